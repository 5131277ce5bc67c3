#!/usr/bin/env python3
"""Write the seed corpora of the fuzz harnesses (deterministic): fuzz_create_run's into
tests/fuzz/corpus/, fuzz_snapshot's into tests/fuzz/corpus_snapshot/.

Seeds of the creation mode: a header choosing N, the box, the periodic mask, the placement
(raw numbers, jittered grid, lattice, one big disc), per-disc arrays and velocities (some with gravity), followed
by filler bytes below 224 so that the numbers the harness reads are ordinary ones (the fuzzer
adds the special values). Seeds of the snapshot mode (first byte 7): real snapshots of small
systems, plain and with gravity, growth (with rescaling) and the Andersen thermostat on, made
with pyedmd when it can be imported (EDMD_LIBRARY / EDMD_HEADER / PYTHONPATH as for the Python
tests; run it after scripts/setup.sh with .venv/bin/python); without pyedmd those seeds are
skipped. fuzz_snapshot's seeds are a base number (byte 0, one of its N_BASES base systems)
followed by random edit choices.

Usage: python3 tests/fuzz/make_corpus.py [output directory [snapshot output directory]]
"""

import os
import random
import sys


def creation_seed(rng, n, pos_mode, periodic, radii_array, masses_array, species, vel_mode,
                  damage, square=True, length=1500, gravity=False):
    out = bytearray()
    out.append(rng.randrange(0, 224) & ~7 | 1)  # mode 1: creation (5 generators, 7 snapshot)
    if n > 64:
        out += bytes([255, 0xA5, n - 8192])  # N = 8192 + k: the spatial reordering
    else:
        out.append(n - 1)
    out += bytes([0, rng.randrange(0, 256), rng.randrange(0, 64)])  # Lx = 0.5 + 19.5 u
    if square:
        out.append(0)  # Ly = Lx
    else:
        out += bytes([64, 0, rng.randrange(0, 256), rng.randrange(0, 256)])
    flags = periodic | pos_mode << 2 | radii_array << 4 | masses_array << 5
    out.append(flags)
    out.append(species | vel_mode << 1 | damage << 3 | (0xC0 if gravity else 0))
    while len(out) < length:
        out.append(rng.randrange(0, 224))
    return bytes(out)


def generator_seed(rng, what, length=600):
    """Mode 5: the initial-condition generators; `what` bit 0 picks random placement."""
    out = bytearray([rng.randrange(0, 224) & ~7 | 5, rng.randrange(0, 64)])
    out += bytes([0, 0, rng.randrange(0, 256), rng.randrange(0, 128)])  # x0 = 0, width
    out += bytes([0, 0, rng.randrange(0, 256), rng.randrange(0, 128)])  # y0 = 0, height
    out += bytes([rng.randrange(0, 4), rng.randrange(0, 16)])  # periodic, walls
    out += bytes([0, rng.randrange(0, 256), rng.randrange(0, 100)])  # fraction
    out += bytes(rng.randrange(0, 256) for _ in range(8))  # seed
    out.append(what)
    while len(out) < length:
        out.append(rng.randrange(0, 224))
    return bytes(out)


