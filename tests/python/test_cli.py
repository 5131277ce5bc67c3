"""The command line (pyedmd.cli), TOML configurations (pyedmd.config) and long runs with
progress, checkpoints and Ctrl-C (pyedmd.progress)."""

import io
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pyedmd
from edmd_helpers import signal_when_written
from pyedmd import cli, config, progress

REPO = Path(__file__).resolve().parents[2]
EXPERIMENTS = ("maxwell", "mixture", "dissipation", "crater")


def _env(extra=None):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(Path(pyedmd.__file__).resolve().parents[1])]
        + [p for p in [env.get("PYTHONPATH")] if p])
    env["MPLBACKEND"] = "Agg"
    if extra:
        env.update(extra)
    return env


def _run(args, timeout=120, **kw):
    return subprocess.run([sys.executable, "-m", "pyedmd"] + list(args), capture_output=True,
                          text=True, env=_env(), timeout=timeout, **kw)


def _frames(path):
    """Every frame, read by ASE (ase.io.iread through pyedmd.io.read_trajectory, which also
    restores arrays['species'] from the tags)."""
    return list(pyedmd.io.read_trajectory(path))


# ---------------------------------------------------------------------------------------------
# help, info


def test_help_lists_every_command_and_each_states_units():
    p = _run(["--help"])
    assert p.returncode == 0, p.stderr
    for cmd in ("info", "demo", "run", "view", "plot", "movie") + EXPERIMENTS:
        assert cmd in p.stdout
    parser = cli.build_parser("edmd")
    sub = next(a for a in parser._actions if a.dest == "command")
    for cmd in EXPERIMENTS + ("run",):
        text = sub.choices[cmd].format_help()
        assert "Units" in text, cmd
        for opt in ("--seed", "--out"):
            assert opt in text, (cmd, opt)
    for cmd in EXPERIMENTS:
        assert "--n" in sub.choices[cmd].format_help()
    assert "(time" in sub.choices["crater"].format_help()


def test_console_script_entry_point_is_main():
    from pyedmd import __main__

    assert __main__.main is cli.main
    text = (REPO / "pyproject.toml").read_text()
    assert 'edmd = "pyedmd.__main__:main"' in text


def test_the_distribution_version_is_the_librarys():
    """pip reads the version from CMakeLists.txt's project(VERSION), the line the library's
    edmd_version comes from; pyproject.toml has no version of its own to disagree."""
    from importlib import metadata

    assert metadata.version("pyedmd") == pyedmd.__version__ == pyedmd.libedmd_version
    cmake = (REPO / "CMakeLists.txt").read_text()
    assert f"project(edmd VERSION {pyedmd.libedmd_version} " in cmake
    assert 'dynamic = ["version"]' in (REPO / "pyproject.toml").read_text()


def test_info_prints_versions_and_build_options():
    p = _run(["info"])
    assert p.returncode == 0, p.stderr
    out = p.stdout
    assert f"libedmd  {pyedmd.libedmd_version}" in out
    for name in ("pyedmd", "numpy", "ase", "matplotlib", "library", "build"):
        assert name in out
    assert os.path.basename(pyedmd.library_path) in out
    assert "sanitizers" in out


def test_no_command_prints_the_usage_and_fails(capsys):
    assert cli.main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage:") and "COMMAND" in err


def test_version_option_prints_both_versions():
    p = _run(["--version"])
    assert p.returncode == 0
    assert pyedmd.__version__ in p.stdout and f"libedmd {pyedmd.libedmd_version}" in p.stdout


# ---------------------------------------------------------------------------------------------
# run CONFIG.toml


SMALL = """
seed = 5
[box]
size = [1.0, 0.5]
periodic = [true, false]
[discs]
n = 50
radius = 0.02
mass = 2.0
[velocities]
distribution = "maxwell"
kT = 1.0
[collisions]
restitution = 0.95
tc = 1e-6
[stop]
until = 1.0
[sampling]
every = 0.25
[output]
dir = "unused"
color_by = "speed"
"""


