"""One definition of each experiment: the command line, a scan and the validation scripts
build the same gases from the same base seed, and run them through one ensemble runner."""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from pyedmd import experiments, scan

VALIDATION = Path(__file__).resolve().parents[2] / "validation"


@pytest.fixture(scope="module")
def common():
    sys.path.insert(0, str(VALIDATION))
    try:
        import common as C
    finally:
        sys.path.remove(str(VALIDATION))
    return C


def test_validation_members_are_the_scans_members(common):
    args = argparse.Namespace(seed=2021, workers=1)
    assert common.member_seeds(args, 4) == scan.derive_seeds(2021, 4)
    assert common.member_seeds(args, 2, first=3) == scan.derive_seeds(2021, 5)[3:]
    # a gas splits its seed as the experiments' gases do
    assert common.gas_seeds(77, 2) == scan.derive_seeds(77, 2)


def test_crater_command_bed_is_the_first_scan_and_validation_bed(tmp_path, common):
    """`pyedmd crater --seed S` impacts bed 0 of the scan `--beds` and of
    validation/04_crater.py with --seed S (before, the three used three different seeds)."""
    # frames every 0.5 fall after the impact's end: no sample synchronises the discs (which
    # changes their round-off), so the command's run is bitwise the scan's
    s = experiments.crater(tmp_path / "c", n=150, seed=5, mass=3.0, sample_every=0.5,
                           masses=[3.0], beds=2, workers=1, progress=False)
    assert s["time"] < 0.5
    bed0 = common.member_seeds(argparse.Namespace(seed=5), 1)[0]
    alone = experiments.crater_impact(n=150, mass=3.0, seed=bed0)
    assert s["scan_rows"][0]["seed"] == bed0 == s["gas_seed"]
    assert s["scan_rows"][0]["state_hash"] == alone["state_hash"]
    assert (s["size"], s["n_collisions"], s["time"]) == \
        (alone["size"], alone["n_collisions"], alone["time"])


def test_validation_crater_impact_is_the_package_run(common):
    """validation/04_crater.py's impact is crater_run's: same final state bit for bit."""
    spec = __import__("importlib.util").util.spec_from_file_location(
        "crater04", VALIDATION / "04_crater.py")
    sys.path.insert(0, str(VALIDATION))
    try:
        mod = __import__("importlib.util").util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(VALIDATION))
    o = mod.impact(150, 99, 4.0, keep_state=True)
    alone = experiments.crater_impact(n=150, mass=4.0, seed=99)
    assert o["hash"] == alone["state_hash"] and o["size"] == alone["size"]
    assert o["moved_not_hit"] == 0 and o["reason"] == "dissipated"


def test_dissipation_command_runs_the_validation_member(tmp_path):
    """`pyedmd dissipation` records the series of dissipation_run on member 0's gas, the
    function validation/03_dissipation.py runs for its ensemble."""
    kw = dict(n=200, collision_times=2.0, per_collision_time=4)
    s = experiments.dissipation(tmp_path / "d", restitutions=(0.9,), progress=False,
                                frame_every=0.5, **kw)
    seed0 = scan.derive_seed(1, 0)
    clock = experiments.dissipation_clock(seed=seed0, **kw)
    assert clock["tau"] == s["mean_free_time"]
    run = experiments.dissipation_run(n=200, restitution=0.9, tc=clock["tc"],
                                      until=clock["t_end"], sample_every=clock["dt"],
                                      seed=seed0)
    saved = json.loads((tmp_path / "d" / "dissipation.json").read_text())["runs"]["0.9"]
    assert np.array_equal(np.array(saved["time"]), run["rows"][:, 0])
    assert np.array_equal(np.array(saved["light"]), run["rows"][:, 1])
    assert len(saved["time"]) == 9  # the start and 8 samples of tau / 4
    assert abs(run["energy_balance"]) < 1e-12 and run["rows"][-1, 5] > 0


