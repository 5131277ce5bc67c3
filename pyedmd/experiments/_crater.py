"""Experiment 4 (report sec. 6, Figs. 4-6): crater formation."""

from __future__ import annotations

import math

import numpy as np

from .. import progress as _progress
from ..io import Output
from ._common import _coverage, _mpl, _place, _positive, _single
from ._gravity import settle_bed


_CRATER_FRACTION = 0.5  # the bed's wall-margin fraction (report sec. 6)


#: Under gravity the impact's t_c is at most this many times r / v0: the bed's own t_c grows
#: as gravity weakens, and once it spans the impact's collision intervals every collision of
#: the impact is elastic and nothing dissipates (at gravity 1e-4 the run never ended).
_CRATER_TC_MAX = 4.0


def _gravity_tc(r, gravity, v0):
    """The TC-model t_c of a crater bed of radius ``r`` settling under ``gravity``, and of
    the impact at ``v0`` that follows: the bed's rattle time 0.05 sqrt(r / gravity) (a disc
    resting on the floor rattles at an event per t_c: a much smaller one would crawl, a much
    larger one spans a disc's fall through its radius, which then never comes to rest), for
    the impact at most _CRATER_TC_MAX r / v0 so that it dissipates. Each scales with its
    phase's time scale, so the experiment's event count stays bounded as gravity goes to 0
    or to infinity."""
    settle = 0.05 * math.sqrt(r / gravity)
    return settle, min(settle, _CRATER_TC_MAX * r / v0)


def crater_gas(n=2000, mass=25.0, v0=5.0, seed=0, size_ratio=5.0, restitution=0.5,
               tc_rel=1e-5, fraction=_CRATER_FRACTION, lattice=False, gravity=0.0):
    """The crater set-up: a bed of ``n`` discs at rest in [0, 1] x [0, 0.5] of a closed unit
    box at the report's wall-margin fraction ``fraction`` (radius r from its eq. 3), placed
    at random (seed) or, with ``lattice``, on a triangular lattice, and a projectile (the
    last disc, species 1) of radius ``size_ratio`` r and mass ``mass`` (bed discs: mass 1)
    at (0.5, 0.75) with velocity (0, -v0) (length/time). Every collision has restitution
    ``restitution`` (disc-disc; walls normal and tangential); TC-model time
    t_c = tc_rel r / v0. Returns ``(gas, bed_positions, r)``.

    With ``gravity`` > 0 (length/time^2) everything falls with (0, -gravity): the bed first
    settles under its weight (:func:`settle_bed`) with t_c = 0.05 sqrt(r / gravity), under
    which a disc resting on the floor rattles cheaply (the rattle takes an event per t_c),
    and the impact then runs with the same t_c, but at most 4 r / v0, under which it
    dissipates; ``bed_positions`` are the settled ones. (The t_c of the report, ``tc_rel``
    r / v0, would make a bed under strong gravity rattle through the impact at an event per
    1e-5 of its collision time, and would leave its collisions elastic: such a run never
    ended.)"""
    import pyedmd

    _positive("v0", v0)
    _positive("mass", mass)
    if not (math.isfinite(gravity) and gravity >= 0.0):
        raise ValueError(f"gravity must be a finite number >= 0, got {gravity!r}")
    r = pyedmd.packing_radius(n, fraction, region=(0.0, 1.0, 0.0, 0.5),
                              walls=(True, True, True, False))
    bed = _place(n, r, (0.0, 1.0, 0.0, 0.5 + r), seed, lattice, fraction)
    tc = tc_rel * r / v0
    bed_vel = np.zeros((n, 2))
    if gravity > 0.0:
        tc_settle, tc = _gravity_tc(r, gravity, v0)
        settled = settle_bed(bed, r, gravity, restitution, tc_settle)
        bed, bed_vel = settled.positions, settled.velocities
    pos = np.vstack([bed, [[0.5, 0.75]]])
    vel = np.vstack([bed_vel, [[0.0, -v0]]])
    radii = np.full(n + 1, r)
    radii[-1] = size_ratio * r
    masses = np.ones(n + 1)
    masses[-1] = mass
    species = np.zeros(n + 1, dtype=int)
    species[-1] = 1
    gas = pyedmd.Gas(pos, vel, radii, masses=masses, species=species, box=(1.0, 1.0),
                     restitution=restitution, wall_restitution=restitution,
                     wall_tangential=restitution, tc=tc, gravity=(0.0, -gravity))
    return gas, bed, r


