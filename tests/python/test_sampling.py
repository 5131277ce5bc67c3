"""Sampling lands exactly on the requested times, with every disc synchronised there."""

import time
from fractions import Fraction

import numpy as np
import pytest

import pyedmd
from pyedmd import errors
from pyedmd.gas import sample_index


class Recorder:
    """on_sample callback keeping the time, a copy of the gas and its arrays."""

    def __init__(self):
        self.times, self.copies, self.positions, self.velocities = [], [], [], []

    def __call__(self, gas):
        self.times.append(gas.time)
        self.copies.append(gas.copy())
        self.positions.append(gas.positions)
        self.velocities.append(gas.velocities)


@pytest.mark.parametrize("which", ["walled_gas", "periodic_gas"])
def test_samples_at_every_multiple_up_to_and_including_until(request, which):
    walled_gas = request.getfixturevalue(which)
    rec = Recorder()
    start = walled_gas.copy()
    r = walled_gas.run(until=1.0, sample_every=0.1, on_sample=rec)
    assert r.reason == "until" and walled_gas.time == 1.0
    assert r.n_samples == len(rec.times) == 10
    assert rec.times == [k * 0.1 for k in range(1, 10)] + [1.0]
    # each sample is exactly the state reached by running the previous one to that time:
    # bitwise, positions, velocities and the full state hash
    prev = start
    for t, snap, pos, vel in zip(rec.times, rec.copies, rec.positions, rec.velocities):
        g = prev.copy()
        assert g.run(until=t).reason == "until"
        assert g.time == t == snap.time
        np.testing.assert_array_equal(g.positions, pos)
        np.testing.assert_array_equal(g.velocities, vel)
        assert g.state_hash() == snap.state_hash()
        prev = snap
    # the last sample is the final state
    assert rec.copies[-1].state_hash() == walled_gas.state_hash()


def test_samples_agree_with_a_single_run_to_round_off(walled_gas):
    """Synchronising at the samples may change round-off but nothing else (round-off
    differences grow chaotically, about tenfold per half collision per disc, hence the
    short run and the loose tolerance)."""
    rec = Recorder()
    single = walled_gas.copy()
    walled_gas.run(until=0.4, sample_every=0.1, on_sample=rec)
    single.run(until=0.4)
    assert single.n_collisions > walled_gas.n / 2
    np.testing.assert_allclose(rec.positions[-1], single.positions, rtol=0, atol=1e-9)
    np.testing.assert_allclose(rec.velocities[-1], single.velocities, rtol=0, atol=1e-9)
    assert walled_gas.n_collisions == single.n_collisions


def test_until_a_multiple_up_to_round_off_is_the_last_sample(walled_gas):
    # 3 * 0.1 = 0.30000000000000004 > 0.3: the third sample is taken at 0.3 itself
    rec = Recorder()
    walled_gas.run(until=0.3, sample_every=0.1, on_sample=rec)
    assert rec.times == [0.1, 0.2, 0.3]
    assert walled_gas.time == 0.3


def test_until_not_a_multiple(walled_gas):
    rec = Recorder()
    r = walled_gas.run(until=0.95, sample_every=0.1, on_sample=rec)
    assert rec.times == [k * 0.1 for k in range(1, 10)]
    assert r.reason == "until" and walled_gas.time == 0.95 and r.n_samples == 9


def test_consecutive_runs_sample_each_multiple_once(walled_gas):
    rec = Recorder()
    walled_gas.run(until=0.5, sample_every=0.1, on_sample=rec)
    walled_gas.run(until=1.0, sample_every=0.1, on_sample=rec)
    assert rec.times == [k * 0.1 for k in range(1, 5)] + [0.5] + [k * 0.1 for k in range(6, 10)] + [1.0]


def test_consecutive_runs_with_rounded_multiples_sample_each_once(walled_gas):
    # 3 * 0.1 = 0.30000000000000004 and 6 * 0.1 = 0.6000000000000001 in floating point: the
    # ends 0.3 and 0.6 are the samples, and the second run does not sample 0.3 again
    rec = Recorder()
    walled_gas.run(until=0.3, sample_every=0.1, on_sample=rec)
    walled_gas.run(until=0.6, sample_every=0.1, on_sample=rec)
    assert rec.times == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]


