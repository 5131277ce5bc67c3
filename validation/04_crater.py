"""Experiment 4 (report section 6, Figs. 4-6): crater formation by a projectile impact.

A bed of N discs at rest in [0, 1] x [0, 0.5] of a unit box with walls, at packing fraction
1/2 with the radius r of the report's eq. 3 (pyedmd.packing_radius with walls left, right and
bottom), placed by random sequential addition with centres in [r, 1 - r] x [r, 0.5] (the
report's Algorithm 2). A projectile of radius 5 r and mass M (bed discs: mass 1) starts at
(0.5, 0.75) with velocity (0, -v0), v0 = 5. Every collision has restitution 1/2
(disc-disc; walls: normal 0.5 and tangential 0.5, as in the exercise). The run stops when
90 % of the initial energy is dissipated. Crater size S = the number of bed discs that moved,
i.e. took part in at least one collision (a disc at rest moves only when hit; the set of discs
with a non-zero displacement is checked to be contained in it).

TC model. A dense inelastic bed collapses (infinitely many collisions in finite time) without
it: the engine reports inelastic collapse at t ~ 0.17 for M = 25. With t_c = 1e-5 r / v0 (a
hundred-thousandth of the time the projectile needs to cross a bed radius), collisions of a
disc that collided less than t_c ago are elastic. The crater size changes by a few per cent
when t_c changes by four orders of magnitude (table below), so the observable does not
depend on this regularisation.

Speed. Hard-disc dynamics has no intrinsic velocity scale: multiplying every velocity by s
divides every collision time by s and leaves every trajectory unchanged as a set of points.
The stop criterion (a fraction of the initial energy) is scale-free, and so is t_c when
scaled as r / v0 (it is a time). Hence the crater is exactly invariant under the projectile
speed. In floating point the invariance is exact, bit for bit, when the speeds differ by a
power of 2: scaling by 2 only changes exponents (no rounding), so every computed time, position
and energy scales exactly (times by 1/2, energies by 4, positions not at all), every comparison
gives the same answer, and the same events happen in the same order. The script checks this at
v0 = 5 and 10 (and 2.5, 20): identical collision counts of every disc, bitwise identical final
positions, velocities exactly doubled, time exactly halved; and likewise for 3 and 6, 4 and 8
(any two speeds a power of 2 apart). Between speeds whose ratio is not a power of 2 (5 against
3, 4, 6, 7, 8) round-off differs in the last bit and the chaotic dynamics amplifies it, so the
crater is statistically, not bitwise, the same: its size changes by a fraction of a per cent,
far less than between beds, with no trend with speed. To see a speed dependence one
needs a stop criterion with a scale (e.g. a fixed time), as the report concludes.

Full mode: 8 beds of 2000 discs, projectile masses 1..25 (the report's Fig. 6); quick mode:
4 beds, masses 1, 3, 5, ..., 25.
"""

from __future__ import annotations

import math
import sys

import numpy as np

import common as C
from pyedmd import experiments

# the set-up of pyedmd.experiments.crater_impact
N_BED_FULL = C.default(experiments.crater_impact, "n")
V0 = C.default(experiments.crater_impact, "v0")
TC_REL = C.default(experiments.crater_impact, "tc_rel")
XI = C.default(experiments.crater_impact, "restitution")
SIZE_RATIO = C.default(experiments.crater_impact, "size_ratio")
STOP = C.default(experiments.crater_impact, "stop")
POWER_SPEEDS = (2.5, 5.0, 10.0, 20.0)
OTHER_SPEEDS = (3.0, 4.0, 6.0, 7.0, 8.0)
MAX_COLLISIONS = 2_000_000


