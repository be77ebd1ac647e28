#!/usr/bin/env bash
# The main job with the embedded defaults, on this machine: set-up and build, then the
# pipeline as far as it is built: scripted-expert demonstrations of one suite, pictures of
# its scenes and a demonstration video, SFT in the 1-demonstration setting, evaluation on
# the fixed 50 init states per task, the progress critic trained from the demonstrations
# and its validation (F1 per strategy, and a plot), and the benchmarks.
# Outputs go to ${EVOLVE_OUT:-out/}; EVOLVE_SUITE picks the suite (default object).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/deploy/setup.sh"
evolve="${EVOLVE_BUILD_DIR:-$here/build}/bin/evolve"
out="${EVOLVE_OUT:-$here/out}"
suite="${EVOLVE_SUITE:-object}"
mkdir -p "$out/scenes" "$out/videos"
step() { printf '\n== %s\n' "$*"; }

step "the benchmark"
"$evolve" suites
for task in $(seq 0 9); do
  "$evolve" render --suite "$suite" --task "$task" --size 256 --out "$out/scenes/${suite}_${task}.png" >/dev/null
done
step "demonstrations ($suite, 10 per task, from the demonstration seed range)"
"$evolve" demos --suite "$suite" --per-task 10 --seed 0 --out "$out/demos_${suite}.hdf5"
"$evolve" replay --data "$out/demos_${suite}.hdf5" --demo 0 --out "$out/videos/demo_${suite}_0.mp4"
step "SFT, 1 demonstration per task"
"$evolve" sft --data "$out/demos_${suite}.hdf5" --demos-per-task 1 --steps 2000 --out "$out/policy_${suite}_1demo.ckpt"
step "evaluation on the 50 fixed init states per task"
"$evolve" eval --policy "$out/policy_${suite}_1demo.ckpt" --suite "$suite" --json "$out/eval_${suite}_sft_1demo.json" \
  --video "$out/videos"
step "progress critic from the demonstrations, and its validation"
"$evolve" critic-train --data "$out/demos_${suite}.hdf5" --steps 2000 --out "$out/critic_${suite}.ckpt"
"$evolve" critic-eval --critic "$out/critic_${suite}.ckpt" --suite "$suite" --successes 50 --failures 50 \
  --json "$out/critic_eval_${suite}.json" --plot "$out/critic_eval_${suite}.png"
step "test-time training in one process (interval reward from the critic; no oracle)"
"$evolve" ttt-local --suite "$suite" --policy "$out/policy_${suite}_1demo.ckpt" --critic "$out/critic_${suite}.ckpt" \
  --iterations 8 --stage-iterations 3 --out "$out/ttt_${suite}"
"$evolve" eval --policy "$out/ttt_${suite}/policy_latest.ckpt" --suite "$suite" --json "$out/eval_${suite}_ttt.json"
python3 - "$out/eval_${suite}_sft_1demo.json" "$out/eval_${suite}_ttt.json" <<'PY' || true
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
print(f"\n{'task':<72} {'SFT 1-demo':>10} {'after TTT':>10}")
for x, y in zip(a["tasks"], b["tasks"]):
    print(f"{x['instruction'][:72]:<72} {100 * x['success_rate']:>9.1f}% {100 * y['success_rate']:>9.1f}%")
print(f"{'suite ' + a['suite']:<72} {100 * a['success_rate']:>9.1f}% {100 * b['success_rate']:>9.1f}%")
PY
step "benchmarks"
"$evolve" bench sim --steps 2000
"$evolve" bench policy
step "done"
echo "outputs in $out: scenes/, videos/, demonstrations, checkpoints, evaluation and critic JSON, critic plot"
