#!/bin/bash
# How the files here were made (from the repository root, after the whole-chunk experiments
# lever_oracle_temperature_03_group_16, lever_critic_policy_rollouts_reward_peak_temperature_03_group_16
# (long) and lever_critic_policy_rollouts_reward_peak_temperature_05_group_16 (spatial) had run):
# 1. their final policies in each mode the 1-demo SFT policy chose for some task, on those
#    tasks' evaluation states (compose.py adds the whole-chunk tasks from each result.json);
# 2. the pilot: the oracle in groups of 16 at 0.3 on long, sampling in the chosen execution
#    (TttConfig "execution"), seed 0 (pilot_long_oracle_s0/);
# 3. the cells of docs/experiments/*_chosen_execution.json through evolve experiment.
set -euo pipefail
E=build/bin/evolve
out=docs/results/ttt_chosen_execution
run() { # name checkpoint suite mode tasks
  if [ "$4" = off4 ]; then a="--ensemble off --execute 4"; else a="--ensemble $4"; fi
  $E eval --policy $2 --suite $3 --tasks $5 $a --json $out/$1_$4.json
}
for s in 0 1 2; do
  for kind in oracle critic; do
    if [ $kind = oracle ]; then L=results/lever_oracle_temperature_03_group_16/long_1demo_oracle_s$s/run/policy_latest.ckpt
    else L=results/lever_critic_policy_rollouts_reward_peak_temperature_03_group_16/long_1demo_interval_s$s/run/policy_latest.ckpt; fi
    run long_${kind}_s$s $L long 0 3,6
    run long_${kind}_s$s $L long 0.5 0,5,7
    run long_${kind}_s$s $L long 1 2,8
    if [ $kind = oracle ]; then P=results/lever_oracle_temperature_03_group_16/spatial_1demo_oracle_s$s/run/policy_latest.ckpt
    else P=results/lever_critic_policy_rollouts_reward_peak_temperature_05_group_16/spatial_1demo_interval_s$s/run/policy_latest.ckpt; fi
    run spatial_${kind}_s$s $P spatial 0 0,5,8,9
    run spatial_${kind}_s$s $P spatial 1 1
    run spatial_${kind}_s$s $P spatial off4 3
  done
done
python3 $out/compose.py
# 2. The pilot (its config.json here):
#   evolve ttt --suite long --policy results/shared/default/sft_long_1of10.ckpt --config pilot.json \
#     --out RUN --trials 50 --actors 3 --critics 0
#   with {"group": 16, "horizon_stages": true, "reward": "oracle", "seed": 0, "suite": "long", "temperature": 0.3,
#         "execution": ["0.5","off","1","0","off","0.5","0","0.5","1","off"]}
# 3. The cells:
for f in docs/experiments/*_chosen_execution.json; do $E experiment run --spec $f; done
