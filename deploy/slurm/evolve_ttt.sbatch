#!/usr/bin/env bash
# One distributed TTT run on a Slurm allocation: the coordinator, the learner and the
# critic pool on the first node, the actors spread over every node of the allocation,
# all on one LCM network (UDP multicast, ttl=1: nodes on one network segment reach each
# other). See the README's "Slurm" section for what a site needs for multicast.
#
#   sbatch [--nodes=N] [--ntasks=T] deploy/slurm/evolve_ttt.sbatch \
#       --policy P.ckpt --critic C.ckpt --config RUN.json --out RUN_DIR [--actors M] [--critics K]
#
# EVOLVE_BIN (default: build/bin under the submit directory) names the binaries, which must
# be visible at the same path on every node; RUN_DIR must be on a shared file system.
# LCM_URL overrides the network (default: LCM's group and port with ttl=1).
#SBATCH --job-name=evolve-ttt
#SBATCH --output=evolve-ttt-%j.out
set -euo pipefail
actors=3 critics=2 policy="" critic="" config="" out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --actors) actors="$2"; shift 2 ;;
    --critics) critics="$2"; shift 2 ;;
    --policy) policy="$2"; shift 2 ;;
    --critic) critic="$2"; shift 2 ;;
    --config) config="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "evolve_ttt.sbatch: unknown argument $1 (accepted: --policy --critic --config --out --actors --critics)" >&2; exit 2 ;;
  esac
done
for v in policy critic config out; do
  [ -n "${!v}" ] || { echo "evolve_ttt.sbatch: --$v is required" >&2; exit 2; }
done
bin="${EVOLVE_BIN:-${SLURM_SUBMIT_DIR:-$PWD}/build/bin}"
run_id="slurm_${SLURM_JOB_ID:-$$}"
url="${LCM_URL:-udpm://239.255.76.67:7667?ttl=1&recv_buf_size=16777216}"
mkdir -p "$out/logs"
cp "$config" "$out/config.json"
# The run's keys (in the shared run directory): a fresh random MAC key, run.key (mode 0600),
# unless one was given, and the learner's and the coordinator's signing key pairs; every step
# finds them through the environment (srun exports it), each secret signing key goes to its
# own role only.
"$bin/evolve" keys --out "$out" > /dev/null
export EVOLVE_AUTH_KEY_FILE="${EVOLVE_AUTH_KEY_FILE:-$out/run.key}"
export EVOLVE_ROLE_KEYS_DIR="$out/keys"
first=$(scontrol show hostnames "${SLURM_JOB_NODELIST:-$(hostname -s)}" | head -n 1)
common=(--lcm-url "$url" --run-id "$run_id")
# Steps share the allocation's CPUs (--overlap): the roles are not one CPU each.
step() { srun --overlap --overcommit --nodes=1 --ntasks=1 --nodelist="$first" "$@"; }
pids=()
for i in $(seq 1 "$critics"); do
  step --job-name="critic-$i" "$bin/evolve-critic" "${common[@]}" --critic "$critic" --config "$out/config.json" > "$out/logs/critic-$i.log" 2>&1 & pids+=($!)
done
step "$bin/evolve-learner" "${common[@]}" --config "$out/config.json" --out "$out" --policy "$policy" \
  --sign-key "$out/keys/learner.sign.key" \
  > "$out/logs/learner.log" 2>&1 & learner=$!
srun --overlap --overcommit --ntasks="$actors" --distribution=cyclic "$bin/evolve-actor" "${common[@]}" \
  --config "$out/config.json" --out "$out" > "$out/logs/actors.log" 2>&1 & actors_step=$!
echo "evolve-ttt: run $run_id on $url, coordinator on $first, $actors actors over ${SLURM_JOB_NUM_NODES:-1} nodes"
status=0
# Each step's exit, as `evolve ttt` writes them: processes.json in the run directory.
procs=()
record() {  # record NAME STATUS (a shell status: 128+N is signal N)
  local what="exit $2"; [ "$2" -gt 128 ] && what="signal $(( $2 - 128 ))"
  procs+=("{\"name\": \"$1\", \"exit\": \"$what\", \"log\": \"$out/logs/$1.log\"}")
}
rc=0; step "$bin/evolve-coordinator" "${common[@]}" --config "$out/config.json" --out "$out" \
  --sign-key "$out/keys/coordinator.sign.key" \
  > "$out/logs/coordinator.log" 2>&1 || rc=$?
status=$rc; record coordinator "$rc"
rc=0; wait "$learner" || rc=$?
[ "$rc" -ne 0 ] && status=$rc; record learner "$rc"
rc=0; wait "$actors_step" || rc=$?
record actors "$rc"
# The critics stop cleanly on SIGTERM, sent to their steps' tasks (scancel --signal signals
# and does not cancel; killing srun itself would cancel the step and report it as killed).
for i in $(seq 1 "$critics"); do
  id=$(squeue -h -s -j "${SLURM_JOB_ID:-0}" -o "%i %j" 2>/dev/null | awk -v n="critic-$i" '$2 == n { print $1 }')
  if [ -n "$id" ]; then scancel --signal=TERM "$id" 2>/dev/null || kill "${pids[$((i - 1))]}" 2>/dev/null || true
  else kill "${pids[$((i - 1))]}" 2>/dev/null || true; fi
done
for i in "${!pids[@]}"; do rc=0; wait "${pids[$i]}" || rc=$?; record "critic-$((i + 1))" "$rc"; done
wait || true
(IFS=,; echo "[${procs[*]}]") > "$out/processes.json.partial" && mv "$out/processes.json.partial" "$out/processes.json"
echo "evolve-ttt: coordinator exit $status; results in $out (metrics.jsonl, run_state.json, policy_latest.ckpt, processes.json)"
exit "$status"
