#!/bin/bash
# Issue 19: each task its own execution. For each policy, the four modes (whole chunks, and
# temporal ensembling at D = 0, 0.5, 1) on all 50 validation and all 50 evaluation states per
# task; summarize.py folds them into summary.json and table.py prints the README's tables
# (the rules composed from them: each task's trials do not depend on the others').
# Policies: the 1-demo SFT policies of every suite (the experiment runner's: demos --per-task
# 10 --seed 0, SFT on the first of each task) and the 50-demo long policies of seed blocks 0
# and 1 at SFT seeds 0 and 1 (SFT defaults). Measured 2026-12-24, beside other runs. The
# evaluation-state files of the 1-demo policies and of block 0 seed 0 were those of
# docs/results/ensemble/summary.json (the same checkpoints and commands; object's whole
# chunks were run again here and matched task by task).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
evolve=${EVOLVE:-build/bin/evolve}
out=${OUT:-/tmp/per_task_execution}
mkdir -p "$out"
modes() {  # modes NAME POLICY SUITE
  mkdir -p "$out/$1"
  for st in validation eval; do
    for m in off 0 0.5 1; do
      [ -f "$out/$1/${st}_$m.json" ] || "$evolve" eval --policy "$2" --suite "$3" --states $st --ensemble $m --json "$out/$1/${st}_$m.json"
    done
  done
}
for s in spatial object goal long; do
  "$evolve" demos --suite $s --per-task 10 --seed 0 --out "$out/demos_${s}_10.hdf5"
  "$evolve" sft --data "$out/demos_${s}_10.hdf5" --demos-per-task 1 --hidden 128 --execution-trials 0 --out "$out/sft_${s}_1of10.ckpt"
  modes ${s}1 "$out/sft_${s}_1of10.ckpt" $s
done
for b in 0 1; do
  "$evolve" demos --suite long --per-task 50 --seed $b --out "$out/demos_long_50_b$b.hdf5"
  for seed in 0 1; do
    "$evolve" sft --data "$out/demos_long_50_b$b.hdf5" --seed $seed --execution-trials 0 --out "$out/long50_b${b}_s$seed.ckpt"
    modes long50_b${b}_s$seed "$out/long50_b${b}_s$seed.ckpt" long
  done
done
# End to end with the defaults (end_to_end/): every 50-demo suite and block (measured here for
# all but long block 1, whose 91.6% is composed from its modes above), then evolve eval.
for s in spatial object goal long; do
  for b in 0 1; do
    [ -f "$out/demos_${s}_50_b$b.hdf5" ] || "$evolve" demos --suite $s --per-task 50 --seed $b --out "$out/demos_${s}_50_b$b.hdf5"
    "$evolve" sft --data "$out/demos_${s}_50_b$b.hdf5" --out "$out/${s}50_b$b.ckpt"
    "$evolve" eval --policy "$out/${s}50_b$b.ckpt" --suite $s --json "$here/end_to_end/eval_${s}50_b$b.json"
  done
done
cd "$here"
python3 summarize.py "1-demo spatial=$out/spatial1" "1-demo object=$out/object1" "1-demo goal=$out/goal1" \
  "1-demo long=$out/long1" "50-demo long, block 0, SFT seed 0=$out/long50_b0_s0" "50-demo long, block 0, SFT seed 1=$out/long50_b0_s1" \
  "50-demo long, block 1, SFT seed 0=$out/long50_b1_s0" "50-demo long, block 1, SFT seed 1=$out/long50_b1_s1"
python3 table.py
