"""Experiment 7: cross-check against ASE.

Three gases (walls; periodic; periodic in x with walls in y), non-square boxes, unequal radii
and masses, are run with a ``pyedmd.io.TrajectoryWriter`` writing extxyz frames at fixed
times (passed directly as ``on_sample`` for the first gas; called from a generator loop over
``gas.sample(times)`` for the others). At every sample the engine's own values are recorded:
kinetic energy, momentum, time, and the smallest gap between discs computed from the
engine's positions by brute force (all pairs, minimum image on periodic axes).

The files are then read back with ``ase.io.iread`` alone, and recomputed with ASE's own
functions: ``atoms.get_kinetic_energy()``, ``atoms.get_momenta().sum(0)``, and the smallest
gap d_ij - r_i - r_j over the pairs of an ``ase.neighborlist.NeighborList`` with per-atom
cutoffs r_i + s, s the largest radius (ASE applies the cell and pbc, including the mixed case,
through the cell offsets it returns). They must match the engine's values (to 1e-12 relative), the positions must be
bitwise those of the engine (the writer uses shortest round-trip formatting), and the
frame times must be the sample times.
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np

import common as C

GASES = (
    # name, box, periodic
    ("walls", (1.0, 0.7), False),
    ("periodic", (1.2, 1.0), True),
    ("periodic x / walls y", (1.0, 0.8), (True, False)),
)


def brute_min_gap(pos, radii, box, periodic):
    px, py = (periodic, periodic) if np.ndim(periodic) == 0 else periodic
    d = pos[None, :, :] - pos[:, None, :]
    if px:
        d[..., 0] -= box[0] * np.round(d[..., 0] / box[0])
    if py:
        d[..., 1] -= box[1] * np.round(d[..., 1] / box[1])
    gap = np.hypot(d[..., 0], d[..., 1]) - radii[None, :] - radii[:, None]
    np.fill_diagonal(gap, np.inf)
    return float(gap.min())


def member(name, box, periodic, n, seed, n_frames, path, use_on_sample):
    pyedmd = C.import_pyedmd()
    from pyedmd.io import TrajectoryWriter

    s_rng, s_pos, s_vel = C.gas_seeds(seed, 3)
    rng = np.random.default_rng(s_rng)
    radii = np.where(rng.random(n) < 0.5, 1.0, 1.4)
    area = box[0] * box[1]
    radii *= math.sqrt(0.35 * area / (math.pi * np.sum(radii**2)))
    masses = rng.uniform(0.5, 3.0, n)
    pos = pyedmd.random_positions(n, radii, region=(0.0, box[0], 0.0, box[1]), periodic=periodic,
                                  seed=s_pos)
    vel = pyedmd.maxwell_velocities(n, 1.0, masses=masses, seed=s_vel)
    vel += (0.05, -0.02)  # a non-zero momentum
    gas = pyedmd.Gas(pos, vel, radii, masses=masses, box=box, periodic=periodic,
                     species=(rng.random(n) < 0.3).astype(int))
    gas.run(mean_collisions=1.0)
    tau = gas.time
    dt = tau / 4.0
    t_first = (math.floor(gas.time / dt) + 1) * dt
    rec = []

    def record(g):
        st = g.stats()
        x = g.positions
        rec.append({"time": st.time, "K": st.kinetic_energy, "P": st.momentum,
                    "gap": brute_min_gap(x, radii, box, periodic), "positions": x,
                    "pref": float(np.sum(g.masses * np.hypot(*g.velocities.T)))})

    with TrajectoryWriter(path) as traj:
        if use_on_sample:
            def both(g):
                traj(g)
                record(g)

            gas.run(until=t_first + (n_frames - 1) * dt, sample_every=dt, on_sample=both)
        else:
            times = [t_first + k * dt for k in range(n_frames)]
            for g in gas.sample(times):
                traj(g)
                record(g)
        frames = traj.n_frames
    return {"name": name, "records": rec, "frames": frames, "radii": radii, "masses": masses,
            "box": box, "periodic": periodic, "path": path, "size": os.path.getsize(path)}


def ase_values(path, skin):
    """Everything recomputed from the file with ASE alone."""
    from ase.io import iread
    from ase.neighborlist import NeighborList, PrimitiveNeighborList

    out = []
    for atoms in iread(path, index=":", format="extxyz"):
        radius = atoms.arrays["radius"]
        # ASE's NeighborList with the PrimitiveNeighborList algorithm. (ase.neighborlist.
        # neighbor_list gives the same pairs but bins space with a minimum bin of 3 length
        # units, i.e. 3 Angstrom: for a unit box it searches 7 x 7 periodic images of every
        # pair, some 5 s per frame of 400 discs; see the report.)
        nl = NeighborList(list(radius + skin), skin=0.0, self_interaction=False, bothways=False,
                          primitive=PrimitiveNeighborList)
        nl.update(atoms)
        cell = np.asarray(atoms.cell)
        pos = atoms.positions
        gap = math.inf
        for a in range(len(atoms)):
            idx, off = nl.get_neighbors(a)
            if len(idx):
                d = np.linalg.norm(pos[idx] + off @ cell - pos[a], axis=1)
                gap = min(gap, float(np.min(d - radius[a] - radius[idx])))
        out.append({"time": float(atoms.info["time"]), "K": float(atoms.get_kinetic_energy()),
                    "P": atoms.get_momenta().sum(axis=0), "gap": gap, "positions": atoms.positions.copy(),
                    "pbc": tuple(bool(b) for b in atoms.pbc), "cell": atoms.cell.lengths().copy(),
                    "radius": radius.copy(), "masses": atoms.get_masses().copy()})
    return out


def main(argv=None):
    args = C.parse_args(__doc__.splitlines()[0], argv)
    ex = C.Experiment("07_ase", "ASE cross-check of extxyz trajectories", args)
    n, n_frames = (400, 12) if ex.quick else (2000, 40)
    ex.params = dict(discs=n, frames=n_frames, gases=[g[0] for g in GASES])
    seeds = C.member_seeds(args, len(GASES))
    jobs = []
    for k, (name, box, per) in enumerate(GASES):
        path = os.path.join(args.out, f"07_ase_{k}.extxyz")
        jobs.append((name, box, per, n, seeds[k], n_frames, path, k == 0))
    res = C.run_calls(member, jobs, args)
    table = []
    for o in res:
        rec = o["records"]
        skin = float(o["radii"].max())
        av = ase_values(o["path"], skin)
        name = o["name"]
        ok_n = len(av) == len(rec) == o["frames"] == n_frames
        ex.check(f"{name}: frames read back by ase.io.iread", len(av), n_frames, "= written", ok_n)
        m = min(len(av), len(rec))
        dK = max(abs(a["K"] - r["K"]) / r["K"] for a, r in zip(av[:m], rec[:m]))
        dP = max(float(np.max(np.abs(a["P"][:2] - r["P"]))) / r["pref"] for a, r in zip(av[:m], rec[:m]))
        Pz = max(abs(float(a["P"][2])) for a in av)
        dG = max(abs(a["gap"] - r["gap"]) / skin for a, r in zip(av[:m], rec[:m]))
        dT = max(abs(a["time"] - r["time"]) for a, r in zip(av[:m], rec[:m]))
        same_pos = all(np.array_equal(a["positions"][:, :2], r["positions"]) and not np.any(a["positions"][:, 2])
                       for a, r in zip(av[:m], rec[:m]))
        px, py = (o["periodic"], o["periodic"]) if np.ndim(o["periodic"]) == 0 else o["periodic"]
        geom = all(a["pbc"] == (bool(px), bool(py), False) and np.allclose(a["cell"][:2], o["box"], rtol=0, atol=0)
                   and np.array_equal(a["radius"], o["radii"]) and np.array_equal(a["masses"], o["masses"])
                   for a in av)
        ex.check_le(f"{name}: kinetic energy, ASE get_kinetic_energy vs engine (relative)", dK, 1e-12)
        ex.check_le(f"{name}: momentum, ASE get_momenta().sum(0) vs engine (relative to sum m|v|)", dP, 1e-12,
                    note=f"z component {Pz:.1e}")
        ex.check_le(f"{name}: smallest gap, ASE NeighborList vs engine positions (relative to r_max)", dG, 1e-12)
        ex.check(f"{name}: positions bitwise, cell, pbc, radii, masses, times", same_pos and geom and dT == 0.0,
                 True, "exact", same_pos and geom and dT == 0.0)
        gmin = min(a["gap"] for a in av)
        ex.check(f"{name}: smallest gap over all frames >= 0 (no overlap, ASE)", gmin / skin, ">= -1e-12",
                 ">= -1e-12", gmin / skin >= -1e-12)
        table.append([name, str(o["box"]), str(o["periodic"]), len(av), f"{dK:.1e}", f"{dP:.1e}", f"{dG:.1e}",
                      f"{gmin:.3e}", f"{o['size'] / 1e6:.2f} MB"])
    ex.table("ASE against the engine (largest differences over the frames)",
             ["gas", "box", "periodic", "frames", "d kinetic", "d momentum", "d min gap", "min gap", "file"], table)
    ex.note("the extxyz files are kept in the output folder (07_ase_*.extxyz) and open in OVITO")
    return ex.finish()


if __name__ == "__main__":
    sys.exit(main())