def crater_size(gas, n, bed=None):
    """The crater size: the number of bed discs (the first ``n``) that collided at least
    once (a disc at rest moves only when hit). Under gravity the discs of a settled bed
    rattle and collide without the impact: there, with ``bed`` the settled positions, it is
    the number of bed discs moved further than their radius from them."""
    if bed is None or not gas.gravity.any():
        return int(np.count_nonzero(gas.collision_counts[:n]))
    moved = np.hypot(*(gas.positions[:n] - np.asarray(bed)[:n]).T)
    return int(np.count_nonzero(moved > gas.radii[:n]))


def crater_run(n=2000, mass=25.0, v0=5.0, seed=0, stop=0.9, size_ratio=5.0, restitution=0.5,
               tc_rel=1e-5, collisions=None, gravity=0.0):
    """One impact (see :func:`crater_gas`; with ``gravity`` > 0 into a bed settled under
    its weight), run until the fraction ``stop`` of the initial energy is dissipated (or
    ``collisions`` collisions, a guard). Returns ``(gas, bed positions, r, run result)``."""
    gas, bed, r = crater_gas(n, mass, v0, seed, size_ratio, restitution, tc_rel,
                             gravity=gravity)
    res = gas.run(dissipated=stop, collisions=collisions)
    return gas, bed, r, res


def crater_impact(n=2000, mass=25.0, v0=5.0, seed=0, stop=0.9, size_ratio=5.0,
                  restitution=0.5, tc_rel=1e-5, gravity=0.0):
    """One impact (:func:`crater_run`). Returns plain numbers: ``size`` (the crater size,
    :func:`crater_size`), ``time`` (time), ``n_collisions``, ``dissipated_fraction``,
    ``reason``, ``state_hash`` (proves a rerun is bitwise identical). Picklable: the unit of
    :mod:`pyedmd.scan` crater scans."""
    gas, bed, r, res = crater_run(n, mass, v0, seed, stop, size_ratio, restitution, tc_rel,
                                  gravity=gravity)
    st = gas.stats()
    return {
        "size": crater_size(gas, n, bed),
        "time": st.time,
        "n_collisions": st.n_collisions,
        "dissipated_fraction": st.dissipated_energy / st.initial_kinetic_energy,
        "reason": res.reason,
        "radius": r,
        "state_hash": gas.state_hash(),
    }


