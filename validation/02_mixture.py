"""Experiment 2 (report section 4, Table 1, Fig. 2): a two-mass mixture reaches equipartition.

Half the discs have mass m, half 4m, all start at the same speed v0 in random directions (so
the heavy discs start with 4 times the kinetic energy of the light ones). After 40 collisions
per disc (the species' energies relax by a factor e every ~3 collisions per disc, so the
initial imbalance is down to ~1e-5), speeds are sampled 8 times, about 5 collisions per disc
apart (each member is ``pyedmd.experiments.mixture_speeds``, the gas of
``python -m pyedmd mixture``). At equilibrium both
species share one temperature kT = E / N = (m + 4m) v0^2 / 4 = 1.25 m v0^2, so

* the mean kinetic energy of each species is kT (equipartition): ratio heavy / light = 1;
* the mean speeds are sqrt(pi kT / 2 m_s): light / heavy = sqrt(4) = 2;
* each species' speeds follow the 2D Maxwell-Boltzmann distribution at that common kT
  (KS test and err2 against its noise floor).

Errors: the standard error of the means over blocks, one block per (ensemble, sample time);
ratios are ratios of the means, with jackknife errors
(the samples of one time are correlated through the fixed total energy; successive times
are ~5 collisions apart and nearly independent: the lag-1 correlation is reported).
8 ensembles x 4000 discs in both modes (quick: a cheaper noise floor).
"""

from __future__ import annotations

import sys

import numpy as np

import common as C
from pyedmd import experiments

# the set-up of pyedmd.experiments.mixture_speeds (light discs: mass 1)
V0 = C.default(experiments.mixture_speeds, "v0")
M_LIGHT, M_HEAVY = 1.0, C.default(experiments.mixture_speeds, "heavy")
PACKING = C.default(experiments.mixture_speeds, "fraction")
EQUILIBRATE = 40.0  # the species' energies relax by e every ~3 collisions per disc
SPACING = 5.0  # collisions per disc between samples
Z_TOL = 4.0  # |measured - expected| <= 4 standard errors
P_MIN = 1e-3
Z_MAX = 3.5


