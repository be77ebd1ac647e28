#!/usr/bin/env bash
# check_no_simulator_links.sh BUILD_DIR
# evolve-learner, evolve-critic and evolve-coordinator link neither the benchmark library nor
# MuJoCo, EGL or HDF5 (issue 14). ldd alone cannot show it: the linker drops an unused
# shared library, so the link lines CMake wrote are read too. evolve-actor must link them
# (it steps the scenes), which shows the check reads real link lines.
set -uo pipefail
build=${1:?usage: check_no_simulator_links.sh BUILD_DIR}
pattern='libmujoco|libhdf5|libEGL|libevolve_sim\.a'
bad=0
link_line() { cat "$build/$1/CMakeFiles/$2.dir/link.txt" 2>/dev/null; }
for pair in learner:evolve-learner critic:evolve-critic coordinator:evolve-coordinator; do
  dir=${pair%%:*} bin=${pair##*:}
  line=$(link_line "$dir" "$bin")
  [ -n "$line" ] || { echo "no link line for $bin under $build"; exit 2; }
  if hits=$(grep -oE "$pattern" <<<"$line" | sort -u | tr '\n' ' ') && [ -n "$hits" ]; then
    echo "$bin links $hits"; bad=1
  fi
  if hits=$(ldd "$build/bin/$bin" | grep -oE 'libmujoco|libhdf5|libEGL' | sort -u | tr '\n' ' ') && [ -n "$hits" ]; then
    echo "$bin loads $hits"; bad=1
  fi
done
grep -qE 'libmujoco' <<<"$(link_line actor evolve-actor)" || { echo "evolve-actor's link line names no MuJoCo: the check reads the wrong files"; exit 2; }
(( bad )) && exit 1
echo "evolve-learner, evolve-critic and evolve-coordinator link no simulator, MuJoCo, EGL or HDF5"
