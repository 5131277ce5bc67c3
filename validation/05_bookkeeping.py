"""Experiment 5: bookkeeping over many collisions.

Five systems of 10 000 discs with unequal radii (r, 1.5 r and a few 6 r "big" discs, which
take the engine's separate big-disc search) and masses drawn uniformly in [0.5, 2]:

* elastic with walls; elastic periodic; elastic periodic in x with walls in y;
* inelastic (disc-disc xi = 0.98, walls normal 0.9 and tangential 0.95) with walls, and
  inelastic periodic; both with a TC model t_c = 1e-4 of the initial mean free time against
  collapse (over 200-1000 collisions per disc such a gas cools by orders of magnitude and
  clusters).

Each runs 10^6 (quick) or 10^7 (full) disc-disc collisions in 10 chunks; at every chunk:

* energy: kinetic + dissipated = initial, to 1e-12 relative (elastic: kinetic = initial);
* momentum: momentum + the impulse given to the walls = initial (periodic axes: momentum
  conserved, no wall impulse), to 1e-12 relative to sum m |v| at t = 0;
* counts: exactly the requested number of collisions; the per-disc counts add up to twice
  the collisions and to the wall collisions.

At the end, no overlap and every disc inside the box, checked independently with
scipy.spatial.cKDTree (with boxsize on periodic axes), not with the engine's own grid.
"""

from __future__ import annotations

import math
import sys

import numpy as np

import common as C
from pyedmd import experiments

N = 10_000
PACKING = 0.3
CONFIGS = (
    # name, periodic, restitution, wall restitution (normal, tangential)
    ("elastic, walls", False, 1.0, (1.0, 1.0)),
    ("elastic, periodic", True, 1.0, (1.0, 1.0)),
    ("elastic, periodic x / walls y", (True, False), 1.0, (1.0, 1.0)),
    ("inelastic, walls", False, 0.98, (0.9, 0.95)),
    ("inelastic, periodic", True, 0.98, (1.0, 1.0)),
)
TOL = 1e-12


def member(name, periodic, xi, wall, total, seed):
    pyedmd = C.import_pyedmd()
    s_rng, s_pos, s_vel = C.gas_seeds(seed, 3)
    rng = np.random.default_rng(s_rng)
    n_big = 5
    kind = rng.random(N)
    radii = np.where(kind < 0.5, 1.0, 1.5)
    radii[:n_big] = 6.0
    # scale so the discs cover PACKING of the box
    r0 = math.sqrt(PACKING / (math.pi * np.sum(radii**2)))
    radii *= r0
    masses = rng.uniform(0.5, 2.0, N)
    pos = pyedmd.random_positions(N, radii, periodic=periodic, seed=s_pos)
    vel = pyedmd.maxwell_velocities(N, 1.0, masses=masses, seed=s_vel)
    vel[:, 0] += 0.1  # a non-zero total momentum, so that its conservation means something
    gas = pyedmd.Gas(pos, vel, radii, masses=masses, periodic=periodic, restitution=xi,
                     wall_restitution=wall[0], wall_tangential=wall[1])
    st0 = gas.stats()
    p_ref = float(np.sum(masses * np.hypot(*vel.T)))
    P0 = st0.momentum
    if xi != 1.0 or wall != (1.0, 1.0):
        probe = gas.copy()
        probe.restitution = 1.0
        probe.wall_restitution = 1.0
        probe.wall_tangential = 1.0
        probe.run(mean_collisions=1.0)
        tau = probe.time / 1.0  # mean free time: 1 collision per disc
        gas.tc = 1e-4 * tau
    rows = []
    chunk = total // 10
    for k in range(10):
        res = gas.run(collisions=chunk)
        st = gas.stats()
        e = abs(st.kinetic_energy + st.dissipated_energy - st.initial_kinetic_energy) / st.initial_kinetic_energy
        ke = abs(st.kinetic_energy - st.initial_kinetic_energy) / st.initial_kinetic_energy
        p = float(np.max(np.abs(st.momentum + st.wall_impulse.sum(axis=0) - P0))) / p_ref
        rows.append((st.n_collisions, e, ke, p, res.n_collisions == chunk, st.kinetic_energy / st.initial_kinetic_energy,
                     st.time))
    st = gas.stats()
    cc = gas.collision_counts
    wc = gas.wall_collision_counts
    final = gas.positions
    pair_ov, wall_ov, min_gap = C.overlap_report(final, radii, gas.box, periodic)
    px, py = (periodic, periodic) if np.ndim(periodic) == 0 else periodic
    per_axis_j = st.wall_impulse.sum(axis=0)
    return {
        "name": name, "rows": np.array(rows, dtype=float), "n_collisions": st.n_collisions,
        "sum_counts": int(cc.sum()), "n_wall": st.n_wall_collisions, "sum_wall": int(wc.sum()),
        "pair_overlap": pair_ov, "wall_overlap": wall_ov, "min_gap": min_gap,
        "engine_max_overlap": st.max_overlap, "tc_share": experiments.tc_share(st),
        "elastic": xi == 1.0 and wall == (1.0, 1.0), "periodic": periodic,
        "periodic_impulse": [float(abs(per_axis_j[0])) if px else 0.0, float(abs(per_axis_j[1])) if py else 0.0],
        "K_final": st.kinetic_energy / st.initial_kinetic_energy, "time": st.time,
        "events": st.n_events,
    }


