'''Custom simulations from a TOML file: ``python -m pyedmd run CONFIG.toml``.

:func:`load` reads and checks a configuration (unknown keys are errors, so a typo never
passes silently), :func:`build_gas` makes the :class:`pyedmd.Gas` it describes and
:func:`run_config` runs it with a progress bar, a trajectory, a figure, a summary and
checkpoints. ``python -m pyedmd run --example`` prints the annotated example below.

Units are the caller's, as everywhere in edmd: lengths, times and masses in any consistent
units; energies (kT) are mass * length^2 / time^2.

Stop criteria in a configuration are *totals since the start of the simulation* (unlike
:meth:`pyedmd.Gas.run`, where ``collisions`` and ``events`` count from the call), so a run
resumed from a checkpoint (``--resume``) stops where the uninterrupted run would have.
'''

from __future__ import annotations

import copy
import math
import os

import numpy as np

__all__ = ["EXAMPLE", "load", "loads", "build_gas", "run_config", "ConfigError"]

EXAMPLE = """\
# edmd run configuration (TOML). Units are yours: lengths, times and masses in any
# consistent units; energies are mass * length^2 / time^2. Only [stop] is required.

seed = 1                          # base seed of every random choice

[box]
size = [1.0, 1.0]                 # Lx, Ly (length); the box is [0, Lx] x [0, Ly]
periodic = false                  # true, false, or [x, y]; other axes have hard walls

# One table per species; species tags are 0, 1, ... in this order.
[[species]]
count = 500
radius = 0.01                     # length (a relative size when packing_fraction is set)
mass = 1.0                        # mass
# radius_spread = 0.2             # polydisperse: radii uniform in radius * [1 - s, 1 + s]

[[species]]
count = 500
radius = 0.01
mass = 4.0

# Instead of [[species]], one species: [discs] n = 1000, radius = 0.005, mass = 1.0
[discs]
# packing_fraction = 0.3          # scale every radius so the discs cover this fraction

[placement]
method = "random"                 # "random" (non-overlapping, up to ~0.5) or "lattice"
# region = [0.0, 1.0, 0.0, 1.0]   # x0, x1, y0, y1 (length; default: the whole box)

[velocities]
distribution = "isotropic"        # "isotropic" (all at `speed`), "maxwell" (at `kT`), "rest"
speed = 1.0                       # length/time
# kT = 1.0                        # energy (maxwell)

[collisions]
restitution = 1.0                 # disc-disc normal restitution, [0, 1]
wall_restitution = 1.0            # disc-wall normal restitution, [0, 1]
wall_tangential = 1.0             # factor on the tangential velocity at a wall, [0, 1]
tc = 0.0                          # TC-model time (time); > 0 prevents inelastic collapse

[stop]                            # totals since the start; the first reached wins
mean_collisions = 20.0            # 2 x disc-disc collisions / N
# until = 10.0                    # time
# collisions = 1000000            # disc-disc collisions
# dissipated = 0.9                # fraction of the initial kinetic energy
# events = 10000000               # events of any kind

[sampling]
every = 0.05                      # time between trajectory frames (omit: first and last only)

[output]
dir = "edmd-run"                  # relative to the current directory
trajectory = "trajectory.extxyz"  # "" for none
figure = "final.png"              # "" for none
color_by = "species"              # "species", "speed" or "collisions"
movie = ""                        # e.g. "movie.mp4" (GIF when ffmpeg is missing)
checkpoint = "checkpoint.edmd"    # saved on Ctrl-C and every checkpoint_every seconds
checkpoint_every = 0              # wall-clock seconds; 0: only on Ctrl-C
"""

_SCHEMA = {
    "": {"seed", "box", "species", "discs", "placement", "velocities", "collisions", "stop",
         "sampling", "output"},
    "box": {"size", "periodic"},
    "species": {"count", "radius", "mass", "radius_spread", "name"},
    "discs": {"n", "radius", "mass", "radius_spread", "packing_fraction"},
    "placement": {"method", "region", "seed"},
    "velocities": {"distribution", "speed", "kT", "seed"},
    "collisions": {"restitution", "wall_restitution", "wall_tangential", "tc"},
    "stop": {"until", "collisions", "mean_collisions", "dissipated", "events"},
    "sampling": {"every"},
    "output": {"dir", "trajectory", "figure", "color_by", "movie", "checkpoint",
               "checkpoint_every"},
}


