#!/bin/bash
# Issue 19 probe: does temporal ensembling at D = 2 beat D = 1 for 50-demo long? Validation states only.
cd /work/main
for c in h384 s9000; do for d in 1 2; do
  build/bin/evolve eval --policy /work/exp/g/sft_long_50_b0_$c.ckpt --suite long --states validation --ensemble $d --json /work/exp/d2/val_${c}_D$d.json > /work/exp/d2/val_${c}_D$d.log 2>&1
done; done
echo done
