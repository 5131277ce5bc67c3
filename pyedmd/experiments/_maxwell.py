"""Experiment 1 (report sec. 3, Fig. 1): relaxation to the Maxwell-Boltzmann distribution."""

from __future__ import annotations

import math

import numpy as np

from .. import progress as _progress
from ..io import Output
from ..theory import mb_mean_speed, mb_pdf
from ..thermo import collision_rate as _collision_rate
from ._common import (_coverage, _ks_pvalue, _mpl, _positive, _positive_int, _single,
                      _speed_gas, err_norms)


def _maxwell_sample(gas, equilibrate, end, samples, sample_every=None, on_frame=None,
                    progress=False, checkpoint=None):
    """Experiment 1's run: ``gas`` to ``equilibrate`` collisions per disc, then its speeds at
    ``samples`` times ``dt`` apart from there, where ``dt`` (time) is ``sample_every`` or, by
    default, the interval that puts the last sample at about ``end`` collisions per disc
    from the collision rate of the equilibrated gas: (end - equilibrate) / samples / omega.
    ``on_frame(gas)`` is called after the equilibration and at every sample. A run that ends
    before the equilibration (``end`` <= ``equilibrate`` and no ``sample_every``) has one
    sample, its final state. Returns a dict with ``speeds`` (samples, n), ``times``,
    ``counts`` (every disc's collision count after the equilibration and at each sample:
    (samples + 1, n)), ``omega`` (collisions per disc per unit time after the equilibration),
    ``sample_every`` (dt) and ``events_per_second`` (of the runs, wall clock)."""
    samples = _positive_int("samples", samples)
    short = sample_every is None and not end > equilibrate
    runs = [_progress.run(gas, mean_collisions=end if short else equilibrate,
                          progress=progress, desc="maxwell: equilibrate", checkpoint=checkpoint)]
    if on_frame is not None:
        on_frame(gas)
    omega = _collision_rate(gas)
    if short:
        dt, times = 0.0, []
    else:
        dt = _positive("sample_every", sample_every) if sample_every is not None else \
            (end - equilibrate) / samples / omega
        times = [gas.time + (k + 1) * dt for k in range(samples)]
    speeds, counts = [], [gas.collision_counts.astype(np.int64)]
    for k, t in enumerate(times):
        res = _progress.run(gas, until=t, progress=progress, checkpoint=checkpoint,
                            desc=f"maxwell: sample {k + 1}/{samples}")
        runs.append(res)
        if res.reason != "until":
            raise RuntimeError(f"the run to sample time {t!r} stopped early at time "
                               f"{res.time!r}: {res.reason}")
        speeds.append(np.hypot(*gas.velocities.T))
        counts.append(gas.collision_counts.astype(np.int64))
        if on_frame is not None:
            on_frame(gas)
    if short:
        speeds.append(np.hypot(*gas.velocities.T))
    elapsed = sum(r.elapsed for r in runs)
    return {"speeds": np.array(speeds), "times": np.array(times), "counts": np.array(counts),
            "omega": omega, "sample_every": dt,
            "events_per_second": sum(r.n_events for r in runs) / elapsed if elapsed > 0
            else math.nan}


def equilibrium_speeds(n=4000, fraction=0.1, v0=1.0, equilibrate=10.0, end=50.0, samples=8,
                       seed=0):
    """One ensemble member of experiment 1: the gas and the run of :func:`maxwell` (without
    its files): ``n`` discs at speed ``v0`` (length/time) in a closed unit box at packing
    fraction ``fraction``, run to ``end`` collisions per disc; the speeds at ``samples``
    times evenly spaced after ``equilibrate`` collisions per disc.
    Returns a dict with ``speeds`` (samples, n), ``times``, ``kT`` (= m v0^2 / 2),
    ``v_init`` (the initial speeds), ``counts`` (every disc's collision count after the
    equilibration and at each sample: (samples + 1, n)), ``omega`` (collisions per disc per
    unit time after the equilibration), ``mean_collisions`` (at the end), ``energy_drift``
    (|K / K0 - 1|) and ``radius``."""
    gas = _speed_gas(n, fraction, seed, v0=v0)
    v_init = np.hypot(*gas.velocities.T)
    r = _maxwell_sample(gas, equilibrate, end, samples)
    return {"speeds": r["speeds"], "times": r["times"], "kT": 0.5 * v0 * v0,
            "seed": seed, "v_init": v_init, "counts": r["counts"], "omega": r["omega"],
            "mean_collisions": 2.0 * gas.n_collisions / n,
            "energy_drift": abs(gas.kinetic_energy / gas.initial_kinetic_energy - 1.0),
            "radius": float(gas.radii[0])}


def delta_bins(v0, per_v0=20, upto=3.0):
    """Histogram edges from 0 to ``upto`` v0, ``per_v0`` bins per v0, with v0 at the centre of
    a bin: speeds that are v0 up to round-off all fall into that bin (an edge at v0 would
    split them between two)."""
    return v0 * (np.arange(int(upto * per_v0) + 2) - 0.5) / per_v0


