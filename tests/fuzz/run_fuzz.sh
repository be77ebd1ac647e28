#!/usr/bin/env bash
# Builds the lcmtypes decoder fuzzer with clang's libFuzzer and AddressSanitizer and runs
# it for a bounded time, from a corpus of valid messages of every type (the round-trip
# test's encodings).
#   run_fuzz.sh SOURCE_DIR GENERATED_CPP_DIR SECONDS
set -euo pipefail
src="$1"; gen="$2"; seconds="${3:-20}"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
sources=("$src/lcmtypes/chunking.cc" "$src/lcmtypes/message_auth.cc" "$src/lcmtypes/digests.cc"
         "$src/lcmtypes/replay_guard.cc" "$src/lcmtypes/role_keys.cc" "$src/learner/weights_payload.cc")
flags=(-std=c++20 -I"$src" -I"$gen" -I/usr/include/eigen3 $(pkg-config --cflags lcm libsodium))
libs=($(pkg-config --libs lcm libsodium))
clang++ "${flags[@]}" -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  "$src/tests/fuzz/lcm_decoders_fuzzer.cc" "${sources[@]}" "${libs[@]}" -o "$work/fuzzer"
# Seeds: one valid encoded message of every type behind its selector byte (written by the
# same file built as a plain program), so the fuzzer starts from real messages.
clang++ "${flags[@]}" -O1 -DEVOLVE_FUZZ_SEED_WRITER "$src/tests/fuzz/lcm_decoders_fuzzer.cc" "${sources[@]}" \
  "${libs[@]}" -o "$work/seeds"
mkdir -p "$work/corpus"
"$work/seeds" "$work/corpus"
[ "$(ls "$work/corpus" | wc -l)" -eq 15 ] || { echo "the seed writer wrote $(ls "$work/corpus" | wc -l) seeds, not 15 (one per case of the fuzzer)"; exit 1; }
"$work/fuzzer" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=64 -max_len=70000 -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" > "$work/log" 2>&1 || { tail -30 "$work/log"; exit 1; }
tail -8 "$work/log"