def test_run_writes_a_trajectory_ase_reads(tmp_path):
    cfg = tmp_path / "small.toml"
    cfg.write_text(SMALL)
    out = tmp_path / "out"
    p = _run(["run", str(cfg), "--out", str(out)])
    assert p.returncode == 0, p.stderr
    assert "until" in p.stdout
    frames = _frames(out / "trajectory.extxyz")
    assert len(frames) == 5  # t = 0, 0.25, 0.5, 0.75, 1.0 (the last sample is the end)
    assert [f.info["time"] for f in frames] == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert all(len(f) == 50 for f in frames)
    assert np.allclose(frames[0].arrays["radius"], 0.02)
    assert np.allclose(frames[0].get_masses(), 2.0)
    assert list(frames[0].pbc) == [True, False, False]
    assert (out / "final.png").stat().st_size > 0
    summary = json.loads((out / "run.json").read_text())
    assert summary["reason"] == "until" and summary["n"] == 50
    assert abs(summary["energy_balance"]) < 1e-12
    assert summary["frames"] == 5
    assert json.loads((out / "config.json").read_text())["seed"] == 5


def test_run_seed_override_changes_the_state_and_same_seed_repeats(tmp_path):
    cfg = config.loads(SMALL)
    a = config.run_config(cfg, out=tmp_path / "a", progress=False)
    b = config.run_config(cfg, out=tmp_path / "b", progress=False)
    c = config.run_config(cfg, out=tmp_path / "c", seed=6, progress=False)
    assert a["n_collisions"] == b["n_collisions"] and a["kinetic_energy"] == b["kinetic_energy"]
    assert c["kinetic_energy"] != a["kinetic_energy"]


def test_example_configuration_is_valid_and_runs(tmp_path):
    p = _run(["run", "--example"])
    assert p.returncode == 0
    assert p.stdout == config.EXAMPLE
    cfg = config.loads(p.stdout)
    assert [s["count"] for s in cfg["species"]] == [500, 500]
    cfg["stop"] = {"mean_collisions": 2.0}
    cfg["output"]["figure"] = ""
    s = config.run_config(cfg, out=tmp_path, progress=False)
    assert s["reason"] == "mean_collisions" and s["n"] == 1000
    frames = _frames(tmp_path / "trajectory.extxyz")
    assert len(frames[-1]) == 1000 and frames[-1].info["time"] == s["time"]
    assert sorted(set(frames[0].arrays["species"])) == [0, 1]


def test_config_builds_what_it_says():
    cfg = config.loads("""
seed = 2
[box]
size = 2.0
periodic = true
[[species]]
count = 30
radius = 1.0
mass = 1.0
radius_spread = 0.2
[[species]]
count = 10
radius = 2.0
mass = 3.0
[discs]
packing_fraction = 0.2
[velocities]
distribution = "isotropic"
speed = 2.0
[collisions]
restitution = 0.8
wall_restitution = 0.7
wall_tangential = 0.6
tc = 0.001
[stop]
total_events = 100
""")
    gas = config.build_gas(cfg)
    assert len(gas) == 40 and gas.box == (2.0, 2.0) and gas.periodic == (True, True)
    sp, r, m = gas.species, gas.radii, gas.masses
    assert (sp == 0).sum() == 30 and (sp == 1).sum() == 10
    assert np.all(m[sp == 1] == 3.0) and np.all(m[sp == 0] == 1.0)
    assert np.pi * np.sum(r**2) / 4.0 == pytest.approx(0.2, rel=1e-12)
    assert np.ptp(r[sp == 0]) > 0 and np.ptp(r[sp == 1]) == 0  # polydisperse species 0
    assert np.allclose(np.hypot(*gas.velocities.T), 2.0)
    assert (gas.restitution, gas.wall_restitution, gas.wall_tangential, gas.tc) == \
        (0.8, 0.7, 0.6, 0.001)
    lattice = config.loads('[discs]\nn = 64\npacking_fraction = 0.7\n[placement]\n'
                           'method = "lattice"\n[velocities]\ndistribution = "rest"\n'
                           '[stop]\nuntil = 1.0\n')
    g = config.build_gas(lattice)
    assert len(g) == 64 and np.all(g.velocities == 0)