class ConfigError(ValueError):
    """A configuration that cannot be used; the message names the key."""


def _toml():
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        try:
            import tomli as tomllib
        except ImportError:
            raise ConfigError("reading TOML needs Python 3.11 (tomllib) or the tomli "
                              "package") from None
    return tomllib


def _check_keys(table, section, where):
    allowed = _SCHEMA[section]
    for key in table:
        if key not in allowed:
            raise ConfigError(f"{where}: unknown key {key!r} (allowed: "
                              f"{', '.join(sorted(allowed))})")


def loads(text, source="<string>") -> dict:
    """Parse and check a configuration from TOML text; returns the normalised dict (every
    section present, defaults filled in)."""
    tomllib = _toml()
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    return normalise(raw, source)


def load(path) -> dict:
    """:func:`loads` of a file."""
    with open(path, encoding="utf-8") as f:
        return loads(f.read(), os.fspath(path))


def _num(cfg, key, where, positive=False, allow_none=True, integer=False):
    v = cfg.get(key)
    if v is None:
        if allow_none:
            return None
        raise ConfigError(f"{where}: {key} is required")
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigError(f"{where}: {key} must be a number, got {v!r}")
    if integer and (not float(v).is_integer() or v < 0):
        raise ConfigError(f"{where}: {key} must be a non-negative integer, got {v!r}")
    if positive and not v > 0:
        raise ConfigError(f"{where}: {key} must be > 0, got {v!r}")
    return int(v) if integer else float(v)


