#!/usr/bin/env python3
"""A policy checkpoint's parameters: the change between two (delta A B), or A with i.i.d.
Gaussian noise of a given RMS added to every parameter (perturb A OUT RMS SEED). Reads and
writes the format of learner/nn/checkpoint.cc (header, FNV-1a-64 of the payload)."""
import array, math, random, struct, sys

def fnv(b):
    h = 1469598103934665603  # the seed learner/nn/checkpoint.h uses
    for x in b:
        h = ((h ^ x) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h

def read(path):
    b = open(path, 'rb').read()
    if b[:8] != b'EVOLVECK':
        sys.exit(f"{path}: not a checkpoint (bad magic)")
    pos = 8
    ver, = struct.unpack_from('<I', b, pos); pos += 4
    n, = struct.unpack_from('<Q', b, pos); pos += 8
    arch = b[pos:pos + n]; pos += n
    nparams, psize, h = struct.unpack_from('<QQQ', b, pos); pos += 24
    payload = b[pos:]
    m, = struct.unpack_from('<Q', payload, 0)
    params = array.array('f'); params.frombytes(payload[8:8 + 4 * m])
    return dict(ver=ver, arch=arch, params=params, rest=payload[8 + 4 * m:])

def write(path, c):
    payload = struct.pack('<Q', len(c['params'])) + c['params'].tobytes() + c['rest']
    header = (b'EVOLVECK' + struct.pack('<I', c['ver']) + struct.pack('<Q', len(c['arch'])) + c['arch'] +
              struct.pack('<QQQ', len(c['params']), len(payload), fnv(payload)))
    open(path, 'wb').write(header + payload)

if __name__ == '__main__':
    if len(sys.argv) == 4 and sys.argv[1] == 'delta':
        a, b = read(sys.argv[2])['params'], read(sys.argv[3])['params']
        d = [y - x for x, y in zip(a, b)]
        print(f"rms {math.sqrt(sum(x * x for x in d) / len(d)):.3e} max {max(abs(x) for x in d):.3e} "
              f"changed {sum(1 for x in d if x != 0) / len(d):.3f}")
    elif len(sys.argv) == 6 and sys.argv[1] == 'perturb':
        c = read(sys.argv[2]); rms = float(sys.argv[4]); rng = random.Random(int(sys.argv[5]))
        c['params'] = array.array('f', (x + rng.gauss(0.0, rms) for x in c['params']))
        write(sys.argv[3], c)
    else:
        sys.exit(__doc__ + "\nusage: ckpt.py delta A.ckpt B.ckpt | perturb A.ckpt OUT.ckpt RMS SEED")
