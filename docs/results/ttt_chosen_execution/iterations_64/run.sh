#!/bin/bash
# How the files here were made (from the repository root, after the cell long_1demo_interval_s0
# of docs/experiments/critic_policy_rollouts_reward_peak_temperature_03_group_16_iterations_64.json
# had run): the 1-demo SFT policy and the policies that run kept after 16, 32, 48 and 64
# iterations, each in the execution evolve sft chose per task for that SFT policy (README
# "Half chunks"; TTT samples and the experiment's tables evaluate whole chunks). Then
# table.py prints the README's table beside the whole-chunk figures of the cell's result.json.
set -euo pipefail
E=build/bin/evolve
out=docs/results/ttt_chosen_execution/iterations_64
R=results/lever_critic_policy_rollouts_reward_peak_temperature_03_group_16_iterations_64/long_1demo_interval_s0/run
X=0.5,off,1,0,off,0.5,0,0.5,1,off
$E eval --policy results/shared/default/sft_long_1of10.ckpt --suite long --execution $X --json $out/long_sft.json
for c in policy_iter_0016 policy_iter_0032 policy_iter_0048 policy_iter_0064; do
  $E eval --policy $R/$c.ckpt --suite long --execution $X --json $out/long_critic_s0_$c.json
done
python3 $out/table.py