def normalise(raw, source="<config>") -> dict:
    """Check a parsed configuration (a dict as from ``tomllib``) and fill in defaults."""
    _check_keys(raw, "", source)
    cfg = {}
    cfg["seed"] = raw.get("seed", 1)
    if isinstance(cfg["seed"], bool) or not isinstance(cfg["seed"], int) or cfg["seed"] < 0:
        raise ConfigError(f"{source}: seed must be a non-negative integer")
    for section in ("box", "discs", "placement", "velocities", "collisions", "stop",
                    "sampling", "output"):
        table = raw.get(section, {})
        if not isinstance(table, dict):
            raise ConfigError(f"{source}: [{section}] must be a table")
        _check_keys(table, section, f"{source} [{section}]")
        cfg[section] = dict(table)
    box = cfg["box"]
    size = box.get("size", [1.0, 1.0])
    if isinstance(size, (int, float)) and not isinstance(size, bool):
        size = [size, size]
    if not (isinstance(size, list) and len(size) == 2 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and x > 0 for x in size)):
        raise ConfigError(f"{source} [box]: size must be [Lx, Ly] with positive numbers")
    box["size"] = [float(x) for x in size]
    per = box.get("periodic", False)
    if isinstance(per, bool):
        per = [per, per]
    if not (isinstance(per, list) and len(per) == 2 and all(isinstance(p, bool) for p in per)):
        raise ConfigError(f"{source} [box]: periodic must be true, false or [x, y]")
    box["periodic"] = per

    discs = cfg["discs"]
    species = raw.get("species")
    if species is not None:
        if not (isinstance(species, list) and species and all(isinstance(s, dict)
                                                                for s in species)):
            raise ConfigError(f"{source}: [[species]] must be a list of tables")
        for key in ("n", "radius", "mass", "radius_spread"):
            if key in discs:
                raise ConfigError(f"{source}: [discs] {key} conflicts with [[species]]; set "
                                  "it per species")
        out = []
        for k, s in enumerate(species):
            where = f"{source} [[species]] #{k + 1}"
            _check_keys(s, "species", where)
            out.append({
                "count": _num(s, "count", where, allow_none=False, integer=True),
                "radius": _num(s, "radius", where, positive=True),
                "mass": _num(s, "mass", where, positive=True) or 1.0,
                "radius_spread": _num(s, "radius_spread", where) or 0.0,
                "name": str(s.get("name", f"species {k}")),
            })
    else:
        where = f"{source} [discs]"
        out = [{
            "count": _num(discs, "n", where, allow_none=False, integer=True),
            "radius": _num(discs, "radius", where, positive=True),
            "mass": _num(discs, "mass", where, positive=True) or 1.0,
            "radius_spread": _num(discs, "radius_spread", where) or 0.0,
            "name": "species 0",
        }]
    for s in out:
        if not 0.0 <= s["radius_spread"] < 1.0:
            raise ConfigError(f"{source}: radius_spread must be in [0, 1), got "
                              f"{s['radius_spread']}")
    cfg["species"] = out
    phi = _num(discs, "packing_fraction", f"{source} [discs]", positive=True)
    if phi is None and any(s["radius"] is None for s in out):
        raise ConfigError(f"{source}: give every species a radius, or [discs] "
                          "packing_fraction")
    if phi is not None and not phi < 0.9069:
        raise ConfigError(f"{source} [discs]: packing_fraction {phi} is beyond close packing "
                          "(0.9069)")
    cfg["discs"] = {"packing_fraction": phi}
    if sum(s["count"] for s in out) == 0:
        raise ConfigError(f"{source}: no discs (every count is 0)")

    pl = cfg["placement"]
    pl["method"] = pl.get("method", "random")
    if pl["method"] not in ("random", "lattice"):
        raise ConfigError(f"{source} [placement]: method must be 'random' or 'lattice'")
    region = pl.get("region", [0.0, box["size"][0], 0.0, box["size"][1]])
    if not (isinstance(region, list) and len(region) == 4):
        raise ConfigError(f"{source} [placement]: region must be [x0, x1, y0, y1]")
    pl["region"] = [float(x) for x in region]

    ve = cfg["velocities"]
    ve["distribution"] = ve.get("distribution", "isotropic")
    if ve["distribution"] not in ("isotropic", "maxwell", "rest"):
        raise ConfigError(f"{source} [velocities]: distribution must be 'isotropic', "
                          "'maxwell' or 'rest'")
    ve["speed"] = _num(ve, "speed", f"{source} [velocities]") or 1.0
    ve["kT"] = _num(ve, "kT", f"{source} [velocities]") or 1.0

    co = cfg["collisions"]
    for key, default in (("restitution", 1.0), ("wall_restitution", 1.0),
                         ("wall_tangential", 1.0), ("tc", 0.0)):
        v = _num(co, key, f"{source} [collisions]")
        co[key] = default if v is None else v

    st = cfg["stop"]
    if not st:
        raise ConfigError(f"{source}: [stop] needs at least one of until, collisions, "
                          "mean_collisions, dissipated, events")
    for key in ("until", "mean_collisions", "dissipated"):
        if key in st:
            st[key] = _num(st, key, f"{source} [stop]")
    for key in ("collisions", "events"):
        if key in st:
            st[key] = _num(st, key, f"{source} [stop]", integer=True)

    sa = cfg["sampling"]
    sa["every"] = _num(sa, "every", f"{source} [sampling]", positive=True)

    ou = cfg["output"]
    defaults = {"dir": "edmd-run", "trajectory": "trajectory.extxyz", "figure": "final.png",
                "color_by": "species", "movie": "", "checkpoint": "checkpoint.edmd",
                "checkpoint_every": 0}
    for key, default in defaults.items():
        ou.setdefault(key, default)
    if ou["color_by"] not in ("species", "speed", "collisions"):
        raise ConfigError(f"{source} [output]: color_by must be 'species', 'speed' or "
                          "'collisions'")
    ou["checkpoint_every"] = _num(ou, "checkpoint_every", f"{source} [output]") or 0.0
    return cfg


def _seed(cfg, section, k):
    from .scan import derive_seed

    explicit = cfg[section].get("seed") if section in cfg else None
    return int(explicit) if explicit is not None else derive_seed(cfg["seed"], k)


def _radii(cfg):
    """(radii (N,), species (N,), masses (N,)) from the species list."""
    from .initial import packing_radius

    rng = np.random.default_rng(np.random.SeedSequence([cfg["seed"], 3]))
    radii, species, masses = [], [], []
    for tag, s in enumerate(cfg["species"]):
        base = s["radius"] if s["radius"] is not None else 1.0
        if s["radius_spread"] > 0:
            r = base * rng.uniform(1 - s["radius_spread"], 1 + s["radius_spread"], s["count"])
        else:
            r = np.full(s["count"], base)
        radii.append(r)
        species.append(np.full(s["count"], tag))
        masses.append(np.full(s["count"], s["mass"]))
    radii = np.concatenate(radii)
    species = np.concatenate(species)
    masses = np.concatenate(masses)
    phi = cfg["discs"]["packing_fraction"]
    if phi is not None:
        x0, x1, y0, y1 = cfg["placement"]["region"]
        per = cfg["box"]["periodic"]
        if len(cfg["species"]) == 1 and cfg["species"][0]["radius_spread"] == 0:
            walls = (not per[0], not per[0], not per[1], not per[1])
            r = packing_radius(len(radii), phi, region=(x0, x1, y0, y1), walls=walls)
            radii = np.full(len(radii), r)
        else:
            scale = math.sqrt(phi * (x1 - x0) * (y1 - y0) / (math.pi * np.sum(radii**2)))
            radii = radii * scale
    return radii, species, masses


