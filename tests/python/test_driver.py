"""The run driver (pyedmd.driver): the stop criteria are one object that Gas.run,
pyedmd.progress.run and the configuration runner share, and one sample-time rule decides
what a resumed run keeps."""

import inspect
import math
from fractions import Fraction

import pytest

import pyedmd
from pyedmd import config, driver, errors, progress
from pyedmd._ffi import lib


def _gas(n=200, seed=3, **kw):
    r = pyedmd.packing_radius(n, 0.3)
    return pyedmd.Gas(pyedmd.random_positions(n, r, seed=seed),
                      pyedmd.isotropic_velocities(n, 1.0, seed=seed + 1), r, **kw)


def test_every_criterion_is_a_keyword_of_each_runner_and_counts_as_its_name_says():
    names = driver.names()
    run = inspect.signature(pyedmd.Gas.run).parameters
    assert all(name in run for name in names)
    for name in names:
        assert name in pyedmd.Gas.run.__doc__
    # the since-creation ones are exactly the [stop] keys of a configuration, the others are
    # refused there with the name of their total
    assert config._SCHEMA["stop"] == set(driver.names("creation"))
    assert set(driver.names("call")) == {"duration", "collisions", "events"}
    assert {n: driver.twin(n) for n in driver.names("call")} == {
        "duration": "until", "collisions": "total_collisions", "events": "total_events"}
    for name in driver.names("call"):
        with pytest.raises(config.ConfigError, match=driver.twin(name)):
            config.loads(f"[discs]\nn = 5\nradius = 0.01\n[stop]\n{name} = 5\n")


def test_every_stop_reason_of_the_library_has_a_name():
    constants = {getattr(lib, k) for k in dir(lib) if k.startswith("EDMD_STOP_")}
    assert constants == set(driver.REASONS)
    assert set(driver.QUANTITIES) <= set(driver.REASONS.values())


def test_no_criterion_names_them_all_and_bad_values_name_themselves():
    with pytest.raises(errors.NoStopError) as err:
        driver.Stop()
    for name in driver.names():
        assert f"{name}=" in str(err.value)
    with pytest.raises(ValueError, match="duration must be a non-negative finite time"):
        driver.Stop(duration=-1.0)
    with pytest.raises(ValueError, match="total_events must be a non-negative integer"):
        driver.Stop(total_events=-3)
    with pytest.raises(ValueError, match="mean_collisions must be a number"):
        driver.Stop(mean_collisions="many")
    s = driver.Stop(collisions=5.0, until=2)  # an integral float is a count; a time a float
    assert s.collisions == 5 and type(s.collisions) is int and type(s.until) is float
    assert str(s) == "until=2.0 (total), collisions=5 (from the call)"


def test_limits_fold_each_criterion_into_one_absolute_target_the_earlier_winning():
    g = _gas()
    g.run(collisions=120)
    st = g._counters()
    lim = driver.Stop(collisions=50, total_collisions=150, duration=0.5, until=10.0,
                      events=10).limits(st, len(g))
    assert lim.targets["collisions"] == 150  # 120 + 50 is later than the total 150
    assert lim.left("collisions", st) == 30
    assert lim.targets["until"] == g.time + 0.5  # the span ends before the end time
    assert lim.targets["events"] == g.n_events + 10
    assert lim.left("dissipated", st) is None
    c = lim.to_c(st)
    assert (c.use_collisions, c.collisions, c.use_until, c.until) == (1, 30, 1, g.time + 0.5)
    assert (c.use_events, c.events, c.use_mean_collisions, c.use_dissipated) == (1, 10, 0, 0)
    chunk = lim.to_c(st, until=g.time + 0.1, events=4)  # a chunk ends earlier still
    assert (chunk.until, chunk.events, chunk.collisions) == (g.time + 0.1, 4, 30)
    # a total already passed is nothing left, not a negative count
    past = driver.Stop(total_collisions=100).limits(st, len(g))
    assert past.to_c(st).collisions == 0 and past.reached(st) == "collisions"
    assert g.run(total_collisions=100).n_events == 0


def test_progress_is_the_largest_fraction_done():
    g = _gas()
    st0 = g._counters()
    lim = driver.Stop(until=1.0, events=10**9).limits(st0, len(g))
    g.run(until=0.25)
    assert lim.fraction(st0, g._counters()) == pytest.approx(0.25)
    assert driver.Stop(total_events=0).limits(st0, len(g)).fraction(st0, st0) == 0.0


def test_chunks_split_a_sampled_run_without_changing_it():
    a, b = _gas(), _gas()
    seen_a, seen_b = [], []
    ra = a.run(collisions=5000, sample_every=0.02,
               on_sample=lambda g: seen_a.append((g.time, g.state_hash())))

    class Tiny:
        calls = 0

        def size(self):
            return 97

        def after(self, gas, n_events, seconds):
            assert 0 <= n_events <= 97
            Tiny.calls += 1

        def between(self, gas):
            pass

    rb = driver.drive(b, driver.Stop(collisions=5000), 0.02,
                      lambda g: seen_b.append((g.time, g.state_hash())), Tiny())
    assert seen_a == seen_b and len(seen_a) > 5
    assert a.state_hash() == b.state_hash() and ra.reason == rb.reason == "collisions"
    assert rb.n_collisions == 5000 and Tiny.calls > rb.n_events // 97
    s = progress.run(_gas(), total_events=3000, chunked=True, chunk_seconds=1e-6)
    assert s.reason == "events" and s.n_events == 3000


def test_one_sample_time_rule_for_what_a_resumed_run_keeps(tmp_path):
    # far from time 0 a fixed relative tolerance let a frame written after the checkpoint
    # survive (1e6 * 1e-12 = 1e-6 > the 2e-7 below) and be written twice on resume
    t_max = 1.0e6
    later = t_max + 2e-7
    assert later <= t_max * (1 + 1e-12)
    assert not driver.at_or_before(later, t_max)
    log = tmp_path / "thermo.csv"
    log.write_text(f"time,kT\n0.0,1\n{t_max!r},1\n{later!r},1\n")
    assert pyedmd.io.truncate_log(log, t_max) == 2
    assert log.read_text().splitlines()[-1] == f"{t_max!r},1"
    # a sample time and an end time within round-off of it are the same sample
    dt = 0.1
    k3 = float(3 * Fraction(dt))  # 3 * dt rounded once
    assert k3 != 0.3 and driver.sample_index(k3, dt) == driver.sample_index(0.3, dt) == 3
    assert driver.at_or_before(k3, 0.3, dt) and driver.at_or_before(0.3, k3, dt)
    assert not driver.at_or_before(0.4, 0.3, dt)
    assert not driver.at_or_before(math.nan, 0.3, dt)


def test_sample_clock_lists_the_times_a_run_samples():
    g = _gas(n=50)
    seen = []
    g.run(until=0.75, sample_every=0.125, on_sample=lambda s: seen.append(s.time))
    assert list(driver.SampleClock(0.0, 0.125, 0.75).times()) == seen == [
        0.125 * k for k in range(1, 7)]
    assert list(driver.SampleClock(0.75, 0.125, 1.0).times()) == [0.875, 1.0]
