#!/usr/bin/env python3
"""The 50-demo spatial, object and goal policies of ../per_task_execution/end_to_end under the
five-mode per-task rule: suites50.json holds each checkpoint's four recorded validation rates
per task (50 states), off/4's on the same states and on the evaluation states, and the modes
chosen before; the evaluation-state rates of the modes chosen before are that folder's
eval_*.json. Prints each policy's choice and its evaluation-state success, before and now."""
import json

MODES = ['off', '0', '0.5', '1', 'off/4']


def main():
    for name, p in json.load(open('suites50.json')).items():
        v, nt = p['validation'], len(p['tasks'])
        suite = max(range(5), key=lambda i: (sum(v[MODES[i]]), -i))
        pick = []
        for t in range(nt):
            b = max(range(5), key=lambda i: (v[MODES[i]][t], -i))
            pick.append(MODES[b] if v[MODES[b]][t] - v[MODES[suite]][t] > 1e-9 else MODES[suite])
        before = json.load(open(f'../per_task_execution/end_to_end/eval_{name}.json'))
        rates = {t['name']: t['success_rate'] for t in before['tasks']}
        now = 0.0
        for t, old, new in zip(range(nt), p['chosen_before'], pick):
            if old == new:
                now += rates[p['tasks'][t]]
            else:
                assert new == 'off/4', (name, t, old, new)
                now += p['eval_off/4'][t]
        print(f'{name}: before {100 * before["success_rate"]:.1f} ({" ".join(p["chosen_before"])}), '
              f'now {100 * now / nt:.1f} ({" ".join(pick)})')


main()
