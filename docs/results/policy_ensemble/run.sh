#!/bin/bash
# Issue 19 lever: a policy ensemble over SFT seeds (`evolve eval --policy a.ckpt,b.ckpt`: a
# product of experts acting on the mean of the members' log-probabilities), 50-demonstration
# long, seed block 0, SFT defaults (256 wide, 6000 steps, the execution chosen on 10 validation
# states per task: D = 1 for both seeds). After the SFT seed alone moved one task by 52 points.
# Measured 2026-12-24, nothing else running: SFT seed 0 4:00 wall with its choice (validation
# 59 / 76 / 78 / 79 %, as before), seed 1 3:56 (60 / 72 / 71 / 76 %); evaluation
#   seed 0 alone      82.8%  86 100 100 72 26 100 78 100 66 100   (64 s)
#   seed 1 alone      77.6%  66 92 90 84 40 100 66 68 72 98       (72 s)
#   both, ensembled   79.0%  60 92 100 76 22 100 76 88 80 96      (110 s)
# The ensemble is below the mean of its members (80.2): not a lever.
set -euo pipefail
evolve=${EVOLVE:-build/bin/evolve}
out=${OUT:-/tmp/policy_ensemble}
mkdir -p "$out"
"$evolve" demos --suite long --per-task 50 --seed 0 --out "$out/demos_long_50_b0.hdf5"
for s in 0 1; do
  "$evolve" sft --data "$out/demos_long_50_b0.hdf5" --seed $s --execution-trials 10 --execution-choice suite --out "$out/long50_b0_s$s.ckpt"
  "$evolve" eval --policy "$out/long50_b0_s$s.ckpt" --suite long --json "$out/eval_s$s.json"
done
"$evolve" eval --policy "$out/long50_b0_s0.ckpt,$out/long50_b0_s1.ckpt" --suite long --json "$out/eval_s0s1.json"
