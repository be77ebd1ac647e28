#!/bin/bash
# Issue 19 lever: the policy at the cameras' own 128 px instead of 64 (four times the pixels
# of each small object), 50-demonstration long, seed block 0, every other flag the default.
# Measured 2026-12-24 beside a TTT cell: SFT 14:10 wall (5.1 GB peak), validation (first 10
# states per task) whole 49 / D0 75 / D0.5 77 / D1 63 % (64 px: 59 / 76 / 78 / 79), chosen
# D = 0.5; evaluation 75.0% (64 px with its chosen D = 1: 82.8%).
set -euo pipefail
evolve=${EVOLVE:-build/bin/evolve}
out=${OUT:-/tmp/image128}
mkdir -p "$out"
"$evolve" demos --suite long --per-task 50 --seed 0 --out "$out/demos_long_50_b0.hdf5"
"$evolve" sft --data "$out/demos_long_50_b0.hdf5" --image 128 --execution-trials 10 --execution-choice suite --out "$out/long50_b0_img128.ckpt"
"$evolve" eval --policy "$out/long50_b0_img128.ckpt" --suite long --json "$out/eval_long50_b0_img128.json"