def main(argv=None):
    args = C.parse_args(__doc__.splitlines()[0], argv)
    ex = C.Experiment("02_mixture", "Two-mass mixture: equipartition (report sec. 4, Table 1)", args)
    n_ens, n_disc, n_samples = 8, 4000, 8
    reps = 300 if ex.quick else 1000
    kT = 0.5 * (M_LIGHT + M_HEAVY) / 2.0 * V0**2
    ex.params = dict(ensembles=n_ens, discs=n_disc, samples=n_samples, masses=[M_LIGHT, M_HEAVY],
                     v0=V0, packing=PACKING, equilibrate=EQUILIBRATE, spacing=SPACING, kT=kT)
    res = C.ensemble(experiments.mixture_speeds, args, n_ens, n=n_disc, fraction=PACKING, v0=V0,
                     heavy=M_HEAVY, equilibrate=EQUILIBRATE, spacing=SPACING, samples=n_samples)
    sp = np.stack([r["speeds"] for r in res])  # (ens, samples, discs)
    species = res[0]["species"]
    masses = res[0]["masses"]
    light, heavy = species == 0, species == 1
    ke = 0.5 * masses * sp**2
    # block means, one block per (ensemble, time)
    kl = ke[:, :, light].mean(axis=2).ravel()
    kh = ke[:, :, heavy].mean(axis=2).ravel()
    vl = sp[:, :, light].mean(axis=2).ravel()
    vh = sp[:, :, heavy].mean(axis=2).ravel()
    KL, eKL = C.mean_error(kl)
    KH, eKH = C.mean_error(kh)
    VL, eVL = C.mean_error(vl)
    VH, eVH = C.mean_error(vh)
    R, eR = C.ratio_of_means(kh, kl)
    S, eS = C.ratio_of_means(vl, vh)
    rho = C.lag_autocorrelation(ke)
    block_rho = C.lag_autocorrelation((kh - kl).reshape(n_ens, n_samples)[:, :, None])

    def zcheck(name, val, err, exp):
        z = (val - exp) / err
        ex.check(f"{name} (z = {z:+.2f})", val, exp, f"|z| <= {Z_TOL} (se {err:.2g})",
                 abs(z) <= Z_TOL)

    zcheck("light: mean kinetic energy = kT", KL, eKL, kT)
    zcheck("heavy: mean kinetic energy = kT", KH, eKH, kT)
    zcheck("equipartition: KE heavy / KE light = 1", R, eR, 1.0)
    zcheck("light: mean speed = sqrt(pi kT / 2m)", VL, eVL, C.mb_mean_speed(kT, M_LIGHT))
    zcheck("heavy: mean speed = sqrt(pi kT / 8m)", VH, eVH, C.mb_mean_speed(kT, M_HEAVY))
    zcheck("mean-speed ratio light / heavy = 2", S, eS, 2.0)
    hist = {}
    for name, mask, m in (("light", light, M_LIGHT), ("heavy", heavy, M_HEAVY)):
        x = sp[:, :, mask].ravel()
        D, p = C.ks_test(x, kT, m)
        edges = C.speed_bins(kT, m, k=100)
        pj = C.bin_probabilities(edges, kT, m)
        d = C.densities(x, edges)
        e1, e2 = C.err_norms(d, pj)
        fl = C.noise_floor(x.size, edges, kT, m, reps=reps, seed=args.seed + (3 if m == M_LIGHT else 4))
        f2 = fl.summary(2)
        f1 = fl.summary(1)
        z2 = (e2 - f2["mean"]) / f2["sd"]
        z1 = (e1 - f1["mean"]) / f1["sd"]
        ex.check(f"{name}: KS vs Maxwell-Boltzmann at the common kT (D = {D:.4f})", p,
                 f">= {P_MIN}", f"p >= {P_MIN}", p >= P_MIN)
        ex.check(f"{name}: err2 within its noise floor (z = {z2:+.2f})", e2,
                 f"{f2['mean']:.5f} +- {f2['sd']:.5f}", f"z <= {Z_MAX}", z2 <= Z_MAX,
                 note=f"err1 = {e1:.5f}, z = {z1:+.2f}")
        hist[name] = (edges, d, m, e1, e2, x.size)
    ex.check_le("energy drift |K/K0 - 1| (max over ensembles)", max(r["energy_drift"] for r in res), 1e-12)
    ex.check("correlation of successive block means (KE heavy - light)", block_rho, "0",
             "|rho| <= 0.5", abs(block_rho) <= 0.5,
             note="blocks are treated as independent; a large correlation would understate the errors")

    ex.table("Table 1: mean speed and kinetic energy per species (units m = v0 = 1; "
             "the report: 1.400798 / 0.701439 and equal energies)",
             ["mass", "average speed", "expected", "average kinetic energy", "expected"],
             [["m", f"{VL:.5f} +- {eVL:.5f}", C.mb_mean_speed(kT, M_LIGHT), f"{KL:.5f} +- {eKL:.5f}", kT],
              ["4m", f"{VH:.5f} +- {eVH:.5f}", C.mb_mean_speed(kT, M_HEAVY), f"{KH:.5f} +- {eKH:.5f}", kT]])
    ex.note(f"{n_ens * n_samples} blocks of {n_disc // 2} discs per species; correlation of a "
            f"disc's kinetic energy between successive samples {rho:+.4f}.")
    ex.data = {"KE_light": [KL, eKL], "KE_heavy": [KH, eKH], "v_light": [VL, eVL], "v_heavy": [VH, eVH],
               "ratio_KE": [R, eR], "ratio_v": [S, eS], "kT": kT, "rho": rho}

    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, color in (("light", "tab:blue"), ("heavy", "tab:red")):
        edges, d, m, e1, e2, nn = hist[name]
        w = np.diff(edges[:-1])
        ax.bar(edges[:-2], d[:-1] / w, width=w, align="edge", alpha=0.45, color=color,
               label=f"{name} (m = {m:g}), {nn} samples, err2 = {e2:.4f}")
        vv = np.linspace(0, edges[-2], 400)
        ax.plot(vv, C.mb_pdf(vv, kT, m), color=color, lw=1.5)
    ax.set(xlabel="v", ylabel="density", xlim=(0, 4.5),
           title=f"Mixture m / 4m: both species at the common kT = {kT:g} (curves)")
    ax.legend(fontsize=8)
    ex.savefig(fig, "speeds", "Fig. 2: speed histograms of the light (blue) and heavy (red) discs "
               "with the 2D Maxwell-Boltzmann curves at the common temperature.")
    return ex.finish()


if __name__ == "__main__":
    sys.exit(main())
