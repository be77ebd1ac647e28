#!/usr/bin/env python3
"""Prints the README's table: the critic's 64-iteration long run (seed 0), its kept policies
in whole chunks (the cell's result.json) and in the chosen execution (the files here)."""
import json, os
here = os.path.dirname(os.path.abspath(__file__))
root = os.path.join(here, '..', '..', '..', '..')
r = json.load(open(os.path.join(root, 'results', 'lever_critic_policy_rollouts_reward_peak_temperature_03_group_16_iterations_64',
                                'long_1demo_interval_s0', 'result.json')))
whole = {0: (100 * r['sft_success'], [t['sft'] for t in r['tasks']])}
for k in r['ttt_by_iteration']:
    whole[k['iterations']] = (100 * k['success'], k['tasks'])
def chosen(name):
    d = json.load(open(os.path.join(here, name)))
    return 100 * d['success_rate'], [t['success_rate'] for t in d['tasks']]
pct = lambda v: ' '.join('%d' % round(100 * x) for x in v)
sft_c = chosen('long_sft.json')
print('| long, critic, seed 0 | whole chunks (gain) | tasks 0-9 | chosen execution (gain) | tasks 0-9 |')
print('|---|---|---|---|---|')
for it in sorted(whole):
    c = sft_c if it == 0 else chosen('long_critic_s0_policy_iter_%04d.json' % it)
    w = whole[it]
    print('| %s | %.1f (%+.1f) | %s | %.1f (%+.1f) | %s |' % ('SFT' if it == 0 else '%d iterations' % it, w[0], w[0] - whole[0][0],
                                                        pct(w[1]), c[0], c[0] - sft_c[0], pct(c[1])))
