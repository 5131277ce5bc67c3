"""The command line: ``python -m pyedmd COMMAND`` or ``edmd COMMAND``.

Commands::

    info          versions (pyedmd, libedmd, numpy, ase, gsd, freud, ovito, ...), library path,
                  build options
    demo          a small gas in a closed box; prints its bookkeeping
    maxwell       experiment 1: relaxation to the Maxwell-Boltzmann speed distribution
    mixture       experiment 2: a two-mass mixture reaches equipartition
    dissipation   experiment 3: energy decay at restitution 1, 0.9, 0.8
    crater        experiment 4: a projectile makes a crater in a bed of discs
    compress      grow the discs (Lubachevsky-Stillinger) to a dense or jammed state; save it
    run           a custom simulation from a TOML file (``run --example`` prints one)
    view          open an extxyz trajectory in ASE's GUI, discs at their true radius
    plot          draw one frame of a trajectory into an image file
    movie         write a movie (MP4 through imageio-ffmpeg or ffmpeg, or GIF) of a trajectory

Every experiment takes ``--n``, ``--seed``, ``--out DIR`` and writes its figures (PNG), an
extxyz trajectory and a JSON summary into DIR, which must be new or empty unless
``--force``. Long runs show a progress bar when the output is a terminal. Ctrl-C or SIGTERM
(a batch scheduler's time limit) stops cleanly and keeps every file written so far; ``run``
then saves a checkpoint that ``run CONFIG --resume`` continues from, while an interrupted
experiment writes none of its results and is simply run again (the same seed gives the same
run). Exit status: 0 on success, 1 on an error, 2 on a usage error, 130 after Ctrl-C, 143
after SIGTERM.

Units: the experiments use the report's units (unit box, light-disc mass 1, initial speed
v0; times in box widths / v0); ``run`` uses the configuration's own consistent units.
"""

from __future__ import annotations

import argparse
import inspect
import math
import os
import signal
import sys

from . import seeds

__all__ = ["main", "build_parser"]

EPILOG_UNITS = (
    "Units: lengths in box widths (the box is the unit square unless stated), masses in "
    "units of the light disc's mass, speeds in units of the initial speed v0, times in box "
    "widths / v0, energies in mass x speed^2."
)


def _prog():
    name = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else ""
    return "edmd" if name == "edmd" else "python -m pyedmd"


# ---------------------------------------------------------------------------------------------
# info and demo (the original commands; output format kept)


# the packages `info` reports: name shown, installed distribution (the optional ones too:
# GSD files, freud's analysis, OVITO)
_PACKAGES = (("numpy", "numpy"), ("ase", "ase"), ("matplotlib", "matplotlib"), ("cffi", "cffi"),
             ("scipy", "scipy"), ("tqdm", "tqdm"), ("dask", "dask"), ("pandas", "pandas"),
             ("gsd", "gsd"), ("freud", "freud-analysis"), ("ovito", "ovito"))


def _versions():
    """{name: version or 'not installed'} of :data:`_PACKAGES`, from the installed
    distributions' metadata: nothing is imported (OVITO would start its Qt)."""
    from importlib import metadata

    out = {}
    for name, dist in _PACKAGES:
        try:
            out[name] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def build_options(library_path=None) -> dict:
    """What can be learnt about how libedmd was built: from a ``CMakeCache.txt`` of the
    build tree holding the library (build type, EDMD_* options, compiler, flags), else from
    the binary itself (compiler string, sanitizer runtime symbols). Also the GSL library the
    process loaded (Linux: ``/proc/self/maps``)."""
    import pyedmd

    path = os.path.realpath(library_path or pyedmd.library_path)
    info = {}
    d = os.path.dirname(path)
    for _ in range(3):
        cache = os.path.join(d, "CMakeCache.txt")
        if os.path.isfile(cache):
            wanted = ("CMAKE_BUILD_TYPE", "EDMD_SANITIZE", "EDMD_NATIVE", "CMAKE_C_COMPILER",
                      "CMAKE_C_FLAGS", "GSL_LIBRARY")
            with open(cache, encoding="utf-8", errors="replace") as f:
                for line in f:
                    if ":" in line and "=" in line and not line.startswith(("#", "//")):
                        key, rest = line.split(":", 1)
                        if key in wanted:
                            info[key] = rest.split("=", 1)[1].strip()
            info["cmake_cache"] = cache
            break
        d = os.path.dirname(d)
    try:
        with open(path, "rb") as f:
            blob = f.read()
        info["sanitizers"] = ", ".join(
            name for name, sym in (("address", b"__asan_init"), ("undefined", b"__ubsan_handle"))
            if sym in blob) or "none"
        k = blob.find(b"GCC: (")
        if k < 0:
            k = blob.find(b"clang version")
        if k >= 0:
            info["compiler"] = blob[k:blob.find(b"\0", k)].decode("ascii", "replace")
    except OSError:
        pass
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as f:
            gsl = sorted({line.split()[-1] for line in f if "libgsl" in line})
        if gsl:
            info["gsl"] = ", ".join(gsl)
    except OSError:
        pass
    return info


def cmd_info(args) -> int:
    import pyedmd
    from . import _ffi

    v = _versions()
    print(f"pyedmd   {pyedmd.__version__}")
    print(f"libedmd  {pyedmd.libedmd_version}")
    print(f"library  {pyedmd.library_path}")
    print(f"header   {_ffi.header_path}")
    print(f"python   {sys.version.split()[0]} ({sys.executable})")
    for name, version in v.items():
        print(f"{name:<8} {version}")
    for key, value in build_options().items():
        print(f"build    {key} = {value}")
    from .plot import ffmpeg_path

    missing = "not found (MP4 needs pip install imageio-ffmpeg; GIF works)"
    print(f"ffmpeg   {ffmpeg_path() or missing}")
    return 0


def _parse_info(sub):
    """The ``info`` command's parser, a subparser of ``sub``."""
    p = sub.add_parser("info", help="print the versions of pyedmd, libedmd, numpy, ase, "
                       "gsd, freud, ovito, ..., the library path and its build options",
                       description="Print the versions of pyedmd, libedmd and the Python "
                       "packages it uses (the optional gsd, freud and ovito too, or 'not "
                       "installed'), the library and header loaded, how the library was "
                       "built (build type, sanitizers, compiler, GSL) and the movie encoder "
                       "found. Takes no options.")
    p.set_defaults(func=cmd_info)


