#!/usr/bin/env python3
"""The tables of README "Each task its own execution" from summary.json: for each policy the
evaluation-state success of the suite's choice (the rule before: the best mode over the first
10 validation states of every task) and of the per-task rule (each task the mode that
succeeds most on its own first N validation states where that beats the suite's best there by
more than the margin; ties go to the earlier of off, 0, 0.5, 1), and the same rules chosen on
validation states 0-24 and scored on 25-49 (held out: what chose the default)."""
import json

MODES = ['off', '0', '0.5', '1']


def rate(bits, lo, hi):
    return sum(b == '1' for b in bits[lo:hi]) / (hi - lo)


def choose(val, lo, hi, margin, per_task, modes=MODES):
    """Indices into `modes`: the suite's best on validation states [lo, hi), or per task the
    task's best where it beats the suite's best there by more than `margin` (ties to the
    earlier mode). half_chunks/table.py uses it with more candidates."""
    nt = len(val[modes[0]])
    suite = [sum(rate(val[m][t], lo, hi) for t in range(nt)) for m in modes]
    s = max(range(len(modes)), key=lambda i: (suite[i], -i))
    if not per_task:
        return [s] * nt
    pick = []
    for t in range(nt):
        r = [rate(val[m][t], lo, hi) for m in modes]
        b = max(range(len(modes)), key=lambda i: (r[i], -i))
        pick.append(b if r[b] - r[s] > margin + 1e-9 else s)
    return pick


def main():
    d = json.load(open('summary.json'))
    print('| policy | suite\'s choice on 10 states (before) | per task on 50 states, margin 0 (now) | modes chosen per task |')
    print('|---|---|---|---|')
    for name, p in d.items():
        nt = len(p['tasks'])
        ev = lambda pick: 100 * sum(p['eval'][MODES[pick[t]]][t] for t in range(nt)) / nt
        before, now = choose(p['validation'], 0, 10, 0, False), choose(p['validation'], 0, 50, 0, True)
        print(f'| {name} | {ev(before):.1f} ({MODES[before[0]]}) | **{ev(now):.1f}** | {" ".join(MODES[i] for i in now)} |')
    print()
    print('Held out: chosen on validation states 0-24, scored on 25-49 (no evaluation state involved):')
    print()
    print('| policy | suite\'s choice | per task, margin 0 | 0.05 | 0.1 | 0.2 |')
    print('|---|---|---|---|---|---|')
    for name, p in d.items():
        v = p['validation']
        nt = len(p['tasks'])
        held = lambda pick: 100 * sum(rate(v[MODES[pick[t]]][t], 25, 50) for t in range(nt)) / nt
        cells = [held(choose(v, 0, 25, 0, False))] + [held(choose(v, 0, 25, m, True)) for m in (0, 0.05, 0.1, 0.2)]
        print(f'| {name} | ' + ' | '.join(f'{c:.1f}' for c in cells) + ' |')


if __name__ == '__main__':
    main()
