#!/usr/bin/env bash
# check_include_order.sh [--self-test] SOURCE_DIR
# Fails when a folder includes a folder above it. The layers, lowest first (DESIGN.md
# section 7): lcmtypes < actor/sim < learner/nn < learner < critic < actor < coordinator
# < deploy. A file's folder is the longest of these that prefixes its path; generated
# message headers ("evolve/*.hpp") belong to lcmtypes. A process main (*_main.cc) is the
# top of its own program and may include anything; tests/ is not a layer.
# --self-test: copies the sources, adds one upward include, and passes only if the check
# then fails and names it (so the check cannot pass by reading nothing).
set -uo pipefail
layers=(lcmtypes actor/sim learner/nn learner critic actor coordinator deploy)

rank_of() {  # path -> rank of its folder, or -1
  local best=-1 best_len=0 i
  for i in "${!layers[@]}"; do
    local l=${layers[$i]}
    if [[ $1 == "$l"/* ]] && (( ${#l} > best_len )); then best=$i; best_len=${#l}; fi
  done
  echo "$best"
}

check() {  # SOURCE_DIR -> prints violations; exit 1 if any
  local src=$1 bad=0 files=0 edges=0
  cd "$src" || { echo "no source folder $src"; return 2; }
  while IFS= read -r f; do
    [[ $f == *_main.cc ]] && continue
    local from; from=$(rank_of "$f"); (( from < 0 )) && continue
    files=$((files + 1))
    while IFS=: read -r line inc; do
      local to
      if [[ $inc == evolve/*.hpp ]]; then to=0; else to=$(rank_of "$inc"); fi
      (( to < 0 )) && continue
      edges=$((edges + 1))
      if (( to > from )); then
        echo "$f:$line: includes \"$inc\" (${layers[$to]}), a layer above ${layers[$from]}"
        bad=1
      fi
    done < <(grep -nE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$f" | sed -E 's/^([0-9]+):.*"([^"]+)".*/\1:\2/')
  done < <(find lcmtypes actor learner critic coordinator deploy -type f \( -name '*.h' -o -name '*.cc' -o -name '*.hpp' \) 2>/dev/null | sort)
  if (( files == 0 || edges == 0 )); then echo "read no sources or no includes under $src"; return 2; fi
  (( bad )) && { echo "include order: violations above (layers: ${layers[*]})"; return 1; }
  echo "include order: $files files, $edges includes between layers, none upward"
}

if [[ ${1:-} == --self-test ]]; then
  src=$(cd "$2" && pwd); tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
  for d in lcmtypes actor learner critic coordinator deploy; do cp -r "$src/$d" "$tmp/"; done
  (check "$tmp" >/dev/null) || { echo "self-test: the unchanged sources should pass"; exit 1; }
  printf '#include "learner/vla_policy.h"\n' >>"$tmp/actor/sim/suites.h"
  out=$(check "$tmp"); rc=$?
  if (( rc == 1 )) && grep -q 'actor/sim/suites.h:.*learner/vla_policy.h' <<<"$out"; then
    echo "self-test: an upward include from actor/sim to learner was caught"; exit 0
  fi
  echo "self-test: the upward include was not caught (rc $rc): $out"; exit 1
fi
check "${1:?usage: check_include_order.sh [--self-test] SOURCE_DIR}"