def test_maxwell_member_reports_its_run():
    r = experiments.equilibrium_speeds(n=200, equilibrate=2.0, end=6.0, samples=2, seed=3)
    assert np.allclose(r["v_init"], 1.0, rtol=0, atol=1e-12)
    assert r["counts"].shape == (3, 200) and np.all(np.diff(r["counts"], axis=0) >= 0)
    # the sample times come from the measured collision rate: the run ends near 6 per disc
    assert 4.0 < r["mean_collisions"] < 8.0 and r["energy_drift"] < 1e-12
    m = experiments.mixture_speeds(n=200, equilibrate=2.0, spacing=1.0, samples=3, seed=3)
    assert m["speeds"].shape == (3, 200) and m["kT"] == pytest.approx(1.25)
    assert set(np.unique(m["masses"])) == {1.0, 4.0}


def test_maxwell_command_samples_the_validation_member(tmp_path):
    """`pyedmd maxwell` and validation/01_maxwell.py's members share the gas and the sample
    times (before, the command sampled every 5 collision times from time 0 by the rate of the
    initial gas, the member from the end of the equilibration by the rate it had then)."""
    kw = dict(n=300, equilibrate=2.0, end=6.0, samples=3)
    s = experiments.maxwell(tmp_path / "m", seed=7, progress=False, **kw)
    m = experiments.equilibrium_speeds(seed=scan.derive_seed(7, 0), **kw)
    assert s["sample_every"] == pytest.approx(np.diff(m["times"]).mean(), rel=1e-12)
    assert s["time"] == m["times"][-1] and s["samples"] == m["speeds"].size == 900
    speeds = m["speeds"].ravel()
    assert s["mean_speed"] == float(speeds.mean())
    edges = np.append(np.linspace(0.0, 5.0 * np.sqrt(0.5), 40), np.inf)
    assert (s["err1"], s["err2"]) == experiments.err_norms(speeds, edges, 0.5)
    # the start, the end of the equilibration and every sample
    assert s["frames"] == 5


def test_maxwell_run_shorter_than_its_equilibration_samples_its_end(tmp_path):
    s = experiments.maxwell(tmp_path / "m", n=100, end=2.0, progress=False)
    assert s["samples"] == 100 and 2.0 <= s["mean_collisions"] < 2.5
    with pytest.raises(ValueError, match="samples must be a positive integer, got 0"):
        experiments.maxwell(tmp_path / "z", n=100, samples=0, progress=False)
    assert not (tmp_path / "z").exists()  # refused before any output


def _square(x, y=0):
    return x * x + y


def _boom(x):
    if x == 1:
        raise RuntimeError(f"boom {x}")
    return x


@pytest.mark.parametrize("workers", [1, 2])
def test_run_calls_keeps_order_and_reports_failures(workers):
    calls = [(3,), {"x": 2, "y": 1}, 5]
    assert scan.run_calls(_square, calls, workers=workers, progress=False) == [9, 5, 25]
    with pytest.raises(scan.RunError, match="1 of 2 runs failed") as e:
        scan.run_calls(_boom, [{"x": 1}, (2,)], workers=workers, progress=False)
    assert e.value.row == {"x": 1} and "boom 1" in str(e.value)


def test_mixture_command_samples_the_validation_member(tmp_path):
    """`pyedmd mixture` and validation/02_mixture.py's members share the gas and the run."""
    kw = dict(n=200, equilibrate=3.0, spacing=1.0, samples=3)
    s = experiments.mixture(tmp_path / "m", progress=False, **kw)
    m = experiments.mixture_speeds(seed=scan.derive_seed(1, 0), **kw)
    assert m["sample_every"] == s["sample_every"]
    for row in s["table"]:
        sel = m["species"] == row["species"]
        assert row["mean_speed"] == float(m["speeds"][:, sel].mean(axis=1).mean())


def _die(x):
    import os

    os._exit(3)  # a crash in the C library looks like this to the pool


def test_run_calls_names_a_crashed_worker():
    with pytest.raises(RuntimeError, match="worker process died while running _die"):
        scan.run_calls(_die, [(1,), (2,)], workers=2, progress=False)
