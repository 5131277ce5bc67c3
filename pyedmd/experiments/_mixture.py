"""Experiment 2 (report sec. 4, Table 1): a two-mass mixture reaches equipartition."""

from __future__ import annotations

import math

import numpy as np

from .. import progress as _progress
from ..io import Output
from ..theory import mb_mean_speed, mb_pdf
from ..thermo import collision_rate as _collision_rate
from ..seeds import derive_seed
from ._common import _coverage, _mpl, _positive, _single, _speed_gas, mean_error


def _mixture_gas(n, fraction, seed, v0=1.0, heavy=4.0, restitution=1.0, tc=0.0,
                 lattice=False):
    _positive("heavy", heavy)
    species = np.arange(n) % 2  # 0 light, 1 heavy (positions are random anyway)
    if lattice:  # a lattice is ordered: mix the species over it
        species = np.random.default_rng(derive_seed(seed, 2)).permutation(species)
    masses = np.where(species == 1, heavy, 1.0)
    return _speed_gas(n, fraction, seed, masses=masses, species=species, v0=v0,
                      restitution=restitution, tc=tc, lattice=lattice)


def _mass_labels(heavy):
    return {0: "mass 1", 1: f"mass {heavy:g}"}


def _mixture_sample(gas, equilibrate, spacing, samples, sample_every=None, on_frame=None,
                    progress=False, checkpoint=None):
    """Experiment 2's run: ``gas`` to ``equilibrate`` collisions per disc, then its speeds at
    ``samples`` times ``sample_every`` apart (time; default: ``spacing`` mean free times of
    the equilibrated gas), on the multiples of that interval (the sample clock of
    ``Gas.run``). ``on_frame(gas)`` is called after the equilibration and at every sample.
    Returns (speeds (samples, n), the interval)."""
    _progress.run(gas, mean_collisions=equilibrate, progress=progress,
                  desc="mixture: equilibrate", checkpoint=checkpoint)
    if on_frame is not None:
        on_frame(gas)
    dt = _positive("sample_every", sample_every) if sample_every is not None else \
        _positive("spacing", spacing) / _collision_rate(gas)
    rows = []

    def on_sample(g):
        if on_frame is not None:
            on_frame(g)
        v = g.velocities
        rows.append(np.hypot(v[:, 0], v[:, 1]))

    # sample_every counts multiples of dt from time 0: shift the end so that exactly
    # `samples` multiples lie after the current time
    k0 = math.floor(gas.time / dt)
    _progress.run(gas, until=(k0 + samples) * dt, sample_every=dt, on_sample=on_sample,
                  progress=progress, desc="mixture: sample", checkpoint=checkpoint)
    return np.array(rows), dt


def mixture_speeds(n=4000, fraction=0.1, v0=1.0, heavy=4.0, equilibrate=20.0, spacing=5.0,
                   samples=8, seed=0):
    """One ensemble member of experiment 2: the gas and the run of :func:`mixture` (without
    its files). Returns a dict with ``speeds`` (samples, n), ``sample_every``, ``species``,
    ``masses``, ``kT`` (= E / N), ``mean_collisions`` and ``energy_drift`` (|K / K0 - 1|)."""
    gas = _mixture_gas(n, fraction, seed, v0=v0, heavy=heavy)
    speeds, dt = _mixture_sample(gas, equilibrate, spacing, samples)
    return {"speeds": speeds, "sample_every": dt, "species": gas.species,
            "masses": gas.masses, "kT": gas.initial_kinetic_energy / n, "seed": seed,
            "mean_collisions": 2.0 * gas.n_collisions / n,
            "energy_drift": abs(gas.kinetic_energy / gas.initial_kinetic_energy - 1.0)}