def cmd_demo(args) -> int:
    import pyedmd

    n, box = args.n, (1.0, 1.0)
    for option, path in (("--out", args.out), ("--thermo", args.thermo)):
        if path and os.path.exists(path) and not args.force:
            raise _Failure(f"{option} {path} exists; choose another name, or pass --force to "
                           "replace it")
    radius = pyedmd.packing_radius(n, args.fraction, box=box)
    pos = pyedmd.random_positions(n, radius, box=box, seed=args.seed)
    vel = pyedmd.maxwell_velocities(n, 1.0, seed=seeds.successor(args.seed))
    gas = pyedmd.Gas(pos, vel, radius, box=box, restitution=args.restitution)
    writer = pyedmd.io.TrajectoryWriter(args.out, gas=gas) if args.out else None
    thermo = pyedmd.thermo.ThermoLog(args.thermo) if args.thermo else None
    outputs = [w for w in (writer, thermo) if w is not None]

    sampled = {"time": gas.time}

    def sample(g):
        for w in outputs:
            w(g)
        sampled["time"] = g.time

    try:
        result = gas.run(
            mean_collisions=args.collisions_per_disc,
            sample_every=args.sample_every if outputs else None,
            on_sample=sample if outputs else None,
        )
    except BaseException:
        if writer:
            writer.close(final=False)
        if thermo:
            thermo.close()
        raise
    if thermo and sampled["time"] != gas.time:
        thermo(gas)  # the last interval, up to the final frame the trajectory gets
    for w in outputs:
        w.close()
    s = gas.stats()
    total = s.momentum + s.wall_impulse.sum(axis=0)
    rate = result.n_collisions / max(result.elapsed, 1e-12)
    rows = [
        ("discs", f"{n} (radius {radius:.6g}, coverage {_coverage(gas):.4g}; wall-margin "
                  f"fraction {args.fraction!r})"),
        ("stopped by", f"{result.reason} at time {result.time:.6g}"),
        ("collisions", f"{s.n_collisions} disc-disc, {s.n_wall_collisions} wall"),
        ("events", f"{s.n_events} ({s.n_invalid} invalid, {s.n_cell_crossings} cell crossings)"),
        ("kinetic energy", f"{s.kinetic_energy:.12g} (initial {s.initial_kinetic_energy:.12g})"),
        ("dissipated", f"{s.dissipated_energy:.6g}"),
        ("energy balance",
         f"{(s.kinetic_energy + s.dissipated_energy) / s.initial_kinetic_energy - 1:.3e}"),
        ("momentum + walls", f"({total[0]:.3e}, {total[1]:.3e})"),
        ("max overlap", f"{s.max_overlap:.3e}"),
        ("run time", f"{result.elapsed:.3f} s ({rate:.3g} collisions/s)"),
    ]
    if writer:
        rows.append(("trajectory", f"{args.out} ({writer.n_frames} frames)"))
    if thermo:
        rows.append(("thermodynamic log", f"{args.thermo} ({thermo.n_rows} rows)"))
    for label, value in rows:
        print(f"{label:<20}{value}")
    return 0


def _parse_demo(sub):
    """The ``demo`` command's parser, a subparser of ``sub``."""
    p = sub.add_parser("demo", help="run a small gas in a closed box and print its bookkeeping",
                       description="A gas in the closed unit box (lengths in box widths), "
                       "Maxwell-Boltzmann velocities at kT = 1 (mass 1), run to a mean number "
                       "of collisions per disc; prints the bookkeeping.")
    p.add_argument("--n", type=_pos_int, default=400, help="number of discs (default 400)")
    p.add_argument("--seed", type=_seed_int, default=1, help="random seed (default 1)")
    p.add_argument("--fraction", type=_below_close_packing, default=0.3,
                   help="the report's wall-margin fraction (eq. 3), dimensionless "
                        "(default 0.3); the coverage printed is slightly lower")
    p.add_argument("--restitution", type=_param("restitution"), default=1.0,
                   help="disc-disc restitution, dimensionless in [0, 1] (default 1)")
    p.add_argument("--collisions-per-disc", type=_nonneg_float, default=20.0,
                   help="stop at this mean number of collisions per disc since the start "
                        "(default 20)")
    p.add_argument("--out", metavar="PATH", help="write a trajectory to PATH (GSD for a .gsd "
                   "suffix, extxyz otherwise; default: none)")
    p.add_argument("--thermo", metavar="PATH", help="write a thermodynamic log (CSV: kT, "
                   "pressure, Z, ...) to PATH, every --sample-every (default: none)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing --out or --thermo file")
    p.add_argument("--sample-every", type=_pos_float, default=0.05,
                   help="trajectory and log sampling interval, with --out or --thermo (time "
                        "in box widths / unit speed; default 0.05)")
    p.set_defaults(func=cmd_demo)


# ---------------------------------------------------------------------------------------------
# experiments


class _UsageError(ValueError):
    """A command line that cannot be run as typed; printed as one line, exit status 2."""


class _Failure(ValueError):
    """A command that cannot do its work (a missing file, no display, a file it would
    overwrite); printed as one line, exit status 1."""


def _coverage(gas):
    from .config import coverage

    return coverage(gas)


def _progress_arg(args):
    if args.progress is None:
        return "auto"
    return bool(args.progress)


def _checkpoint_path(args):
    return os.path.abspath(args.checkpoint) if args.checkpoint else None


def _print_files(summary):
    files = [f for f in summary.get("files", []) if os.path.exists(f)]
    if files:
        print("files:")
        for f in files:
            print(f"  {f}")