def build_gas(cfg):
    """The :class:`pyedmd.Gas` a normalised configuration describes (placement, velocities,
    collision parameters)."""
    import pyedmd

    radii, species, masses = _radii(cfg)
    n = len(radii)
    box = cfg["box"]
    pl = cfg["placement"]
    region = tuple(pl["region"])
    periodic = tuple(box["periodic"])
    if pl["method"] == "lattice":
        if np.ptp(radii) > 1e-12 * radii.max():
            raise ConfigError("[placement] method = 'lattice' needs one radius for all discs")
        pos = pyedmd.lattice_positions(n, float(radii[0]), region=region, periodic=periodic)
        # species would otherwise fill the lattice row by row
        order = np.random.default_rng(np.random.SeedSequence([cfg["seed"], 4])).permutation(n)
        pos = pos[order]
    else:
        pos = pyedmd.random_positions(n, radii if np.ptp(radii) > 0 else float(radii[0]),
                                      region=region, seed=_seed(cfg, "placement", 1),
                                      periodic=periodic)
    ve = cfg["velocities"]
    if ve["distribution"] == "rest":
        vel = np.zeros((n, 2))
    elif ve["distribution"] == "maxwell":
        vel = pyedmd.maxwell_velocities(n, ve["kT"], masses=masses,
                                        seed=_seed(cfg, "velocities", 2))
    else:
        vel = pyedmd.isotropic_velocities(n, ve["speed"], seed=_seed(cfg, "velocities", 2))
    co = cfg["collisions"]
    return pyedmd.Gas(pos, vel, radii, masses=masses, box=tuple(box["size"]), periodic=periodic,
                      restitution=co["restitution"], wall_restitution=co["wall_restitution"],
                      wall_tangential=co["wall_tangential"], tc=co["tc"], species=species)


def truncate_trajectory(path, t_max, rtol=1e-12) -> int:
    """Cut an extxyz file written by :class:`pyedmd.io.TrajectoryWriter` after the last
    complete frame whose ``time`` is at most ``t_max`` (so a resumed run appends without
    duplicates or a half-written frame). Returns the number of frames kept."""
    import re

    keep_bytes = 0
    kept = 0
    pattern = re.compile(rb"\btime=([^ ]+)")
    with open(path, "rb") as f:
        while True:
            line = f.readline()
            if not line:
                break
            try:
                n = int(line.strip())
            except ValueError:
                break
            comment = f.readline()
            m = pattern.search(comment)
            t = float(m.group(1)) if m else math.inf
            complete = True
            for _ in range(n):
                row = f.readline()
                if not row.endswith(b"\n"):
                    complete = False
                    break
            if not complete or t > t_max * (1 + rtol) + 1e-300:
                break
            keep_bytes = f.tell()
            kept += 1
    with open(path, "r+b") as f:
        f.truncate(keep_bytes)
    return kept


