"""The command line: ``python -m pyedmd COMMAND`` or ``edmd COMMAND``.

Commands::

    info          versions (pyedmd, libedmd, numpy, ase, ...), library path, build options
    demo          a small gas in a closed box; prints its bookkeeping
    maxwell       experiment 1: relaxation to the Maxwell-Boltzmann speed distribution
    mixture       experiment 2: a two-mass mixture reaches equipartition
    dissipation   experiment 3: energy decay at restitution 1, 0.9, 0.8
    crater        experiment 4: a projectile makes a crater in a bed of discs
    run           a custom simulation from a TOML file (``run --example`` prints one)
    view          open an extxyz trajectory in ASE's GUI, discs at their true radius
    plot          draw one frame of a trajectory into an image file
    movie         write a movie (MP4 via ffmpeg, else GIF) of a trajectory

Every experiment takes ``--n``, ``--seed``, ``--out DIR`` and writes its figures (PNG), an
extxyz trajectory and a JSON summary into DIR. Long runs show a progress bar when the output
is a terminal; Ctrl-C stops cleanly, keeps every file written so far and saves a checkpoint
(``Gas.load`` restores it; ``run --resume`` continues a custom run). Exit status: 0 on
success, 1 on an error, 130 after Ctrl-C.

Units: the experiments use the report's units (unit box, light-disc mass 1, initial speed
v0; times in box widths / v0); ``run`` uses the configuration's own consistent units.
"""

from __future__ import annotations

import argparse
import os
import sys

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


def _versions():
    import importlib

    out = {}
    for mod in ("numpy", "ase", "matplotlib", "cffi", "scipy", "tqdm", "dask", "pandas"):
        try:
            m = importlib.import_module(mod)
            out[mod] = getattr(m, "__version__", "unknown")
        except Exception:
            out[mod] = "not installed"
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
    for mod in ("numpy", "ase", "matplotlib", "cffi", "scipy", "tqdm", "dask", "pandas"):
        print(f"{mod:<8} {v[mod]}")
    for key, value in build_options().items():
        print(f"build    {key} = {value}")
    import shutil

    print(f"ffmpeg   {shutil.which('ffmpeg') or 'not found (movies are written as GIF)'}")
    return 0