def _source_trees():
    """Folders that may be the edmd source tree: the one holding this package, then the
    current directory and its parents."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    yield here
    d = os.path.abspath(os.getcwd())
    while True:
        yield d
        parent = os.path.dirname(d)
        if parent == d:
            return
        d = parent


def _validation_script(key):
    """``validation/<key>.py`` of the edmd source tree (see :func:`_source_trees`), or None."""
    for root in _source_trees():
        script = os.path.join(root, "validation", f"{key}.py")
        if os.path.isfile(script) and os.path.isfile(os.path.join(root, "validation",
                                                                  "common.py")):
            return script
    return None


def _check_validation(key):
    """The validation script of ``key`` and the reason it cannot run (None when it can):
    checked before the simulation, so a run is never wasted on a --validate that fails."""
    import importlib.util

    script = _validation_script(key)
    if script is None:
        return None, (f"--validate runs validation/{key}.py of the edmd source tree, which is "
                      "neither beside this pyedmd nor in the current directory or above: run "
                      "the command from the source tree, or drop --validate")
    if importlib.util.find_spec("scipy") is None:
        return script, "--validate needs scipy (pip install scipy, or pyedmd[validation])"
    return script, None


def _run_validation(script, args) -> int:
    """Run the source tree's validation script ``--quick`` into ``OUT/validation``; its exit
    status (0: every check passed)."""
    import subprocess

    out = os.path.join(os.path.abspath(args.out), "validation")
    cmd = [sys.executable, script, "--quick", "--out", out, "--seed", str(args.seed)]
    print("validate: " + " ".join(cmd), flush=True)
    return subprocess.call(cmd, cwd=os.path.dirname(script))


def _experiment(key, func, args, **kwargs):
    """Run experiment ``func`` with the common options; the summary and the validation
    script (checked before the run when --validate is given)."""
    from . import experiments

    script = None
    if args.validate:
        script, problem = _check_validation(key)
        if problem:
            raise _Failure(problem)
    try:
        s = func(args.out, n=args.n, seed=args.seed, progress=_progress_arg(args),
                 checkpoint=_checkpoint_path(args), force=args.force, **kwargs)
    except experiments.PlacementError as exc:
        raise _Failure(f"random placement could not place {exc.n} discs at --fraction "
                          f"{exc.fraction!r} (random placement jams near a coverage of 0.55); "
                          "pass --lattice for a triangular lattice") from None
    return s, script


def _finish_experiment(script, summary, args, lines):
    for line in lines:
        print(line)
    _print_files(summary)
    if script is not None:
        return _run_validation(script, args)
    return 0


def cmd_maxwell(args) -> int:
    from . import experiments

    s, script = _experiment("01_maxwell", experiments.maxwell, args, fraction=args.fraction,
                            v0=args.v0, equilibrate=args.equilibrate, end=args.collisions,
                            sample_every=args.sample_every, samples=args.samples,
                            lattice=args.lattice)
    ks = "n/a (needs scipy)" if s["ks_pvalue"] is None else f"{s['ks_pvalue']:.3g}"
    return _finish_experiment(script, s, args, [
        f"maxwell: {s['n']} discs (coverage {s['coverage']:.4g}), {s['mean_collisions']:.3g} "
        f"collisions per disc, t = {s['time']:.4g}",
        f"speed samples      {s['samples']} (every {s['sample_every']:.4g} time units)",
        f"err1, err2         {s['err1']:.4g}, {s['err2']:.4g} "
        f"(err2 of ideal samples ~ {s['err2_ideal']:.2g})",
        f"KS p-value         {ks}",
        f"mean speed         {s['mean_speed']:.4f} (expected {s['mean_speed_expected']:.4f})",
        f"energy drift       {s['energy_drift']:.2e}",
    ])


def _parse_maxwell(sub):
    """The ``maxwell`` command's parser, a subparser of ``sub``."""
    from . import experiments as ex

    p = _experiment_parser(
        sub, "maxwell", cmd_maxwell, "experiment 1: relaxation to Maxwell-Boltzmann",
        "Experiment 1 (report sec. 3, Fig. 1): N discs of mass 1, all at speed v0 "
        "in random directions, in the closed unit box, run to --collisions per disc; the "
        "speeds sampled --samples times after --equilibrate collisions per disc against the "
        "2D Maxwell-Boltzmann distribution at kT = m v0^2 / 2 (err1, err2 of the report's "
        "eq. 2, a KS test). The run of member 0 of validation/01_maxwell.py with the same "
        "--seed. Writes maxwell_speeds.png, maxwell_final.png, maxwell.extxyz, "
        "maxwell.json.")
    _gas_opts(p, ex.maxwell, "maxwell")
    _arg(p, "--collisions", ex.maxwell, "end", _nonneg_float,
         "mean collisions per disc since the start at the last sample")
    _arg(p, "--equilibrate", ex.maxwell, "equilibrate", _nonneg_float,
         "collisions per disc before speeds are sampled")
    _arg(p, "--samples", ex.maxwell, "samples", _pos_int, "number of sample times (and "
         "trajectory frames) after the equilibration, evenly spaced up to --collisions")
    p.add_argument("--sample-every", type=_pos_float, default=None,
                   help="interval between speed samples (time; default: the one that puts "
                        "the last sample at --collisions, from the collision rate after "
                        "the equilibration)")


def cmd_mixture(args) -> int:
    from . import experiments

    s, script = _experiment("02_mixture", experiments.mixture, args, fraction=args.fraction,
                            v0=args.v0, heavy=args.heavy, equilibrate=args.equilibrate,
                            samples=args.samples, sample_every=args.sample_every,
                            lattice=args.lattice)
    lines = [f"mixture: {s['n']} discs (half mass 1, half {s['heavy']:g}; coverage "
             f"{s['coverage']:.4g}), kT = {s['kT']:.4g}",
             "(± one standard error of the mean over the sample times)",
             f"{'species':<9}{'mass':>6}{'<v>':>22}{'expected':>10}{'<E>':>22}{'expected':>10}"]
    for row in s["table"]:
        lines.append(
            f"{row['species']:<9}{row['mass']:>6g}"
            f"{row['mean_speed']:>13.4f} ± {row['mean_speed_err']:<6.4f}"
            f"{row['mean_speed_expected']:>10.4f}"
            f"{row['mean_kinetic_energy']:>13.4f} ± {row['mean_kinetic_energy_err']:<6.4f}"
            f"{row['mean_kinetic_energy_expected']:>10.4f}")
    lines.append(f"<v> light / heavy  {s['speed_ratio']:.4f} (expected "
                 f"{s['heavy'] ** 0.5:.4f}); <E> heavy / light {s['energy_ratio']:.4f} "
                 "(expected 1)")
    return _finish_experiment(script, s, args, lines)


def _parse_mixture(sub):
    """The ``mixture`` command's parser, a subparser of ``sub``."""
    from . import experiments as ex

    p = _experiment_parser(
        sub, "mixture", cmd_mixture, "experiment 2: two-mass mixture, equipartition",
        "Experiment 2 (report sec. 4, Table 1): half the discs of mass 1, half of "
        "mass --heavy, all at speed v0; after --equilibrate collisions per disc, mean speed "
        "and mean kinetic energy per species with standard errors against kT = E/N. Writes "
        "mixture_speeds.png, mixture_final.png, mixture.extxyz, mixture.json.")
    _gas_opts(p, ex.mixture, "mixture", heavy=True)
    _arg(p, "--equilibrate", ex.mixture, "equilibrate", _nonneg_float,
         "collisions per disc before sampling")
    _arg(p, "--samples", ex.mixture, "samples", _pos_int, "number of sample times, "
         f"{_default(ex.mixture, 'spacing'):g} collisions per disc apart")
    _sample_every_opt(p, ex.mixture, "interval between samples")


def cmd_dissipation(args) -> int:
    from . import experiments

    s, script = _experiment("03_dissipation", experiments.dissipation, args,
                            fraction=args.fraction, v0=args.v0, heavy=args.heavy,
                            restitutions=tuple(args.restitution),
                            collision_times=args.collision_times,
                            per_collision_time=args.per_collision_time, tc_rel=args.tc_rel,
                            lattice=args.lattice)
    lines = [f"dissipation: {s['n']} discs (coverage {s['coverage']:.4g}), mean free time "
             f"{s['mean_free_time']:.4g}"]
    for xi, r in s["runs"].items():
        lines.append(
            f"ξ = {xi:<5} final <E> light {r['light'][-1]:.4g}, heavy {r['heavy'][-1]:.4g}, "
            f"heavy/light {r['final_ratio_heavy_light']:.3f}, energy balance "
            f"{r['energy_balance']:.1e}, TC share {r['tc_share']:.1e}")
    return _finish_experiment(script, s, args, lines)


