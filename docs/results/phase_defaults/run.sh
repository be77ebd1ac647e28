#!/bin/bash
# Issue 19 lever: the phase input (`evolve sft --phase 1`: the grasp cycles completed so far)
# with today's defaults (256 wide, 6000 steps, the execution chosen on 10 validation states per
# task), 50-demonstration long, seed block 0. It was measured before only in whole chunks
# (62.4% against 61.8%). Measured 2026-12-24, nothing else running: SFT with its choice 4:02 wall, evaluation 65 s; validation
# whole 61 / D0 79 / D0.5 75 / D1 74 % (without the phase: 59 / 76 / 78 / 79), D = 0 chosen;
# evaluation 80.0% (without: 82.8% at its chosen D = 1), per task
# 68 100 88 84 46 100 72 66 84 92 (without: 86 100 100 72 26 100 78 100 66 100).
set -euo pipefail
evolve=${EVOLVE:-build/bin/evolve}
out=${OUT:-/tmp/phase_defaults}
mkdir -p "$out"
"$evolve" demos --suite long --per-task 50 --seed 0 --out "$out/demos_long_50_b0.hdf5"
"$evolve" sft --data "$out/demos_long_50_b0.hdf5" --phase 1 --execution-trials 10 --execution-choice suite --out "$out/long50_b0_phase1.ckpt"
"$evolve" eval --policy "$out/long50_b0_phase1.ckpt" --suite long --json "$out/eval_long50_b0_phase1.json"
