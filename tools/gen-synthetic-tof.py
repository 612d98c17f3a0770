#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Writes tests/data/synthetic_state_ToF.csv: 256 deterministic edge-case frames in the dataset's
state_ToF.csv format (our own synthetic data). Every status byte, odd nb_target values,
negative / zero / boundary / maximal distances, checkerboards and full frames, so the
Cortex-M4 SIMD path is compared with the host on inputs the recorded flights never contain.
Usage: tools/gen-synthetic-tof.py > tests/data/synthetic_state_ToF.csv"""
import random

rng = random.Random(20261213)
DIST = [-32768, -30768, -1, 0, 1, 150, 400, 1999, 2000, 2001, 2047, 2048, 32767]
STATUS = [5, 9, 1, 13, 4, 12, 8, 10, 6, 0, 255, 133, 137, 0x85]
NB = [1, 1, 1, 1, 0, 2, 255, 17]
out = []
for frame in range(256):
    out.append(f"{1000 + 67 * frame},0,0")
    density = rng.random()
    pattern = frame % 8
    for z in range(64):
        r, c = divmod(z, 8)
        if pattern == 0:            # every status byte in turn, valid otherwise
            d, n, s = 500 + z, 1, (frame * 64 + z) % 256
        elif pattern == 1:          # checkerboard of isolated zones
            on = (r + c) % 2 == 0
            d, n, s = (300 + 10 * z, 1, 5) if on else (100, 0, 255)
        elif pattern == 2:          # full frame at boundary distances
            d, n, s = rng.choice(DIST), 1, rng.choice((5, 9))
        else:                       # random clusters with random everything
            if rng.random() < density:
                d = rng.choice(DIST) if rng.random() < 0.3 else rng.randint(0, 2100)
                n, s = rng.choice(NB), rng.choice(STATUS)
            else:
                d, n, s = rng.randint(-32768, 32767), 0, 255
        out.append(f"{d},{n},{s}")
print("\n".join(out))