def _parse_dissipation(sub):
    """The ``dissipation`` command's parser, a subparser of ``sub``."""
    from . import experiments as ex

    p = _experiment_parser(
        sub, "dissipation", cmd_dissipation, "experiment 3: energy decay with restitution",
        "Experiment 3 (report sec. 5, Fig. 3): the two-mass mixture at each "
        "restitution (disc-disc and walls), mean kinetic energy of the light, heavy and all "
        "discs against time, in units of the mean free time tau of the elastic gas. Writes "
        "dissipation_energy.png, dissipation_xi<ξ>.extxyz, dissipation.json.")
    _gas_opts(p, ex.dissipation, "dissipation", heavy=True)
    d = _default(ex.dissipation, "restitutions")
    p.add_argument("--restitution", type=_param("restitution"), nargs="+", default=list(d),
                   metavar="XI", help="restitutions, dimensionless in [0, 1] (default "
                   f"{' '.join(f'{x:g}' for x in d)})")
    _arg(p, "--collision-times", ex.dissipation, "collision_times", _pos_float,
         "run length in mean free times tau")
    _arg(p, "--per-collision-time", ex.dissipation, "per_collision_time", _pos_int,
         "energy samples per tau")
    _arg(p, "--tc-rel", ex.dissipation, "tc_rel", _nonneg_float,
         "TC-model time t_c in units of tau")


def cmd_crater(args) -> int:
    from . import experiments

    s, script = _experiment("04_crater", experiments.crater, args, mass=args.mass, v0=args.v0,
                            stop=args.stop, sample_every=args.sample_every,
                            masses=args.masses, beds=args.beds, movie=args.movie,
                            workers=args.workers, lattice=args.lattice,
                            gravity=args.gravity)
    lines = [f"crater: {s['n']} bed discs (radius {s['radius']:.4g}, bed coverage "
             f"{s['bed_coverage']:.4g}), projectile mass {s['mass']:g} at v0 = {s['v0']:g}",
             f"stopped by {s['reason']} at t = {s['time']:.4g}; crater size {s['size']} "
             f"bed discs; {s['n_collisions']} collisions"]
    if s.get("scan"):
        lines.append("crater size against projectile mass (mean ± sample standard deviation "
                     "over the beds):")
    for row in s.get("scan", []):
        lines.append(f"  mass {row['mass']:>6g}: size {row['mean']:8.1f} ± {row['std']:.1f} "
                     f"({row['count']} beds)")
    return _finish_experiment(script, s, args, lines)


def _parse_crater(sub):
    """The ``crater`` command's parser, a subparser of ``sub``."""
    from . import experiments as ex

    p = _experiment_parser(
        sub, "crater", cmd_crater, "experiment 4: crater formation by an impact",
        "Experiment 4 (report sec. 6, Figs. 4-6): a bed of N discs (mass 1) at "
        "rest in [0,1] x [0,0.5] at the report's wall-margin fraction "
        f"{_default(ex.crater_gas, 'fraction'):g} (eq. 3), a projectile of "
        f"{_default(ex.crater_gas, 'size_ratio'):g}x the bed radius and mass --mass from "
        "(0.5, 0.75) at velocity (0, -v0), restitution "
        f"{_default(ex.crater_gas, 'restitution'):g} everywhere, stopped when --stop of the "
        "energy is "
        "dissipated. Crater size = bed discs hit. Writes crater_initial.png, crater_bed.png "
        "(coloured by collision count on a log scale, never-hit discs grey), crater.extxyz, "
        "crater.json; --movie adds a video, --masses a mass scan (crater_scan.csv, "
        "crater_size_vs_mass.png).")
    _common(p, ex.crater, "edmd-crater", n_help="number of bed discs")
    _arg(p, "--mass", ex.crater, "mass", _pos_float, "projectile mass in bed-disc masses")
    _arg(p, "--v0", ex.crater, "v0", _pos_float,
         "projectile speed (box widths per time unit)")
    _arg(p, "--stop", ex.crater, "stop", _unit_float,
         "stop when this fraction of the initial energy is dissipated, in [0, 1]")
    _arg(p, "--sample-every", ex.crater, "sample_every", _pos_float,
         "interval between trajectory frames (time)")
    _arg(p, "--gravity", ex.crater, "gravity", _nonneg_float,
         "acceleration (0, -G) on every disc (length/time^2); > 0: the bed first settles "
         "under its weight, then the impact")
    p.add_argument("--movie", metavar="FILE", nargs="?", const="crater.mp4", default=None,
                   help="also write the impact as a movie in DIR (default: none; without a "
                        "name crater.mp4), MP4 or GIF by its extension")
    p.add_argument("--masses", type=_pos_float, nargs="+", metavar="M",
                   help="also scan the crater size over these projectile masses (default: "
                        "no scan)")
    _arg(p, "--beds", ex.crater, "beds", _pos_int, "beds (seeds) per mass in the scan")
    p.add_argument("--workers", type=_pos_int, default=None,
                   help="processes for the scan (default: all cores; 1: serial)")


def cmd_compress(args) -> int:
    if args.fraction is None and args.pressure is None:
        raise _UsageError("compress needs --fraction or --pressure (or both)")
    for option, path in (("--save", args.save), ("--trajectory", args.trajectory)):
        if path is not None and os.path.exists(path):
            raise _Failure(f"{option} {path} exists; choose another name")
    if args.trajectory is not None and os.path.abspath(args.trajectory) == \
            os.path.abspath(args.save):
        raise _UsageError("--trajectory and --save need different files")
    if args.every is not None and args.trajectory is None:
        raise _UsageError("--every needs --trajectory (the file its frames go to)")
    from . import experiments as ex

    gas, res = ex.compress(args.save, n=args.n, fraction=args.fraction,
                           pressure=args.pressure, rate=args.rate, ratio=args.ratio,
                           start=args.start, seed=args.seed, kT=args.kT, hold=args.hold,
                           verify=not args.no_verify, result=True,
                           trajectory=args.trajectory, every=args.every)
    print(f"{args.save}: {len(gas)} discs at packing fraction {gas.packing_fraction:.6f} "
          f"(time {gas.time:.6g}, {gas.n_collisions} collisions, max overlap "
          f"{gas.max_overlap:.2e}); load it with pyedmd.Gas.load, or start a run from it "
          f"with [placement] method = \"file\", path = \"{args.save}\"")
    if args.trajectory is not None:
        print(f"{args.trajectory}: the compression's trajectory")
    print(f"stopped by {res.reason.replace('_', ' ')} after {res.attempts} growth(s), the "
          f"last at rate {res.rate:.3g} (dimensionless {res.reduced_rate:.3g})")
    if res.jammed_verified is not None:
        verdict = "jammed" if res.jammed_verified else (
            "NOT jammed: the pressure fell once the growth stopped; try a lower --rate or "
            "more attempts from Python (Gas.compress)")
        print(f"{verdict}: reduced pressure {res.held_pressure:.4g} at fixed radii over "
              f"{args.hold:g} collisions per disc (target {args.pressure:g})")
    return 0


