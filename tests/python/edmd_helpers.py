"""Helpers shared by the pyedmd tests (import them; fixtures are in conftest.py)."""

import sys

import numpy as np

import pyedmd
from edmd_reference import random_discs


def make_gas(
    n=20,
    radius=0.02,
    box=(1.0, 1.0),
    periodic=False,
    seed=0,
    speed=1.0,
    masses=1.0,
    margin=0.0,
    **kw,
):
    """A gas with numpy-placed random discs (independent of the library's placement) and
    normal random velocities; returns (gas, positions, velocities)."""
    pos = random_discs(n, radius, box=box, periodic=periodic, seed=seed, margin=margin)
    rng = np.random.default_rng(seed + 1000)
    vel = speed * rng.normal(size=(n, 2))
    gas = pyedmd.Gas(pos, vel, radius, masses=masses, box=box, periodic=periodic, **kw)
    return gas, pos, vel


SNAPSHOT_HEADER = 32  # "EDMDSNAP" | u32 version | u32 byte-order mark | u64 payload size | u64 checksum


def fnv1a(data):
    """FNV-1a, the checksum of a snapshot's payload (libedmd/src/snapshot.c)."""
    h = 14695981039346656037
    for b in data:
        h ^= b
        h = (h * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def reseal(snapshot):
    """The snapshot with its checksum recomputed after an edit of its payload: what a file
    edited on purpose looks like to the loader."""
    data = bytearray(snapshot)
    data[24:32] = fnv1a(data[SNAPSHOT_HEADER:]).to_bytes(8, sys.byteorder)
    return bytes(data)
