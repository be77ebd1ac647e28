#!/bin/bash
# SFT seed 1 on spatial at both settings: how much of the 7-substep gap is SFT's own seed spread.
set -e
cd /work/main
E=build/bin/evolve
P=timestep=0.0071428571428571
$E sft --data /work/exp/ph7/demos_spatial.hdf5 --demos-per-task 1 --execution-trials 0 --hidden 128 --seed 1 --out /work/exp/ph7/sft_spatial_s1.ckpt > /work/exp/ph7/sft_spatial_s1.log 2>&1
$E eval --policy /work/exp/ph7/sft_spatial_s1.ckpt --suite spatial --ensemble off --physics $P --json /work/exp/ph7/eval_spatial_s1.json > /work/exp/ph7/eval_spatial_s1.log 2>&1
$E sft --data results/shared/default/demos_spatial_10.hdf5 --demos-per-task 1 --execution-trials 0 --hidden 128 --seed 1 --out /work/exp/ph7/sft_spatial_default_s1.ckpt > /work/exp/ph7/sft_spatial_default_s1.log 2>&1
$E eval --policy /work/exp/ph7/sft_spatial_default_s1.ckpt --suite spatial --ensemble off --json /work/exp/ph7/eval_spatial_default_s1.json > /work/exp/ph7/eval_spatial_default_s1.log 2>&1
echo done