def _parse_compress(sub):
    """The ``compress`` command's parser, a subparser of ``sub``."""
    from . import experiments as ex

    p = sub.add_parser(
        "compress", formatter_class=_FMT,
        help="grow the discs to a dense or jammed state and save it as a snapshot",
        description="Lubachevsky-Stillinger compression: N discs (radius 1 and, with --ratio, "
        "half of radius --ratio; mass 1) at random in a periodic square box at packing "
        "fraction --start, Maxwell velocities at kT, grow at the relative --rate (velocities "
        "rescaled to kT every collision per disc) until the packing fraction --fraction or "
        "the reduced pressure beta P A / N --pressure (jamming: the radii are then held fixed "
        "for --hold collisions per disc, and the growth resumes 10x slower until the "
        "pressure holds); the state is saved to "
        "--save (never over an existing file), for pyedmd.Gas.load or a TOML run's "
        "[placement] method = \"file\".")
    _arg(p, "--n", ex.compress, "n", _pos_int, "number of discs")
    _arg(p, "--seed", ex.compress, "seed", _seed_int, "random seed")
    p.add_argument("--fraction", type=_below_close_packing, default=None,
                   help="target packing fraction, dimensionless (default: none)")
    p.add_argument("--pressure", type=_pos_float, default=None,
                   help="target reduced pressure beta P A / N, dimensionless (default: none; "
                        "e.g. 1000 for a jammed state)")
    _arg(p, "--rate", ex.compress, "rate", _pos_float,
         "relative growth rate (1/time); dimensionless, rate x sigma / sqrt(kT / m) with "
         "sigma the mean diameter (2 x the mean radius at --start) and m = 1")
    _arg(p, "--ratio", ex.compress, "ratio", _pos_float,
         "radius of the second half of the discs (1: all equal; 1.4: O'Hern's mixture)")
    _arg(p, "--start", ex.compress, "start", _below_close_packing,
         "packing fraction of the random start (at most about 0.5)")
    _arg(p, "--kT", ex.compress, "kT", _pos_float, "temperature (energy)")
    _arg(p, "--hold", ex.compress, "hold", _pos_float,
         "collisions per disc at fixed radii that check a --pressure stop is a jam (the "
         "pressure must hold within a factor 2, else the growth resumes 10x slower)")
    p.add_argument("--no-verify", action="store_true",
                   help="stop at --pressure as the growth reaches it, without the check at "
                        "fixed radii (the compression's pressure, not the state's)")
    p.add_argument("--save", metavar="PATH", required=True,
                   help="snapshot file to write (.edmd); must not exist (no default: required)")
    p.add_argument("--trajectory", metavar="PATH", default=None,
                   help="also write the compression as a trajectory (.extxyz, or .gsd for "
                        "GSD): its first and last states, and with --every the frames "
                        "between; must not exist (default: none)")
    p.add_argument("--every", type=_pos_float, default=None, metavar="DT",
                   help="time between trajectory frames (default: first and last only)")
    p.set_defaults(func=cmd_compress)


