#!/usr/bin/env bash
# The smoke test of a new cluster (issue 18 §5), on one Slurm allocation, one task per node:
#   1. `evolve doctor` on every task's node (EGL, UDP buffers, multicast, key, disk, CPU);
#   2. `evolve netcheck` between every pair of tasks: ping loss, latency p50/p99, and the
#      loss and MB/s of a 7.5 MB weight-sized burst, both directions;
#   3. with --policy and --critic: one TTT iteration across every task (evolve_ttt.sbatch,
#      one actor per task);
# then one table. Exit 0 only when every check passed.
#
#   sbatch --nodes=N --ntasks-per-node=1 deploy/slurm/smoke.sbatch --out DIR [--policy P.ckpt --critic C.ckpt]
#
# EVOLVE_BIN and LCM_URL as for evolve_ttt.sbatch; DIR must be on a shared file system.
#SBATCH --job-name=evolve-smoke
#SBATCH --output=evolve-smoke-%j.out
set -uo pipefail
out="" policy="" critic=""
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --policy) policy="$2"; shift 2 ;;
    --critic) critic="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "smoke.sbatch: unknown argument $1 (accepted: --out --policy --critic)" >&2; exit 2 ;;
  esac
done
[ -n "$out" ] || { echo "smoke.sbatch: --out is required" >&2; exit 2; }
bin="${EVOLVE_BIN:-${SLURM_SUBMIT_DIR:-$PWD}/build/bin}"
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -f "$here/evolve_ttt.sbatch" ] && [ -n "${SLURM_JOB_ID:-}" ]; then  # sbatch runs a copy: find the original
  here="$(dirname "$(scontrol show job -o "$SLURM_JOB_ID" | sed -n 's/.*Command=\([^ ]*\).*/\1/p')")"
fi
[ -f "$here/evolve_ttt.sbatch" ] || here="${SLURM_SUBMIT_DIR:-$PWD}/deploy/slurm"
url="${LCM_URL:-udpm://239.255.76.67:7667?ttl=1&recv_buf_size=16777216}"
mkdir -p "$out/doctor" "$out/netcheck"
"$bin/evolve" keys --out "$out" > /dev/null
export EVOLVE_AUTH_KEY_FILE="${EVOLVE_AUTH_KEY_FILE:-$out/run.key}"
mapfile -t nodes < <(scontrol show hostnames "${SLURM_JOB_NODELIST:-$(hostname -s)}")
ntasks="${SLURM_NTASKS:-1}"
node_of() { echo "${nodes[$(( $1 % ${#nodes[@]} ))]}"; }
on() { local n="$1"; shift; srun --overlap --overcommit --nodes=1 --ntasks=1 --nodelist="$n" "$@"; }
failed=0
rows=()

# 1. evolve doctor on every task's node.
for t in $(seq 0 $((ntasks - 1))); do
  n=$(node_of "$t")
  if on "$n" "$bin/evolve" doctor --lcm-url "$url" --out "$out" > "$out/doctor/task$t.txt" 2>&1; then r=ok; else r=FAILED; failed=1; fi
  rows+=("doctor|task $t ($n)|$r|$(grep -c PASS "$out/doctor/task$t.txt") pass, $(grep -c WARN "$out/doctor/task$t.txt") warn, $(grep -c FAIL "$out/doctor/task$t.txt") fail")
done

# 2. netcheck between every ordered pair of tasks.
for a in $(seq 0 $((ntasks - 1))); do
  for b in $(seq 0 $((ntasks - 1))); do
    [ "$a" -eq "$b" ] && continue
    na=$(node_of "$a") nb=$(node_of "$b") run="smoke_${SLURM_JOB_ID:-$$}_${a}_$b"
    on "$nb" "$bin/evolve" netcheck --mode echo --id "task$b" --run-id "$run" --lcm-url "$url" --duration 60 \
      > "$out/netcheck/echo_${a}_$b.log" 2>&1 & echo_pid=$!
    if on "$na" "$bin/evolve" netcheck --mode probe --id "task$a" --peer "task$b" --run-id "$run" --lcm-url "$url" \
         --json "$out/netcheck/${a}_$b.json" > "$out/netcheck/probe_${a}_$b.log" 2>&1; then r=ok; else r=FAILED; failed=1; fi
    kill "$echo_pid" 2>/dev/null; wait "$echo_pid" 2>/dev/null
    rows+=("netcheck|task $a ($na) -> task $b ($nb)|$r|$(grep -- ' -> ' "$out/netcheck/probe_${a}_$b.log" | tail -n 1 | sed 's/^[^:]*: //')")
  done
done
[ "$ntasks" -lt 2 ] && rows+=("netcheck|-|skipped|one task: no pair to check (run with --ntasks 2 or more)")

# 3. One TTT iteration across every task.
if [ -n "$policy" ] && [ -n "$critic" ]; then
  printf '{"suite": "object", "tasks": [0], "iterations": 1, "max_horizon": 64, "horizon_stages": false}\n' > "$out/ttt_config.json"
  if EVOLVE_BIN="$bin" LCM_URL="$url" EVOLVE_AUTH_KEY_FILE= bash "$here/evolve_ttt.sbatch" --policy "$policy" --critic "$critic" \
       --config "$out/ttt_config.json" --out "$out/ttt" --actors "$ntasks" --critics 1 > "$out/ttt.log" 2>&1; then
    r=ok; detail="$(grep -c . "$out/ttt/metrics.jsonl") iteration, $ntasks actors, weight version $(sed -n 's/.*"weight_version": *\([0-9-]*\).*/\1/p' "$out/ttt/run_state.json" | head -n 1)"
  else
    r=FAILED; failed=1; detail="see $out/ttt.log"
  fi
  rows+=("ttt|all tasks|$r|$detail")
else
  rows+=("ttt|-|skipped|no --policy and --critic given")
fi

printf '%-9s %-38s %-8s %s\n' check where result detail
for row in "${rows[@]}"; do IFS='|' read -r c w r d <<< "$row"; printf '%-9s %-38s %-8s %s\n' "$c" "$w" "$r" "$d"; done
[ "$failed" -eq 0 ] && echo "smoke: every check passed" || echo "smoke: some checks FAILED (details in $out)"
exit "$failed"
