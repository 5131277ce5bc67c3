"""Every bad input raises the right exception class with a message naming what is wrong."""

import pickle
import re

import numpy as np
import pytest

import pyedmd
from pyedmd import errors
from pyedmd._ffi import lib
from edmd_reference import random_discs

N = 30


@pytest.fixture
def good():
    pos = random_discs(N, 0.02, seed=1, margin=0.01)
    return dict(positions=pos, velocities=np.ones((N, 2)), radii=np.full(N, 0.02),
                masses=np.ones(N))


def _raises(exc, kwargs, *needles):
    with pytest.raises(exc) as info:
        pyedmd.Gas(**kwargs)
    err = info.value
    msg = str(err)
    for needle in needles:
        assert re.search(needle, msg), f"{needle!r} not in {msg!r}"
    return err


def test_overlap_names_both_discs(good):
    pos = good["positions"].copy()
    pos[27] = pos[13] + [0.03, 0.0]
    # keep 27 away from everything but 13
    err = _raises(errors.OverlapError, dict(good, positions=pos), r"\b13\b", r"\b27\b")
    assert isinstance(err, ValueError) and isinstance(err, errors.InputError)
    assert err.code == lib.EDMD_EOVERLAP and err.name == "EDMD_EOVERLAP"


def test_touching_within_round_off_is_accepted(good):
    pos = good["positions"][:2].copy()
    pos[:] = [[0.3, 0.5], [0.3 + 0.04 * (1 - 1e-12), 0.5]]
    gas = pyedmd.Gas(pos, [[1.0, 0.0], [-1.0, 0.0]], 0.02)
    assert gas.run(collisions=1).reason == "collisions"


def test_outside_box_names_disc_and_value(good):
    pos = good["positions"].copy()
    pos[5] = [1.5, 0.5]
    _raises(errors.OutsideBoxError, dict(good, positions=pos), r"\b5\b", r"1\.5")
    pos[5] = [0.995, 0.5]  # centre inside, disc crossing the right wall
    err = _raises(errors.OutsideBoxError, dict(good, positions=pos), r"\b5\b", r"0\.995")
    assert isinstance(err, ValueError)


@pytest.mark.parametrize("field, index, value, needle", [
    ("positions", (4, 1), np.nan, r"nan"),
    ("velocities", (8, 0), np.inf, r"inf"),
    ("radii", 6, np.nan, r"nan"),
    ("masses", 3, -np.inf, r"inf"),
])
def test_non_finite_values(good, field, index, value, needle):
    arr = good[field].copy()
    arr[index] = value
    disc = index[0] if isinstance(index, tuple) else index
    err = _raises(errors.NonFiniteError, dict(good, **{field: arr}), rf"\b{disc}\b", needle)
    assert err.code == lib.EDMD_ENONFINITE


@pytest.mark.parametrize("value", [0.0, -0.01])
def test_radius_not_positive(good, value):
    radii = good["radii"].copy()
    radii[6] = value
    _raises(errors.RadiusError, dict(good, radii=radii), r"\b6\b", "radius")
    _raises(errors.RadiusError, dict(good, radii=value), "radius")  # scalar too


@pytest.mark.parametrize("value", [0.0, -1.0])
def test_mass_not_positive(good, value):
    masses = good["masses"].copy()
    masses[2] = value
    _raises(errors.MassError, dict(good, masses=masses), r"\b2\b", "mass")


@pytest.mark.parametrize("kw, needle", [
    (dict(restitution=1.5), r"1\.5"),
    (dict(restitution=-0.5), r"-0\.5"),
    (dict(wall_restitution=-0.2), r"-0\.2"),
    (dict(wall_tangential=2.0), r"\b2\b"),
])
def test_restitution_out_of_range(good, kw, needle):
    err = _raises(errors.RestitutionError, dict(good, **kw), needle)
    assert err.code == lib.EDMD_ERESTITUTION


def test_negative_tc(good):
    _raises(errors.TcError, dict(good, tc=-0.1), r"t_c", r"-0\.1")


@pytest.mark.parametrize("box, exc", [((0.0, 1.0), errors.BoxError),
                                      ((1.0, -2.0), errors.BoxError),
                                      ((0.03, 1.0), errors.BoxError),
                                      ((np.nan, 1.0), errors.NonFiniteError)])
def test_bad_box(box, exc):
    with pytest.raises(exc) as info:
        pyedmd.Gas([[0.015, 0.5]], None, 0.02, box=box)
    assert isinstance(info.value, ValueError) and "box" in str(info.value)


def test_no_discs():
    with pytest.raises(errors.NoDiscsError) as info:
        pyedmd.Gas(np.zeros((0, 2)), None, 0.1)
    assert "N = 0" in str(info.value)


def test_periodic_box_too_small_for_the_grid():
    pos = [[0.5, 0.5], [0.1, 0.1], [0.9, 0.1], [0.1, 0.9], [0.9, 0.9], [0.5, 0.1]]
    with pytest.raises(errors.GridError) as info:
        pyedmd.Gas(pos, None, 0.2, periodic=True)
    assert "periodic" in str(info.value)


