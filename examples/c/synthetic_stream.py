#!/usr/bin/env python3
"""A synthetic sample stream for comparing controller implementations (flpec replay, the C
library, the firmware): strokes of P_p with sensor noise, missing readings (empty and NaN),
a clock that jumps, goes back and is not finite, and time stamps that exercise the number
format: every power of two a double can hold and random doubles of every exponent.

  python3 examples/c/synthetic_stream.py [SEED] > synthetic.csv
"""
import math
import random
import struct
import sys

rng = random.Random(int(sys.argv[1]) if len(sys.argv) > 1 else 1)
odd = [float("nan"), None, float("inf"), -1.0, -0.0, 50.0, 1e16, 1.5e-7, 0.1 + 0.2]
times = [k * 1e-4 for k in range(6000)]
for k in range(0, 6000, 157):
    times[k] = odd[(k // 157) % len(odd)]
times += [2.0**e for e in range(-1074, 1024)]
while len(times) < 14000:
    v = struct.unpack("<d", struct.pack("<Q", rng.getrandbits(64)))[0]
    if math.isfinite(v):
        times.append(v)


def field(v):
    if v is None or (math.isnan(v) and rng.random() < 0.5):
        return ""
    return repr(v)


print("t_s,pc_pa,pe_pa,pp_pa,ps_pa")
for k, t in enumerate(times):
    pp = 101325.0 + 3e5 * (1 - math.cos(k * 2 * math.pi * 20e-4)) + rng.gauss(0, 2000)
    pc = "" if k % 97 == 0 else repr(pp * 1.2)
    p = "NaN" if k % 301 == 0 else repr(pp)
    ps = repr(5.8e5 + rng.gauss(0, 2000)) if k % 211 else ""
    print(",".join([field(t), pc, repr(pp * 0.9), p, ps]))
