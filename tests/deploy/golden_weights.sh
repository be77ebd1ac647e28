#!/usr/bin/env bash
# The numbers every published figure was made with, locked: a short chain of the real
# commands (demonstrations, SFT, critic training, one TTT iteration) from fixed seeds must
# write the same checkpoint bytes as the build that made the README's tables. A change
# that alters any result in the last bit (an optimisation level, a reordered sum, a new
# Eigen) fails here; one that means to change them updates the sums below and says in its
# commit that the published figures came from the old numbers.
#   golden_weights.sh EVOLVE_BINARY EVOLVE_ARCH [--print]
# The sums are the same from the builds of 2026-12-16 and 2026-12-17 (before and after the
# faster im2col), which made the oneshot, oracle and lever tables.
# The sums hold for Debian 12's packages (Eigen, MuJoCo 2.2, Mesa's llvmpipe, which renders the
# demonstrations): a machine set up by deploy/setup.sh. Exits 77 (skipped) for a build level
# other than the default x86-64-v3: its numbers differ.
set -u
evolve="$(readlink -f "$1")"; arch="$2"; print="${3:-}"
if [ "$arch" != "x86-64-v3" ]; then echo "skipped: the sums are those of an x86-64-v3 build, this is $arch"; exit 77; fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
export LCM_DEFAULT_URL="udpm://239.255.76.90:$((17600 + $$ % 300))?ttl=0"
cd "$tmp"  # relative paths: a checkpoint records where its data came from
run() { "$@" > "$tmp/log" 2>&1 || { echo "FAIL: $*"; cat "$tmp/log"; exit 1; }; }
run "$evolve" demos --suite object --tasks 0,1 --per-task 1 --out demos.hdf5
run "$evolve" sft --data demos.hdf5 --steps 20 --batch 16 --execution-trials 0 --out sft.ckpt  # no execution record: the bytes of the published build
run "$evolve" critic-train --data demos.hdf5 --failures-per-task 1 --steps 20 --batch 16 --out critic.ckpt
run "$evolve" ttt-local --suite object --policy sft.ckpt --critic critic.ckpt --tasks 0,1 --iterations 1 \
  --group 4 --out ttt
declare -A want=(
  [sft.ckpt]=5cb2fec5f12517070f37c7dbb742b946
  [critic.ckpt]=731be8590609f2e9001ba11c248928bd
  [ttt/policy_latest.ckpt]=52ad45386119e9b2b165c5f349020a96
)
fail=0
for f in sft.ckpt critic.ckpt ttt/policy_latest.ckpt; do
  got=$(md5sum < "$tmp/$f" | cut -d' ' -f1)
  if [ "$print" = "--print" ]; then echo "$f $got"; continue; fi
  if [ "$got" = "${want[$f]}" ]; then echo "ok   $f"; else echo "FAIL $f: md5 $got, the published build wrote ${want[$f]}"; fail=1; fi
done
exit $fail
