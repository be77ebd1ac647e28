#!/bin/bash
# Issue 19 lever: the instruction embedding with word pairs (`evolve sft --bigrams 1`), one
# change against the 50-demo SFT policy of the README (seed block 0, every other flag the
# default). Long tasks 2 and 8 share five of their instructions' words, and whatever data
# favours one costs the other; a bag of words cannot read their order.
# Usage: docs/results/bigrams/run.sh [SUITE[:SFT_SEED]...]   (default: long, SFT seed 0)
# Writes SUITE_bigrams.eval.json (SUITE_bigrams_sftSEED.eval.json for a seed other than 0) here; the checkpoints go to RUN_ROOT (default /tmp/bigrams);
# a finished step is not rerun.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
evolve=${EVOLVE:-$root/build/bin/evolve}
runs=${RUN_ROOT:-/tmp/bigrams}
mkdir -p "$runs"
suites=("$@"); [ ${#suites[@]} -gt 0 ] || suites=(long)
for arg in "${suites[@]}"; do
  suite=${arg%%:*}; seed=0; [ "$arg" != "$suite" ] && seed=${arg#*:}
  tag=${suite}_bigrams; [ "$seed" = 0 ] || tag=${tag}_sft$seed
  data=$root/results/shared/default/demos_${suite}_50.hdf5
  [ -f "$data" ] || { echo "no demonstrations at $data: run 'evolve experiment run sft50 --cell ${suite}_50demo_interval_s0' first" >&2; exit 2; }
  [ -f "$here/$tag.eval.json" ] && { echo "$tag: done"; continue; }
  ckpt=$runs/sft_${suite}_50_bigrams.ckpt; [ "$seed" = 0 ] || ckpt=$runs/sft_${suite}_50_bigrams_sft$seed.ckpt
  [ -f "$ckpt" ] || "$evolve" sft --data "$data" --execution-trials 10 --execution-choice suite --out "$ckpt" --bigrams 1 --seed "$seed" > "$runs/sft_$tag.log" 2>&1
  "$evolve" eval --ensemble off --policy "$ckpt" --suite "$suite" --json "$here/$tag.eval.json" > "$runs/eval_$tag.log" 2>&1
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(sys.argv[2], d['success_rate'], [t['success_rate'] for t in d['tasks']])" \
    "$here/$tag.eval.json" "$tag"
done
