#!/bin/bash
# Issue 19 lever: temporal ensembling at evaluation (`evolve eval --execute 1 --ensemble D`),
# measured on the SFT policies of the README, one change at a time against the plain chunks.
# Usage: docs/results/ensemble/run.sh [NAME...]   (default: every row of rows.txt)
# Each row of rows.txt: NAME POLICY SUITE [eval flags]. POLICY is a path under the repository,
# or sft50:SUITE[:SEED] for the 50-demo SFT policy of that suite (demonstrations from seed block
# 0, `evolve sft` defaults, made here when missing, in RUN_ROOT). The evaluations go to RUN_ROOT
# (default /tmp/ensemble); summary.json here collects every finished row (suite rate and per
# task); a finished row is not rerun. SUMMARY_ONLY=1 summarises the finished rows and runs nothing.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
evolve=${EVOLVE:-$root/build/bin/evolve}
runs=${RUN_ROOT:-/tmp/ensemble}
mkdir -p "$runs"
shared=$root/results/shared/default
policy_path() {  # POLICY spec -> checkpoint path (made when missing)
  case "$1" in
    sft50:*)
      local rest=${1#sft50:} suite seed=0
      suite=${rest%%:*}; [ "$rest" != "$suite" ] && seed=${rest#*:}
      local data=$shared/demos_${suite}_50.hdf5 ckpt=$runs/sft_${suite}_50of50_seed$seed.ckpt
      if [ ! -f "$data" ]; then
        "$evolve" demos --suite "$suite" --per-task 50 --seed 0 --out "$runs/demos_${suite}_50.partial.hdf5" > "$runs/demos_$suite.log" 2>&1
        mv "$runs/demos_${suite}_50.partial.hdf5" "$data"
      fi
      [ -f "$ckpt" ] || "$evolve" sft --data "$data" --demos-per-task 50 --seed "$seed" --out "$ckpt" > "$runs/sft_${suite}_$seed.log" 2>&1
      echo "$ckpt" ;;
    *) echo "$root/$1" ;;
  esac
}
while read -r name policy suite flags; do
  [ -z "$name" ] || [ "${name:0:1}" = "#" ] && continue
  if [ $# -gt 0 ] && [[ " $* " != *" $name "* ]]; then continue; fi
  out=$runs/$name.eval.json
  if [ ! -f "$out" ]; then
    [ "${SUMMARY_ONLY:-0}" = 1 ] && continue
    ckpt=$(policy_path "$policy")
    # shellcheck disable=SC2086
    "$evolve" eval --policy "$ckpt" --suite "$suite" $flags --json "$out" > "$runs/$name.log" 2>&1
  fi
  python3 - "$here/summary.json" "$out" "$name" "$policy" "$suite" "$flags" <<'PY'
import json, os, sys
path, out, name, policy, suite, flags = sys.argv[1:]
rows = json.load(open(path)) if os.path.exists(path) else {}
d = json.load(open(out))
rows[name] = {"policy": policy, "suite": suite, "flags": flags, "success_rate": d["success_rate"],
              "tasks": [t["success_rate"] for t in d["tasks"]]}
json.dump(dict(sorted(rows.items())), open(path, "w"), indent=1)
print(name, d["success_rate"], [t["success_rate"] for t in d["tasks"]])
PY
done < "$here/rows.txt"
