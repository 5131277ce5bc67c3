"""Experiment 1 (report section 3, Fig. 1): relaxation to the 2D Maxwell-Boltzmann distribution.

Ensembles of discs in the unit box with walls, all at speed v0 in random directions (the
initial speed distribution is delta(v - v0)), run to 50 mean collisions per disc. After an
equilibration of 10 collisions per disc the speeds are sampled at fixed times about 5
collisions per disc apart (each member is ``pyedmd.experiments.equilibrium_speeds``, the gas
and sample times of ``python -m pyedmd maxwell``), and the histogram is compared with the 2D Maxwell-Boltzmann
distribution at kT = m v0^2 / 2 (energy is conserved and E = N kT in 2D):

* err1 and err2 (the report's eq. 2) with exact bin probabilities, each compared with its own
  noise floor: the distribution of the same norm for the same number of independent samples
  drawn from the exact distribution (scipy.stats.rayleigh);
* a Kolmogorov-Smirnov test against the exact CDF 1 - exp(-m v^2 / 2kT);
* the correlation of successive samples of the same disc;
* a sensitivity check: the same tests reject the simulated speeds scaled by 1.02 (a 4 %
  temperature error), so they are not toothless.

Full mode: 8 ensembles x 4000 discs, 8 samples each = 256 000 samples (the report's size).
Quick mode: the same samples with a noise floor from 300 instead of 1000 ideal sets.
"""

from __future__ import annotations

import math
import sys

import numpy as np

import common as C
from pyedmd import experiments

# the set-up of pyedmd.experiments.equilibrium_speeds: speed v0 (mass 1), wall-margin fraction
# (not stated in the report; a moderately dilute gas), mean collisions per disc before the
# first sample and at the last one (the report's stop criterion)
V0 = C.default(experiments.equilibrium_speeds, "v0")
MASS = 1.0
PACKING = C.default(experiments.equilibrium_speeds, "fraction")
EQUILIBRATE = C.default(experiments.equilibrium_speeds, "equilibrate")
END = C.default(experiments.equilibrium_speeds, "end")
Z_MAX = 3.5  # an error norm passes when it is within 3.5 sd of its noise floor's mean
P_MIN = 1e-3  # KS p-value threshold
RHO_MAX = 0.05  # largest acceptable correlation of successive samples