def impact(n, seed, mass, v0=V0, tc_rel=TC_REL, keep_state=False):
    """One impact (``pyedmd.experiments.crater_run``, the run of the mass scans of ``python -m
    pyedmd crater --masses``); returns the crater size and the final state summary."""
    # the collision cap only guards against a broken engine that never dissipates 90 % (normal
    # runs need < 10^5 collisions); a run stopped by it fails the 'stopped at 90 %' check
    gas, bed, r, res = experiments.crater_run(n, mass, v0, seed, STOP, SIZE_RATIO, XI, tc_rel,
                                              collisions=MAX_COLLISIONS)
    st = gas.stats()
    counts = gas.collision_counts
    radii = gas.radii
    final = gas.positions
    disp = np.hypot(*(final[:n] - bed).T)
    hit = counts[:n] > 0
    out = {
        "mass": mass, "v0": v0, "seed": seed, "tc_rel": tc_rel, "reason": res.reason,
        "size": experiments.crater_size(gas, n), "radius": r,
        "size_disp": int((disp > 1e-9).sum()),
        "moved_not_hit": int(np.sum((disp > 0) & ~hit)),
        "time": st.time, "n_collisions": st.n_collisions, "n_wall": st.n_wall_collisions,
        "dissipated_fraction": st.dissipated_energy / st.initial_kinetic_energy,
        "accounts": abs(st.kinetic_energy + st.dissipated_energy - st.initial_kinetic_energy)
        / st.initial_kinetic_energy,
        "tc_share": experiments.tc_share(st),
        "overlap": C.overlap_report(final, radii, (1.0, 1.0), False)[:2],
    }
    if keep_state:
        out.update(positions=final, velocities=gas.velocities, counts=counts,
                   wall_counts=gas.wall_collision_counts, radii=radii, K=st.kinetic_energy,
                   D=st.dissipated_energy, hash=gas.state_hash())
    return out


