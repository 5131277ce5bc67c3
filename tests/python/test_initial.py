"""Initial conditions: geometry, statistics and reproducibility."""

import numpy as np
import pytest

import pyedmd
from pyedmd import errors


def _pair_gaps(pos, radii, box=None, periodic=(False, False)):
    """Centre distance minus contact distance for every pair (minimum image if periodic)."""
    i, j = np.triu_indices(len(pos), 1)
    d = pos[j] - pos[i]
    for a in range(2):
        if periodic[a]:
            L = box[a]
            d[:, a] -= L * np.round(d[:, a] / L)
    radii = np.broadcast_to(radii, (len(pos),))
    return np.sqrt(np.sum(d * d, axis=1)) - (radii[i] + radii[j])


def test_random_positions_geometry_and_reproducibility():
    n, r = 300, 0.015
    region = (0.5, 2.5, -1.0, 0.0)
    a = pyedmd.random_positions(n, r, region=region, seed=42)
    assert a.shape == (n, 2) and a.dtype == np.float64
    assert np.all(a[:, 0] >= 0.5 + r) and np.all(a[:, 0] <= 2.5 - r)
    assert np.all(a[:, 1] >= -1.0 + r) and np.all(a[:, 1] <= 0.0 - r)
    assert _pair_gaps(a, r).min() >= -1e-12
    b = pyedmd.random_positions(n, r, region=region, seed=42)
    np.testing.assert_array_equal(a, b)
    c = pyedmd.random_positions(n, r, region=region, seed=43)
    assert not np.array_equal(a, c)
    # uniform: the mean centre is near the middle of the region
    assert abs(a[:, 0].mean() - 1.5) < 0.1 and abs(a[:, 1].mean() + 0.5) < 0.05
    # seed=None draws a fresh seed each time
    d = pyedmd.random_positions(n, r, region=region)
    e = pyedmd.random_positions(n, r, region=region)
    assert not np.array_equal(d, e)


def test_random_positions_polydisperse():
    rng = np.random.default_rng(0)
    n = 200
    radii = rng.uniform(0.005, 0.03, n)
    radii[17] = 0.1  # one big disc
    pos = pyedmd.random_positions(n, radii, seed=3)
    assert np.all(pos - radii[:, None] >= 0) and np.all(pos + radii[:, None] <= 1)
    assert _pair_gaps(pos, radii).min() >= -1e-12
    gas = pyedmd.Gas(pos, None, radii)  # a valid state for the engine
    assert gas.n == n


@pytest.mark.parametrize("periodic", [True, (True, False), (False, True)])
def test_random_positions_periodic(periodic):
    n, r = 200, 0.02
    per = (periodic, periodic) if isinstance(periodic, bool) else periodic
    pos = pyedmd.random_positions(n, r, seed=5, periodic=periodic)
    for a in range(2):
        if per[a]:
            assert np.all(pos[:, a] >= 0) and np.all(pos[:, a] < 1)
        else:
            assert np.all(pos[:, a] >= r) and np.all(pos[:, a] <= 1 - r)
    assert _pair_gaps(pos, r, box=(1, 1), periodic=per).min() >= -1e-12
    pyedmd.Gas(pos, None, r, periodic=periodic)


def test_random_positions_too_dense():
    with pytest.raises(errors.PackingError):
        pyedmd.random_positions(500, pyedmd.packing_radius(500, 0.7), seed=1)


def test_lattice_positions_dense():
    n = 400
    r = pyedmd.packing_radius(n, 0.85)
    pos = pyedmd.lattice_positions(n, r)
    assert pos.shape == (n, 2)
    assert np.all(pos >= r - 1e-12) and np.all(pos <= 1 - r + 1e-12)
    assert _pair_gaps(pos, r).min() >= -1e-12
    np.testing.assert_array_equal(pos, pyedmd.lattice_positions(n, r))  # deterministic
    pyedmd.Gas(pos, None, r)
    pos = pyedmd.lattice_positions(n, 0.9 * r, periodic=True)
    assert _pair_gaps(pos, 0.9 * r, box=(1, 1), periodic=(True, True)).min() >= -1e-12
    with pytest.raises(errors.PackingError):
        pyedmd.lattice_positions(n, 2 * r)


def test_packing_radius_is_the_reports_eq3():
    for n in (10, 100, 1000):
        r = pyedmd.packing_radius(n, 0.5, region=(0, 1, 0, 0.5), walls=(True, True, True, False))
        npi = n * np.pi
        assert r == pytest.approx((np.sqrt(npi) - 1) / (2 * (npi - 1)), rel=1e-12)


@pytest.mark.parametrize("walls", [(True, True, True, True), (False, False, False, False),
                                   (True, False, False, True), 5, 0, 15])
