#!/usr/bin/env python3
"""The README's tables of "Half chunks as a candidate" from ../per_task_execution/summary.json
(modes off, 0, 0.5, 1) and summary.json (off/4, 2): the per-task rule of evolve sft (each task
the mode that succeeds most on its own validation states where that beats the suite's best
there; ties to the earlier candidate) over four candidate sets, chosen on validation states
0-24 and scored on 25-49 (held out: what chose the new default), and chosen on all 50 and
scored on the evaluation states."""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'per_task_execution'))
from table import choose, rate  # noqa: E402  (the rule of evolve sft, written once)

SETS = {'four (before)': ['off', '0', '0.5', '1'], '+ off/4 (now)': ['off', '0', '0.5', '1', 'off/4'],
        '+ D = 2': ['off', '0', '0.5', '1', '2'], '+ both': ['off', '0', '0.5', '1', 'off/4', '2']}


def main():
    base = json.load(open('../per_task_execution/summary.json'))
    extra = json.load(open('summary.json'))
    rows = {}
    for name, p in base.items():
        for k in ('validation', 'eval'):
            p[k].update(extra[name][k])
        rows[name] = p
    for title, lo, hi in (('held out: chosen on validation states 0-24, scored on 25-49', 0, 25),
                          ('chosen on all 50 validation states, scored on the 50 evaluation states', 0, 50)):
        print(f'{title}:\n')
        print('| policy | ' + ' | '.join(SETS) + ' | modes chosen per task (now) |')
        print('|---|' + '---|' * (len(SETS) + 1))
        means = [0.0] * len(SETS)
        for name, p in rows.items():
            v, nt = p['validation'], len(p['tasks'])
            cells, now = [], None
            for i, modes in enumerate(SETS.values()):
                pick = choose(v, lo, hi, 0, True, modes)
                if hi == 25:
                    c = 100 * sum(rate(v[modes[pick[t]]][t], 25, 50) for t in range(nt)) / nt
                else:
                    c = 100 * sum(p['eval'][modes[pick[t]]][t] for t in range(nt)) / nt
                cells.append(c)
                means[i] += c / len(rows)
                if i == 1:
                    now = ' '.join(modes[k] for k in pick)
            print(f'| {name} | ' + ' | '.join(f'{c:.1f}' for c in cells) + f' | {now} |')
        print('| mean | ' + ' | '.join(f'{c:.1f}' for c in means) + ' | |\n')
    print('each mode alone on the evaluation states:\n')
    modes = ['off', '0', '0.5', '1', 'off/4', '2']
    print('| policy | ' + ' | '.join(modes) + ' |')
    print('|---|' + '---|' * len(modes))
    for name, p in rows.items():
        print(f'| {name} | ' + ' | '.join(f'{100 * sum(p["eval"][m]) / len(p["tasks"]):.1f}' for m in modes) + ' |')


if __name__ == '__main__':
    main()
