#!/usr/bin/env bash
# The main job with the embedded defaults, on this machine: set-up and build, then the
# benchmark's scripted-expert demonstrations of one suite (one per task, the 1-demo
# setting), a rendered picture of every task's scene and a video of one demonstration.
# Outputs go to ${EVOLVE_OUT:-out/}.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/deploy/setup.sh"
evolve="${EVOLVE_BUILD_DIR:-$here/build}/bin/evolve"
out="${EVOLVE_OUT:-$here/out}"
suite="${EVOLVE_SUITE:-long}"
mkdir -p "$out/scenes"
"$evolve" suites
"$evolve" demos --suite "$suite" --per-task 1 --seed 0 --out "$out/demos_${suite}_1.hdf5"
for task in $(seq 0 9); do
  "$evolve" render --suite "$suite" --task "$task" --size 256 --out "$out/scenes/${suite}_${task}.png" >/dev/null
done
"$evolve" replay --data "$out/demos_${suite}_1.hdf5" --demo 0 --out "$out/demo_${suite}_0.mp4"
"$evolve" bench sim --steps 2000
echo "outputs in $out: demonstrations, scenes/*.png, a demonstration video"
