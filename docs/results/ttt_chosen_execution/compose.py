#!/usr/bin/env python3
"""The whole-chunk TTT runs' final policies evaluated in the execution evolve sft chose per
task for the 1-demo SFT policy (README "Half chunks"), composed task by task: whole-chunk
tasks from each run's own result.json, the others from the evaluations here (run.sh). Prints
the table of README "TTT in the execution the table measures"."""
import json, os
here = os.path.dirname(os.path.abspath(__file__))
root = os.path.join(here, '..', '..', '..')
modes = {'long': ['0.5', 'off', '1', '0', 'off', '0.5', '0', '0.5', '1', 'off'],
         'spatial': ['0', '1', 'off', 'off4', 'off', '0', 'off', 'off', '0', '0']}
runs = {('long', 'oracle'): 'lever_oracle_temperature_03_group_16/long_1demo_oracle_s%d',
        ('long', 'critic'): 'lever_critic_policy_rollouts_reward_peak_temperature_03_group_16/long_1demo_interval_s%d',
        ('spatial', 'oracle'): 'lever_oracle_temperature_03_group_16/spatial_1demo_oracle_s%d',
        ('spatial', 'critic'): 'lever_critic_policy_rollouts_reward_peak_temperature_05_group_16/spatial_1demo_interval_s%d'}
sft_chosen = {'long': 61.0, 'spatial': 92.6}  # evolve eval --execution (the same composition)
def mean_sd(x):
    m = sum(x) / len(x)
    return m, (sum((v - m) ** 2 for v in x) / (len(x) - 1)) ** 0.5
print('| suite, reward | SFT whole / chosen | after TTT in whole chunks (seeds 0 / 1 / 2) | the same policies in the chosen execution | gain whole | gain chosen |')
print('|---|---|---|---|---|---|')
for (suite, kind), pat in runs.items():
    whole, chosen = [], []
    for s in range(3):
        r = json.load(open(os.path.join(root, 'results', pat % s, 'result.json')))
        per = {'off': {t['name']: t['ttt'] for t in r['tasks']}}
        names = [t['name'] for t in r['tasks']]
        for m in set(modes[suite]) - {'off'}:
            d = json.load(open(os.path.join(here, '%s_%s_s%d_%s.json' % (suite, kind, s, m))))
            per[m] = {t['name']: t['success_rate'] for t in d['tasks']}
        whole.append(100 * r['ttt_success'])
        chosen.append(10 * sum(per[modes[suite][i]][names[i]] for i in range(10)))
        sft_whole = 100 * r['sft_success']
    gw, gc = mean_sd([w - sft_whole for w in whole]), mean_sd([c - sft_chosen[suite] for c in chosen])
    print('| %s, %s | %.1f / %.1f | %s | %s | %+.1f ± %.1f | %+.1f ± %.1f |' % (
        suite, kind, sft_whole, sft_chosen[suite], ' / '.join('%.1f' % w for w in whole),
        ' / '.join('%.1f' % c for c in chosen), gw[0], gw[1], gc[0], gc[1]))