def test_packing_radius_solves_its_equation(walls):
    n, f, (x0, x1, y0, y1) = 50, 0.4, (0.0, 2.0, 1.0, 2.5)
    r = pyedmd.packing_radius(n, f, region=(x0, x1, y0, y1), walls=walls)
    if isinstance(walls, int):
        flags = [bool(walls & b) for b in (1, 2, 4, 8)]
    else:
        flags = walls
    kx, ky = flags[0] + flags[1], flags[2] + flags[3]
    lhs = n * np.pi * r * r
    rhs = f * ((x1 - x0) - r * kx) * ((y1 - y0) - r * ky)
    assert lhs == pytest.approx(rhs, rel=1e-12)
    assert r > 0


def test_walls_mask_forms_agree():
    a = pyedmd.packing_radius(20, 0.3, walls=(True, False, True, False))
    b = pyedmd.packing_radius(20, 0.3, walls=1 | 4)
    assert a == b


def test_isotropic_velocities():
    n = 20000
    v = pyedmd.isotropic_velocities(n, 2.5, seed=7)
    assert v.shape == (n, 2) and v.dtype == np.float64
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 2.5, rtol=1e-14)
    angles = np.arctan2(v[:, 1], v[:, 0])
    assert abs(np.mean(np.cos(angles))) < 5 / np.sqrt(n)
    assert abs(np.mean(np.sin(2 * angles))) < 5 / np.sqrt(n)
    np.testing.assert_array_equal(v, pyedmd.isotropic_velocities(n, 2.5, seed=7))
    assert not np.array_equal(v, pyedmd.isotropic_velocities(n, 2.5, seed=8))


def test_maxwell_velocities_equal_masses():
    n, kT = 20000, 0.7
    v = pyedmd.maxwell_velocities(n, kT, masses=2.0, seed=9)
    assert v.shape == (n, 2)
    np.testing.assert_allclose(v.sum(axis=0), 0.0, atol=1e-10)
    # each component: variance kT / m, to the statistical error 3 sqrt(2/n)
    np.testing.assert_allclose(v.var(axis=0), kT / 2.0, rtol=3 * np.sqrt(2 / n))
    np.testing.assert_array_equal(v, pyedmd.maxwell_velocities(n, kT, masses=2.0, seed=9))


def test_maxwell_velocities_unequal_masses_zero_momentum():
    rng = np.random.default_rng(1)
    n, kT = 20000, 1.3
    m = rng.uniform(0.5, 5.0, n)
    v = pyedmd.maxwell_velocities(n, kT, masses=m, seed=10)
    p = (m[:, None] * v).sum(axis=0)
    assert np.abs(p).max() < 1e-10 * np.sum(m * np.linalg.norm(v, axis=1))
    # equipartition: <m v_x^2> = kT
    np.testing.assert_allclose(np.mean(m[:, None] * v * v, axis=0), kT, rtol=0.05)


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, "x"])
def test_bad_seeds(seed):
    with pytest.raises(ValueError):
        pyedmd.isotropic_velocities(10, 1.0, seed=seed)


def test_largest_seed_is_accepted():
    v = pyedmd.isotropic_velocities(4, 1.0, seed=2**64 - 1)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0)


def test_bad_shapes():
    with pytest.raises(ValueError, match="radius"):
        pyedmd.random_positions(5, [0.01, 0.02])
    with pytest.raises(ValueError, match="masses"):
        pyedmd.maxwell_velocities(5, 1.0, masses=[1.0, 2.0])
    with pytest.raises(ValueError, match="region"):
        pyedmd.random_positions(5, 0.01, region=(0, 1))
    with pytest.raises(ValueError, match="walls"):
        pyedmd.packing_radius(5, 0.1, walls=(True, False))
    with pytest.raises(ValueError, match="n must"):
        pyedmd.isotropic_velocities(-2, 1.0)


def test_a_whole_setup_runs():
    n = 300
    r = pyedmd.packing_radius(n, 0.4)
    gas = pyedmd.Gas(pyedmd.random_positions(n, r, seed=1),
                     pyedmd.maxwell_velocities(n, 1.0, seed=2), r)
    assert gas.momentum == pytest.approx([0.0, 0.0], abs=1e-12)
    gas.run(mean_collisions=10)
    assert gas.n_collisions == 1500


def test_per_disc_values_are_checked_as_the_gas_checks_them():
    # the same rule as Gas(radii=...): a complex array is refused, not cast to its real part
    with pytest.raises(ValueError, match="radius: cannot convert.*complex"):
        pyedmd.random_positions(3, np.array([0.01 + 1j] * 3), seed=1)
    with pytest.raises(ValueError, match="masses: cannot convert.*complex"):
        pyedmd.maxwell_velocities(3, 1.0, masses=np.array([1 + 1j] * 3), seed=1)
    with pytest.raises(ValueError, match=r"radius must be a scalar or have shape \(N,\) = \(3,\)"):
        pyedmd.random_positions(3, [0.01, 0.01], seed=1)
