#!/bin/bash
# Issue 19: the 50-demonstration long policy with the SFT defaults at two SFT seeds per
# demonstration block (how much of the 85% target is the seed), and `--views 2` (one image
# tower per camera, measured before only in whole chunks) with today's defaults.
# Measured 2026-12-24 (beside other runs; SFT 4-8 min wall each), the execution chosen on 10
# validation states per task over the suite (block 0 seeds 0 and 1: ../policy_ensemble/eval_s0.json, eval_s1.json):
#   block 0, SFT seed 0   82.8%  86 100 100 72 26 100 78 100 66 100  (D = 1)
#   block 0, SFT seed 1   77.6%  66 92 90 84 40 100 66 68 72 98      (D = 1)
#   block 1, SFT seed 0   87.8%  72 98 88 98 74 100 92 84 78 94      (D = 0.5)
#   block 1, SFT seed 1   79.8%  70 96 42 94 20 100 90 90 98 98      (D = 0.5)
#   block 0, --views 2    78.6%  68 86 98 92 42 100 60 80 70 90      (D = 1 for every task)
set -euo pipefail
evolve=${EVOLVE:-build/bin/evolve}
out=${OUT:-/tmp/sft_seeds_long50}
mkdir -p "$out"
for b in 0 1; do
  "$evolve" demos --suite long --per-task 50 --seed $b --out "$out/demos_long_50_b$b.hdf5"
  for s in 0 1; do
    "$evolve" sft --data "$out/demos_long_50_b$b.hdf5" --seed $s --execution-trials 10 --execution-choice suite --out "$out/long50_b${b}_s$s.ckpt"
    "$evolve" eval --policy "$out/long50_b${b}_s$s.ckpt" --suite long --json "$out/eval_long50_b${b}_s$s.json"
  done
done
"$evolve" sft --data "$out/demos_long_50_b0.hdf5" --views 2 --execution-trials 10 --execution-choice suite --out "$out/long50_b0_views2.ckpt"
"$evolve" eval --policy "$out/long50_b0_views2.ckpt" --suite long --json "$out/eval_long50_b0_views2.json"