def maxwell(out, n=4000, seed=1, fraction=0.1, v0=1.0, equilibrate=10.0, end=50.0,
            sample_every=None, samples=8, bins=40, progress="auto", checkpoint=None,
            lattice=False, force=False):
    """Experiment 1 (report sec. 3, Fig. 1): relaxation to the Maxwell-Boltzmann distribution.

    ``n`` discs of mass 1 at speed ``v0`` (length/time) in random directions (``lattice``:
    on a triangular lattice instead of at random), in a unit box with walls at the report's
    wall-margin fraction ``fraction`` (eq. 3, :func:`pyedmd.packing_radius`; the JSON has
    the resulting ``coverage``). After ``equilibrate`` collisions per disc the speeds are
    sampled ``samples`` times, evenly spaced up to about ``end`` collisions per disc (with
    the default 10, 50 and 8: 5 collisions per disc apart, so successive samples are nearly
    independent), or ``sample_every`` (time) apart; a trajectory frame is written at the
    start, after the equilibration and at every sample. This is the run of each member of
    ``validation/01_maxwell.py`` (:func:`equilibrium_speeds`): the same base seed gives the
    speeds of its member 0. The histogram of the sampled speeds is compared with the 2D
    Maxwell-Boltzmann distribution at kT = m v0^2 / 2 (energy is conserved and E = N kT in
    2D).

    Writes into ``out``: ``maxwell_speeds.png`` (the initial delta and the final histogram
    with the curve), ``maxwell_final.png`` (the gas coloured by speed), ``maxwell.extxyz`` and
    ``maxwell.json`` (err1, err2 of the report's eq. 2, KS p-value). Returns the summary dict.
    """
    samples = _positive_int("samples", samples)
    plt = _mpl()
    from .. import plot
    from ..io import FrameLimit

    o = Output(out, force=force)
    gas = _speed_gas(n, fraction, _single(seed), v0=v0, lattice=lattice)
    kT = 0.5 * v0 * v0
    v_init = np.hypot(*gas.velocities.T)
    limit = FrameLimit(gas, "--samples", force, o.dir)
    limit.check_ahead(samples)

    def on_frame(g):
        limit(g)
        traj(g)

    with o.trajectory("maxwell.extxyz") as traj:
        traj(gas)
        run = _maxwell_sample(gas, equilibrate, end, samples, sample_every, on_frame=on_frame,
                              progress=progress, checkpoint=checkpoint)
    dt = run["sample_every"]
    speeds = run["speeds"].ravel()
    edges = np.append(np.linspace(0.0, 5.0 * math.sqrt(kT), bins), np.inf)
    e1, e2 = err_norms(speeds, edges, kT)
    p_ks = _ks_pvalue(speeds, kT)

    fig, (a0, a1) = plt.subplots(1, 2, figsize=(10, 4))
    a0.hist(v_init, bins=delta_bins(v0), color="0.4")
    a0.set_xlim(0, 3 * v0)
    a0.set_title("initial speeds: all v0")
    a0.set_xlabel("speed (length/time)")
    a0.set_ylabel("discs")
    finite = edges[:-1]
    a1.hist(speeds, bins=np.append(finite, 8 * math.sqrt(kT)), density=True, color="C0",
            alpha=0.6, label=f"simulation, {speeds.size} samples")
    v = np.linspace(0, 5 * math.sqrt(kT), 400)
    a1.plot(v, mb_pdf(v, kT), "k-", label="2D Maxwell-Boltzmann, kT = m v0²/2")
    a1.set_xlim(0, 5 * math.sqrt(kT))
    a1.set_xlabel("speed (length/time)")
    a1.set_ylabel("probability density (time/length)")
    a1.set_title(f"after {2.0 * gas.n_collisions / n:.3g} collisions per disc")
    a1.legend(fontsize="small")
    o.savefig(fig, "maxwell_speeds.png")
    plot_fig, _, _ = plot.plot_discs(gas, color_by="speed")
    o.savefig(plot_fig, "maxwell_final.png")
    summary = {
        "experiment": "maxwell", "n": n, "seed": seed, "gas_seed": _single(seed),
        "wall_margin_fraction": fraction,
        "coverage": _coverage(gas), "placement": "lattice" if lattice else "random", "v0": v0,
        "kT": kT, "mean_collisions": 2.0 * gas.n_collisions / n, "time": gas.time,
        "samples": int(speeds.size), "sample_every": dt, "err1": e1, "err2": e2,
        "err2_ideal": math.sqrt(1.0 / (2.0 * speeds.size)), "ks_pvalue": p_ks,
        "mean_speed": float(speeds.mean()),
        "mean_speed_expected": mb_mean_speed(kT),
        "energy_drift": abs(gas.kinetic_energy / gas.initial_kinetic_energy - 1.0),
        "events_per_second": run["events_per_second"], "frames": traj.n_frames,
    }
    summary["files"] = list(o.files) + [o.path("maxwell.json")]
    o.write_json("maxwell.json", summary)
    return summary