def cmd_demo(args) -> int:
    import pyedmd

    n, box = args.n, (1.0, 1.0)
    radius = pyedmd.packing_radius(n, args.fraction, region=(0, box[0], 0, box[1]))
    pos = pyedmd.random_positions(n, radius, region=(0, box[0], 0, box[1]), seed=args.seed)
    vel = pyedmd.maxwell_velocities(n, 1.0, seed=args.seed + 1)
    gas = pyedmd.Gas(pos, vel, radius, box=box, restitution=args.restitution)
    writer = pyedmd.io.TrajectoryWriter(args.out) if args.out else None
    thermo = pyedmd.io.ThermoLog(args.thermo) if args.thermo else None
    outputs = [w for w in (writer, thermo) if w is not None]

    def sample(g):
        for w in outputs:
            w(g)

    try:
        if writer:
            writer(gas)
        result = gas.run(
            mean_collisions=args.collisions_per_disc,
            sample_every=args.sample_every if outputs else None,
            on_sample=sample if outputs else None,
        )
    finally:
        for w in outputs:
            w.close()
    s = gas.stats()
    total = s.momentum + s.wall_impulse.sum(axis=0)
    rate = result.n_collisions / max(result.elapsed, 1e-12)
    rows = [
        ("discs", f"{n} (radius {radius:.6g}, packing fraction {args.fraction})"),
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


# ---------------------------------------------------------------------------------------------
# experiments


def _progress_arg(args):
    if args.progress is None:
        return "auto"
    return bool(args.progress)


def _checkpoint_path(args):
    return os.path.abspath(args.checkpoint) if args.checkpoint else \
        os.path.join(os.path.abspath(args.out), "checkpoint.edmd")


def _print_files(summary):
    files = [f for f in summary.get("files", []) if os.path.exists(f)]
    if files:
        print("files:")
        for f in files:
            print(f"  {f}")


def _validation_script(key):
    here = os.path.dirname(os.path.abspath(__file__))
    script = os.path.join(os.path.dirname(here), "validation", f"{key}.py")
    return script if os.path.isfile(script) else None


def _run_validation(key, args) -> int:
    """Run the source tree's validation script ``validation/<key>.py --quick`` into
    ``OUT/validation``; its exit status (0: every check passed)."""
    import subprocess

    script = _validation_script(key)
    if script is None:
        print(f"--validate: validation/{key}.py is not here (it ships with the source tree, "
              "not the installed package)", file=sys.stderr)
        return 1
    out = os.path.join(os.path.abspath(args.out), "validation")
    cmd = [sys.executable, script, "--quick", "--out", out, "--seed", str(args.seed)]
    print("validate: " + " ".join(cmd), flush=True)
    return subprocess.call(cmd, cwd=os.path.dirname(script))


def _finish_experiment(key, summary, args, lines):
    for line in lines:
        print(line)
    _print_files(summary)
    if args.validate:
        return _run_validation(key, args)
    return 0


def cmd_maxwell(args) -> int:
    from . import experiments

    s = experiments.maxwell(args.out, n=args.n, seed=args.seed, fraction=args.fraction,
                            v0=args.v0, equilibrate=args.equilibrate, end=args.collisions,
                            sample_every=args.sample_every, progress=_progress_arg(args),
                            checkpoint=_checkpoint_path(args))
    ks = "n/a (needs scipy)" if s["ks_pvalue"] is None else f"{s['ks_pvalue']:.3g}"
    return _finish_experiment("01_maxwell", s, args, [
        f"maxwell: {s['n']} discs, {s['mean_collisions']:.3g} collisions per disc, "
        f"t = {s['time']:.4g}",
        f"speed samples      {s['samples']} (every {s['sample_every']:.4g} time units)",
        f"err1, err2         {s['err1']:.4g}, {s['err2']:.4g} "
        f"(err2 of ideal samples ~ {s['err2_ideal']:.2g})",
        f"KS p-value         {ks}",
        f"mean speed         {s['mean_speed']:.4f} (expected {s['mean_speed_expected']:.4f})",
        f"energy drift       {s['energy_drift']:.2e}",
    ])


def cmd_mixture(args) -> int:
    from . import experiments

    s = experiments.mixture(args.out, n=args.n, seed=args.seed, fraction=args.fraction,
                            v0=args.v0, heavy=args.heavy, equilibrate=args.equilibrate,
                            samples=args.samples, sample_every=args.sample_every,
                            progress=_progress_arg(args), checkpoint=_checkpoint_path(args))
    lines = [f"mixture: {s['n']} discs (half mass 1, half {s['heavy']:g}), kT = {s['kT']:.4g}",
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
    return _finish_experiment("02_mixture", s, args, lines)


def cmd_dissipation(args) -> int:
    from . import experiments

    s = experiments.dissipation(args.out, n=args.n, seed=args.seed, fraction=args.fraction,
                                v0=args.v0, heavy=args.heavy,
                                restitutions=tuple(args.restitution),
                                collision_times=args.collision_times,
                                per_collision_time=args.per_collision_time,
                                tc_rel=args.tc_rel, progress=_progress_arg(args),
                                checkpoint=_checkpoint_path(args))
    lines = [f"dissipation: {s['n']} discs, mean free time {s['mean_free_time']:.4g}"]
    for xi, r in s["runs"].items():
        lines.append(
            f"ξ = {xi:<5} final <E> light {r['light'][-1]:.4g}, heavy {r['heavy'][-1]:.4g}, "
            f"heavy/light {r['final_ratio_heavy_light']:.3f}, energy balance "
            f"{r['energy_balance']:.1e}, TC share {r['tc_share']:.1e}")
    return _finish_experiment("03_dissipation", s, args, lines)


def cmd_crater(args) -> int:
    from . import experiments

    masses = args.masses
    s = experiments.crater(args.out, n=args.n, seed=args.seed, mass=args.mass, v0=args.v0,
                           stop=args.stop, sample_every=args.sample_every, masses=masses,
                           beds=args.beds, movie=args.movie, workers=args.workers,
                           progress=_progress_arg(args), checkpoint=_checkpoint_path(args))
    lines = [f"crater: {s['n']} bed discs (radius {s['radius']:.4g}), projectile mass "
             f"{s['mass']:g} at v0 = {s['v0']:g}",
             f"stopped by {s['reason']} at t = {s['time']:.4g}; crater size {s['size']} "
             f"bed discs; {s['n_collisions']} collisions"]
    for row in s.get("scan", []):
        lines.append(f"  mass {row['mass']:>6g}: size {row['mean']:8.1f} ± {row['std']:.1f} "
                     f"({row['count']} beds)")
    return _finish_experiment("04_crater", s, args, lines)


# ---------------------------------------------------------------------------------------------
# run, view, plot, movie


def cmd_run(args) -> int:
    from . import config

    if args.example:
        sys.stdout.write(config.EXAMPLE)
        return 0
    if not args.config:
        print(f"{_prog()} run: give a CONFIG.toml (or --example for a template)",
              file=sys.stderr)
        return 2
    cfg = config.load(args.config)
    if args.n is not None:
        if len(cfg["species"]) != 1:
            raise config.ConfigError("--n applies to a one-species configuration only")
        cfg["species"][0]["count"] = args.n
    resume = args.resume
    if resume == "":
        resume = True
    s = config.run_config(cfg, out=args.out, seed=args.seed, progress=_progress_arg(args),
                          resume=resume, checkpoint_every=args.checkpoint_every)
    rows = [
        ("discs", f"{s['n']}"),
        ("stopped by", f"{s['reason']} at time {s['time']:.6g}"),
        ("collisions", f"{s['n_collisions']} disc-disc, {s['n_wall_collisions']} wall "
                       f"({s['mean_collisions']:.4g} per disc)"),
        ("events", f"{s['n_events']} ({s['events_per_second']:.3g} per second)"),
        ("kinetic energy", f"{s['kinetic_energy']:.12g} (initial "
                           f"{s['initial_kinetic_energy']:.12g})"),
        ("energy balance", f"{s['energy_balance']:.3e}"),
        ("frames", f"{s['frames']}"),
    ]
    if s["resumed_from"]:
        rows.append(("resumed from", s["resumed_from"]))
    for label, value in rows:
        print(f"{label:<20}{value}")
    _print_files(s)
    return 0


def _size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must be WIDTHxHEIGHT in pixels, got {text!r}")
    return w, h


def cmd_view(args) -> int:
    from . import viewer

    try:
        import tkinter  # noqa: F401
    except ImportError:
        print("view: ASE's GUI needs tkinter, which this Python lacks (Debian: apt-get "
              "install python3-tk; a pyenv Python must be built against tk-dev)",
              file=sys.stderr)
        return 1
    if not os.path.exists(args.file):
        print(f"view: {args.file}: no such file", file=sys.stderr)
        return 1
    return viewer.view(args.file, index=args.index, radius_classes=args.radius_classes,
                       size=args.size)


def _frame(path, index):
    from .io import read_trajectory

    frames = list(read_trajectory(path, index=str(index)))
    if not frames:
        raise ValueError(f"{path}: no frame {index}")
    return frames[-1]


def cmd_plot(args) -> int:
    from . import experiments, plot

    experiments._mpl()
    out = args.output or os.path.splitext(args.file)[0] + ".png"
    plot.save_figure(_frame(args.file, args.frame), out, color_by=args.color_by,
                     dpi=args.dpi)
    print(out)
    return 0


def cmd_movie(args) -> int:
    from . import experiments, plot

    experiments._mpl()
    out = plot.animate(args.file, args.output, color_by=args.color_by, fps=args.fps,
                       every=args.every, dpi=args.dpi, progress=_progress_arg(args))
    print(out)
    return 0


# ---------------------------------------------------------------------------------------------
# the parser


def _common(p, n_default, out_default, seed_default=1, n_help="number of discs"):
    p.add_argument("--n", type=int, default=n_default,
                   help=f"{n_help} (default {n_default})")
    p.add_argument("--seed", type=int, default=seed_default,
                   help=f"base seed of every random choice (default {seed_default}); the same "
                        "seed gives the same run, bit for bit")
    p.add_argument("--out", metavar="DIR", default=out_default,
                   help=f"output folder for figures, trajectory and summary (default "
                        f"{out_default}/)")
    _progress_opts(p)
    p.add_argument("--checkpoint", metavar="PATH",
                   help="where Ctrl-C saves a snapshot of the running gas (default "
                        "DIR/checkpoint.edmd; pyedmd.Gas.load restores it)")
    p.add_argument("--validate", action="store_true",
                   help="afterwards also run the source tree's validation script in quick "
                        "mode (checks against theory; writes DIR/validation/)")


def _progress_opts(p):
    g = p.add_mutually_exclusive_group()
    g.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help="always show the progress bar (default: only on a terminal)")
    g.add_argument("--no-progress", dest="progress", action="store_false",
                   help="never show the progress bar")


def build_parser(prog=None) -> argparse.ArgumentParser:
    prog = prog or _prog()
    fmt = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(
        prog=prog, formatter_class=fmt,
        description="pyedmd: event-driven molecular dynamics of hard discs in 2D (over libedmd).",
        epilog="Run '%(prog)s COMMAND --help' for a command's options and units. "
               "Ctrl-C stops a run cleanly and saves a checkpoint (exit status 130).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("info", help="print the versions of pyedmd, libedmd, numpy, ase, "
                       "the library path and its build options")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("demo", help="run a small gas in a closed box and print its bookkeeping",
                       description="A gas in the closed unit box (lengths in box widths), "
                       "Maxwell-Boltzmann velocities at kT = 1 (mass 1), run to a mean number "
                       "of collisions per disc; prints the bookkeeping.")
    p.add_argument("--n", type=int, default=400, help="number of discs (default 400)")
    p.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    p.add_argument("--fraction", type=float, default=0.3,
                   help="packing fraction, dimensionless (default 0.3)")
    p.add_argument("--restitution", type=float, default=1.0,
                   help="disc-disc restitution, dimensionless in [0, 1] (default 1)")
    p.add_argument("--collisions-per-disc", type=float, default=20.0,
                   help="stop at this mean number of collisions per disc (default 20)")
    p.add_argument("--out", metavar="PATH", help="write a trajectory to PATH (GSD for a .gsd "
                   "suffix, extxyz otherwise)")
    p.add_argument("--thermo", metavar="PATH", help="write a thermodynamic log (CSV: kT, "
                   "pressure, Z, ...) to PATH, every --sample-every")
    p.add_argument("--sample-every", type=float, default=0.05,
                   help="trajectory and log sampling interval, with --out or --thermo (time "
                        "in box widths / unit speed; default 0.05)")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser(
        "maxwell", formatter_class=fmt, help="experiment 1: relaxation to Maxwell-Boltzmann",
        description="Experiment 1 (report sec. 3, Fig. 1): N discs of mass 1, all at speed v0 "
        "in random directions, in the closed unit box, run to --collisions per disc; the "
        "speeds sampled after --equilibrate collisions per disc against the 2D "
        "Maxwell-Boltzmann distribution at kT = m v0^2 / 2 (err1, err2 of the report's "
        "eq. 2, a KS test). Writes maxwell_speeds.png, maxwell_final.png, maxwell.extxyz, "
        "maxwell.json.", epilog=EPILOG_UNITS)
    _common(p, 4000, "edmd-maxwell")
    p.add_argument("--fraction", type=float, default=0.1,
                   help="packing fraction, dimensionless (default 0.1)")
    p.add_argument("--v0", type=float, default=1.0,
                   help="initial speed (box widths per time unit; default 1)")
    p.add_argument("--collisions", type=float, default=50.0,
                   help="stop at this mean number of collisions per disc (default 50)")
    p.add_argument("--equilibrate", type=float, default=10.0,
                   help="collisions per disc before speeds are sampled (default 10)")
    p.add_argument("--sample-every", type=float, default=None,
                   help="interval between speed samples and trajectory frames (time; "
                        "default: 5 mean free times)")
    p.set_defaults(func=cmd_maxwell)

    p = sub.add_parser(
        "mixture", formatter_class=fmt, help="experiment 2: two-mass mixture, equipartition",
        description="Experiment 2 (report sec. 4, Table 1): half the discs of mass 1, half of "
        "mass --heavy, all at speed v0; after --equilibrate collisions per disc, mean speed "
        "and mean kinetic energy per species with standard errors against kT = E/N. Writes "
        "mixture_speeds.png, mixture_final.png, mixture.extxyz, mixture.json.",
        epilog=EPILOG_UNITS)
    _common(p, 4000, "edmd-mixture")
    p.add_argument("--fraction", type=float, default=0.1,
                   help="packing fraction, dimensionless (default 0.1)")
    p.add_argument("--v0", type=float, default=1.0, help="initial speed (default 1)")
    p.add_argument("--heavy", type=float, default=4.0,
                   help="mass of the heavy discs, in light-disc masses (default 4)")
    p.add_argument("--equilibrate", type=float, default=20.0,
                   help="collisions per disc before sampling (default 20)")
    p.add_argument("--samples", type=int, default=8,
                   help="number of sample times, 5 collisions per disc apart (default 8)")
    p.add_argument("--sample-every", type=float, default=None,
                   help="interval between samples (time; default: 5 mean free times)")
    p.set_defaults(func=cmd_mixture)

    p = sub.add_parser(
        "dissipation", formatter_class=fmt, help="experiment 3: energy decay with restitution",
        description="Experiment 3 (report sec. 5, Fig. 3): the two-mass mixture at each "
        "restitution (disc-disc and walls), mean kinetic energy of the light, heavy and all "
        "discs against time, in units of the mean free time tau of the elastic gas. Writes "
        "dissipation_energy.png, dissipation_xi<ξ>.extxyz, dissipation.json.",
        epilog=EPILOG_UNITS)
    _common(p, 2000, "edmd-dissipation")
    p.add_argument("--fraction", type=float, default=0.1,
                   help="packing fraction, dimensionless (default 0.1)")
    p.add_argument("--v0", type=float, default=1.0, help="initial speed (default 1)")
    p.add_argument("--heavy", type=float, default=4.0,
                   help="mass of the heavy discs (default 4)")
    p.add_argument("--restitution", type=float, nargs="+", default=[1.0, 0.9, 0.8],
                   metavar="XI", help="restitutions in [0, 1] (default 1 0.9 0.8)")
    p.add_argument("--collision-times", type=float, default=20.0,
                   help="run length in mean free times tau (default 20)")
    p.add_argument("--per-collision-time", type=int, default=20,
                   help="energy samples per tau (default 20)")
    p.add_argument("--tc-rel", type=float, default=1e-4,
                   help="TC-model time t_c in units of tau (default 1e-4)")
    p.set_defaults(func=cmd_dissipation)

    p = sub.add_parser(
        "crater", formatter_class=fmt, help="experiment 4: crater formation by an impact",
        description="Experiment 4 (report sec. 6, Figs. 4-6): a bed of N discs (mass 1) at "
        "rest in [0,1] x [0,0.5] at packing fraction 0.5, a projectile of 5x the bed radius "
        "and mass --mass from (0.5, 0.75) at velocity (0, -v0), restitution 0.5 everywhere, "
        "stopped when --stop of the energy is dissipated. Crater size = bed discs hit. "
        "Writes crater_initial.png, crater_bed.png (coloured by collision count), "
        "crater.extxyz, crater.json; --movie adds a video, --masses a mass scan "
        "(crater_scan.csv, crater_size_vs_mass.png).", epilog=EPILOG_UNITS)
    _common(p, 2000, "edmd-crater", n_help="number of bed discs")
    p.add_argument("--mass", type=float, default=25.0,
                   help="projectile mass in bed-disc masses (default 25)")
    p.add_argument("--v0", type=float, default=5.0,
                   help="projectile speed (box widths per time unit; default 5)")
    p.add_argument("--stop", type=float, default=0.9,
                   help="stop when this fraction of the initial energy is dissipated "
                        "(default 0.9)")
    p.add_argument("--sample-every", type=float, default=0.01,
                   help="interval between trajectory frames (time; default 0.01)")
    p.add_argument("--movie", metavar="FILE", nargs="?", const="crater.mp4", default=None,
                   help="also write the impact as a movie in DIR (default name crater.mp4; "
                        "a GIF when ffmpeg is missing)")
    p.add_argument("--masses", type=float, nargs="+", metavar="M",
                   help="also scan the crater size over these projectile masses")
    p.add_argument("--beds", type=int, default=4,
                   help="beds (seeds) per mass in the scan (default 4)")
    p.add_argument("--workers", type=int, default=None,
                   help="processes for the scan (default: all cores; 1: serial)")
    p.set_defaults(func=cmd_crater)

    p = sub.add_parser(
        "run", formatter_class=fmt, help="a custom simulation from a TOML configuration",
        description="Run the simulation a TOML file describes: box, periodic axes, species "
        "(count, radius, mass, polydispersity), placement (random or lattice), velocities "
        "(isotropic or Maxwell-Boltzmann), restitutions, t_c, stop criteria (totals since "
        "the start), sampling interval and outputs (trajectory, figure, movie, checkpoint). "
        "'%(prog)s --example' prints an annotated template.",
        epilog="Units are the configuration's own: lengths, times and masses in any "
               "consistent units; kT in mass x length^2 / time^2. Ctrl-C saves "
               "DIR/checkpoint.edmd; '--resume' continues from it.")
    p.add_argument("config", nargs="?", metavar="CONFIG.toml", help="the configuration")
    p.add_argument("--example", action="store_true", help="print an example configuration")
    p.add_argument("--out", metavar="DIR", help="output folder (overrides [output] dir)")
    p.add_argument("--seed", type=int, help="base seed (overrides the configuration's)")
    p.add_argument("--n", type=int, help="number of discs (one-species configurations)")
    p.add_argument("--resume", nargs="?", const="", default=None, metavar="CHECKPOINT",
                   help="continue from a checkpoint (default: DIR/checkpoint.edmd), "
                        "appending to the trajectory")
    p.add_argument("--checkpoint-every", type=float, metavar="SECONDS",
                   help="also save the checkpoint every SECONDS of wall-clock time")
    _progress_opts(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser(
        "view", formatter_class=fmt, help="open a trajectory in ASE's GUI, discs at true radius",
        description="Open an extxyz trajectory in ASE's GUI (needs tkinter and a display). "
        "ASE draws one radius per element, so every (species, radius) class of discs is "
        "drawn as its own element with the class's radius: exact for one radius per species; "
        "a continuously polydisperse species is drawn in --radius-classes classes at their "
        "mean radii (see pyedmd.viewer).", epilog="Lengths are the file's (box units).")
    p.add_argument("file", metavar="FILE.extxyz")
    p.add_argument("--index", default=":",
                   help="frames to load, as in ase.io.read (default ':' all; '-1' the last)")
    p.add_argument("--radius-classes", type=int, default=None, metavar="K",
                   help="radius classes per polydisperse species (default: up to 8)")
    p.add_argument("--size", type=_size, default=None, metavar="WxH",
                   help="drawing area in pixels (default ASE's 450x450)")
    p.set_defaults(func=cmd_view)

    p = sub.add_parser("plot", help="draw one frame of a trajectory (discs at true radius)",
                       description="Draw one frame of an extxyz trajectory into an image "
                       "(PNG, PDF, SVG by extension), every disc at its true radius.",
                       epilog="Lengths in the file's units; speed in length/time.")
    p.add_argument("file", metavar="FILE.extxyz")
    p.add_argument("--frame", default="-1", help="frame index (default -1: the last)")
    p.add_argument("--color-by", default="species", choices=["species", "speed", "collisions"])
    p.add_argument("-o", "--output", metavar="IMAGE", help="default: FILE.png")
    p.add_argument("--dpi", type=int, default=150)
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("movie", help="write a movie of a trajectory (MP4 or GIF)",
                       description="Write a movie of an extxyz trajectory: MP4 through ffmpeg "
                       "when installed, otherwise an animated GIF (Pillow).",
                       epilog="One movie frame per trajectory frame (--every to thin).")
    p.add_argument("file", metavar="FILE.extxyz")
    p.add_argument("output", metavar="MOVIE", help="output file, .mp4 or .gif")
    p.add_argument("--color-by", default="species", choices=["species", "speed", "collisions"])
    p.add_argument("--fps", type=int, default=20, help="frames per second (default 20)")
    p.add_argument("--every", type=int, default=1, help="keep every k-th frame (default 1)")
    p.add_argument("--dpi", type=int, default=100)
    _progress_opts(p)
    p.set_defaults(func=cmd_movie)
    return parser


def main(argv=None) -> int:
    """Entry point of ``python -m pyedmd`` and the ``edmd`` console script; returns the exit
    status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    from .errors import EdmdError
    from .progress import RunInterrupted

    if args.command not in ("view", "info", "demo") and "matplotlib.pyplot" not in sys.modules \
            and not os.environ.get("MPLBACKEND"):
        import matplotlib

        matplotlib.use("Agg")  # figures are written to files, never shown
    try:
        return int(args.func(args) or 0)
    except RunInterrupted as exc:
        print(f"\n{parser.prog} {args.command}: interrupted at t = {exc.gas.time:.6g} "
              f"({exc.gas.n_collisions} collisions); the files written so far are kept",
              file=sys.stderr)
        if exc.checkpoint:
            hint = f"; continue with '{parser.prog} run CONFIG --resume'" \
                if args.command == "run" else ""
            print(f"checkpoint saved: {exc.checkpoint} (pyedmd.Gas.load restores it){hint}",
                  file=sys.stderr)
        elif exc.checkpoint_error:
            print(f"checkpoint not saved: {exc.checkpoint_error}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print(f"\n{parser.prog} {args.command}: interrupted", file=sys.stderr)
        return 130
    except (EdmdError, ValueError, OSError) as exc:
        if os.environ.get("EDMD_TRACEBACK"):
            raise
        print(f"{parser.prog} {args.command}: error: {exc}", file=sys.stderr)
        return 1
