#!/bin/sh
# lcm-gen 1.3.1's C++ decoders size an array from the message's count field before
# checking that the bytes are there, so a 50-byte datagram claiming 2^31 elements makes
# the receiver allocate gigabytes. Every element takes at least one byte, so a count above
# the bytes left is refused before anything is allocated. Run on the generated headers.
set -e
for f in "$@"; do
  sed -i -E 's/^( *)this->([a-z_]+)\.resize\(this->([a-z_]+)\);/\1if (this->\3 < 0 || this->\3 > maxlen - pos) return -1;  \/\/ hardened\n\1this->\2.resize(this->\3);/' "$f"
done
