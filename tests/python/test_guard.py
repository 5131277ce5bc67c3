"""Runs that cannot finish end with an error, units at the edge of double precision run or are
refused, a late first collision keeps its precision, and every seed has its own stream.

Each example here never returned, crashed or gave a silently wrong number before: the lattice
bed at the largest radius with restitution 0.5 and t_c = 0 (CollapseError); touching discs
between walls, a touching square lattice, a touching row (JammedError, naming the discs);
criteria a single disc or an elastic periodic box can never meet (StopCriterionError, also
through the command line with ``--n 1``); the Zeno squeeze with masses 1e-300 and 1e300
(refused as out of range) and one with 1e-100 and 1e100 (JammedError); gases scaled to
speeds 1e154, lengths and speeds 1e+-80, 1e155, box and speeds 1e-300, lengths 1e-160 at
rest, mass 1e300 at speed 1e5 (OutOfRangeError), and a gas scaled by powers of two that runs
as the unit gas bit for bit; a projectile falling from 1e5 and 1e7 onto a bed at rest
(overlap < 1e-9); seeds 1 and 2**32 + 1, 0 and 4357 (the same stream before; now each
matches numpy's reference MT19937, init_genrand below 2**32 and init_by_array above); the
ensemble seeds of pyedmd.scan and validation/common.py (which coincided for bases of 2**32
and more).
"""

import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import pyedmd
from pyedmd import errors, scan

REPO = Path(__file__).resolve().parents[2]


def _largest_lattice_radius(n):
    lo, hi = 1e-3, 0.5
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        try:
            pyedmd.lattice_positions(n, mid)
            lo = mid
        except pyedmd.PackingError:
            hi = mid
    return lo


def test_bed_at_the_largest_lattice_radius_collapses():
    n = 100
    r = _largest_lattice_radius(n)
    gas = pyedmd.Gas(pyedmd.lattice_positions(n, r), pyedmd.isotropic_velocities(n, 1.0, seed=3),
                     r, restitution=0.5, tc=0.0)
    t0 = time.perf_counter()
    with pytest.raises(pyedmd.CollapseError, match="t_c > 0") as info:
        gas.run(until=1.0)
    assert time.perf_counter() - t0 < 30.0
    assert info.value.name == "EDMD_ECOLLAPSE"
    assert gas.time < 1e-6
    assert np.all(np.isfinite(gas.positions))


def _two_touching():
    return pyedmd.Gas([[0.25, 0.5], [0.75, 0.5]], [[1.0, 0.0], [-1.0, 0.0]], 0.25)


