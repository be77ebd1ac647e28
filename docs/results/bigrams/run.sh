#!/bin/bash
# Issue 19 lever: the instruction embedding with word pairs (`evolve sft --bigrams 1`), one
# change against the 50-demo SFT policy of the README (seed block 0, every other flag the
# default). Long tasks 2 and 8 share five of their instructions' words, and whatever data
# favours one costs the other; a bag of words cannot read their order.
# Usage: docs/results/bigrams/run.sh [SUITE...]   (default: long)
# Writes SUITE_bigrams.eval.json here; the checkpoints go to RUN_ROOT (default /tmp/bigrams);
# a finished step is not rerun.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
evolve=${EVOLVE:-$root/build/bin/evolve}
runs=${RUN_ROOT:-/tmp/bigrams}
mkdir -p "$runs"
suites=("$@"); [ ${#suites[@]} -gt 0 ] || suites=(long)
for suite in "${suites[@]}"; do
  data=$root/results/shared/default/demos_${suite}_50.hdf5
  [ -f "$data" ] || { echo "no demonstrations at $data: run 'evolve experiment run sft50 --cell ${suite}_50demo_interval_s0' first" >&2; exit 2; }
  [ -f "$here/${suite}_bigrams.eval.json" ] && { echo "$suite: done"; continue; }
  ckpt=$runs/sft_${suite}_50_bigrams.ckpt
  [ -f "$ckpt" ] || "$evolve" sft --data "$data" --out "$ckpt" --bigrams 1 > "$runs/sft_$suite.log" 2>&1
  "$evolve" eval --policy "$ckpt" --suite "$suite" --json "$here/${suite}_bigrams.eval.json" > "$runs/eval_$suite.log" 2>&1
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(sys.argv[2], d['success_rate'], [t['success_rate'] for t in d['tasks']])" \
    "$here/${suite}_bigrams.eval.json" "$suite"
done
