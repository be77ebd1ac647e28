#!/usr/bin/env python3
"""Rewrites the metadata (JSON) of an EVOLVE checkpoint (learner/nn/checkpoint.h: header, then
the payload of parameters, extra sections and metadata, under an FNV-1a 64 checksum), for
tests that need a record no training run makes, such as a mixed per-task execution choice.

usage: checkpoint_metadata.py IN.ckpt OUT.ckpt 'python expression of m'  (m: the metadata dict)
"""
import json
import struct
import sys


def fnv1a64(data):
    h = 1469598103934665603
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def main():
    src, dst, expr = sys.argv[1:4]
    buf = open(src, 'rb').read()
    assert buf[:8] == b'EVOLVECK', 'not an EVOLVE checkpoint'
    pos = 12  # magic, format version
    (n,) = struct.unpack_from('<Q', buf, pos)
    pos += 8 + n  # architecture
    count, size, checksum = struct.unpack_from('<QQQ', buf, pos)
    header, payload = buf[:pos + 8], buf[pos + 24:]
    assert len(payload) == size and fnv1a64(payload) == checksum, 'damaged checkpoint'
    p = 8 + 4 * struct.unpack_from('<Q', payload, 0)[0]
    (extra,) = struct.unpack_from('<I', payload, p)
    p += 4
    for _ in range(extra):
        p += 8 + 4 * struct.unpack_from('<Q', payload, p)[0]
    (m_len,) = struct.unpack_from('<Q', payload, p)
    m = json.loads(payload[p + 8:p + 8 + m_len])
    exec(expr, {'m': m})
    text = json.dumps(m).encode()
    payload = payload[:p] + struct.pack('<Q', len(text)) + text
    open(dst, 'wb').write(header + struct.pack('<QQ', len(payload), fnv1a64(payload)) + payload)


main()