def crater(out, n=2000, seed=1, mass=25.0, v0=5.0, stop=0.9, sample_every=0.01,
           masses=None, beds=4, movie=None, executor=None, workers=None, progress="auto",
           checkpoint=None, lattice=False, force=False, gravity=0.0):
    """Experiment 4 (report sec. 6, Figs. 4-6): crater formation (with ``gravity`` > 0, into
    a bed first settled under its weight: :func:`crater_gas`).

    One impact of a projectile of mass ``mass`` (radius 5 r, bed discs mass 1) at speed
    ``v0`` (length/time) into a bed of ``n`` discs (see :func:`crater_gas`; the bed is the
    first of the scan's beds), stopped when
    the fraction ``stop`` of the initial energy is dissipated, with a trajectory frame every
    ``sample_every`` (time). Writes ``crater.extxyz``, ``crater_initial.png``,
    ``crater_bed.png`` (the final bed coloured by collision count), ``crater.json`` and,
    with ``movie`` (a file name ending .mp4 or .gif), the impact as a movie (MP4 through
    ffmpeg when installed, else GIF).

    With ``masses`` (a list), also the crater size against projectile mass: ``beds`` beds
    (seeds derived from ``seed``) per mass, run through :func:`pyedmd.scan.run_scan` on
    ``executor`` (default: a process pool of ``workers``); writes ``crater_scan.csv`` and
    ``crater_size_vs_mass.png`` (mean and standard deviation over beds).
    """
    plt = _mpl()
    from .. import plot
    from ..io import FrameLimit

    if not 0.0 <= float(stop) <= 1.0:
        raise ValueError(f"stop must be a fraction in [0, 1], got {stop!r}")
    _positive("sample_every", sample_every)
    o = Output(out, force=force)
    if movie:
        movie_path = o.name(movie)
    gas, bed, r = crater_gas(n, mass, v0, _single(seed), lattice=lattice, gravity=gravity)
    labels = {0: "bed", 1: "projectile"}
    fig, _, _ = plot.plot_discs(gas, color_by="species", labels=labels,
                                title=f"before impact: {n} bed discs, projectile mass {mass:g}")
    o.savefig(fig, "crater_initial.png")
    limit = FrameLimit(gas, "--sample-every", force, o.dir)
    # nothing dissipates before the projectile reaches the bed: the run lasts at least that
    bed_top = float(np.max(bed[:, 1])) + r
    limit.check_ahead((0.75 - float(gas.radii[-1]) - bed_top) / v0 / sample_every)

    def on_sample(g):
        limit(g)
        traj(g)

    with o.trajectory("crater.extxyz", gas=gas) as traj:
        res = _progress.run(gas, dissipated=stop, sample_every=sample_every,
                            on_sample=on_sample, progress=progress, desc="crater",
                            checkpoint=checkpoint)
    size = crater_size(gas, n, bed)
    fig, _, _ = plot.plot_discs(
        gas, color_by="collisions",
        title=f"projectile mass {mass:g}, v0 = {v0:g}: crater size {size} "
              f"(t = {gas.time:.3g})")
    o.savefig(fig, "crater_bed.png")
    summary = {
        "experiment": "crater", "n": n, "seed": seed, "gas_seed": _single(seed), "mass": mass,
        "v0": v0, "stop": stop,
        "radius": r, "wall_margin_fraction": _CRATER_FRACTION,
        "bed_coverage": float(n * math.pi * r * r / 0.5), "coverage": _coverage(gas),
        "placement": "lattice" if lattice else "random", "size": size, "time": gas.time,
        "reason": res.reason, "n_collisions": gas.n_collisions, "frames": traj.n_frames,
        "sample_every": sample_every, "gravity": gravity,
        # v0^2 / (gravity r): below about 1 the fall, not the impact, moves the bed
        "froude": v0 * v0 / (gravity * r) if gravity > 0.0 else None,
    }
    if movie:
        summary["movie"] = o.add(plot.animate(o.name("crater.extxyz"), movie_path,
                                              color_by="collisions", progress=progress))
    if masses:
        from .. import scan

        table = scan.run_scan(crater_impact, scan.grid(n=[n], mass=list(masses), v0=[v0],
                                                       stop=[stop], gravity=[gravity]),
                              repeats=beds, base_seed=seed, executor=executor,
                              workers=workers, progress=progress, desc="crater scan")
        table.to_csv(o.path("crater_scan.csv"))
        stats = table.group("mass", value="size")
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.errorbar([s["mass"] for s in stats], [s["mean"] for s in stats],
                    yerr=[0 if math.isnan(s["std"]) else s["std"] for s in stats],
                    fmt="o-", capsize=3, label="mean ± sample standard deviation over beds")
        ax.set_xlabel("projectile mass (bed disc masses)")
        ax.set_ylabel("crater size (bed discs hit)")
        ax.set_title(f"{n} bed discs, {beds} beds per mass, v0 = {v0:g}")
        ax.legend(fontsize="small", loc="best")
        o.savefig(fig, "crater_size_vs_mass.png")
        summary["scan"] = stats
        summary["scan_spread"] = "std: sample standard deviation over the beds (ddof 1)"
        summary["scan_rows"] = [{k: v for k, v in row.items()} for row in table.rows]
    summary["files"] = list(o.files) + [o.path("crater.json")]
    o.write_json("crater.json", summary)
    return summary
