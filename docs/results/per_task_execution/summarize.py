#!/usr/bin/env python3
"""Folds the evaluations of run.sh (one folder per policy: validation_M.json and eval_M.json
for M in off, 0, 0.5, 1, from `evolve eval --states validation|eval --ensemble M`) into
summary.json: per policy and mode, each task's validation trials as a string of 0/1 (trial
order) and each task's success on the evaluation states."""
import json
import sys

MODES = ['off', '0', '0.5', '1']


def main():
    out = {}
    for arg in sys.argv[1:]:
        name, folder = arg.split('=')
        entry = {'validation': {}, 'eval': {}}
        for m in MODES:
            v = json.load(open(f'{folder}/validation_{m}.json'))
            tasks = [t['name'] for t in v['tasks']]
            bits = {t: ['0'] * v['trials_per_task'] for t in range(len(tasks))}
            index = {i: k for k, i in enumerate(v.get('task_indices', range(len(tasks))))}
            for x in v['trials']:
                bits[index[x['task']]][x['trial']] = '1' if x['success'] else '0'
            entry['validation'][m] = [''.join(bits[t]) for t in range(len(tasks))]
            entry['tasks'] = tasks
            e = json.load(open(f'{folder}/eval_{m}.json'))
            entry['eval'][m] = [t['success_rate'] for t in e['tasks']]
        out[name] = entry
    json.dump(out, open('summary.json', 'w'), indent=1)


main()