@pytest.mark.parametrize("text, words", [
    ("[discs]\nn = 5\nradius = 0.1\n[stop]\nuntill = 1\n", ["until", "untill"]),
    ("[discs]\nn = 5\nradius = 0.1\n", ["[stop]"]),
    ("[discs]\nn = 5\n[stop]\nuntil = 1\n", ["radius", "packing_fraction"]),
    ("[discs]\nn = 5\nradius = 0.1\n[velocities]\ndistribution = 'hot'\n[stop]\nuntil = 1\n",
     ["maxwell"]),
    ("[box]\nsize = [1, -1]\n[discs]\nn = 5\nradius = 0.1\n[stop]\nuntil = 1\n", ["size"]),
])
def test_bad_configurations_name_the_problem(text, words):
    with pytest.raises(config.ConfigError) as err:
        config.loads(text)
    for w in words:
        assert w in str(err.value)


def test_cli_reports_a_bad_configuration_without_a_traceback(tmp_path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[discs]\nn = 5\nradius = 0.1\n[stop]\nuntil = 1\nfoo = 2\n")
    p = _run(["run", str(cfg), "--out", str(tmp_path / "o")])
    assert p.returncode == 1
    assert "foo" in p.stderr and "Traceback" not in p.stderr
    p = _run(["run"])
    assert p.returncode == 2 and "--example" in p.stderr


def test_truncate_trajectory_drops_later_and_partial_frames(tmp_path):
    path = tmp_path / "t.extxyz"
    gas = pyedmd.Gas(pyedmd.lattice_positions(9, 0.05), pyedmd.isotropic_velocities(9, 1.0,
                     seed=1), 0.05)
    with pyedmd.io.TrajectoryWriter(path) as w:
        w(gas)
        gas.run(until=0.3, sample_every=0.1, on_sample=w)
    text = path.read_text()
    path.write_text(text + text.split("\n", 12)[-1][:50])  # a half-written frame at the end
    assert config.truncate_trajectory(path, 0.2) == 3
    assert [f.info["time"] for f in _frames(path)] == [0.0, 0.1, 0.2]


# ---------------------------------------------------------------------------------------------
# the experiments


def test_maxwell_subcommand(tmp_path):
    p = _run(["maxwell", "--n", "300", "--seed", "2", "--out", str(tmp_path),
              "--collisions", "20"])
    assert p.returncode == 0, p.stderr
    for name in ("maxwell_speeds.png", "maxwell_final.png", "maxwell.json"):
        assert (tmp_path / name).stat().st_size > 0
    frames = _frames(tmp_path / "maxwell.extxyz")
    assert len(frames) >= 3 and all(len(f) == 300 for f in frames)
    s = json.loads((tmp_path / "maxwell.json").read_text())
    assert s["n"] == 300 and s["mean_collisions"] >= 20 and s["energy_drift"] < 1e-12
    assert 0 < s["err2"] < 0.05 and s["samples"] >= 300
    assert "err1, err2" in p.stdout


def test_mixture_subcommand(tmp_path):
    p = _run(["mixture", "--n", "300", "--out", str(tmp_path), "--equilibrate", "10",
              "--samples", "3"])
    assert p.returncode == 0, p.stderr
    s = json.loads((tmp_path / "mixture.json").read_text())
    assert [row["mass"] for row in s["table"]] == [1.0, 4.0]
    assert s["speed_ratio"] == pytest.approx(2.0, rel=0.15)
    frames = _frames(tmp_path / "mixture.extxyz")
    assert len(frames) == 2 + 3 and sorted(set(frames[-1].arrays["species"])) == [0, 1]
    assert (tmp_path / "mixture_speeds.png").exists()


def test_dissipation_subcommand(tmp_path):
    p = _run(["dissipation", "--n", "200", "--out", str(tmp_path), "--restitution", "1",
              "0.8", "--collision-times", "4"])
    assert p.returncode == 0, p.stderr
    s = json.loads((tmp_path / "dissipation.json").read_text())
    elastic, inelastic = s["runs"]["1"], s["runs"]["0.8"]
    assert abs(elastic["energy_balance"]) < 1e-12 and abs(inelastic["energy_balance"]) < 1e-12
    assert inelastic["all"][-1] < 0.8 * inelastic["all"][0]
    assert elastic["all"][-1] == pytest.approx(elastic["all"][0], rel=1e-12)
    for name in ("dissipation_xi1.extxyz", "dissipation_xi0.8.extxyz"):
        frames = _frames(tmp_path / name)
        assert len(frames) == 5 and len(frames[0]) == 200  # one frame per tau, t = 0 .. 4 tau
    assert (tmp_path / "dissipation_energy.png").exists()


def test_crater_subcommand_with_scan_and_movie(tmp_path):
    p = _run(["crater", "--n", "300", "--out", str(tmp_path), "--masses", "1", "10",
              "--beds", "2", "--workers", "1", "--movie", "impact.gif",
              "--sample-every", "0.05"])
    assert p.returncode == 0, p.stderr
    s = json.loads((tmp_path / "crater.json").read_text())
    assert s["reason"] == "dissipated" and 0 < s["size"] <= 300
    frames = _frames(tmp_path / "crater.extxyz")
    assert len(frames[0]) == 301 and frames[0].arrays["radius"][-1] == pytest.approx(
        5 * frames[0].arrays["radius"][0])
    assert np.count_nonzero(frames[-1].arrays["collisions"][:300]) == s["size"]
    assert (tmp_path / "impact.gif").stat().st_size > 0
    rows = s["scan_rows"]
    assert len(rows) == 4 and {r["mass"] for r in rows} == {1.0, 10.0}
    assert (tmp_path / "crater_scan.csv").exists() and (tmp_path / "crater_size_vs_mass.png").exists()
    # any point of the scan reruns alone to the same bits
    from pyedmd.experiments import crater_impact

    r = rows[3]
    again = crater_impact(n=r["n"], mass=r["mass"], v0=r["v0"], stop=r["stop"], seed=r["seed"])
    assert again["state_hash"] == r["state_hash"] and again["size"] == r["size"]


def test_plot_and_movie_subcommands(tmp_path):
    cfg = config.loads(SMALL)
    config.run_config(cfg, out=tmp_path, progress=False)
    traj = tmp_path / "trajectory.extxyz"
    # in this process (the other tests cover the subprocess path)
    assert cli.main(["plot", str(traj), "--color-by", "collisions", "-o",
                     str(tmp_path / "f.png")]) == 0
    assert (tmp_path / "f.png").stat().st_size > 0
    assert cli.main(["movie", str(traj), str(tmp_path / "m.gif"), "--fps", "5"]) == 0
    from PIL import Image

    assert Image.open(tmp_path / "m.gif").n_frames == 5


# ---------------------------------------------------------------------------------------------
# progress, chunks, Ctrl-C, checkpoints


def _gas(n=600, seed=1, **kw):
    r = pyedmd.packing_radius(n, 0.3)
    return pyedmd.Gas(pyedmd.random_positions(n, r, seed=seed),
                      pyedmd.isotropic_velocities(n, 1.0, seed=seed + 1), r, **kw)


def test_chunked_run_is_bitwise_the_plain_run():
    a, b = _gas(restitution=0.9, tc=1e-6), _gas(restitution=0.9, tc=1e-6)
    ra = a.run(mean_collisions=60)
    rb = progress.run(b, mean_collisions=60, chunked=True, chunk_seconds=1e-4)
    assert rb.n_chunks > 3
    assert a.state_hash() == b.state_hash() and rb.reason == ra.reason == "mean_collisions"
    assert rb.n_collisions == ra.n_collisions
    # with sampling: the same samples at the same times
    a, b = _gas(), _gas()
    sa, sb = [], []
    a.run(until=0.5, sample_every=0.05, on_sample=lambda g: sa.append((g.time, g.state_hash())))
    progress.run(b, until=0.5, sample_every=0.05, on_sample=lambda g: sb.append(
        (g.time, g.state_hash())), chunked=True, chunk_seconds=1e-4)
    assert sa == sb and len(sa) == 10


def test_progress_bar_shows_rates_and_completion():
    pytest.importorskip("tqdm")
    buf = io.StringIO()
    s = progress.run(_gas(), mean_collisions=40, progress=True, file=buf, chunk_seconds=1e-4,
                     desc="bar")
    text = buf.getvalue()
    assert s.n_chunks > 1
    assert "bar:" in text and "events/s" in text and "coll/s" in text and "100.0%" in text


def test_relative_criteria_count_from_the_call_across_chunks():
    g = _gas()
    g.run(collisions=100)
    s = progress.run(g, collisions=30000, chunked=True, chunk_seconds=1e-5)
    assert s.reason == "collisions" and s.n_collisions == 30000 and g.n_collisions == 30100
    assert s.n_chunks > 1
    s = progress.run(g, events=77777, chunked=True, chunk_seconds=1e-5)
    assert s.reason == "events" and s.n_events == 77777 and s.n_chunks > 1


def test_progress_is_quiet_when_not_a_terminal(capsys):
    assert progress.progress_enabled("auto") is False  # pytest captures: not a terminal
    assert progress.progress_enabled(False) is False
    progress.run(_gas(), mean_collisions=5)
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_interrupt_saves_a_checkpoint_and_keeps_the_gas_valid(tmp_path):
    g = _gas()
    ck = tmp_path / "ck.edmd"
    calls = []

    def on_sample(gas):
        calls.append(gas.time)
        if len(calls) == 3:
            raise KeyboardInterrupt

    with pytest.raises(progress.RunInterrupted) as err:
        progress.run(g, until=10.0, sample_every=0.01, on_sample=on_sample, checkpoint=ck)
    assert isinstance(err.value, KeyboardInterrupt)
    assert err.value.checkpoint == str(ck) and err.value.gas is g
    back = pyedmd.Gas.load(ck)
    assert back.time == g.time == pytest.approx(0.03) and back.state_hash() == g.state_hash()
    assert not os.path.exists(str(ck) + ".tmp")


def test_periodic_checkpoints(tmp_path):
    g = _gas(n=2000)
    ck = tmp_path / "periodic.edmd"
    s = progress.run(g, mean_collisions=400, checkpoint=ck, checkpoint_every=0.0,
                     chunk_seconds=0.01)
    assert s.checkpoints and ck.exists()
    assert pyedmd.Gas.load(ck).time <= g.time


LONG = """
seed = 4
[box]
periodic = true
[discs]
n = 1500
packing_fraction = 0.3
[velocities]
distribution = "maxwell"
[stop]
until = {until}
[sampling]
every = 0.01
[output]
figure = ""
"""


def test_ctrl_c_stops_cleanly_keeps_files_and_resumes(tmp_path):
    cfg = tmp_path / "long.toml"
    cfg.write_text(LONG.format(until=1e6))
    out = tmp_path / "out"
    traj = out / "trajectory.extxyz"
    code, err = signal_when_written(["run", cfg, "--out", out, "--force"], traj, 1_200_000,
                                    signal.SIGINT, seconds=30)
    assert code == 130, err
    assert "interrupted" in err and "checkpoint saved" in err and "Traceback" not in err
    ck = out / "checkpoint.edmd"
    gas = pyedmd.Gas.load(ck)
    frames = _frames(traj)  # every frame whole
    times = [f.info["time"] for f in frames]
    assert len(frames) >= 3 and all(len(f) == 1500 for f in frames)
    assert times[-1] <= gas.time
    # resume with a reachable end: the trajectory continues without a gap or a duplicate
    t_end = round(gas.time + 0.05, 2)
    cfg.write_text(LONG.format(until=t_end))
    p = _run(["run", str(cfg), "--out", str(out), "--resume"])
    assert p.returncode == 0, p.stderr
    times = [f.info["time"] for f in _frames(traj)]
    assert times[-1] == t_end
    assert np.allclose(np.diff(times), 0.01) and len(times) == round(t_end / 0.01) + 1
    assert json.loads((out / "run.json").read_text())["resumed_from"] == str(ck)
