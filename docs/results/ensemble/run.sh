#!/bin/bash
# Issue 19 lever: temporal ensembling at evaluation (`evolve eval --execute 1 --ensemble D`),
# measured on the SFT policies of the README, one change at a time against the plain chunks.
# Usage: docs/results/ensemble/run.sh [NAME...]   (default: every row of rows.txt)
# Each row of rows.txt: NAME POLICY SUITE [eval flags]. POLICY is a path under the repository,
# or sft50:SUITE[:SEED[:BLOCK]] for the 50-demo SFT policy of that suite (demonstrations from seed
# block BLOCK, default 0; `evolve sft` defaults at SFT seed SEED; made here when missing, in RUN_ROOT). The evaluations go to RUN_ROOT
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
      local rest=${1#sft50:} suite seed=0 block=0
      IFS=: read -r suite seed block <<< "$rest"
      seed=${seed:-0}; block=${block:-0}
      local tag=""; [ "$block" != 0 ] && tag=_b$block
      local data=$shared/demos_${suite}_50$tag.hdf5 ckpt=$runs/sft_${suite}_50of50_seed$seed$tag.ckpt
      if [ ! -f "$data" ]; then
        "$evolve" demos --suite "$suite" --per-task 50 --seed "$block" --out "$runs/demos_${suite}_50$tag.partial.hdf5" > "$runs/demos_$suite$tag.log" 2>&1
        mv "$runs/demos_${suite}_50$tag.partial.hdf5" "$data"
      fi
      [ -f "$ckpt" ] || "$evolve" sft --data "$data" --demos-per-task 50 --seed "$seed" --execution-trials 10 --execution-choice suite --out "$ckpt" > "$runs/sft_${suite}_$seed$tag.log" 2>&1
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
if ("--states validation" in flags) != (d.get("states") == "validation"):
    sys.exit("%s: %s was made on other init states than its row's flags (%s) say" % (name, out, flags))
# The rate over each task's first 10 states: what evolve sft's choice of execution sees
# (--execution-trials 10), read from a row of more trials without running it again.
first = [t["success"] for t in d.get("trials", []) if t["trial"] < 10]
rows[name] = {"policy": policy, "suite": suite, "flags": flags, "states": d.get("states", "eval"), "success_rate": d["success_rate"],
              "success_first10": sum(first) / len(first) if first else None,
              "tasks": [t["success_rate"] for t in d["tasks"]]}
json.dump(dict(sorted(rows.items())), open(path, "w"), indent=1)
print(name, d["success_rate"], [t["success_rate"] for t in d["tasks"]])
PY
done < "$here/rows.txt"