def _square_lattice(k=10):
    r = 0.5 / k
    i = np.arange(k * k)
    pos = np.column_stack([r + 2 * r * (i % k), r + 2 * r * (i // k)])
    vel = np.column_stack([np.cos(1.7 * i), np.sin(1.7 * i)])
    return pyedmd.Gas(pos, vel, r)


def _touching_row(n=10):
    r = 0.5 / n
    i = np.arange(n)
    pos = np.column_stack([r + 2 * r * i, np.full(n, 0.5)])
    vel = np.column_stack([np.cos(1.3 * i), 0.3 * np.sin(1.3 * i)])
    return pyedmd.Gas(pos, vel, r)


@pytest.mark.parametrize("make", [_two_touching, _square_lattice, _touching_row],
                         ids=["two discs", "10 x 10 square lattice", "touching row"])
def test_jammed_discs_end_with_an_error_naming_them(make):
    gas = make()
    t0 = time.perf_counter()
    with pytest.raises(pyedmd.JammedError, match="jammed") as info:
        gas.run(until=1.0)
    assert time.perf_counter() - t0 < 30.0
    assert info.value.name == "EDMD_EJAMMED"
    assert isinstance(info.value, RuntimeError)
    assert "discs 0, 1" in str(info.value)
    assert gas.time < 1e-6
    # the gas stays usable: it refuses again, and its state is finite
    with pytest.raises(pyedmd.JammedError):
        gas.run(until=1.0)
    assert np.all(np.isfinite(gas.velocities))


def test_zeno_squeeze():
    pos, vel = [[0.2, 0.5], [0.5, 0.5]], [[0.0, 0.0], [-1.0, 0.0]]
    with pytest.raises(pyedmd.OutOfRangeError, match="mass"):
        pyedmd.Gas(pos, vel, 0.05, masses=[1e-300, 1e300])
    gas = pyedmd.Gas(pos, vel, 0.05, masses=[1e-100, 1e100])
    with pytest.raises(pyedmd.JammedError, match="discs 0, 1"):
        gas.run(until=1.0)
    assert gas.time == pytest.approx(0.35, abs=1e-6)


def _single_disc(**kw):
    return pyedmd.Gas([[0.5, 0.5]], [[0.3, 0.7]], 0.1, **kw)


@pytest.mark.parametrize("criterion", [{"collisions": 1}, {"mean_collisions": 1.0}])
@pytest.mark.parametrize("periodic", [False, True])
def test_single_disc_criteria_are_refused(criterion, periodic):
    gas = _single_disc(periodic=periodic)
    name = next(iter(criterion))
    with pytest.raises(errors.StopCriterionError, match=f"{name} = 1"):
        gas.run(**criterion)
    assert gas.time == 0.0
    assert gas.run(collisions=0).reason == "collisions"  # met at once


def test_dissipated_without_anything_that_dissipates_is_refused():
    pos = [[0.25, 0.3], [0.75, 0.6]]
    vel = [[0.4, 0.1], [-0.3, 0.2]]
    gas = pyedmd.Gas(pos, vel, 0.05, periodic=True, wall_restitution=0.5)
    with pytest.raises(errors.StopCriterionError, match="no walls"):
        gas.run(dissipated=0.5)
    gas = _single_disc(restitution=0.5)
    with pytest.raises(errors.StopCriterionError, match="single disc"):
        gas.run(dissipated=0.5)
    # with walls on one axis the same target is reached
    gas = pyedmd.Gas(pos, vel, 0.05, periodic=(True, False), wall_restitution=0.5)
    assert gas.run(dissipated=0.5).reason == "dissipated"


@pytest.mark.parametrize("experiment", ["maxwell", "mixture", "dissipation"])
def test_cli_experiments_with_one_disc_fail_in_one_line(experiment, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pyedmd", experiment, "--n", "1", "--out",
                           str(tmp_path / "out")], capture_output=True, text=True, timeout=120,
                          env={"PYTHONPATH": str(Path(pyedmd.__file__).resolve().parents[1]),
                               "MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin"})
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "never reached" in lines[0] and "single disc" in lines[0]


def test_dense_elastic_gas_is_never_stopped():
    # packing 0.89 in a periodic box, a solid whose discs rattle in their cages
    nx = ny = 32
    d = np.sqrt(nx * ny * np.pi * 0.25 / (0.89 * nx * ny * np.sqrt(3.0) / 2.0))
    box = (nx * d, ny * d * np.sqrt(3.0) / 2.0)
    pos = pyedmd.lattice_positions(nx * ny, 0.5, region=(0.0, box[0], 0.0, box[1]), periodic=True)
    gas = pyedmd.Gas(pos, pyedmd.maxwell_velocities(nx * ny, 1.0, seed=2), 0.5, box=box,
                     periodic=True)
    res = gas.run(collisions=300000)
    assert res.reason == "collisions"
    assert gas.stats().max_overlap < 1e-9


# ---- units


def _unit_gas():
    pos = pyedmd.random_positions(100, 0.03, seed=7)
    vel = pyedmd.isotropic_velocities(100, 1.0, seed=8)
    return pos, vel


def _scaled(length, speed, mass=1.0):
    pos, vel = _unit_gas()
    return pyedmd.Gas(pos * length, vel * speed, 0.03 * length, masses=mass,
                      box=(length, length))


@pytest.mark.parametrize("length,speed,mass,word", [
    (1.0, 1e154, 1.0, "speed"),
    (1e80, 1e80, 1.0, "speed"),
    (1e-80, 1e-80, 1.0, "speed"),
    (1e155, 1e155, 1.0, "box side"),
    (1e-300, 1e-300, 1.0, "box side"),
    (1e-160, 0.0, 1.0, "box side"),
    (1.0, 1e5, 1e300, "mass"),
    (1.0, 1e98, 1e60, "energy"),
])
def test_units_outside_the_safe_range_are_refused(length, speed, mass, word):
    with pytest.raises(pyedmd.OutOfRangeError, match=word) as info:
        _scaled(length, speed, mass)
    assert isinstance(info.value, ValueError)
    assert info.value.name == "EDMD_ERANGE"


def test_power_of_two_units_run_as_the_unit_gas():
    length, speed = 2.0 ** 150, 2.0 ** -150
    a, b = _scaled(1.0, 1.0), _scaled(length, speed)
    a.run(collisions=5000)
    b.run(collisions=5000)
    assert np.array_equal(b.positions / length, a.positions)
    assert b.time == a.time * length / speed
    assert b.stats().max_overlap < 1e-9


# ---- a late first collision


@pytest.mark.parametrize("height", [1e5, 1e7])
def test_late_impact_keeps_overlaps_below_round_off(height):
    nb, r = 20, 0.45
    pos = [[i + 0.5, r] for i in range(nb)] + [[0.5 * nb + 0.3, 3 * r + height]]
    vel = np.zeros((nb + 1, 2))
    vel[-1, 1] = -5.0
    gas = pyedmd.Gas(pos, vel, r, box=(nb, 3 * r + height + 2 * r))
    gas.run(collisions=1)
    assert gas.time == pytest.approx(height / 5.0, rel=1e-5)
    gas.run(until=gas.time + 100.0)
    st = gas.stats()
    assert st.max_overlap < 1e-9
    assert st.kinetic_energy == pytest.approx(st.initial_kinetic_energy, rel=1e-9)


# ---- seeds


def _reference_isotropic(seed, n):
    """The velocities edmd_velocities_isotropic must give (theta = 2 pi u, u = raw / 2^32),
    from numpy's MT19937: init_genrand(seed) for seeds in [1, 2^32), init_by_array on the
    two 32-bit halves otherwise."""
    if 1 <= seed < 2**32:
        bits = np.random.RandomState(seed)
    else:
        bits = np.random.RandomState([seed & 0xFFFFFFFF, seed >> 32])
    raw = bits._bit_generator.random_raw(n)
    theta = 2.0 * np.pi * (raw.astype(np.float64) / 4294967296.0)
    return np.column_stack([np.cos(theta), np.sin(theta)])


SEEDS = [0, 1, 5, 4357, 2**32 - 1, 2**32, 2**32 + 1, 2**32 + 4357, 2**63, 2**64 - 1]


@pytest.mark.parametrize("seed", SEEDS)
def test_seed_streams_match_the_reference_generator(seed):
    got = pyedmd.isotropic_velocities(16, 1.0, seed=seed)
    np.testing.assert_allclose(got, _reference_isotropic(seed, 16), rtol=0, atol=1e-15)


def test_every_seed_has_its_own_stream():
    draws = {s: pyedmd.isotropic_velocities(8, 1.0, seed=s).tobytes() for s in SEEDS}
    assert len(set(draws.values())) == len(SEEDS)
    places = {s: pyedmd.random_positions(8, 0.01, seed=s).tobytes() for s in SEEDS}
    assert len(set(places.values())) == len(SEEDS)


def test_ensemble_seeds_do_not_coincide():
    # an entropy list [base, index] read (2**32 * 5 + 3, 0) as (3, 5) and (7, 0) as [7]
    assert scan.derive_seed(2**32 * 5 + 3, 0) != scan.derive_seed(3, 5)
    seeds = {scan.derive_seed(b, k) for b in (0, 1, 3, 7, 2**32, 2**32 * 5 + 3)
             for k in range(8)}
    assert len(seeds) == 6 * 8
    sys.path.insert(0, str(REPO / "validation"))
    try:
        import common
    finally:
        sys.path.pop(0)
    # the validation's members and gases take the package's scheme
    class Args:
        seed = 2**32 * 5 + 3
    assert common.member_seeds(Args, 4) == [scan.derive_seed(Args.seed, k) for k in range(4)]
    Args.seed = 3
    assert common.member_seeds(Args, 4, first=5)[0] != common.member_seeds(Args, 1)[0]
    many = common.gas_seeds(1, 10000)
    assert len(set(many)) == len(many)
