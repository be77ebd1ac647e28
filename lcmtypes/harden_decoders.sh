#!/bin/sh
# Hardens lcm-gen 1.3.1's C++ decoders (run on the generated headers; found by the fuzzer):
#  - an array is sized from the message's count field before the bytes are checked, so a
#    50-byte datagram claiming 2^31 elements makes the receiver allocate gigabytes: every
#    element takes at least one byte, so a count above the bytes left is refused first;
#  - a string's length field of 0 or below makes `len - 1` throw std::length_error or
#    overflow: a length below 1 (every string carries its NUL) is refused.
set -e
for f in "$@"; do
  sed -i -E \
    -e 's/^( *)this->([a-z_]+)\.resize\(this->([a-z_]+)\);/\1if (this->\3 < 0 || this->\3 > maxlen - pos) return -1;  \/\/ hardened\n\1this->\2.resize(this->\3);/' \
    -e 's/if\((__[a-z_]+_len__|__elem_len) > maxlen - pos\) return -1;/if(\1 > maxlen - pos || \1 < 1) return -1;  \/\/ hardened/' \
    "$f"
done
