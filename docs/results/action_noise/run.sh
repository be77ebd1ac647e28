#!/bin/bash
# Issue 19 lever: more execution noise in the demonstrations (`evolve demos --action-noise`,
# default 0.08; the labels stay the expert's commands before it, so the policy sees the
# expert correct a larger drift), 50-demonstration long, seed block 0, SFT defaults otherwise.
# Measured 2026-12-24 beside other runs: 0.15 gives 49,928 frames (0.08: 48,933), final loss
# 2.6439 (0.08: 2.5068), and 69.4% on the evaluation states (per task 82 94 96 68 2 100 54 68 52 78;
# each task as chosen on 10 validation states per task: D = 1 but task 3 whole chunks and
# task 8 D = 0), against 82.8% at 0.08. With `--retries 2` as well (the expert may retry a
# sub-goal its noise made it miss) the same 500 demonstrations were recorded (the same frame
# count and final loss; the files differ in the recorded flag) and the same 69.4%.
# Not a lever; the default stays 0.08.
set -euo pipefail
evolve=${EVOLVE:-build/bin/evolve}
out=${OUT:-/tmp/action_noise}
mkdir -p "$out"
"$evolve" demos --suite long --per-task 50 --seed 0 --action-noise 0.15 --out "$out/demos_long_50_b0_n015.hdf5"
"$evolve" sft --data "$out/demos_long_50_b0_n015.hdf5" --execution-trials 10 --execution-margin 0.2 --out "$out/long50_b0_n015.ckpt"
"$evolve" eval --policy "$out/long50_b0_n015.ckpt" --suite long --json "$out/eval_long50_b0_noise015.json"