def main(argv=None):
    args = C.parse_args(__doc__.splitlines()[0], argv)
    ex = C.Experiment("01_maxwell", "Maxwell-Boltzmann speed distribution (report sec. 3, Fig. 1)", args)
    n_ens, n_disc, n_samples = 8, 4000, 8
    reps = 300 if ex.quick else 1000
    nbins = 100
    kT = MASS * V0**2 / 2.0
    ex.params = dict(ensembles=n_ens, discs=n_disc, samples_per_disc=n_samples, v0=V0, mass=MASS,
                     packing=PACKING, equilibrate=EQUILIBRATE, end=END, bins=nbins,
                     floor_reps=reps, kT=kT)
    res = C.ensemble(experiments.equilibrium_speeds, args, n_ens, n=n_disc, fraction=PACKING,
                     v0=V0, equilibrate=EQUILIBRATE, end=END, samples=n_samples)
    v_init = np.concatenate([r["v_init"] for r in res])
    speeds = np.stack([r["speeds"] for r in res])  # (ens, samples, discs)
    counts = np.stack([r["counts"] for r in res])  # (ens, samples + 1, discs)
    samples = speeds.ravel()
    n = samples.size

    edges = C.speed_bins(kT, MASS, k=nbins)
    p = C.bin_probabilities(edges, kT, MASS)
    d = C.densities(samples, edges)
    e1, e2 = C.err_norms(d, p)
    floor = C.noise_floor(n, edges, kT, MASS, reps=reps, seed=args.seed + 11)
    f1, f2 = floor.summary(1), floor.summary(2)
    z1 = (e1 - f1["mean"]) / f1["sd"]
    z2 = (e2 - f2["mean"]) / f2["sd"]
    D, p_ks = C.ks_test(samples, kT, MASS)
    rho_v2 = C.lag_autocorrelation(speeds**2)
    rho_v = C.lag_autocorrelation(speeds)
    between = np.diff(counts, axis=1)  # collisions of each disc between successive samples
    mean_between = float(between[:, 1:, :].mean())
    frac_none = float((between[:, 1:, :] == 0).mean())
    n_eff = C.effective_size(n, rho_v2)

    ex.check_le("initial speeds: delta at v0 (max |v - v0| / v0)",
                float(np.max(np.abs(v_init - V0)) / V0), 1e-12)
    ex.check(f"err1 within its noise floor (z = {z1:+.2f} sd)", e1,
             f"{f1['mean']:.5f} +- {f1['sd']:.5f}", f"<= mean + {Z_MAX} sd = {f1['mean'] + Z_MAX * f1['sd']:.5f}",
             z1 <= Z_MAX, note=f"empirical p = {floor.p_value(1, e1):.3f}")
    ex.check(f"err2 within its noise floor (z = {z2:+.2f} sd)", e2,
             f"{f2['mean']:.5f} +- {f2['sd']:.5f}", f"<= mean + {Z_MAX} sd = {f2['mean'] + Z_MAX * f2['sd']:.5f}",
             z2 <= Z_MAX, note=f"empirical p = {floor.p_value(2, e2):.3f}; sqrt(1/2n) = {math.sqrt(0.5 / n):.5f}")
    ex.check(f"KS test against 1 - exp(-m v^2/2kT) (D = {D:.5f})", p_ks, f">= {P_MIN}",
             f"p >= {P_MIN}", p_ks >= P_MIN)
    ex.check("correlation of v^2 between successive samples", rho_v2, "0",
             f"|rho| <= {RHO_MAX}", abs(rho_v2) <= RHO_MAX,
             note=f"effective sample size {n_eff:.0f} of {n}")
    ex.check("mean collisions per disc between samples", mean_between, ">= 1", ">= 1",
             mean_between >= 1.0, note=f"{100 * frac_none:.2f} % of discs had none")
    ex.check_le("energy drift |K - K0| / K0 (max over ensembles)",
                max(r["energy_drift"] for r in res), 1e-12)
    # sensitivity: a 2 % speed error must be detected
    bad = samples * 1.02
    eb1, eb2 = C.err_norms(C.densities(bad, edges), p)
    Db, p_bad = C.ks_test(bad, kT, MASS)
    zb2 = (eb2 - f2["mean"]) / f2["sd"]
    ex.check("sensitivity: KS rejects the speeds scaled by 1.02", p_bad, f"< {P_MIN}", f"p < {P_MIN}",
             p_bad < P_MIN, note=f"D = {Db:.4f}")
    ex.check("sensitivity: err2 rejects the speeds scaled by 1.02", zb2, f"> {Z_MAX}", f"z > {Z_MAX}",
             zb2 > Z_MAX, note=f"err2 = {eb2:.5f}")

    ex.table("Error norms (report: err1 = 0.007455, err2 = 0.001262 with 256 000 samples)",
             ["quantity", "simulated", "ideal mean", "ideal sd", "ideal q99.9", "z"],
             [["err1", e1, f1["mean"], f1["sd"], f1["q999"], z1],
              ["err2", e2, f2["mean"], f2["sd"], f2["q999"], z2]])
    ex.note(f"{n} samples ({n_ens} ensembles x {n_disc} discs x {n_samples} times), "
            f"{nbins} bins (the last one [{edges[-2]:.3f}, inf)); the err1 floor depends on the "
            f"binning, the err2 floor hardly (about sqrt(1/2n) = {math.sqrt(0.5 / n):.5f}).")
    ex.note(f"Successive samples of a disc are {mean_between:.2f} collisions apart on average; "
            f"their correlation is rho(v^2) = {rho_v2:+.4f}, rho(v) = {rho_v:+.4f}.")
    ex.note("With walls and fixed energy the exact finite-N distribution is "
            "p(v) ~ v (1 - m v^2 / 2E)^(N-2); it differs from Maxwell-Boltzmann by about 0.2/N "
            f"in the CDF ({0.2 / n_disc:.1e} here), far below the KS resolution "
            f"1/sqrt(n) = {1 / math.sqrt(n):.1e}.")
    ex.data = {"err1": e1, "err2": e2, "ks_D": D, "ks_p": p_ks, "rho_v2": rho_v2, "rho_v": rho_v,
               "floor_err1": f1, "floor_err2": f2, "n_samples": n, "radius": res[0]["radius"],
               "omega": [r["omega"] for r in res]}

    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    w = np.diff(edges[:-1])
    ax[0].hist(v_init, bins=edges[:-1], density=True, color="tab:gray")
    ax[0].set(title="initial speeds: delta(v - v0)", xlabel="v", ylabel="density")
    vv = np.linspace(0, edges[-2], 400)
    ax[1].bar(edges[:-2], d[:-1] / w, width=w, align="edge", alpha=0.6, label=f"simulated ({n} samples)")
    ax[1].plot(vv, C.mb_pdf(vv, kT, MASS), "k-", lw=1.5, label="2D Maxwell-Boltzmann, kT = m v0^2/2")
    ax[1].set(title=f"after {END:.0f} collisions/disc: err1 = {e1:.4f}, err2 = {e2:.5f}",
              xlabel="v", ylabel="density")
    ax[1].legend(fontsize=8)
    ax[2].hist(floor.err2, bins=30, color="tab:green", alpha=0.7, label=f"{reps} ideal samples of n")
    ax[2].axvline(e2, color="r", label=f"simulated (z = {z2:+.2f})")
    ax[2].set(title="noise floor of err2", xlabel="err2")
    ax[2].legend(fontsize=8)
    ex.savefig(fig, "speeds", "Fig. 1: initial delta, final histogram with the 2D Maxwell-Boltzmann "
               "curve, and the err2 of the simulation against its noise floor.")
    return ex.finish()


if __name__ == "__main__":
    sys.exit(main())