def mixture(out, n=4000, seed=1, fraction=0.1, v0=1.0, heavy=4.0, equilibrate=20.0,
            spacing=5.0, samples=8, sample_every=None, progress="auto", checkpoint=None,
            lattice=False, force=False):
    """Experiment 2 (report sec. 4, Table 1): a two-mass mixture reaches equipartition.

    Half the discs have mass 1, half ``heavy`` (default 4), all start at speed ``v0``
    (length/time), in a unit box with walls at the report's wall-margin fraction
    ``fraction`` (as in :func:`maxwell`; ``lattice`` as there). After
    ``equilibrate`` collisions per disc the speeds are sampled ``samples`` times,
    ``spacing`` collisions per disc apart (or every ``sample_every``, time). At equilibrium
    both species share kT = E / N = (1 + heavy) v0^2 / 4 (energy), so each species' mean
    kinetic energy is kT and the mean speeds are sqrt(pi kT / 2 m_s).

    Writes ``mixture_speeds.png`` (both histograms with the Maxwell-Boltzmann curves),
    ``mixture_final.png`` (coloured by species), ``mixture.extxyz``, ``mixture.json`` (the
    table: mean speed and mean kinetic energy per species with standard errors over the
    sample times, and the expected values). Returns the summary.
    """
    plt = _mpl()
    from .. import plot

    o = Output(out, force=force)
    gas = _mixture_gas(n, fraction, _single(seed), v0=v0, heavy=heavy, lattice=lattice)
    species = gas.species
    kT = gas.initial_kinetic_energy / n
    with o.trajectory("mixture.extxyz") as traj:
        traj(gas)
        speeds, dt = _mixture_sample(gas, equilibrate, spacing, samples, sample_every,
                                     on_frame=traj, progress=progress, checkpoint=checkpoint)
    table = []
    for s, m in ((0, 1.0), (1, heavy)):
        sel = species == s
        mean_v = speeds[:, sel].mean(axis=1)
        mean_k = (0.5 * m * speeds[:, sel] ** 2).mean(axis=1)
        v_mean, v_err = mean_error(mean_v)
        k_mean, k_err = mean_error(mean_k)
        table.append({"species": s, "mass": m, "count": int(sel.sum()),
                      "mean_speed": v_mean, "mean_speed_err": v_err,
                      "mean_speed_expected": mb_mean_speed(kT, m),
                      "mean_kinetic_energy": k_mean, "mean_kinetic_energy_err": k_err,
                      "mean_kinetic_energy_expected": kT})
    fig, ax = plt.subplots(figsize=(7, 4))
    vmax = 5.0 * math.sqrt(kT)
    v = np.linspace(0, vmax, 400)
    for row, c in zip(table, ("C0", "C3")):
        sel = species == row["species"]
        ax.hist(speeds[:, sel].ravel(), bins=60, range=(0, vmax), density=True, color=c,
                alpha=0.45, label=f"mass {row['mass']:g} (simulation)")
        ax.plot(v, mb_pdf(v, kT, row["mass"]), color=c, lw=1.5,
                label=f"mass {row['mass']:g}: Maxwell-Boltzmann at kT = {kT:.3g}")
    ax.set_xlabel("speed (length/time)")
    ax.set_ylabel("probability density (time/length)")
    ax.set_title("two-mass mixture: equipartition")
    ax.legend(fontsize="small")
    o.savefig(fig, "mixture_speeds.png")
    pfig, _, _ = plot.plot_discs(gas, color_by="species", labels=_mass_labels(heavy))
    o.savefig(pfig, "mixture_final.png")
    summary = {
        "experiment": "mixture", "n": n, "seed": seed, "gas_seed": _single(seed),
        "wall_margin_fraction": fraction,
        "coverage": _coverage(gas), "placement": "lattice" if lattice else "random",
        "errors": "standard error of the mean over the sample times",
        "v0": v0, "heavy": heavy, "kT": kT, "table": table,
        "speed_ratio": table[0]["mean_speed"] / table[1]["mean_speed"],
        "energy_ratio": table[1]["mean_kinetic_energy"] / table[0]["mean_kinetic_energy"],
        "mean_collisions": 2.0 * gas.n_collisions / n, "time": gas.time,
        "sample_every": dt, "frames": traj.n_frames,
    }
    summary["files"] = list(o.files) + [o.path("mixture.json")]
    o.write_json("mixture.json", summary)
    return summary