def test_sampling_starts_at_the_first_multiple_after_the_current_time(walled_gas):
    walled_gas.run(collisions=7)
    t0 = walled_gas.time
    assert 0 < t0
    dt = 0.05
    rec = Recorder()
    walled_gas.run(until=t0 + 0.3, sample_every=dt, on_sample=rec)
    k0 = int(np.floor(t0 / dt)) + 1
    assert rec.times[0] == k0 * dt and rec.times[0] > t0
    assert rec.times == [k * dt for k in range(k0, k0 + len(rec.times))]
    assert rec.times[-1] <= t0 + 0.3 < rec.times[-1] + dt


def test_sampling_with_a_collision_criterion_counts_from_the_call(walled_gas):
    walled_gas.run(collisions=11)
    n0 = walled_gas.n_collisions
    rec = Recorder()
    r = walled_gas.run(collisions=200, sample_every=0.01, on_sample=rec)
    assert r.reason == "collisions"
    assert walled_gas.n_collisions - n0 == 200 == r.n_collisions
    assert len(rec.times) > 3 and r.n_samples == len(rec.times)
    assert all(t < r.time for t in rec.times)
    k = np.round(np.array(rec.times) / 0.01)
    np.testing.assert_array_equal(np.diff(k), 1)
    np.testing.assert_array_equal(np.array(rec.times), k * 0.01)


def test_sampling_with_an_event_criterion(walled_gas):
    rec = Recorder()
    r = walled_gas.run(events=400, sample_every=0.02, on_sample=rec)
    assert r.reason == "events" and r.n_events == 400 == walled_gas.n_events
    assert len(rec.times) > 2


def test_sampling_with_absolute_criteria(gas_factory):
    gas = gas_factory(n=30, radius=0.03, seed=5, restitution=0.8)[0]
    rec = Recorder()
    r = gas.run(mean_collisions=3.0, sample_every=0.01, on_sample=rec)
    assert r.reason == "mean_collisions"
    assert 2 * gas.n_collisions / gas.n >= 3.0 > 2 * (gas.n_collisions - 1) / gas.n
    rec2 = Recorder()
    r = gas.run(dissipated=0.5, sample_every=0.01, on_sample=rec2)
    assert r.reason == "dissipated"
    assert gas.dissipated_energy >= 0.5 * gas.initial_kinetic_energy
    assert rec2.times[0] > rec.times[-1]


def test_an_exception_in_on_sample_propagates_and_leaves_the_gas_at_the_sample(walled_gas):
    def boom(gas):
        if gas.time > 0.25:
            raise KeyError("stop here")

    with pytest.raises(KeyError):
        walled_gas.run(until=1.0, sample_every=0.1, on_sample=boom)
    assert walled_gas.time == 0.30000000000000004
    assert walled_gas.run(until=1.0).reason == "until"


def test_on_sample_may_change_parameters(walled_gas):
    def cool(gas):
        gas.restitution = 0.5

    walled_gas.run(until=0.5, sample_every=0.25, on_sample=cool)
    assert walled_gas.restitution == 0.5
    assert walled_gas.dissipated_energy > 0


def test_sample_generator_yields_at_each_time(walled_gas):
    start = walled_gas.copy()
    times = [0.05, 0.2, 0.2, 0.33, 1.0]
    seen = []
    prev = start
    for t, g in zip(times, walled_gas.sample(times)):
        assert g is walled_gas
        assert g.time == t
        seen.append(t)
        ref = prev.copy()
        if t > ref.time:
            ref.run(until=t)
        np.testing.assert_array_equal(ref.positions, g.positions)
        np.testing.assert_array_equal(ref.velocities, g.velocities)
        prev = g.copy()
    assert seen == times


def test_sample_generator_is_lazy_and_checks_order(walled_gas):
    gen = walled_gas.sample(iter([0.1, 0.05]))
    assert walled_gas.time == 0.0  # nothing ran yet
    assert next(gen).time == 0.1
    with pytest.raises(ValueError):
        next(gen)
    with pytest.raises(ValueError):
        list(walled_gas.sample([0.0]))  # before the current time 0.1
    with pytest.raises(ValueError):
        list(walled_gas.sample([float("nan")]))
    # the current time itself yields without running
    h = walled_gas.state_hash()
    assert [g.time for g in walled_gas.sample([0.1])] == [0.1]
    assert walled_gas.state_hash() == h


def test_sampling_makes_no_python_call_per_event(walled_gas):
    calls = []
    r = walled_gas.run(until=2.0, sample_every=0.5, on_sample=lambda g: calls.append(g.time))
    assert r.n_events > 100
    assert calls == [0.5, 1.0, 1.5, 2.0]


