"""Gases under gravity: the isothermal column (validation experiment 11) and a bed settled
under its weight (the crater's under gravity)."""

from __future__ import annotations

import math

import numpy as np

from ..seeds import successor


def gravity_column(n=400, width=20.0, height=300.0, g=0.02, seed=0, equilibrate=5000.0,
                   production=5000.0, every=1.0, nblocks=10, bin_width=2.0, fill=1.0 / 3.0):
    """An elastic gas in a column under gravity (0, -g) (length/time^2): ``n`` discs of
    radius 1/2 and mass 1, periodic in x (side ``width``), walls at y = 0 and ``height``,
    placed at random in its lower ``fill`` (so that the fall heats the gas little) with
    Maxwell velocities at kT = 1, run for ``equilibrate`` (time) and
    then sampled every ``every`` over ``production`` in ``nblocks`` blocks. Returns numbers:
    the bin edges of the centres' heights (``bin_width`` wide over [r, height - r]); per block
    the counts and the summed m v^2 / 2 in each bin, the time-averaged net y force of the
    floor and ceiling on the discs (minus the y impulse the walls took, per time); kT over the
    production; the residual of the exact momentum balance dP = M g t - wall impulses, and
    of kinetic + potential = constant, each relative to its scale; the largest overlap."""
    import pyedmd

    r = 0.5
    pos = pyedmd.random_positions(n, r, region=(0.0, width, 0.0, fill * height), seed=seed,
                                  periodic=(True, False))
    vel = pyedmd.maxwell_velocities(n, 1.0, seed=successor(seed))
    gas = pyedmd.Gas(pos, vel, r, box=(width, height), periodic=(True, False),
                     gravity=(0.0, -g))
    e0 = gas.kinetic_energy + gas.potential_energy
    gas.run(until=equilibrate)
    edges = np.arange(r, height - r + 1e-12, bin_width)
    nbins = len(edges) - 1
    counts = np.zeros((nblocks, nbins))
    ke = np.zeros((nblocks, nbins))
    force = np.zeros(nblocks)
    frames = int(round(production / every))
    per_block = max(frames // nblocks, 1)
    start = gas.stats()
    kinetic = 0.0
    for b in range(nblocks):
        mark = gas.stats()
        for _ in range(per_block):
            gas.run(until=gas.time + every)
            y = gas.positions[:, 1]
            v = gas.velocities
            e = 0.5 * np.sum(v * v, axis=1)
            k = np.clip(np.searchsorted(edges, y, side="right") - 1, 0, nbins - 1)
            counts[b] += np.bincount(k, minlength=nbins)
            ke[b] += np.bincount(k, weights=e, minlength=nbins)
            kinetic += float(np.sum(e))
        now = gas.stats()
        walls = now.wall_impulse[2:, 1].sum() - mark.wall_impulse[2:, 1].sum()
        force[b] = -walls / (now.time - mark.time)
    end = gas.stats()
    t = end.time - start.time
    walls = end.wall_impulse[:, 1].sum() - start.wall_impulse[:, 1].sum()
    momentum = end.momentum[1] - start.momentum[1]
    scale = float(np.abs(end.wall_impulse[:, 1]).max())
    balance = (momentum - (-g * n * t - walls)) / scale
    energy = (end.kinetic_energy + end.potential_energy - e0) / abs(e0)
    return {"edges": edges, "counts": counts, "ke": ke, "force": force, "weight": n * g,
            "kT": kinetic / (nblocks * per_block * n), "momentum_balance": balance,
            "energy_balance": energy, "width": width, "height": height, "g": g, "n": n,
            "radius": r, "frames": nblocks * per_block, "n_collisions": end.n_collisions,
            "max_overlap": end.max_overlap}


def settle_bed(positions, r, gravity, restitution, tc, falls=20.0):
    """A bed of discs of radius ``r`` at ``positions`` (at rest, in a closed unit box) left to
    settle under gravity (0, -gravity) with restitution ``restitution`` everywhere and the
    TC model at t_c = ``tc`` for ``falls`` times the time of a fall through the unit box.
    Returns the gas (at rest up to the rattle of the TC model, speeds about gravity t_c)."""
    import pyedmd

    gas = pyedmd.Gas(positions, None, r, box=(1.0, 1.0), restitution=restitution,
                     wall_restitution=restitution, wall_tangential=restitution, tc=tc,
                     gravity=(0.0, -gravity))
    gas.run(until=falls * math.sqrt(2.0 / gravity))
    return gas
