#!/bin/bash
# Issue 15. The whole 1-demo pipeline at 7 physics substeps per control step (timestep 1/140 s):
# demonstrations, SFT and evaluation all at that setting, against the published figures.
set -e
cd /work/main
E=build/bin/evolve
P=timestep=0.0071428571428571
for s in spatial long; do
  $E demos --suite $s --per-task 10 --seed 0 --physics $P --out /work/exp/ph7/demos_$s.hdf5 > /work/exp/ph7/demos_$s.log 2>&1
  $E sft --data /work/exp/ph7/demos_$s.hdf5 --demos-per-task 1 --execution-trials 0 --hidden 128 --out /work/exp/ph7/sft_$s.ckpt > /work/exp/ph7/sft_$s.log 2>&1
  $E eval --policy /work/exp/ph7/sft_$s.ckpt --suite $s --ensemble off --physics $P --json /work/exp/ph7/eval_$s.json > /work/exp/ph7/eval_$s.log 2>&1
done
echo done