def test_interrupt_from_on_sample_stops_before_the_next_chunk(walled_gas):
    def stop_at_third(gas):
        if gas.time > 0.25:
            gas.interrupt()

    r = walled_gas.run(until=1.0, sample_every=0.1, on_sample=stop_at_third)
    assert r.reason == "interrupted" and r.n_samples == 3
    assert walled_gas.time == 0.30000000000000004
    # the next run is not affected by the old request
    assert walled_gas.run(until=1.0).reason == "until"


# ------------------------------------------------------------------ the clock at the edges

class TooManySamples(Exception):
    pass


def bounded(limit=1000):
    """on_sample that fails after `limit` calls: a clock that would take a sample per
    representable time, or loop for ever, is caught instead of hanging the test."""
    seen = []

    def on_sample(gas):
        seen.append(gas.time)
        if len(seen) > limit:
            raise TooManySamples(len(seen))

    on_sample.times = seen
    return on_sample


def resting_gas_at(t):
    """One disc at rest (no event ever): a gas that reaches any time at once."""
    gas = pyedmd.Gas([[0.5, 0.5]], [[0.0, 0.0]], 0.1)
    if t > 0:
        assert gas.run(until=t).reason == "until"
    assert gas.time == t
    return gas


@pytest.mark.parametrize("t0, until, dt", [
    (0.0, 2.0, 1e-300),        # 2e300 samples, each a chunk
    (0.0, 2.0, 5e-324),        # was an OverflowError
    (1e6, 1e6 + 1e-9, 1e-13),  # below the spacing of doubles at 1e6 (1.2e-10)
    (1.0, 2.0, 1e-300),
])
def test_a_sample_interval_below_the_time_resolution_is_refused_at_once(t0, until, dt):
    gas = resting_gas_at(t0)
    h = gas.state_hash()
    on_sample = bounded()
    start = time.perf_counter()
    with pytest.raises(errors.InvalidArgumentError, match="sample_every") as err:
        gas.run(until=until, sample_every=dt, on_sample=on_sample)
    assert time.perf_counter() - start < 0.5
    assert isinstance(err.value, ValueError) and "resolution" in str(err.value)
    assert on_sample.times == [] and gas.state_hash() == h and gas.time == t0


def test_the_resolution_is_judged_at_the_current_time_without_an_end_time():
    gas = resting_gas_at(1e6)
    with pytest.raises(errors.InvalidArgumentError, match="sample_every"):
        gas.run(events=10, sample_every=1e-13, on_sample=bounded())
    # an unbounded run whose samples reach a time where the interval is too fine stops with
    # the same error, at its last good sample: the samples below 2**20, none from there on
    dt = 2.0**-33  # the spacing of doubles in [2**19, 2**20); 2**-32 from 2**20 on
    gas = resting_gas_at(2.0**20 - 3 * dt)
    on_sample = bounded()
    with pytest.raises(errors.InvalidArgumentError, match="sample_every"):
        gas.run(events=10**6, sample_every=dt, on_sample=on_sample)
    assert on_sample.times == [2.0**20 - 2 * dt, 2.0**20 - dt]
    assert gas.time == 2.0**20 - dt


