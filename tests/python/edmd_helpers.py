"""Helpers shared by the pyedmd tests (import them; fixtures are in conftest.py)."""

import os
import subprocess
import sys
import time
from pathlib import Path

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


def cli_env():
    """The environment for ``python -m pyedmd`` in a subprocess: this pyedmd first on the
    path, figures without a display."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(Path(pyedmd.__file__).resolve().parents[1])]
        + [p for p in [env.get("PYTHONPATH")] if p])
    env["MPLBACKEND"] = "Agg"
    return env


def signal_when_written(args, path, size, signum, seconds=60):
    """Start ``python -m pyedmd ARGS``, send it ``signum`` once ``path`` holds ``size`` bytes
    (or after ``seconds``); returns ``(returncode, stderr)``."""
    proc = subprocess.Popen([sys.executable, "-m", "pyedmd"] + [str(a) for a in args],
                            env=cli_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        deadline = time.time() + seconds
        while time.time() < deadline and proc.poll() is None and (
                not path.exists() or path.stat().st_size < size):
            time.sleep(0.05)
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    return proc.returncode, err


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
