#!/bin/bash
# Issue 16 probe (offline; mix.cc beside this script, built against build/learner/nn/libevolve_nn.a): the final TTT weights interpolated half way back to the SFT start (WiSE-FT,
# alpha 0.5 fixed beforehand), evaluated on the 50 evaluation states per task, whole chunks.
cd /work/main
for exp in lever_critic_policy_rollouts_reward_peak_tau_09_temperature_05 lever_critic_policy_rollouts_reward_peak_truncate_temperature_05; do
  for suite in spatial goal; do
    for s in 0 1 2; do
      run=results/$exp/${suite}_1demo_interval_s$s/run
      [ -f $run/policy_latest.ckpt ] && [ -f results/$exp/${suite}_1demo_interval_s$s/result.json ] || continue
      out=/work/exp/wise/${exp}_${suite}_s$s
      [ -f $out.json ] && continue
      /work/exp/wise/mix results/shared/default/sft_${suite}_1of10.ckpt $run/policy_latest.ckpt 0.5 $out.ckpt
      build/bin/evolve eval --policy $out.ckpt --suite $suite --ensemble off --json $out.json > $out.log 2>&1
    done
  done
done
echo done