def cmd_thermostat(args) -> int:
    import json

    import numpy as np

    from . import experiments

    if args.json and os.path.exists(args.json) and not args.force:
        raise _Failure(f"--json {args.json} exists; choose another name, or pass --force to "
                       "replace it")
    r = experiments.andersen_steady(n=args.n, fraction=args.fraction,
                                    restitution=args.restitution, kT=args.kT, rate=args.rate,
                                    length=args.length, seed=args.seed)
    w = r["t"] >= r["steady_from"]
    i0 = int(np.argmax(w))
    span = r["t"][-1] - r["t"][i0]
    k_mean = float(r["K"][w].mean())
    s = {"n": r["n"], "nu": r["nu"], "kT": r["kT"], "restitution": r["restitution"],
         "steady_kinetic_energy_per_disc": k_mean / r["n"],
         "injected_power": float(r["injected"][-1] - r["injected"][i0]) / span,
         "dissipated_power": float(r["dissipated"][-1] - r["dissipated"][i0]) / span,
         "kick_power_theory": r["nu"] * (r["n"] * r["kT"] - k_mean),
         "energy_identity": float(np.max(np.abs(r["identity"]))), "time": float(r["t"][-1])}
    for label, key in (("discs", "n"), ("kicks per disc per time", "nu"),
                       ("steady <K>/N", "steady_kinetic_energy_per_disc"),
                       ("injected power", "injected_power"),
                       ("dissipated power", "dissipated_power"),
                       ("nu (N kT - <K>)", "kick_power_theory"),
                       ("energy identity", "energy_identity")):
        print(f"{label:<24}{s[key]:.6g}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(s, f, indent=1)
    return 0


def _parse_thermostat(sub):
    """The ``thermostat`` command's parser, a subparser of ``sub``."""
    from . import experiments as ex

    p = sub.add_parser(
        "thermostat", formatter_class=_FMT,
        help="a driven granular gas under the Andersen thermostat",
        description="Inelastic discs in the periodic unit box (mass 1, Maxwellian at kT, TC "
        "model) under the Andersen thermostat: each disc gets a fresh Maxwell-Boltzmann "
        "velocity at kT at Poisson times of rate nu = --rate kicks per collision. After 5/nu "
        "the gas is steady: prints its kinetic energy per disc, the injected and dissipated "
        "power (equal in the steady state) and the kicks' power nu (N kT - <K>), and the "
        "largest residual of kinetic + dissipated - injected = initial (validation "
        "experiment 12, part B).", epilog=EPILOG_UNITS)
    st = ex.andersen_steady
    _arg(p, "--n", st, "n", _pos_int, "number of discs")
    _arg(p, "--fraction", st, "fraction", _below_close_packing,
         "coverage N pi r^2 of the unit box, dimensionless")
    _arg(p, "--restitution", st, "restitution", _param("restitution"),
         "disc-disc restitution, dimensionless in [0, 1]")
    _arg(p, "--kT", st, "kT", _pos_float, "the thermostat's temperature (energy)")
    _arg(p, "--rate", st, "rate", _pos_float, "kicks per disc per collision at the start")
    _arg(p, "--length", st, "length", _pos_float, "steady stretch, in units of 1/nu")
    _arg(p, "--seed", st, "seed", _seed_int, "seed of the gas and its thermostat")
    p.add_argument("--json", metavar="PATH", help="also write the numbers as JSON (default: "
                   "none)")
    p.add_argument("--force", action="store_true", help="replace an existing --json file")
    p.set_defaults(func=cmd_thermostat)


# ---------------------------------------------------------------------------------------------
# run, view, plot, movie


def cmd_run(args) -> int:
    from . import config

    if args.example:
        sys.stdout.write(config.EXAMPLE)
        return 0
    if not args.config:
        raise _UsageError("give a CONFIG.toml (or --example for a template)")
    cfg = config.load(args.config)
    if args.n is not None:
        if len(cfg["species"]) != 1:
            raise _UsageError("--n applies to a one-species configuration only")
        if args.n == 0:
            raise _UsageError("--n 0: a run needs at least one disc")
        cfg["species"][0]["count"] = args.n
    resume = args.resume
    if resume == "":
        resume = True
    s = config.run_config(cfg, out=args.out, seed=args.seed, progress=_progress_arg(args),
                          resume=resume, checkpoint_every=args.checkpoint_every,
                          force=args.force)
    rate = (f"{s['events_this_process']} in this process, {s['events_per_second']:.3g} per "
            "second" if s["resumed_from"] else f"{s['events_per_second']:.3g} per second")
    rows = [
        ("discs", f"{s['n']} (coverage {s['coverage']:.4g})"),
        ("stopped by", f"{s['reason']} at time {s['time']:.6g}"),
        ("collisions", f"{s['n_collisions']} disc-disc, {s['n_wall_collisions']} wall "
                       f"({s['mean_collisions']:.4g} per disc)"),
        ("events", f"{s['n_events']} ({rate})"),
        ("kinetic energy", f"{s['kinetic_energy']:.12g} (initial "
                           f"{s['initial_kinetic_energy']:.12g})"),
        ("energy balance", f"{s['energy_balance']:.3e}"),
        ("frames", f"{s['frames']}"),
    ]
    if s["resumed_from"]:
        rows.append(("resumed from", s["resumed_from"]))
    if s.get("stop_changed_on_resume"):
        c = s["stop_changed_on_resume"]
        rows.append(("stop changed", f"{c['before']} -> {c['now']}"))
    for label, value in rows:
        print(f"{label:<20}{value}")
    _print_files(s)
    return 0


def _parse_run(sub):
    """The ``run`` command's parser, a subparser of ``sub``."""
    from . import config, driver

    sections = ", ".join(config.sections())
    p = sub.add_parser(
        "run", formatter_class=_FMT, help="a custom simulation from a TOML configuration",
        description="Run the simulation a TOML file describes: box, periodic axes, species "
        "(count, radius, mass, polydispersity), coverage, placement (random, lattice, "
        "compressed or from a file), velocities (isotropic or Maxwell-Boltzmann), collision "
        "parameters, gravity, growth, thermostat, stop criteria, sampling interval and "
        f"outputs (trajectory, figure, movie, checkpoint), in the sections {sections}. "
        f"Every stop criterion ([stop] {', '.join(driver.names('creation'))}) counts since "
        "the start of the simulation, also after --resume. "
        "'%(prog)s --example' prints an annotated template.",
        epilog="Units are the configuration's own: lengths, times and masses in any "
               "consistent units; kT in mass x length^2 / time^2. Ctrl-C or SIGTERM saves "
               "DIR/checkpoint.edmd, and so does the end of every run; '--resume' continues "
               "from it when the configuration is the interrupted run's (only [stop] may "
               "change: a larger one extends a finished run). The outputs are on disk before "
               "each checkpoint, so a run killed outright (SIGKILL) resumes too.")
    p.add_argument("config", nargs="?", metavar="CONFIG.toml", help="the configuration")
    p.add_argument("--example", action="store_true", help="print an example configuration")
    p.add_argument("--out", metavar="DIR", help="output folder, new or empty (default: the "
                   "configuration's [output] dir)")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty --out (replacing this run's files and a stale "
                        "checkpoint there), and lift the limit on the trajectory's size "
                        "(default: refuse)")
    p.add_argument("--seed", type=_seed_int, help="base seed (default: the configuration's)")
    p.add_argument("--n", type=_nonneg_int,
                   help="number of discs (one-species configurations; default: the "
                        "configuration's)")
    p.add_argument("--resume", nargs="?", const="", default=None, metavar="CHECKPOINT",
                   help="continue from a checkpoint (default: DIR/checkpoint.edmd), "
                        "appending to the trajectory and the thermo log")
    p.add_argument("--checkpoint-every", type=_nonneg_float, metavar="SECONDS",
                   help="also save the checkpoint every SECONDS of wall-clock time "
                        "(default: the configuration's, else only on an interruption)")
    _progress_opts(p)
    p.set_defaults(func=cmd_run)


def _size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must be WIDTHxHEIGHT in pixels, got {text!r}")
    if w <= 0 or h <= 0:
        raise argparse.ArgumentTypeError(f"size must be positive pixels, got {text!r}")
    return w, h


def _have_display():
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) or \
        sys.platform in ("win32", "darwin")


def cmd_view(args) -> int:
    from . import viewer

    _readable_trajectory(args.file)
    try:
        import tkinter  # noqa: F401
    except ImportError:
        raise _Failure("ASE's GUI needs tkinter, which this Python lacks (Debian: apt-get "
                          "install python3-tk; a pyenv Python must be built against tk-dev); "
                          "'edmd plot' or 'edmd movie' draw the file without it") from None
    if not _have_display():
        raise _Failure("no display (DISPLAY is not set), which ASE's GUI needs; draw the "
                          f"file with '{_prog()} plot {args.file}' or '{_prog()} movie "
                          f"{args.file} OUT.mp4' instead (or use Xvfb / ssh -X)")
    return viewer.view(args.file, index=args.index, radius_classes=args.radius_classes,
                       size=args.size)


def _parse_view(sub):
    """The ``view`` command's parser, a subparser of ``sub``."""
    p = sub.add_parser(
        "view", formatter_class=_FMT, help="open a trajectory in ASE's GUI, discs at true radius",
        description="Open a trajectory (extxyz or GSD) in ASE's GUI (needs tkinter and a display). "
        "ASE draws one radius per element, so every (species, radius) class of discs is "
        "drawn as its own element with the class's radius: exact for one radius per species; "
        "a continuously polydisperse species is drawn in --radius-classes classes at their "
        "mean radii (see pyedmd.viewer). The window title shows each frame's simulated time.",
        epilog="Lengths are the file's (box units).")
    p.add_argument("file", **_TRAJECTORY)
    p.add_argument("--index", default=":",
                   help="frames to load, as in ase.io.read (default ':' all; '-1' the last)")
    p.add_argument("--radius-classes", type=_pos_int, default=None, metavar="K",
                   help="radius classes per polydisperse species (default: up to 8)")
    p.add_argument("--size", type=_size, default=None, metavar="WxH",
                   help="drawing area in pixels (default ASE's 450x450)")
    p.set_defaults(func=cmd_view)


def _frame(path, index):
    from .io import read_trajectory

    frames = list(read_trajectory(path, index=str(index)))
    if not frames:
        raise ValueError(f"{path}: no frame {index}")
    return frames[-1]


def _readable_trajectory(path):
    from .io import check_readable

    check_readable(path)


def _output_of(args, default=None):
    """The output file of plot and movie: positional or -o (not two different ones)."""
    a, b = args.output, args.output_opt
    if a is not None and b is not None and a != b:
        raise _UsageError(f"two output files given ({a} and -o {b}); give one")
    out = a if a is not None else b if b is not None else default
    if out is None:
        raise _UsageError("give the output file (positional, or -o)")
    return out


