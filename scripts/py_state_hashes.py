"""Print edmd_state_hash of fixed-seed runs driven through every Python run path (Gas.run
with each stop criterion, sampled runs, pyedmd.progress.run in chunks), one line each: two
trees whose outputs are identical run the same dynamics bit for bit.

    .venv/bin/python scripts/py_state_hashes.py
"""

import hashlib

import pyedmd
from pyedmd import progress


def gas(n=300, fraction=0.3, seed=7, periodic=False, restitution=1.0, tc=0.0):
    r = pyedmd.packing_radius(n, fraction)
    pos = pyedmd.random_positions(n, r, seed=seed)
    vel = pyedmd.isotropic_velocities(n, 1.0, seed=seed + 1)
    return pyedmd.Gas(pos, vel, r, periodic=periodic, restitution=restitution, tc=tc,
                      wall_restitution=0.95, wall_tangential=0.9)


def sampled(run, g, **kw):
    seen = hashlib.sha256()

    def on_sample(s):
        seen.update(f"{s.time!r} {s.state_hash()}\n".encode())

    res = run(g, on_sample=on_sample, **kw)
    return f"{g.state_hash():016x} samples={res.n_samples} {seen.hexdigest()[:16]}"


def main():
    rows = []
    g = gas()
    g.run(mean_collisions=20)
    rows.append(("mean_collisions", f"{g.state_hash():016x}"))
    g.run(collisions=1234)
    rows.append(("+collisions", f"{g.state_hash():016x}"))
    g.run(events=4321)
    rows.append(("+events", f"{g.state_hash():016x}"))
    g.run(total_collisions=g.n_collisions + 500, total_events=g.n_events + 700)
    rows.append(("+totals", f"{g.state_hash():016x}"))
    g.run(duration=0.37)
    rows.append(("+duration", f"{g.state_hash():016x}"))
    g.run(until=g.time + 0.3)
    rows.append(("+until", f"{g.state_hash():016x}"))

    g = gas(periodic=True, restitution=0.8, tc=1e-4, seed=11)
    g.run(dissipated=0.5)
    rows.append(("dissipated periodic tc", f"{g.state_hash():016x}"))

    g = gas(periodic=(True, False), seed=5)
    rows.append(("sampled until", sampled(lambda g, **k: g.run(**k), g, until=0.3,
                                          sample_every=0.1)))
    rows.append(("sampled +collisions", sampled(lambda g, **k: g.run(**k), g,
                                                collisions=3000, sample_every=0.01)))
    rows.append(("sampled +events", sampled(lambda g, **k: g.run(**k), g, events=20000,
                                            sample_every=0.013)))

    g = gas(seed=21)
    s = progress.run(g, mean_collisions=15, chunked=True, chunk_seconds=1e-5)
    rows.append(("progress chunked", f"{g.state_hash():016x} {s.reason}"))
    s = progress.run(g, events=33333, chunked=True, chunk_seconds=1e-5)
    rows.append(("progress +events", f"{g.state_hash():016x} {s.reason}"))
    rows.append(("progress sampled", sampled(
        lambda g, **k: progress.run(g, chunked=True, chunk_seconds=1e-5, **k), g,
        until=g.time + 1.0, sample_every=0.1)))
    for name, value in rows:
        print(f"{name:24s} {value}")


if __name__ == "__main__":
    main()