def test_sampling_late_takes_every_sample_time_and_finds_the_first_in_closed_form():
    # at t0 = 1e6 the doubles are 1.16e-10 apart: dt = 3e-10 has a sample time every 2-3
    # of them, and the old tolerance (1e-12 of k*dt, k ~ 3e15) called all of them done
    t0, dt, until = 1e6, 3e-10, 1e6 + 3e-9
    gas = resting_gas_at(t0)
    on_sample = bounded()
    start = time.perf_counter()
    r = gas.run(until=until, sample_every=dt, on_sample=on_sample)
    assert time.perf_counter() - start < 0.5
    k0 = int(Fraction(t0) // Fraction(dt)) + 1
    expected = []
    k = k0
    while float(k * Fraction(dt)) <= until:
        expected.append(float(k * Fraction(dt)))
        k += 1
    assert len(expected) == 10
    assert on_sample.times == expected and r.n_samples == 10
    assert all(b > a for a, b in zip(expected, expected[1:])) and expected[0] > t0
    assert gas.time == until


def test_a_late_start_that_is_a_sample_time_counts_as_done():
    # 1e15 = 2e15 * 0.5 exactly; the old start-up loop skipped 2000 samples after it
    t0 = 1e15
    gas = resting_gas_at(t0)
    on_sample = bounded()
    gas.run(until=t0 + 5.0, sample_every=0.5, on_sample=on_sample)
    assert on_sample.times == [t0 + 0.5 * k for k in range(1, 11)]


def test_sample_index_is_exact_and_unambiguous():
    assert sample_index(0.3, 0.1) == 3                   # 3 * 0.1 rounds to 0.30000000000000004
    assert sample_index(3 * 0.1, 0.1) == 3
    assert sample_index(0.35, 0.1) is None
    assert sample_index(0.0, 0.1) is None and sample_index(0.04, 0.1) is None
    assert sample_index(1e15 + 0.5, 0.5) == 2 * 10**15 + 1
    assert sample_index(1e15 + 0.5, 0.25) == 4 * 10**15 + 2
    # within round-off, but never a quarter interval away: at 1e6 with dt = 3e-10 the
    # neighbours of a sample time are not sample times of the next index
    dt = 3e-10
    k = int(Fraction(1e6) // Fraction(dt)) + 1
    s = float(k * Fraction(dt))
    assert sample_index(s, dt) == k
    assert sample_index(np.nextafter(s, np.inf), dt) in (k, None)
    assert sample_index(float(s + dt / 2), dt) is None
    assert sample_index(float("nan"), 0.1) is None and sample_index(1.0, float("inf")) is None


@pytest.mark.parametrize("kw", [
    dict(until=float("nan")),
    dict(until=float("inf")),
    dict(until=-float("inf")),
    dict(until=10**400),
    dict(until=-10**400),
    dict(until=0.05),                       # before the current time
    dict(until=1.0, mean_collisions=float("nan")),
    dict(collisions=5, dissipated=2.0),
    dict(events=5, dissipated=0.5),         # every collision elastic
], ids=["nan", "inf", "-inf", "huge", "-huge", "past", "mean-nan", "dissipated-2",
        "dissipated-elastic"])
def test_bad_criteria_raise_the_same_error_with_and_without_sampling(walled_gas, kw):
    walled_gas.run(until=0.1)
    h = walled_gas.state_hash()
    with pytest.raises(errors.EdmdError) as plain:
        walled_gas.copy().run(**kw)
    with pytest.raises(errors.EdmdError) as sampled:
        walled_gas.run(sample_every=0.01, on_sample=bounded(), **kw)
    assert type(sampled.value) is type(plain.value) is errors.StopCriterionError
    assert str(sampled.value) == str(plain.value)
    assert walled_gas.state_hash() == h  # nothing ran


@pytest.mark.parametrize("dt", [0.0, -0.1, float("nan"), float("inf"), 10**400, -10**400],
                         ids=["0", "negative", "nan", "inf", "huge", "-huge"])
def test_a_bad_sample_interval_is_an_invalid_argument_naming_it(walled_gas, dt):
    with pytest.raises(errors.InvalidArgumentError, match="sample_every"):
        walled_gas.run(until=1.0, sample_every=dt, on_sample=bounded())
    assert walled_gas.time == 0.0


def test_runs_stopped_anywhere_sample_the_same_times_as_one_run(walled_gas):
    # stops after a few events land between sample times; each run starts its clock afresh
    dt, until = 0.03, 0.6
    one = walled_gas.copy()
    rec_one = bounded()
    one.run(until=until, sample_every=dt, on_sample=rec_one)
    rec = bounded()
    while walled_gas.run(until=until, events=7, sample_every=dt, on_sample=rec).reason != "until":
        pass
    assert rec.times == rec_one.times and rec.times[-1] == 0.6 and len(rec.times) == 20


def test_an_interrupted_config_run_writes_the_frame_of_a_rounded_end_time(tmp_path, monkeypatch):
    """A Ctrl-C while the last frame (at until = 0.3, the third sample of 0.1) is written:
    the frame is written afterwards, since a run resumed from 0.3 counts 0.3 as sampled."""
    from pyedmd import config, io, progress

    cfg = config.loads("""
        [discs]
        n = 20
        radius = 0.02
        [stop]
        until = 0.3
        [sampling]
        every = 0.1
        [output]
        figure = ""
        checkpoint = ""
    """)
    real = io.TrajectoryWriter.__call__
    state = {"raised": False}

    def flaky(self, gas):
        if gas.time == 0.3 and not state["raised"]:
            state["raised"] = True
            raise KeyboardInterrupt
        real(self, gas)

    monkeypatch.setattr(io.TrajectoryWriter, "__call__", flaky)
    with pytest.raises(progress.RunInterrupted):
        config.run_config(cfg, out=tmp_path / "out", progress=False)
    text = (tmp_path / "out" / "trajectory.extxyz").read_text()
    times = [float(line.split("time=")[1].split()[0]) for line in text.splitlines()
             if "time=" in line]
    assert times == [0.0, 0.1, 0.2, 0.3]