def _output_file(path, force):
    if os.path.exists(path) and not force:
        raise _Failure(f"{path} exists; choose another name, or pass --force to replace it")


def cmd_plot(args) -> int:
    from . import experiments, plot

    _readable_trajectory(args.file)
    experiments._mpl()
    out = _output_of(args, os.path.splitext(args.file)[0] + ".png")
    _output_file(out, args.force)
    from .io import FrameIndexError

    try:
        frame = _frame(args.file, args.frame)
    except FrameIndexError:
        raise  # (its message names the file and the frame already)
    except (KeyError, IndexError, StopIteration) as exc:
        raise _Failure(f"{args.file}: cannot read frame {args.frame} ({exc})") from None
    d = plot.discs_of(frame)
    if d.radius_note:
        print(f"{args.file}: {d.radius_note}", file=sys.stderr)
    plot.save_figure(d, out, color_by=args.color_by, dpi=args.dpi)
    print(out)
    return 0


def _parse_plot(sub):
    """The ``plot`` command's parser, a subparser of ``sub``."""
    p = sub.add_parser("plot", help="draw one frame of a trajectory (discs at true radius)",
                       description="Draw one frame of a trajectory (GSD, or extxyz with a "
                       "Lattice, as edmd writes both) into an image (PNG, PDF, SVG by "
                       "extension), every disc at its true radius.",
                       epilog="Lengths in the file's units; speed in length/time.")
    _frames_opts(p, "IMAGE", "PNG, PDF or SVG (default FILE.png, FILE's suffix replaced)")
    p.add_argument("--frame", default="-1", help="frame index (default -1: the last)")
    p.add_argument("--force", action="store_true", help="replace an existing IMAGE")
    p.add_argument("--dpi", type=_pos_int, default=150,
                   help="resolution in dots per inch of the 6-inch-wide figure (default 150)")
    p.set_defaults(func=cmd_plot)


def cmd_movie(args) -> int:
    from . import experiments, plot

    _readable_trajectory(args.file)
    experiments._mpl()
    out = _output_of(args)
    _output_file(out, args.force)
    out = plot.animate(args.file, out, color_by=args.color_by, fps=args.fps,
                       every=args.every, dpi=args.dpi, progress=_progress_arg(args))
    print(out)
    return 0


def _parse_movie(sub):
    """The ``movie`` command's parser, a subparser of ``sub``."""
    p = sub.add_parser("movie", help="write a movie of a trajectory (MP4 or GIF)",
                       description="Write a movie of a trajectory (extxyz or GSD): MP4 through "
                       "ffmpeg (the one of the imageio-ffmpeg package, or the system's), or "
                       "an animated GIF (Pillow), by the extension of MOVIE. The movie is "
                       "written under a temporary name and renamed when complete.",
                       epilog="One movie frame per trajectory frame (--every to thin).")
    _frames_opts(p, "MOVIE", ".mp4 or .gif (required, here or as -o)")
    p.add_argument("--fps", type=_pos_int, default=20,
                   help="movie frames per second (default 20)")
    p.add_argument("--every", type=_pos_int, default=1,
                   help="keep every k-th trajectory frame (default 1: all)")
    p.add_argument("--dpi", type=_pos_int, default=100,
                   help="resolution in dots per inch of the 6-inch-wide frame (default 100)")
    p.add_argument("--force", action="store_true", help="replace an existing MOVIE")
    _progress_opts(p)
    p.set_defaults(func=cmd_movie)


# ---------------------------------------------------------------------------------------------
# the parser

_FMT = argparse.RawDescriptionHelpFormatter


class _Parser(argparse.ArgumentParser):
    """argparse, with a usage error printed as one line (and where to find the help)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _checked(kind, test, what):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            name = "an integer" if kind is int else "a number"
            raise argparse.ArgumentTypeError(f"must be {name}, got {text!r}") from None
        if kind is float and not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
        if not test(value):
            raise argparse.ArgumentTypeError(f"must be {what}, got {text}")
        return value

    parse.__name__ = what  # argparse names the type in some messages
    return parse


_pos_int = _checked(int, lambda v: v > 0, "a positive integer")
_nonneg_int = _checked(int, lambda v: v >= 0, "a non-negative integer")
_pos_float = _checked(float, lambda v: v > 0, "> 0")
_nonneg_float = _checked(float, lambda v: v >= 0, ">= 0")
_unit_float = _checked(float, lambda v: 0 <= v <= 1, "in [0, 1]")
def _param(name):
    """The type of an option that sets the scalar parameter ``name``: a finite number, in
    the range of the library's rule (:func:`pyedmd._params.check`)."""
    from . import _params
    from .errors import InputError

    def in_range(value):
        try:
            _params.check({name: value})
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        return True

    return _checked(float, in_range, "in range")


_seed_int = _checked(int, seeds.in_range, seeds.SEED_RULE)
_below_close_packing = _checked(float, lambda v: 0 < v < _close_packing(),
                                "in (0, 0.9069), below close packing")


def _close_packing():
    from .initial import CLOSE_PACKING

    return CLOSE_PACKING


def _default(func, name):
    """The default of parameter ``name`` of ``func``: the CLI's defaults are the Python
    functions' own."""
    return inspect.signature(func).parameters[name].default


_V0 = "initial speed (box widths per time unit)"
_HEAVY = "mass of the heavy discs, in light-disc masses"


def _arg(p, flag, func, param, kind, what):
    """Option ``flag`` whose default is parameter ``param`` of ``func``; ``what`` says what it
    is and its unit, the help adds the default."""
    d = _default(func, param)
    p.add_argument(flag, type=kind, default=d, help=f"{what} (default {d:g})")


def _gas_opts(p, func, name, heavy=False):
    """The options of the experiments' speed gas (:func:`pyedmd.experiments.maxwell`'s, and
    with ``heavy`` the two-mass mixture's): discs, seed, output, wall-margin fraction, v0."""
    _common(p, func, f"edmd-{name}")
    _fraction_opt(p, func)
    _arg(p, "--v0", func, "v0", _pos_float, _V0)
    if heavy:
        _arg(p, "--heavy", func, "heavy", _pos_float, _HEAVY)


def _sample_every_opt(p, func, what):
    """--sample-every (time), by default ``spacing`` mean free times of ``func``."""
    p.add_argument("--sample-every", type=_pos_float, default=None,
                   help=f"{what} (time; default: {_default(func, 'spacing'):g} mean free "
                        "times)")


