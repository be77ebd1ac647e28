#!/bin/bash
# Issue 19: the 256-wide head on every 50-demonstration suite (README, "A 256-wide head for
# every 50-demonstration policy"). For each suite and demonstration seed block: record 50
# demonstrations per task, SFT with --hidden 256 (now the default for 1,500 frames per task
# and more; everything else the defaults, the execution chosen on validation states), and
# evaluate with the defaults (and goal in whole chunks too). Outputs go to RUN_ROOT (default
# /tmp/width256); summary.json here collects them. A finished step is not rerun.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
evolve=${EVOLVE:-$root/build/bin/evolve}
runs=${RUN_ROOT:-/tmp/width256}
mkdir -p "$runs"
cd "$runs"
for s in spatial object goal; do
  for b in 0 1; do
    [ -f demos_${s}_50_b$b.hdf5 ] || "$evolve" demos --suite $s --per-task 50 --seed $b --out demos_${s}_50_b$b.hdf5 > demos_${s}_b$b.log 2>&1
    [ -f sft_${s}_50_b${b}_h256.ckpt ] || "$evolve" sft --data demos_${s}_50_b$b.hdf5 --hidden 256 --execution-trials 10 --execution-choice suite --out sft_${s}_50_b${b}_h256.ckpt > sft_${s}_b${b}_h256.log 2>&1
    [ -f eval_${s}_b${b}_h256.json ] || "$evolve" eval --policy sft_${s}_50_b${b}_h256.ckpt --suite $s --json eval_${s}_b${b}_h256.json > eval_${s}_b${b}_h256.log 2>&1
    if [ $s = goal ]; then
      [ -f evaloff_${s}_b${b}_h256.json ] || "$evolve" eval --policy sft_${s}_50_b${b}_h256.ckpt --suite $s --ensemble off --json evaloff_${s}_b${b}_h256.json > evaloff_${s}_b${b}_h256.log 2>&1
    fi
  done
done
python3 - "$here/summary.json" <<'PY'
import glob, json, os, re, sys
rows = {}
for ev in sorted(glob.glob("eval*_h256.json")):
    name = ev[:-len(".json")]
    m = re.fullmatch(r"eval(?:off)?_(spatial|object|goal)_b(\d)_h256\.json", ev)
    if not m: continue
    suite, block = m.groups()
    d = json.load(open(ev))
    log = open("sft_%s_b%s_h256.log" % (suite, block)).read().replace("\r", "\n")
    rows[name] = {"suite": suite, "block": int(block), "ensemble": "off" if name.startswith("evaloff") else "auto",
                  "success_rate": d["success_rate"], "tasks": [t["success_rate"] for t in d["tasks"]],
                  "sft": [l for l in log.splitlines() if l.startswith("sft: ")]}
json.dump(rows, open(sys.argv[1], "w"), indent=1)
PY
