#!/usr/bin/env bash
# The main job with the embedded defaults, on this machine: set-up and build, then the
# pipeline as far as it is built: scripted-expert demonstrations of one suite, pictures of
# its scenes and a demonstration video, SFT in the 1-demonstration setting, evaluation on
# the fixed 50 init states per task, the progress critic trained from the demonstrations and
# labelled failures of its own init states, and its validation (F1 per strategy, and a plot),
# distributed test-time training with
# evaluation after it and the SFT-against-TTT table, and the benchmarks.
# Outputs go to ${EVOLVE_OUT:-out/}; EVOLVE_SUITE picks the suite (default object).
# Each step prints the time since the start; the wall time of every step is written to
# $out/timings.txt at the end (and printed).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${EVOLVE_OUT:-$here/out}"
suite="${EVOLVE_SUITE:-object}"
started=$(date +%s); last=$started; current=""; timings=""
clock() { local s=$(($1)); printf '%d:%02d' $((s / 60)) $((s % 60)); }
step() {
  local now; now=$(date +%s)
  [ -n "$current" ] && timings+="$(printf '%7s  %s' "$(clock $((now - last)))" "$current")"$'\n'
  current="$*"; last=$now
  [ -n "$current" ] && printf '\n== [%s] %s\n' "$(clock $((now - started)))" "$*"
  return 0
}
step "set-up: missing Debian packages, configure, build the programs"
"$here/deploy/setup.sh" --runtime
evolve="${EVOLVE_BUILD_DIR:-$here/build}/bin/evolve"
mkdir -p "$out/scenes" "$out/videos"

step "the benchmark"
"$evolve" suites
# Two scenes at a time (each render is one thread).
seq 0 9 | xargs -P 2 -I{} "$evolve" render --suite "$suite" --task {} --size 256 --out "$out/scenes/${suite}_{}.png" >/dev/null
step "demonstrations ($suite, 10 per task, from the demonstration seed range)"
"$evolve" demos --suite "$suite" --per-task 10 --seed 0 --out "$out/demos_${suite}.hdf5"
"$evolve" replay --data "$out/demos_${suite}.hdf5" --demo 0 --out "$out/videos/demo_${suite}_0.mp4"
step "SFT, 1 demonstration per task"
# No choice of execution (--execution-trials 0): this job measures TTT, which trains and is
# evaluated in whole chunks; evolve eval's default for a policy of evolve sft alone would
# run it as sft chose on validation states (see "Temporal ensembling at evaluation").
"$evolve" sft --data "$out/demos_${suite}.hdf5" --demos-per-task 1 --execution-trials 0 --out "$out/policy_${suite}_1demo.ckpt"
step "evaluation on the 50 fixed init states per task, beside the progress critic (demonstrations and labelled failures), and its validation"
# The evaluation (two worker processes) runs beside critic-train, whose labelled failures are
# built on one thread first: together they keep both cores busy. Each is deterministic, so
# running them together changes no result; the evaluation's report is printed once it ends.
eval_log="$out/eval_${suite}_sft_1demo.log"
"$evolve" eval --policy "$out/policy_${suite}_1demo.ckpt" --suite "$suite" --ensemble off --json "$out/eval_${suite}_sft_1demo.json" \
  --video "$out/videos" > "$eval_log" 2>&1 &
eval_pid=$!
"$evolve" critic-train --data "$out/demos_${suite}.hdf5" --steps 2000 --out "$out/critic_${suite}.ckpt"
if ! wait "$eval_pid"; then cat "$eval_log" >&2; echo "main job: the evaluation failed (log above: $eval_log)" >&2; exit 1; fi
cat "$eval_log"
"$evolve" critic-eval --critic "$out/critic_${suite}.ckpt" --suite "$suite" --successes 50 --failures 50 \
  --policy "$out/policy_${suite}_1demo.ckpt" --json "$out/critic_eval_${suite}.json" --plot "$out/critic_eval_${suite}.png"
step "distributed test-time training: critic workers, learner, actors, coordinator over LCM (interval reward; no oracle)"
"$evolve" ttt --suite "$suite" --policy "$out/policy_${suite}_1demo.ckpt" --critic "$out/critic_${suite}.ckpt" \
  --out "$out/ttt_${suite}" --eval-before "$out/eval_${suite}_sft_1demo.json"
step "benchmarks"
"$evolve" bench sim --steps 2000
"$evolve" bench policy
"$evolve" bench ttt --suite "$suite" --policy "$out/policy_${suite}_1demo.ckpt" --critic "$out/critic_${suite}.ckpt"
step ""
{ echo "wall time per step (main job, $suite, $(nproc) cores):"; printf '%s' "$timings"
  printf '%7s  %s\n' "$(clock $(($(date +%s) - started)))" "in all"; } | tee "$out/timings.txt"
echo "outputs in $out: scenes/, videos/, demonstrations, checkpoints, evaluation and critic JSON, critic plot, timings.txt"