def snapshot_seeds():
    try:
        import numpy as np
        import pyedmd
    except Exception as exc:  # pragma: no cover - depends on the environment
        print(f"make_corpus: no snapshot seeds ({exc})", file=sys.stderr)
        return []
    seeds = []
    # n, periodic, restitution, t_c, gravity, growth rate, rescaling kT, thermostat
    for n, periodic, xi, tc, g, growth, kT, andersen in (
            (1, False, 1.0, 0.0, None, 0.0, 0.0, None),
            (3, True, 1.0, 0.0, None, 0.0, 0.0, None),
            (5, False, 0.5, 1e-3, None, 0.0, 0.0, None),
            (12, (True, False), 0.9, 0.0, None, 0.0, 0.0, None),
            (12, False, 1.0, 0.0, (0.0, -1.0), 0.0, 0.0, None),
            (7, (True, False), 0.8, 1e-3, (0.3, -2.0), 0.0, 0.0, None),
            (12, True, 1.0, 0.0, None, 0.05, 0.0, None),
            (9, False, 1.0, 0.0, None, 0.05, 1.0, None),
            (5, False, 0.8, 1e-3, None, 0.0, 0.0, (1.0, 5.0, 3)),
            (12, (False, True), 1.0, 0.0, (0.0, -1.0), 0.0, 0.0, (0.5, 2.0, 4)),
            (12, True, 0.9, 0.0, None, 0.05, 1.0, (1.0, 1.0, 5))):
        rng = np.random.default_rng(n)
        r = 0.05
        pos = pyedmd.lattice_positions(n, r, periodic=periodic)
        vel = rng.normal(size=(n, 2))
        gas = pyedmd.Gas(pos, vel, r, periodic=periodic, restitution=xi, tc=tc,
                         gravity=g or (0.0, 0.0))
        gas.growth_rate = growth
        if kT:
            gas.set_rescale(kT, 2.0)
        if andersen:
            gas.thermostat = pyedmd.Andersen(*andersen)
        gas.run(events=50 * n)
        seeds.append(b"\x07" + gas.to_bytes())
    return seeds


def edit_seeds(rng, bases=7, per_base=2):
    """fuzz_snapshot's inputs: a base, then choices of the edits (tests/c/forge.h)."""
    seeds = []
    for k in range(bases * per_base):
        out = bytearray([k % bases])
        out += bytes(rng.randrange(0, 256) for _ in range(48 + 16 * (k // bases)))
        seeds.append(bytes(out))
    return seeds


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    outdir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "corpus")
    snapdir = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "corpus_snapshot")
    os.makedirs(outdir, exist_ok=True)
    rng = random.Random(20261214)
    seeds = []
    for pos_mode in range(4):
        for periodic in range(4):
            n = (1, 2, 7, 20, 64)[(pos_mode + periodic) % 5]
            seeds.append(creation_seed(rng, n, pos_mode, periodic, periodic & 1, pos_mode & 1,
                                       periodic >> 1, 1 + (pos_mode + periodic) % 3,
                                       0))
    # long thin boxes, discs at rest, damaged discs, a dense grid, 64 discs with a big one
    seeds.append(creation_seed(rng, 16, 1, 0, 0, 0, 0, 1, 0, square=False))
    seeds.append(creation_seed(rng, 9, 1, 3, 1, 1, 1, 3, 0))
    seeds.append(creation_seed(rng, 10, 1, 0, 0, 0, 0, 1, 1))
    seeds.append(creation_seed(rng, 10, 2, 3, 0, 0, 0, 1, 1))
    seeds.append(creation_seed(rng, 64, 3, 3, 1, 1, 1, 1, 0))
    seeds.append(creation_seed(rng, 64, 3, 0, 1, 0, 0, 2, 0))
    seeds.append(creation_seed(rng, 8200, 1, 3, 0, 0, 0, 1, 0, length=200))
    # under gravity: walls, a channel along and across it, a lattice at rest
    for pos_mode, periodic, vel_mode in ((1, 0, 1), (1, 1, 1), (2, 2, 2), (2, 0, 3)):
        seeds.append(creation_seed(rng, 20, pos_mode, periodic, 0, 0, 0, vel_mode, 0,
                                   gravity=True))
    for what in (0, 1, 3, 0, 1, 3):
        seeds.append(generator_seed(rng, what))
    seeds.extend(snapshot_seeds())
    for k, data in enumerate(seeds):
        with open(os.path.join(outdir, f"seed-{k:02d}"), "wb") as f:
            f.write(data)
    print(f"make_corpus: {len(seeds)} seeds in {outdir}")
    os.makedirs(snapdir, exist_ok=True)
    edits = edit_seeds(rng)
    for k, data in enumerate(edits):
        with open(os.path.join(snapdir, f"seed-{k:02d}"), "wb") as f:
            f.write(data)
    print(f"make_corpus: {len(edits)} seeds in {snapdir}")


if __name__ == "__main__":
    main()