@pytest.mark.parametrize("kwargs, needle", [
    (dict(positions=np.zeros((3, 3))), "positions"),
    (dict(positions=np.zeros(6)), "positions"),
    (dict(velocities=np.zeros((N, 3))), "velocities"),
    (dict(velocities=np.zeros((N - 1, 2))), "velocities"),
    (dict(radii=np.full(N + 1, 0.02)), "radii"),
    (dict(radii=np.full((N, 1), 0.02)), "radii"),
    (dict(masses=np.ones(3)), "masses"),
    (dict(species=np.zeros(2, dtype=int)), "species"),
    (dict(species=np.full(N, 0.5)), "species"),
    (dict(species=np.full(N, 2**40)), "species"),
    (dict(species=["a"] * N), "species"),
    (dict(box=(1.0, 1.0, 1.0)), "box"),
    (dict(periodic=(True, False, True)), "periodic"),
    (dict(periodic="xy"), "periodic"),
    (dict(positions=[[0.1, 0.2], [0.3]]), "positions"),
    (dict(restitution="elastic"), "restitution"),
])
def test_bad_shapes_and_types_name_the_argument(good, kwargs, needle):
    with pytest.raises(ValueError) as info:
        pyedmd.Gas(**dict(good, **kwargs))
    assert needle in str(info.value)
    assert not isinstance(info.value, errors.EdmdError)  # caught in Python, before C


def test_run_without_criterion(good):
    gas = pyedmd.Gas(**good)
    with pytest.raises(ValueError) as info:
        gas.run()
    assert isinstance(info.value, errors.NoStopError)
    assert "criterion" in str(info.value)


def test_every_code_maps_to_its_class():
    expected = {
        "EDMD_EINVAL": errors.InvalidArgumentError,
        "EDMD_ENOMEM": errors.OutOfMemoryError,
        "EDMD_ENODISCS": errors.NoDiscsError,
        "EDMD_ENONFINITE": errors.NonFiniteError,
        "EDMD_ERADIUS": errors.RadiusError,
        "EDMD_EMASS": errors.MassError,
        "EDMD_ERESTITUTION": errors.RestitutionError,
        "EDMD_ETC": errors.TcError,
        "EDMD_EBOX": errors.BoxError,
        "EDMD_EGRID": errors.GridError,
        "EDMD_EOUTSIDE": errors.OutsideBoxError,
        "EDMD_EOVERLAP": errors.OverlapError,
        "EDMD_EPACKING": errors.PackingError,
        "EDMD_ENOSTOP": errors.NoStopError,
        "EDMD_ESTOP": errors.StopCriterionError,
        "EDMD_ECOLLAPSE": errors.CollapseError,
        "EDMD_EBUFFER": errors.BufferSizeError,
        "EDMD_ECORRUPT": errors.CorruptSnapshotError,
        "EDMD_EVERSION": errors.SnapshotVersionError,
        "EDMD_EIO": errors.FileError,
        "EDMD_EJAMMED": errors.JammedError,
        "EDMD_ERANGE": errors.OutOfRangeError,
    }
    inputs = {"EDMD_EINVAL", "EDMD_ENODISCS", "EDMD_ENONFINITE", "EDMD_ERADIUS", "EDMD_EMASS",
              "EDMD_ERESTITUTION", "EDMD_ETC", "EDMD_EBOX", "EDMD_EGRID", "EDMD_EOUTSIDE",
              "EDMD_EOVERLAP", "EDMD_EPACKING", "EDMD_ENOSTOP", "EDMD_ESTOP", "EDMD_EBUFFER",
              "EDMD_ERANGE"}
    for name, cls in expected.items():
        code = getattr(lib, name)
        with pytest.raises(cls) as info:
            errors.check(code, "the C message")
        err = info.value
        assert type(err) is cls and err.code == code and err.name == name
        assert str(err) == err.message == "the C message"
        assert isinstance(err, errors.EdmdError)
        assert isinstance(err, ValueError) == (name in inputs or name in
                                               ("EDMD_ECORRUPT", "EDMD_EVERSION"))
    assert issubclass(errors.CollapseError, RuntimeError)
    assert issubclass(errors.JammedError, RuntimeError)
    assert issubclass(errors.OutOfMemoryError, MemoryError)
    assert issubclass(errors.FileError, OSError)
    errors.check(0, "ignored")  # success raises nothing
    with pytest.raises(errors.EdmdError) as info:
        errors.check(999)
    assert type(info.value) is errors.EdmdError and info.value.code == 999


def test_empty_message_falls_back_to_strerror():
    with pytest.raises(errors.OverlapError) as info:
        errors.check(lib.EDMD_EOVERLAP, "")
    assert str(info.value) == errors.strerror(lib.EDMD_EOVERLAP) != ""


def test_errors_pickle():
    err = errors.OverlapError("discs 1 and 2 overlap", lib.EDMD_EOVERLAP)
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is errors.OverlapError and back.code == err.code
    assert str(back) == str(err)


def test_handle_less_function_messages():
    with pytest.raises(errors.PackingError) as info:
        pyedmd.random_positions(1000, 0.05, seed=1)
    assert "0.547" in str(info.value) or "jam" in str(info.value)
    with pytest.raises(errors.PackingError) as info:
        pyedmd.lattice_positions(1000, 0.05)
    assert "1000" in str(info.value)
    with pytest.raises(errors.RadiusError) as info:
        pyedmd.random_positions(3, [0.05, 0.05, -1.0], seed=1)
    assert re.search(r"\b2\b", str(info.value))
    with pytest.raises(errors.MassError) as info:
        pyedmd.maxwell_velocities(3, 1.0, masses=[1.0, 1.0, 0.0], seed=1)
    assert re.search(r"\b2\b", str(info.value))
    with pytest.raises(errors.InputError):
        pyedmd.maxwell_velocities(10, -1.0, seed=1)
    with pytest.raises(errors.InputError):
        pyedmd.isotropic_velocities(10, float("nan"), seed=1)
    with pytest.raises(errors.NoDiscsError):
        pyedmd.random_positions(0, 0.05, seed=1)
    with pytest.raises(errors.InputError):
        pyedmd.random_positions(3, 0.05, region=(0, 1, 1, 0), seed=1)
    with pytest.raises(errors.PackingError):
        pyedmd.packing_radius(10, 0.95)
