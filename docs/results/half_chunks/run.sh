#!/bin/bash
# Issue 19: two more execution modes as candidates of evolve sft's per-task choice: whole chunks
# executing 4 of their 8 steps before planning again ("off/4": evolve eval --ensemble off
# --execute 4) and temporal ensembling at D = 2. Each on all 50 validation and all 50 evaluation
# states per task of the eight policies of ../per_task_execution (its run.sh made them; OUT is
# its folder, the four other modes are in its summary.json). summarize.py folds them into
# summary.json, table.py prints the README's table (rules composed from per-task trials, as
# there: each task's trials do not depend on the others'). Measured 2026-12-24, beside other runs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
evolve=${EVOLVE:-build/bin/evolve}
out=${OUT:-/tmp/per_task_execution}
extra() {  # extra NAME POLICY SUITE
  mkdir -p "$out/$1"
  for st in validation eval; do
    [ -f "$out/$1/${st}_off_4.json" ] || "$evolve" eval --policy "$2" --suite "$3" --states $st --ensemble off --execute 4 --json "$out/$1/${st}_off_4.json"
    [ -f "$out/$1/${st}_2.json" ] || "$evolve" eval --policy "$2" --suite "$3" --states $st --ensemble 2 --json "$out/$1/${st}_2.json"
  done
}
for s in spatial object goal long; do extra ${s}1 "$out/sft_${s}_1of10.ckpt" $s; done
for b in 0 1; do for seed in 0 1; do extra long50_b${b}_s$seed "$out/long50_b${b}_s$seed.ckpt" long; done; done
# The 50-demo spatial, object and goal policies of ../per_task_execution/run.sh's end-to-end
# part (their checkpoints record the four other modes' validation rates): off/4 on validation
# and evaluation states; suites50.json (folded by hand from those records and these files)
# feeds suites50.py.
for s in spatial object goal; do for b in 0 1; do
  for st in validation eval; do
    [ -f "$out/${s}50_b${b}_${st}_off_4.json" ] || "$evolve" eval --policy "$out/${s}50_b$b.ckpt" --suite $s --states $st --ensemble off --execute 4 --json "$out/${s}50_b${b}_${st}_off_4.json"
  done
done; done
# End to end with the new defaults, long block 0 and 1 (end_to_end/).
for b in 0 1; do
  "$evolve" sft --data "$out/demos_long_50_b$b.hdf5" --out "$out/long50_b${b}_now.ckpt"
  "$evolve" eval --policy "$out/long50_b${b}_now.ckpt" --suite long --json "$here/end_to_end/eval_long50_b$b.json"
done
cd "$here"
python3 suites50.py
python3 summarize.py "1-demo spatial=$out/spatial1" "1-demo object=$out/object1" "1-demo goal=$out/goal1" \
  "1-demo long=$out/long1" "50-demo long, block 0, SFT seed 0=$out/long50_b0_s0" "50-demo long, block 0, SFT seed 1=$out/long50_b0_s1" \
  "50-demo long, block 1, SFT seed 0=$out/long50_b1_s0" "50-demo long, block 1, SFT seed 1=$out/long50_b1_s1"
python3 table.py
