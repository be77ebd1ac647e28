#!/bin/bash
# #18 §4: how many actions the safety limits clamp, and how many rollouts they end unsafe, in
# the first two TTT iterations (full horizon) of every suite (the 1-demo SFT policy sampled at T = 1.0, all 10
# tasks, group 8: 80 rollouts; oracle reward, which does not change iteration 0's rollouts).
B=/work/exp/bin36/evolve
cd /work/exp/safety
for s in spatial object goal long; do
  [ -f audit_$s.json ] && continue
  echo '{"safety_limits": true, "iterations": 2, "horizon_stages": false}' > cfg_$s.json
  $B ttt --suite $s --policy /work/main/results/shared/default/sft_${s}_1of10.ckpt --reward oracle --critics 0 \
    --config cfg_$s.json --tasks all --out run_$s --no-eval > ttt_$s.log 2>&1
  $B audit --run run_$s --json audit_$s.json > audit_$s.log 2>&1
done
echo done > all.done