def run_config(cfg, out=None, seed=None, progress="auto", resume=None, quiet=False,
               checkpoint_every=None, echo=print) -> dict:
    """Run a normalised configuration; return the summary dict (also written as
    ``run.json`` into the output folder, with the configuration as ``config.json``).

    ``out`` and ``seed`` override the configuration's; ``resume`` is the path of a checkpoint
    (``True``: the configuration's checkpoint in the output folder) to continue from: the
    trajectory is cut back to the checkpoint's time and appended to. Ctrl-C saves the
    checkpoint and raises :class:`pyedmd.progress.RunInterrupted`.
    """
    import json

    import pyedmd

    from . import _sigint, progress as _progress
    from .experiments import Output, _jsonable
    from .gas import sample_index

    cfg = copy.deepcopy(cfg)
    if seed is not None:
        cfg["seed"] = int(seed)
    ou = cfg["output"]
    if out is not None:
        ou["dir"] = os.fspath(out)
    if checkpoint_every is not None:
        ou["checkpoint_every"] = float(checkpoint_every)
    o = Output(ou["dir"])
    ckpt = o.path(ou["checkpoint"]) if ou["checkpoint"] else None
    if ckpt:
        o.files.remove(ckpt)  # listed only once written
    if resume:
        path = ckpt if resume is True else os.fspath(resume)
        if not path or not os.path.exists(path):
            raise ConfigError(f"--resume: no checkpoint at {path!r}")
        gas = pyedmd.Gas.load(path)
        resumed_from = path
    else:
        gas = build_gas(cfg)
        resumed_from = None
    with open(o.path("config.json"), "w", encoding="utf-8") as f:
        json.dump(_jsonable(cfg), f, indent=1)
    traj = None
    last = {"time": None}

    def write(g):
        # (a Ctrl-C between the two would make the handler below write the frame twice)
        with _sigint.held():
            traj(g)
            last["time"] = g.time

    if ou["trajectory"]:
        tpath = o.path(ou["trajectory"])
        if resumed_from and os.path.exists(tpath):
            truncate_trajectory(tpath, gas.time)
            traj = pyedmd.io.TrajectoryWriter(tpath, mode="a")
        else:
            traj = pyedmd.io.TrajectoryWriter(tpath)
            write(gas)
    st = cfg["stop"]
    s0 = gas.stats()
    kwargs = {}
    if "until" in st:
        kwargs["until"] = st["until"]
    if "mean_collisions" in st:
        kwargs["mean_collisions"] = st["mean_collisions"]
    if "dissipated" in st:
        kwargs["dissipated"] = st["dissipated"]
    if "collisions" in st:
        kwargs["collisions"] = max(0, st["collisions"] - s0.n_collisions)
    if "events" in st:
        kwargs["events"] = max(0, st["events"] - s0.n_events)
    every = cfg["sampling"]["every"]
    if every is not None and traj is not None:
        kwargs.update(sample_every=every, on_sample=write)
    try:
        res = _progress.run(gas, progress=progress, desc="run", checkpoint=ckpt,
                            checkpoint_every=ou["checkpoint_every"] or None, **kwargs)
        if traj is not None and last["time"] != gas.time:
            write(gas)  # the final state, unless it was just sampled
    except _progress.RunInterrupted:
        # A Ctrl-C that came after the engine reached a sample time but before (or while) its
        # frame was written leaves the gas exactly at that time: write the frame now, or a
        # resumed run (which counts its start as sampled when it is a sample time) would
        # leave a gap.
        if (traj is not None and every and last["time"] != gas.time
                and sample_index(gas.time, every) is not None):
            write(gas)
        raise
    finally:
        if traj is not None:
            traj.close()
    if ckpt and os.path.exists(ckpt) and ckpt not in o.files:
        o.files.append(ckpt)
    if ou["figure"]:
        from . import plot

        plot.save_figure(gas, o.path(ou["figure"]), color_by=ou["color_by"])
    if ou["movie"] and traj is not None:
        from . import plot

        path = plot.animate(traj.path, o.path(ou["movie"]), color_by=ou["color_by"],
                            progress=progress)
        if path not in o.files:
            o.files.append(path)
    s = gas.stats()
    summary = {
        "n": len(gas), "seed": cfg["seed"], "reason": res.reason, "time": s.time,
        "n_collisions": s.n_collisions, "n_wall_collisions": s.n_wall_collisions,
        "n_events": s.n_events, "mean_collisions": 2.0 * s.n_collisions / len(gas),
        "kinetic_energy": s.kinetic_energy, "initial_kinetic_energy":
        s.initial_kinetic_energy, "dissipated_energy": s.dissipated_energy,
        "energy_balance": (s.kinetic_energy + s.dissipated_energy) /
        s.initial_kinetic_energy - 1.0 if s.initial_kinetic_energy > 0 else 0.0,
        "momentum_plus_wall_impulse": (s.momentum + s.wall_impulse.sum(axis=0)).tolist(),
        "max_overlap": s.max_overlap, "elapsed": res.elapsed,
        "events_per_second": res.events_per_second,
        "frames": traj.n_frames if traj is not None else 0,
        "resumed_from": resumed_from,
    }
    summary["files"] = list(o.files) + [o.path("run.json")]
    with open(o.path("run.json"), "w", encoding="utf-8") as f:
        json.dump(_jsonable(summary), f, indent=1)
    return summary

