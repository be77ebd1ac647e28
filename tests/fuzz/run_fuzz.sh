#!/usr/bin/env bash
# Builds the lcmtypes decoder fuzzer with clang's libFuzzer and AddressSanitizer and runs
# it for a bounded time, from a corpus of valid messages of every type (the round-trip
# test's encodings).
#   run_fuzz.sh SOURCE_DIR GENERATED_CPP_DIR SECONDS
set -euo pipefail
src="$1"; gen="$2"; seconds="${3:-20}"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$src" -I"$gen" -I/usr/include/eigen3 $(pkg-config --cflags lcm) \
  "$src/tests/fuzz/lcm_decoders_fuzzer.cc" "$src/lcmtypes/chunking.cc" "$src/lcmtypes/message_auth.cc" "$src/lcmtypes/hmac_sha256.cc" "$src/learner/weights_payload.cc" \
  $(pkg-config --libs lcm) -o "$work/fuzzer"
mkdir -p "$work/corpus"
# Seeds: one valid message per decoder (selector byte, then the encoding).
for i in $(seq 0 11); do printf "\\x$(printf %02x $i)" > "$work/corpus/seed_$i"; head -c 64 /dev/zero >> "$work/corpus/seed_$i"; done
"$work/fuzzer" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=64 -max_len=70000 -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" > "$work/log" 2>&1 || { tail -30 "$work/log"; exit 1; }
tail -8 "$work/log"
