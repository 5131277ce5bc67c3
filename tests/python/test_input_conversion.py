"""Python values the C types cannot hold: numbers beyond the double range, paths with a NUL.

A Python int too large for a double is the infinity it rounds towards, so it gets exactly the
error an infinite value of that argument gets (a ValueError subclass naming the argument),
never a bare OverflowError. A path with an embedded NUL byte is refused as open() refuses it:
the C string would end at the NUL and name another file.
"""

import os

import numpy as np
import pytest

import pyedmd
from pyedmd import errors, progress
from edmd_helpers import make_gas

HUGE = 10**400
INF = float("inf")


def error_of(call):
    with pytest.raises(Exception) as info:
        call()
    return info.value


def assert_same_error(huge_call, inf_call, name):
    huge, inf = error_of(huge_call), error_of(inf_call)
    assert not isinstance(huge, OverflowError), repr(huge)
    assert type(huge) is type(inf), (huge, inf)
    assert isinstance(huge, errors.InputError) and isinstance(huge, ValueError)
    assert name in str(huge), str(huge)
    return huge


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("name", ["restitution", "wall_restitution", "wall_tangential", "tc"])
def test_a_setter_given_a_huge_int_raises_what_infinity_raises(walled_gas, name, sign):
    before = getattr(walled_gas, name)
    assert_same_error(lambda: setattr(walled_gas, name, sign * HUGE),
                      lambda: setattr(walled_gas, name, sign * INF),
                      "t_c" if name == "tc" else name.split("_")[0])
    assert getattr(walled_gas, name) == before


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("criterion", ["until", "mean_collisions", "dissipated"])
def test_a_stop_criterion_given_a_huge_int_raises_what_infinity_raises(walled_gas, criterion,
                                                                       sign):
    err = assert_same_error(lambda: walled_gas.run(**{criterion: sign * HUGE}),
                            lambda: walled_gas.run(**{criterion: sign * INF}), criterion)
    assert isinstance(err, errors.StopCriterionError)
    assert walled_gas.time == 0.0


def test_a_sample_time_given_a_huge_int_raises_what_infinity_raises(walled_gas):
    assert_same_error(lambda: list(walled_gas.sample([0.1, HUGE])),
                      lambda: list(walled_gas.sample([0.1, INF])), "until")


def _disc_args():
    gas, pos, vel = make_gas(n=5, radius=0.05, seed=3)
    return dict(positions=pos.tolist(), velocities=vel.tolist(), radii=0.05)


@pytest.mark.parametrize("where, name", [
    ("positions", "position"),
    ("velocities", "velocity"),
    ("radii", "radius"),
    ("masses", "mass"),
    ("box", "box"),
    ("restitution", "restitution"),
    ("tc", "t_c"),
])
def test_creation_with_a_huge_int_raises_what_infinity_raises(where, name):
    def make(value):
        kw = _disc_args()
        if where in ("positions", "velocities"):
            rows = kw[where]
            rows[2][0] = value  # a nested list of Python numbers: numpy makes it an object array
        elif where == "radii":
            kw["radii"] = [0.05, 0.05, value, 0.05, 0.05]
        elif where == "masses":
            kw["masses"] = [1, 2, value, 1, 1]
        elif where == "box":
            kw["box"] = (value, 1)
        else:
            kw[where] = value
        return lambda: pyedmd.Gas(**kw)

    assert_same_error(make(HUGE), make(INF), name)


def test_a_huge_scalar_radius_or_mass():
    kw = _disc_args()
    kw["radii"] = HUGE
    assert_same_error(lambda: pyedmd.Gas(**kw), lambda: pyedmd.Gas(**{**kw, "radii": INF}),
                      "radius")
    kw = _disc_args()
    assert_same_error(lambda: pyedmd.Gas(**kw, masses=-HUGE),
                      lambda: pyedmd.Gas(**kw, masses=-INF), "mass")


