"""Experiment 3 (report sec. 5, Fig. 3): energy dissipation in the two-mass mixture."""

from __future__ import annotations

import numpy as np

from .. import progress as _progress
from ..io import Output
from ..thermo import collision_rate as _collision_rate
from ._common import _coverage, _mpl, _positive, _single, tc_share
from ._mixture import _mixture_gas


def dissipation_clock(n=2000, fraction=0.1, v0=1.0, heavy=4.0, collision_times=20.0,
                      per_collision_time=20, tc_rel=1e-4, seed=0, lattice=False):
    """The time scales of experiment 3 from the elastic mixture of base seed ``seed``: its
    mean free time ``tau`` (the inverse collision rate over its first 2 collisions per
    disc), the run's end ``t_end`` = ``collision_times`` tau, the sample interval ``dt`` =
    tau / ``per_collision_time`` and the TC-model time ``tc`` = ``tc_rel`` tau (a dict)."""
    probe = _mixture_gas(n, fraction, seed, v0=v0, heavy=heavy, lattice=lattice)
    tau = 1.0 / _collision_rate(probe, per_disc=2.0)
    return {"tau": tau, "t_end": collision_times * tau, "dt": tau / per_collision_time,
            "tc": tc_rel * tau, "coverage": _coverage(probe)}


def dissipation_run(n=2000, fraction=0.1, v0=1.0, heavy=4.0, restitution=1.0, tc=0.0,
                    until=1.0, sample_every=0.05, seed=0, lattice=False, on_sample=None,
                    progress=False, desc="dissipation", checkpoint=None):
    """One run of experiment 3: the mixture of :func:`mixture` at restitution
    ``restitution`` (disc-disc and the walls' normal and tangential factors; the TC model
    with time ``tc`` only when inelastic), run to time ``until`` and sampled every
    ``sample_every`` (and at the start); ``on_sample(gas)`` is called at every sample.

    Returns a dict: ``rows`` (one per sample: time, mean kinetic energy of the light, the
    heavy and all discs, total kinetic energy K, dissipated energy D, collisions), ``K0``,
    ``energy_balance`` ((K + D) / K0 - 1 at the end), ``tc_share`` (the share of collisions
    made elastic by the TC model), ``mean_collisions`` (per disc)."""
    gas = _mixture_gas(n, fraction, seed, v0=v0, heavy=heavy, restitution=restitution,
                       tc=tc if restitution < 1.0 else 0.0, lattice=lattice)
    light = gas.species == 0
    m = gas.masses
    rows = []

    def record(g):
        v = g.velocities
        ke = 0.5 * m * (v * v).sum(axis=1)
        st = g.stats()
        rows.append((g.time, ke[light].mean(), ke[~light].mean(), ke.mean(), st.kinetic_energy,
                     st.dissipated_energy, st.n_collisions))
        if on_sample is not None:
            on_sample(g)

    record(gas)
    _progress.run(gas, until=until, sample_every=sample_every, on_sample=record,
                  progress=progress, desc=desc, checkpoint=checkpoint)
    st = gas.stats()
    return {"rows": np.array(rows), "K0": st.initial_kinetic_energy,
            "energy_balance": (st.kinetic_energy + st.dissipated_energy) /
            st.initial_kinetic_energy - 1.0,
            "tc_share": tc_share(st),
            "mean_collisions": 2.0 * st.n_collisions / n}


def dissipation(out, n=2000, seed=1, fraction=0.1, v0=1.0, heavy=4.0,
                restitutions=(1.0, 0.9, 0.8), collision_times=20.0, per_collision_time=20,
                frame_every=1.0, tc_rel=1e-4, progress="auto", checkpoint=None, lattice=False,
                force=False):
    """Experiment 3 (report sec. 5, Fig. 3): energy dissipation in the two-mass mixture.

    The mixture of :func:`mixture` (``n`` discs, all at speed ``v0``) at each restitution in
    ``restitutions`` (disc-disc and, as in the exercise, the walls' normal and tangential
    factors), run for ``collision_times`` mean collision times of the elastic gas (time
    unit: the measured initial mean free time tau), the mean kinetic energies of the light,
    heavy and all discs sampled ``per_collision_time`` times per tau. A TC model with
    t_c = ``tc_rel`` tau guards against inelastic collapse. A trajectory frame is written
    every ``frame_every`` tau.

    Writes ``dissipation_energy.png`` (one panel per restitution), ``dissipation_xi<ξ>.extxyz``
    per restitution, ``dissipation.json`` (time series and the final ratios). Returns the
    summary.
    """
    plt = _mpl()
    if not (isinstance(per_collision_time, (int, np.integer)) and per_collision_time > 0):
        raise ValueError(f"per_collision_time must be a positive integer, got "
                         f"{per_collision_time!r}")
    _positive("collision_times", collision_times)
    _positive("frame_every", frame_every)
    for xi in restitutions:
        if not 0.0 <= float(xi) <= 1.0:
            raise ValueError(f"every restitution must be in [0, 1], got {xi!r}")
    o = Output(out, force=force)
    seed0 = _single(seed)
    clock = dissipation_clock(n, fraction, v0, heavy, collision_times, per_collision_time,
                              tc_rel, seed0, lattice)
    tau, dt = clock["tau"], clock["dt"]
    every = max(1, int(round(frame_every * per_collision_time)))
    series = {}
    for xi in restitutions:
        with o.trajectory(f"dissipation_xi{xi:g}.extxyz") as traj:
            frames = []

            def frame(g):
                if len(frames) % every == 0:
                    traj(g)
                frames.append(g.time)

            run = dissipation_run(n, fraction, v0, heavy, xi, clock["tc"], clock["t_end"], dt,
                                  seed0, lattice, on_sample=frame, progress=progress,
                                  desc=f"dissipation ξ={xi:g}", checkpoint=checkpoint)
        a = run["rows"]
        series[xi] = {
            "time": a[:, 0], "light": a[:, 1], "heavy": a[:, 2], "all": a[:, 3],
            "final_ratio_heavy_light": float(a[-1, 2] / a[-1, 1]),
            "energy_balance": run["energy_balance"], "tc_share": run["tc_share"],
            "mean_collisions": run["mean_collisions"],
        }
    k = len(restitutions)
    fig, axes = plt.subplots(1, k, figsize=(4.2 * k, 3.6), sharey=True, squeeze=False)
    for ax, xi in zip(axes[0], restitutions):
        s = series[xi]
        ax.plot(s["time"] / tau, s["light"], label="light (m)")
        ax.plot(s["time"] / tau, s["heavy"], label=f"heavy ({heavy:g}m)")
        ax.plot(s["time"] / tau, s["all"], "k--", label="all")
        ax.set_title(f"ξ = {xi:g}")
        ax.set_xlabel("time / mean free time τ")
    axes[0][0].set_ylabel("mean kinetic energy (m v0²)")
    axes[0][0].legend(fontsize="small")
    o.savefig(fig, "dissipation_energy.png")
    summary = {
        "experiment": "dissipation", "n": n, "seed": seed, "gas_seed": _single(seed),
        "wall_margin_fraction": fraction,
        "coverage": clock["coverage"], "placement": "lattice" if lattice else "random",
        "v0": v0, "heavy": heavy, "mean_free_time": tau, "sample_every": dt,
        "restitutions": list(restitutions),
        "runs": {f"{xi:g}": s for xi, s in series.items()},
    }
    summary["files"] = list(o.files) + [o.path("dissipation.json")]
    o.write_json("dissipation.json", summary)
    return summary
