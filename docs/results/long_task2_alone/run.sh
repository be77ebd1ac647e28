#!/bin/bash
# Long task 2 ("turn on the stove and put the moka pot on it") trained alone: oracle-reward
# GRPO on this one task's groups (tasks [2]), 16 iterations from the 1-demo SFT policy, then
# task 2 evaluated (argmax, 50 fixed init states). Is its collapse in full-suite runs caused
# by the other tasks' updates (task 8 shares its scene), or by its own?
# Usage: docs/results/long_task2_alone/run.sh [CASE...]   (default: every case below)
# Writes CASE.eval.json here; the runs go to RUN_ROOT (default /tmp/long_task2_alone), and a
# cut-off run resumes. Every other key is evolve ttt's default (evolve-coordinator --print-config).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
evolve=${EVOLVE:-$root/build/bin/evolve}
policy=${POLICY:-$root/results/shared/default/sft_long_1of10.ckpt}
runs=${RUN_ROOT:-/tmp/long_task2_alone}
url="udpm://239.255.76.98:7798?ttl=0&recv_buf_size=16777216"
[ -f "$policy" ] || { echo "no SFT policy at $policy: run 'evolve experiment run oneshot --cell long_1demo_interval_s0' first" >&2; exit 2; }
# case name -> temperature, learning rate, seed, positive-only advantages, greedy members of
# each group (TttConfig::greedy_members), the demonstration anchor's weight (TttConfig::
# demo_loss, on the SFT policy's own demonstrations: the first of each task of demos), and
# whether the horizon grows in stages (TttConfig horizon_stages; default true), the sampling
# window (TttConfig::sample_window; default 0, the whole distribution), and the tasks trained
# (default 2; "2,8" adds long's other stove task, whose groups share task 2's scene); or "noise RMS SEED":
# the SFT policy with i.i.d. Gaussian noise of that RMS on every parameter (ckpt.py), no TTT
# (a TTT run at lr 3e-6 moved the parameters by an RMS of 1e-5, at 3e-5 by 1e-4).
declare -A cases=(
  [T0.5_lr3e-5_s0]="0.5 3e-5 0" [T0.5_lr3e-5_s1]="0.5 3e-5 1" [T0.5_lr3e-5_s2]="0.5 3e-5 2"
  [T0.3_lr3e-5_s0]="0.3 3e-5 0" [T0.3_lr3e-5_s1]="0.3 3e-5 1" [T0.3_lr3e-5_s2]="0.3 3e-5 2"
  [T0.5_lr1e-5_s0]="0.5 1e-5 0" [T0.5_lr1e-5_s1]="0.5 1e-5 1" [T0.5_lr1e-5_s2]="0.5 1e-5 2"
  [T0.3_lr1e-5_s0]="0.3 1e-5 0" [T0.3_lr1e-5_s1]="0.3 1e-5 1" [T0.3_lr1e-5_s2]="0.3 1e-5 2"
  [T0.5_lr3e-6_s0]="0.5 3e-6 0" [T0.5_lr3e-6_s1]="0.5 3e-6 1" [T0.5_lr3e-6_s2]="0.5 3e-6 2"
  [T0.5_lr3e-5_positive_s0]="0.5 3e-5 0 true" [T0.5_lr3e-5_positive_s1]="0.5 3e-5 1 true"
  [T0.5_lr3e-5_positive_s2]="0.5 3e-5 2 true"
  [T0.5_lr3e-5_greedy1_s0]="0.5 3e-5 0 false 1" [T0.5_lr3e-5_greedy1_s1]="0.5 3e-5 1 false 1"
  [T0.5_lr3e-5_greedy1_s2]="0.5 3e-5 2 false 1"
  [T0.5_lr1e-5_greedy1_s0]="0.5 1e-5 0 false 1" [T0.5_lr1e-5_greedy1_s1]="0.5 1e-5 1 false 1"
  [T0.5_lr1e-5_greedy1_s2]="0.5 1e-5 2 false 1"
  [T0.5_lr3e-5_anchor1_s0]="0.5 3e-5 0 false 0 1" [T0.5_lr3e-5_anchor1_s1]="0.5 3e-5 1 false 0 1"
  [T0.5_lr3e-5_anchor1_s2]="0.5 3e-5 2 false 0 1"
  [T0.5_lr3e-5_anchor5_s0]="0.5 3e-5 0 false 0 5" [T0.5_lr3e-5_anchor5_s1]="0.5 3e-5 1 false 0 5"
  [T0.5_lr3e-5_anchor5_s2]="0.5 3e-5 2 false 0 5"
  [T0.5_lr3e-5_nostages_s0]="0.5 3e-5 0 false 0 0 false" [T0.5_lr3e-5_nostages_s1]="0.5 3e-5 1 false 0 0 false"
  [T0.5_lr3e-5_nostages_s2]="0.5 3e-5 2 false 0 0 false"
  [T0.3_lr3e-5_window3_s0]="0.3 3e-5 0 false 0 0 true 3" [T0.3_lr3e-5_window3_s1]="0.3 3e-5 1 false 0 0 true 3"
  [T0.3_lr3e-5_window3_s2]="0.3 3e-5 2 false 0 0 true 3"
  [T0.3_lr3e-5_window3_positive_with8_s0]="0.3 3e-5 0 true 0 0 true 3 2,8" [T0.3_lr3e-5_window3_positive_with8_s1]="0.3 3e-5 1 true 0 0 true 3 2,8"
  [T0.3_lr3e-5_window3_positive_with8_s2]="0.3 3e-5 2 true 0 0 true 3 2,8"
  [T0.3_lr3e-5_window3_positive_with0_s0]="0.3 3e-5 0 true 0 0 true 3 2,0"
  [T0.3_lr3e-5_window3_positive_with1_s0]="0.3 3e-5 0 true 0 0 true 3 2,1"
  [T0.3_lr3e-5_window3_positive_with3_s0]="0.3 3e-5 0 true 0 0 true 3 2,3"
  [T0.3_lr3e-5_window3_positive_with4_s0]="0.3 3e-5 0 true 0 0 true 3 2,4"
  [T0.3_lr3e-5_window3_positive_with5_s0]="0.3 3e-5 0 true 0 0 true 3 2,5"
  [T0.3_lr3e-5_window3_positive_with6_s0]="0.3 3e-5 0 true 0 0 true 3 2,6"
  [T0.3_lr3e-5_window3_positive_with7_s0]="0.3 3e-5 0 true 0 0 true 3 2,7"
  [T0.3_lr3e-5_window3_positive_with9_s0]="0.3 3e-5 0 true 0 0 true 3 2,9"
  [T0.3_lr3e-5_positive_s0]="0.3 3e-5 0 true" [T0.3_lr3e-5_positive_s1]="0.3 3e-5 1 true" [T0.3_lr3e-5_positive_s2]="0.3 3e-5 2 true"
  [T0.3_lr3e-5_window3_positive_s0]="0.3 3e-5 0 true 0 0 true 3" [T0.3_lr3e-5_window3_positive_s1]="0.3 3e-5 1 true 0 0 true 3"
  [T0.3_lr3e-5_window3_positive_s2]="0.3 3e-5 2 true 0 0 true 3"
  [noise_1e-5_s0]="noise 1e-5 0" [noise_1e-5_s1]="noise 1e-5 1" [noise_1e-5_s2]="noise 1e-5 2"
  [noise_1e-4_s0]="noise 1e-4 0" [noise_1e-4_s1]="noise 1e-4 1" [noise_1e-4_s2]="noise 1e-4 2"
  [sft]="sft"
)
names=("$@"); [ ${#names[@]} -gt 0 ] || names=($(printf '%s\n' "${!cases[@]}" | sort))
mkdir -p "$runs"
for name in "${names[@]}"; do
  [ -n "${cases[$name]:-}" ] || { echo "unknown case '$name' (accepted: ${!cases[*]})" >&2; exit 2; }
  [ -f "$here/$name.eval.json" ] && { echo "$name: done"; continue; }
  read -r temp lr seed positive greedy anchor stages window tasks <<< "${cases[$name]}"
  d=$runs/$name
  if [ "$temp" = sft ]; then
    evaluated=$policy
  elif [ "$temp" = noise ]; then
    mkdir -p "$d"; evaluated=$d/policy_latest.ckpt
    python3 "$here/ckpt.py" perturb "$policy" "$evaluated" "$lr" "$seed"
  else
    printf '{"suite": "long", "reward": "oracle", "tasks": [%s], "temperature": %s, "lr": %s, "seed": %s, "advantage_positive_only": %s, "greedy_members": %s, "demo_loss": %s, "demo_data": "%s", "horizon_stages": %s, "sample_window": %s}\n' \
      "${tasks:-2}" "$temp" "$lr" "$seed" "${positive:-false}" "${greedy:-0}" "${anchor:-0}" "${DEMOS:-$root/results/shared/default/demos_long_10.hdf5}" "${stages:-true}" "${window:-0}" > "$runs/$name.json"
    resume=(); [ -f "$d/run.json" ] && resume=(--resume)
    if ! grep -q '"iteration":15' "$d/metrics.jsonl" 2>/dev/null; then
      "$evolve" ttt --suite long --policy "$policy" --reward oracle --critics 0 --config "$runs/$name.json" --out "$d" \
        --no-eval --lcm-url "$url" "${resume[@]}" > "$runs/$name.log" 2>&1
    fi
    evaluated=$d/policy_latest.ckpt
  fi
  "$evolve" eval --ensemble off --policy "$evaluated" --suite long --tasks 2 --json "$here/$name.eval.json" > "$runs/$name.eval.log"
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(sys.argv[2], d['tasks'][0]['success_rate'])" "$here/$name.eval.json" "$name"
done