def test_huge_ints_in_an_array_are_converted_one_by_one_and_the_rest_kept():
    # the positions are fine, the velocity of disc 2 is huge: the error names disc 2
    kw = _disc_args()
    kw["velocities"][2][1] = -HUGE
    err = error_of(lambda: pyedmd.Gas(**kw))
    assert isinstance(err, errors.NonFiniteError) and "disc 2" in str(err)
    assert "velocity y" in str(err)
    # integers that fit are converted exactly as before
    kw = _disc_args()
    kw["masses"] = [1, 2, 10**90, 1, 1]  # (inside the safe range of masses)
    gas = pyedmd.Gas(**kw)
    np.testing.assert_array_equal(gas.masses, [1.0, 2.0, 1e90, 1.0, 1.0])


# -------------------------------------------------------------------------- paths with a NUL


@pytest.mark.parametrize("path", ["snap\0shot", b"snap\0shot"], ids=["str", "bytes"])
def test_a_path_with_a_nul_is_refused_as_open_refuses_it(walled_gas, tmp_path, monkeypatch,
                                                         path):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match="null byte"):
        open(path, "wb")  # what Python itself does
    with pytest.raises(ValueError, match="null byte") as err:
        walled_gas.save(path)
    assert isinstance(err.value, errors.InvalidArgumentError)
    with pytest.raises(ValueError, match="null byte"):
        progress.save_checkpoint(walled_gas, path)
    with pytest.raises(ValueError, match="null byte"):
        pyedmd.io.TrajectoryWriter(path)
    assert os.listdir(tmp_path) == []  # nothing written under the truncated name "snap"
    walled_gas.save("snap")
    with pytest.raises(ValueError, match="null byte"):
        pyedmd.Gas.load(path)  # not "snap", which exists
    assert pyedmd.Gas.load("snap").state_hash() == walled_gas.state_hash()


# ------------------------------------------------------- initial conditions with huge numbers


@pytest.mark.parametrize("call", [
    lambda: pyedmd.packing_radius(10, HUGE),
    lambda: pyedmd.coverage_radius(10, HUGE),
    lambda: pyedmd.random_positions(10, HUGE),
    lambda: pyedmd.lattice_positions(10, HUGE),
    lambda: pyedmd.isotropic_velocities(10, HUGE),
    lambda: pyedmd.maxwell_velocities(10, HUGE),
    lambda: pyedmd.random_positions(10, 0.01, box=(HUGE, 1.0)),
    lambda: pyedmd.random_positions(10, 0.01, region=(0, HUGE, 0, 1)),
], ids=["packing_radius", "coverage_radius", "random_positions", "lattice_positions",
        "isotropic_velocities", "maxwell_velocities", "box", "region"])
def test_initial_condition_helpers_refuse_huge_ints_as_their_infinity(call):
    err = error_of(call)
    assert isinstance(err, ValueError) and not isinstance(err, OverflowError), repr(err)
    assert isinstance(err, errors.EdmdError) or "inf" in str(err), repr(err)


@pytest.mark.parametrize("value", ["1.0", b"1.0", True])
def test_a_number_given_as_a_string_or_bool_is_refused_naming_the_argument(walled_gas, value):
    # float() would take "1.0" and True silently; the TOML front end refuses them, and so
    # does every Python setter, naming the argument
    with pytest.raises(ValueError, match="thermostat kT"):
        walled_gas.thermostat = pyedmd.Andersen(kT=value, rate=1.0, seed=1)
    assert walled_gas.thermostat is None
    with pytest.raises(ValueError, match="restitution"):
        walled_gas.restitution = value
    assert walled_gas.restitution == 1.0


@pytest.mark.parametrize("g", [("0", "-1"), (b"0", b"-1")])
def test_gravity_given_as_strings_is_refused(g):
    with pytest.raises(ValueError, match="gravity"):
        make_gas(gravity=g)