def main(argv=None):
    args = C.parse_args(__doc__.splitlines()[0], argv)
    ex = C.Experiment("04_crater", "Crater formation (report sec. 6, Figs. 4-6)", args)
    n = N_BED_FULL
    n_beds = 4 if ex.quick else 8
    masses = list(range(1, 26, 2)) if ex.quick else list(range(1, 26))
    speed_beds = 2 if ex.quick else 4
    ex.params = dict(bed=n, beds=n_beds, masses=masses, v0=V0, xi=XI, stop=STOP, tc_rel=TC_REL,
                     power_speeds=POWER_SPEEDS, other_speeds=OTHER_SPEEDS, speed_beds=speed_beds)
    seeds = C.member_seeds(args, n_beds)  # the beds of `python -m pyedmd crater --beds`
    r = experiments.crater_gas(n, seed=seeds[0])[2]
    ex.note(f"bed radius r = {r:.9f} (eq. 3: (sqrt(N pi) - 1) / (2 (N pi - 1)) = "
            f"{(math.sqrt(n * math.pi) - 1) / (2 * (n * math.pi - 1)):.9f}); t_c = {TC_REL:g} r / v0")

    # mass scan
    jobs = [(n, s, float(m)) for m in masses for s in seeds]
    scan = C.run_calls(impact, jobs, args)
    sizes = np.array([o["size"] for o in scan]).reshape(len(masses), n_beds)
    # speed scan (M = 25), and the illustration runs (kept states)
    sjobs = [(n, seeds[b], 25.0, v) for b in range(speed_beds) for v in POWER_SPEEDS + OTHER_SPEEDS]
    sres = C.run_calls(impact, [j + (TC_REL, True) for j in sjobs], args)
    ill = impact(n, seeds[0], 5.0, V0, TC_REL, True)
    # TC sensitivity
    tcs = (1e-7, 1e-6, 1e-5, 1e-4, 1e-3)
    tres = C.run_calls(impact, [(n, seeds[b], 25.0, V0, t) for b in range(2) for t in tcs], args)

    everything = scan + sres + tres + [ill]
    ex.check("every run stopped at 90 % dissipated", sum(o["reason"] != "dissipated" for o in everything),
             0, "runs stopped otherwise = 0", all(o["reason"] == "dissipated" for o in everything),
             note=f"{len(everything)} runs")
    ex.check_le("energy accounts |K + D - K0| / K0 (max over runs)",
                max(o["accounts"] for o in everything), 1e-12)
    ex.check("discs with displacement > 0 but no collision", sum(o["moved_not_hit"] for o in everything),
             0, "= 0", sum(o["moved_not_hit"] for o in everything) == 0,
             note="crater = discs with >= 1 collision; displacement > 1e-9 differs by "
                  f"<= {max(o['size'] - o['size_disp'] for o in everything)} disc(s) (hit at the very end)")
    ov = max(max(o["overlap"]) for o in everything)
    ex.check_le("no overlap at the end (cKDTree; relative)", ov, 1e-9)

    # exact speed invariance
    def state(b, v):
        return sres[b * len(POWER_SPEEDS + OTHER_SPEEDS) + (POWER_SPEEDS + OTHER_SPEEDS).index(v)]

    def mantissa(v):
        return math.frexp(v)[0]  # v = mantissa x 2^k: speeds with equal mantissas differ by 2^k

    speeds = POWER_SPEEDS + OTHER_SPEEDS
    exact_ok = True
    details = []
    for b in range(speed_beds):
        for i, v1 in enumerate(speeds):
            for v2 in speeds[i + 1:]:
                if mantissa(v1) != mantissa(v2):
                    continue
                s = v2 / v1
                ref, o = state(b, v1), state(b, v2)
                same = (np.array_equal(o["counts"], ref["counts"])
                        and np.array_equal(o["wall_counts"], ref["wall_counts"])
                        and np.array_equal(o["positions"], ref["positions"])
                        and np.array_equal(o["velocities"], ref["velocities"] * s)
                        and o["time"] * s == ref["time"]
                        and o["D"] == ref["D"] * s * s
                        and o["n_collisions"] == ref["n_collisions"])
                exact_ok &= same
                details.append((b, v1, v2, o["size"], ref["size"], same))
    pairs = sorted({(d[1], d[2]) for d in details})
    ex.check(f"speed invariance, speeds a power of 2 apart ({len(pairs)} pairs x {speed_beds} beds): "
             "bitwise identical", sum(not d[5] for d in details), 0, "differing runs = 0", exact_ok,
             note="pairs " + ", ".join(f"{a:g}/{b:g}" for a, b in pairs) + ": same collision count "
                  "for every disc, same positions, velocities x s, time / s, dissipated x s^2")
    others = [v for v in speeds if mantissa(v) != mantissa(V0)]
    rel = []
    for b in range(speed_beds):
        ref = state(b, V0)["size"]
        rel += [state(b, v)["size"] / ref - 1.0 for v in others]
    rel = np.array(rel)
    bed_sd = float(np.std(sizes[-1], ddof=1) / np.mean(sizes[-1]))
    m_rel, e_rel = C.mean_error(rel)
    ex.check(f"speeds not 5 x 2^k ({', '.join(f'{v:g}' for v in others)}): mean relative change of S",
             m_rel, 0.0, f"|mean| <= 4 se ({e_rel:.2g}) + 0.02",
             abs(m_rel) <= 4 * e_rel + 0.02,
             note=f"rms {np.sqrt(np.mean(rel**2)):.3f} (round-off amplified by chaos); "
                  f"bed-to-bed sd at M = 25: {bed_sd:.3f}")

    # mass dependence
    from scipy import stats

    mean_s = sizes.mean(axis=1)
    sd_s = sizes.std(axis=1, ddof=1)
    rho, p_rho = stats.spearmanr(masses, mean_s)
    fit = stats.linregress(np.repeat(masses, n_beds), sizes.ravel())
    ex.check("crater size grows with projectile mass (Spearman rho of the means)", float(rho), "> 0.95",
             "rho > 0.95", rho > 0.95, note=f"p = {p_rho:.1e}")
    ex.check("linear fit S = a + b M: slope b > 0 (t-statistic)", fit.slope / fit.stderr, "> 10",
             "t > 10", fit.slope / fit.stderr > 10,
             note=f"b = {fit.slope:.2f} +- {fit.stderr:.2f} discs per unit mass, a = {fit.intercept:.1f}, "
                  f"R^2 = {fit.rvalue**2:.3f}")
    tsz = np.array([o["size"] for o in tres]).reshape(2, len(tcs))
    spread = float(np.max(np.abs(tsz / tsz[:, [2]] - 1.0)))
    ex.check("TC model: crater size vs t_c over 1e-7 .. 1e-3 r/v0 (max relative change)", spread, 0,
             "<= 0.1", spread <= 0.1)

    ex.table("Crater size S against projectile mass (mean and sd over beds)",
             ["M", "mean S", "sd", "min", "max"],
             [[m, f"{a:.1f}", f"{s:.1f}", int(lo), int(hi)] for m, a, s, lo, hi in
              zip(masses, mean_s, sd_s, sizes.min(axis=1), sizes.max(axis=1))])
    ex.table("Crater size against projectile speed (M = 25)", ["bed", "v0", "S", "collisions", "time"],
             [[b, v, state(b, v)["size"], state(b, v)["n_collisions"], f"{state(b, v)['time']:.6g}"]
              for b in range(speed_beds) for v in sorted(POWER_SPEEDS + OTHER_SPEEDS)])
    ex.table("TC sensitivity (M = 25)", ["bed"] + [f"t_c = {t:g} r/v0" for t in tcs],
             [[b] + list(tsz[b]) for b in range(2)])
    ex.data = {"masses": masses, "sizes": sizes, "speed_details": details, "fit": [fit.intercept, fit.slope],
               "tc_sizes": tsz, "radius": r}

    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection

    def draw(ax, o, title):
        pos, radii, counts = o["positions"], o["radii"], o["counts"].astype(float)
        bed = slice(0, n)
        c = np.log1p(counts[bed])
        ec = EllipseCollection(2 * radii[bed], 2 * radii[bed], np.zeros(n), units="xy", offsets=pos[bed],
                               offset_transform=ax.transData, cmap="inferno_r", linewidths=0)
        ec.set_array(c)
        ec.set_clim(0, max(1.0, c.max()))
        ax.add_collection(ec)
        ax.add_patch(plt.Circle(pos[-1], radii[-1], color="tab:blue", alpha=0.8))
        ax.set(xlim=(0, 1), ylim=(0, 1), aspect="equal", title=title)
        return ec

    fig, ax = plt.subplots(1, 2, figsize=(12, 6))
    big = state(0, 5.0)
    ec = draw(ax[0], ill, f"M = 5: S = {ill['size']} discs moved")
    draw(ax[1], big, f"M = 25: S = {big['size']} discs moved")
    fig.colorbar(ec, ax=ax, shrink=0.7, label="log(1 + collisions)  (yellow: never hit)")
    ex.savefig(fig, "beds", "Figs. 4-5: the bed at 90 % dissipation coloured by collision count "
               "(darker: more collisions), projectile mass 5 and 25 (blue disc).")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for b in range(n_beds):
        ax.plot(masses, sizes[:, b], ".", color="0.7", ms=4)
    ax.errorbar(masses, mean_s, yerr=sd_s, fmt="o-", color="tab:red", capsize=3,
                label=f"mean +- sd over {n_beds} beds of {n}")
    mm = np.array([masses[0], masses[-1]])
    ax.plot(mm, fit.intercept + fit.slope * mm, "k--", lw=1, label=f"linear fit, slope {fit.slope:.1f}")
    ax.set(xlabel="projectile mass / bed disc mass", ylabel="crater size S (discs moved)")
    ax.legend()
    ex.savefig(fig, "mass", "Fig. 6: crater size against projectile mass.")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for b in range(speed_beds):
        vs = sorted(POWER_SPEEDS + OTHER_SPEEDS)
        ax.plot(vs, [state(b, v)["size"] for v in vs], "-", color="0.7")
        ax.plot(POWER_SPEEDS, [state(b, v)["size"] for v in POWER_SPEEDS], "s", color="tab:green",
                label="v0 = 5 x 2^k: bitwise identical" if b == 0 else None)
        ax.plot(OTHER_SPEEDS, [state(b, v)["size"] for v in OTHER_SPEEDS], "o", color="tab:orange",
                label="other speeds: same statistics" if b == 0 else None)
    ax.set(xscale="log", xlabel="projectile speed v0", ylabel="crater size S", title="M = 25, one line per bed")
    vs = sorted(POWER_SPEEDS + OTHER_SPEEDS)
    ax.set_xticks(vs, [f"{v:g}" for v in vs])
    ax.minorticks_off()
    ax.legend()
    ex.savefig(fig, "speed", "Crater size against projectile speed: exactly invariant for speeds "
               "5 x 2^k, statistically invariant otherwise (no velocity scale in hard-disc dynamics).")
    return ex.finish()


if __name__ == "__main__":
    sys.exit(main())