def _common(p, func, out_default, n_help="number of discs"):
    n = _default(func, "n")
    seed = _default(func, "seed")
    p.add_argument("--n", type=_pos_int, default=n, help=f"{n_help} (default {n})")
    p.add_argument("--seed", type=_seed_int, default=seed,
                   help=f"base seed of every random choice (default {seed}); the same "
                        "seed gives the same run, bit for bit")
    p.add_argument("--out", metavar="DIR", default=out_default,
                   help=f"output folder for figures, trajectory and summary, new or empty "
                        f"(default {out_default}/)")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty --out, replacing this command's files there, "
                        "and lift the limit on the trajectory's size (default: refuse)")
    p.add_argument("--lattice", action="store_true",
                   help="place the discs on a triangular lattice instead of at random "
                        "(default: random; needed near and beyond a coverage of 0.55)")
    _progress_opts(p)
    p.add_argument("--checkpoint", metavar="PATH",
                   help="on Ctrl-C, save the running gas here for pyedmd.Gas.load (default: "
                        "none); an experiment cannot be resumed, only run again")
    p.add_argument("--validate", action="store_true",
                   help="afterwards also run the source tree's validation script in quick "
                        "mode (checks against theory; writes DIR/validation/; default off)")


def _fraction_opt(p, func):
    f = _default(func, "fraction")
    p.add_argument("--fraction", type=_below_close_packing, default=f,
                   help="the report's wall-margin fraction (eq. 3): N pi r^2 / ((1 - 2r)^2), "
                        "the disc area over the area open to the centres, dimensionless "
                        f"(default {f}); the coverage N pi r^2 is slightly lower and is "
                        "written to the JSON as coverage")


def _progress_opts(p):
    g = p.add_mutually_exclusive_group()
    g.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help="always show the progress bar (default: only on a terminal)")
    g.add_argument("--no-progress", dest="progress", action="store_false",
                   help="never show the progress bar")


# the trajectory argument of view, plot and movie: either format reads (pyedmd.io.read_trajectory)
_TRAJECTORY = dict(metavar="FILE", help="a trajectory, extxyz or GSD (.gsd)")


def _frames_opts(p, output, what):
    """The options of the commands that draw a trajectory's frames: the file, the output
    (``output`` as its metavar, positional or ``-o``), the colouring."""
    p.add_argument("file", **_TRAJECTORY)
    p.add_argument("output", metavar=output, nargs="?", default=None,
                   help=f"the output file: {what}")
    p.add_argument("-o", "--output", dest="output_opt", metavar=output, default=None,
                   help=f"the same as the positional {output} (default: the positional one)")
    p.add_argument("--color-by", default="species", choices=["species", "speed", "collisions"],
                   help="color by species (one colour each), speed |v| (length/time, colour "
                        "bar) or collisions (disc-disc count, log colour bar); default species")


def _experiment_parser(sub, name, cmd, help, description):
    """The command ``name`` of an experiment, run by ``cmd``: its help, its description and
    the units epilog."""
    p = sub.add_parser(name, formatter_class=argparse.RawDescriptionHelpFormatter, help=help,
                       description=description, epilog=EPILOG_UNITS)
    p.set_defaults(func=cmd, experiment=True)
    return p


#: The parser of each command (beside the command), in the order of the help.
_COMMANDS = (_parse_info, _parse_demo, _parse_maxwell, _parse_mixture, _parse_dissipation,
             _parse_crater, _parse_compress, _parse_thermostat, _parse_run, _parse_view,
             _parse_plot, _parse_movie)


def build_parser(prog=None) -> argparse.ArgumentParser:
    import pyedmd

    prog = prog or _prog()
    parser = _Parser(
        prog=prog, formatter_class=_FMT,
        description="pyedmd: event-driven molecular dynamics of hard discs in 2D (over libedmd).",
        epilog="Run '%(prog)s COMMAND --help' for a command's options and units. "
               "Ctrl-C or SIGTERM stops a run cleanly (exit status 130 / 143).")
    parser.add_argument("--version", action="version",
                        version=f"%(prog)s {pyedmd.__version__} (libedmd "
                                f"{pyedmd.libedmd_version})")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for parse in _COMMANDS:
        parse(sub)
    return parser


def _print_no_resume():
    print("the experiment's results were not written, and it cannot be resumed: run it again "
          "(add --force for the same --out; the same --seed gives the same run)",
          file=sys.stderr)


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C would be (so every run stops and checkpoints alike)."""


def _on_sigterm(signum, frame):
    # raised directly, not through SIGINT, which a shell ignores in background jobs
    _on_sigterm.came = True
    raise _Terminated("SIGTERM")


def main(argv=None) -> int:
    """Entry point of ``python -m pyedmd`` and the ``edmd`` console script; returns the exit
    status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_usage(sys.stderr)
        print(f"{parser.prog}: error: give a COMMAND (see '{parser.prog} --help')",
              file=sys.stderr)
        return 2
    from .errors import EdmdError
    from .progress import RunInterrupted

    if args.command not in ("view", "info", "demo") and "matplotlib.pyplot" not in sys.modules \
            and not os.environ.get("MPLBACKEND"):
        import matplotlib

        matplotlib.use("Agg")  # figures are written to files, never shown
    previous = None
    if threading_main():
        _on_sigterm.came = False
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    prefix = f"{parser.prog} {args.command}"
    try:
        return int(args.func(args) or 0)
    except RunInterrupted as exc:
        how = "terminated (SIGTERM)" if getattr(_on_sigterm, "came", False) else "interrupted"
        print(f"\n{prefix}: {how} at t = {exc.gas.time:.6g} ({exc.gas.n_collisions} "
              "collisions); the files written so far are kept", file=sys.stderr)
        if args.command == "run":
            if exc.checkpoint:
                print(f"checkpoint saved: {exc.checkpoint}; continue with '{parser.prog} run "
                      "CONFIG --resume'", file=sys.stderr)
            elif exc.checkpoint_error:
                print(f"checkpoint not saved: {exc.checkpoint_error}", file=sys.stderr)
        else:
            if exc.checkpoint:
                print(f"the gas is saved in {exc.checkpoint} (pyedmd.Gas.load restores it)",
                      file=sys.stderr)
            _print_no_resume()
        return 143 if getattr(_on_sigterm, "came", False) else 130
    except KeyboardInterrupt:  # outside a run: e.g. while an experiment writes a frame
        how = "terminated (SIGTERM)" if getattr(_on_sigterm, "came", False) else "interrupted"
        print(f"\n{prefix}: {how}", file=sys.stderr)
        if getattr(args, "experiment", False):
            _print_no_resume()
        return 143 if getattr(_on_sigterm, "came", False) else 130
    except _UsageError as exc:
        print(f"{prefix}: error: {exc}", file=sys.stderr)
        return 2
    except (EdmdError, ValueError, OSError, MemoryError) as exc:
        if os.environ.get("EDMD_TRACEBACK"):
            raise
        print(f"{prefix}: error: {_one_line(exc)}", file=sys.stderr)
        return 1
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def threading_main() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def _one_line(exc):
    """The message of ``exc`` on one line; an OSError with its file name."""
    if isinstance(exc, OSError) and exc.filename and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    else:
        text = str(exc) or type(exc).__name__
    return " ".join(text.split())
