#!/usr/bin/env python3
"""README "TTT in the execution the tables measure", second table: each lever run in the
chosen execution (results/<spec>_chosen_execution/, the pilot for long oracle seed 0) beside
the same seed in whole chunks (results/<spec>/) and that whole-chunk run's policy evaluated in
the chosen execution (compose.py's figures)."""
import json, os, subprocess, sys
here = os.path.dirname(os.path.abspath(__file__))
root = os.path.join(here, '..', '..', '..')
rows = [('long', 'oracle, 0.3', 'lever_oracle_temperature_03_group_16', 'long_1demo_oracle_s%d'),
        ('long', 'critic (peak), 0.3', 'lever_critic_policy_rollouts_reward_peak_temperature_03_group_16', 'long_1demo_interval_s%d'),
        ('spatial', 'oracle, 0.3', 'lever_oracle_temperature_03_group_16', 'spatial_1demo_oracle_s%d'),
        ('spatial', 'critic (peak), 0.5', 'lever_critic_policy_rollouts_reward_peak_temperature_05_group_16', 'spatial_1demo_interval_s%d')]
def load(p):
    return json.load(open(p)) if os.path.exists(p) else None
def chosen_run(exp, cell, s):
    r = load(os.path.join(root, 'results', exp + '_chosen_execution', cell % s, 'result.json'))
    if r: return 100 * r['sft_success'], 100 * r['ttt_success']
    if exp.startswith('lever_oracle') and cell.startswith('long') and s == 0:  # the pilot, before the runner took the key
        b, a = (load(os.path.join(here, 'pilot_long_oracle_s0', f)) for f in ('eval_before.json', 'eval_after.json'))
        return 100 * b['success_rate'], 100 * a['success_rate']
    return None
def fmt(x): return ' / '.join('-' if v is None else '%.1f' % v for v in x)
def gain(x, start):
    g = [v - start for v in x if v is not None]
    if not g: return '-'
    m = sum(g) / len(g)
    sd = (sum((v - m) ** 2 for v in g) / (len(g) - 1)) ** 0.5 if len(g) > 1 else 0
    return '%+.1f ± %.1f (n = %d: %s)' % (m, sd, len(g), ', '.join('%+.1f' % v for v in g))
print('| suite, reward (groups of 16) | SFT, chosen execution | TTT sampling in it, after (seeds 0 / 1 / 2) | gain | the same lever in whole chunks, gain there |')
print('|---|---|---|---|---|')
for suite, what, exp, cell in rows:
    ch = [chosen_run(exp, cell, s) for s in range(3)]
    if not any(ch):
        continue  # not run in the chosen execution
    start = next(c[0] for c in ch if c)
    whole = [load(os.path.join(root, 'results', exp, cell % s, 'result.json')) for s in range(3)]
    w = [100 * r['ttt_success'] for r in whole]
    print('| %s, %s | %.1f | %s | %s | %s |' % (suite, what, start, fmt([c and c[1] for c in ch]),
          gain([c and c[1] for c in ch], start), gain(w, 100 * whole[0]['sft_success'])))
