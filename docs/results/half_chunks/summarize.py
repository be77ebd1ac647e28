#!/usr/bin/env python3
"""Folds the evaluations of run.sh (per policy: validation_M.json and eval_M.json for M in
off_4, 2) into summary.json, as ../per_task_execution/summarize.py does for the other four
modes: per policy and mode, each task's validation trials as a string of 0/1 (trial order)
and each task's success on the evaluation states."""
import json
import sys

MODES = {'off/4': 'off_4', '2': '2'}


def main():
    out = {}
    for arg in sys.argv[1:]:
        name, folder = arg.split('=')
        entry = {'validation': {}, 'eval': {}}
        for m, f in MODES.items():
            v = json.load(open(f'{folder}/validation_{f}.json'))
            bits = [['0'] * v['trials_per_task'] for _ in v['tasks']]
            for x in v['trials']:
                bits[x['task']][x['trial']] = '1' if x['success'] else '0'
            entry['validation'][m] = [''.join(b) for b in bits]
            entry['eval'][m] = [t['success_rate'] for t in json.load(open(f'{folder}/eval_{f}.json'))['tasks']]
        out[name] = entry
    json.dump(out, open('summary.json', 'w'), indent=1)


main()