def main(argv=None):
    args = C.parse_args(__doc__.splitlines()[0], argv)
    ex = C.Experiment("05_bookkeeping", "Bookkeeping: energy, momentum, counts, overlaps", args)
    total = 1_000_000 if ex.quick else 10_000_000
    ex.params = dict(discs=N, packing=PACKING, collisions=total, configs=[c[0] for c in CONFIGS])
    seeds = C.member_seeds(args, len(CONFIGS))
    res = C.run_calls(member, [c + (total, s) for c, s in zip(CONFIGS, seeds)], args)
    table = []
    for r in res:
        rows = r["rows"]
        name = r["name"]
        ex.check_le(f"{name}: |K + D - K0| / K0 (max over 10 checkpoints)", float(rows[:, 1].max()), TOL)
        if r["elastic"]:
            ex.check_le(f"{name}: |K - K0| / K0", float(rows[:, 2].max()), TOL)
        ex.check_le(f"{name}: |P + wall impulse - P0| / sum m|v|", float(rows[:, 3].max()), TOL)
        if np.ndim(r["periodic"]) or r["periodic"]:
            ex.check(f"{name}: no wall impulse on periodic axes", max(r["periodic_impulse"]), 0.0,
                     "exactly 0", max(r["periodic_impulse"]) == 0.0)
        ex.check(f"{name}: collisions counted (= requested; sum of per-disc counts = 2 x)",
                 r["n_collisions"], total,
                 "exact", r["n_collisions"] == total and bool(rows[:, 4].all())
                 and r["sum_counts"] == 2 * r["n_collisions"] and r["sum_wall"] == r["n_wall"])
        ex.check_le(f"{name}: overlap at the end (cKDTree, relative; walls too)",
                    max(r["pair_overlap"], r["wall_overlap"]), 1e-10,
                    note=f"engine's own max_overlap {r['engine_max_overlap']:.2e}")
        table.append([name, r["n_collisions"], r["n_wall"], f"{rows[:, 1].max():.1e}",
                      f"{rows[:, 3].max():.1e}", f"{r['K_final']:.3g}", f"{r['tc_share']:.1e}",
                      f"{max(r['pair_overlap'], r['wall_overlap']):.1e}", f"{r['min_gap']:.2e}"])
    ex.table(f"Accounts after {total:.0e} collisions",
             ["system", "collisions", "wall collisions", "max energy error", "max momentum error",
              "K/K0 at end", "TC share", "max overlap", "min gap / contact"], table)
    ex.data = {r["name"]: {"rows": r["rows"], "K_final": r["K_final"], "tc_share": r["tc_share"]} for r in res}
    return ex.finish()


if __name__ == "__main__":
    sys.exit(main())
