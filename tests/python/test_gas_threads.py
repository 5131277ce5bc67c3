"""One gas, several threads: while a run is in progress, calls from other threads are refused
with RuntimeError (never a torn state or a crash); at other times they take turns."""

import json
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import pyedmd
from gas_hammer import run_beside

HERE = os.path.dirname(os.path.abspath(__file__))
# names that need no guard: pure Python, or meant for other threads (interrupt)
UNGUARDED = {"n", "__len__", "interrupt", "sample"}


def periodic_gas(n=1500, phi=0.4):
    r = pyedmd.packing_radius(n, phi, walls=(False, False, False, False))
    pos = pyedmd.random_positions(n, r, seed=11, periodic=True)
    vel = pyedmd.maxwell_velocities(n, 1.0, seed=12)
    return pyedmd.Gas(pos, vel, r, periodic=True)


@pytest.mark.parametrize("mode", ["main", "worker", "sampled"])
def test_every_method_while_another_thread_runs_the_gas(mode):
    """gas_hammer.py calls every public method and property of Gas in a loop while another
    thread runs the same gas (in a child process: a crash must fail this test, not end the
    session). Before the guard, copies and snapshots came out torn within a second (energy
    off, positions outside the box, 'cell contents inconsistent') and the process could
    segfault."""
    env = dict(os.environ)
    package_root = os.path.dirname(os.path.dirname(os.path.abspath(pyedmd.__file__)))
    env["PYTHONPATH"] = os.pathsep.join([package_root, HERE, env.get("PYTHONPATH", "")])
    proc = subprocess.run([sys.executable, os.path.join(HERE, "gas_hammer.py"), mode, "2.5"],
                          capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, f"status {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["failures"] == []
    worked, refused = out["worked"], out["refused"]
    # both outcomes were seen: calls overlapped runs, and went through between them
    assert sum(refused.values()) > 100 and sum(worked.values()) > 100
    assert out["ran"]["runs"] > 5
    if mode == "sampled":
        assert out["ran"]["samples"] > 10  # on_sample used the gas in the running thread
    assert all(refused[name] == 0 for name in UNGUARDED)
    guarded = [name for name in refused if name not in UNGUARDED]
    assert sum(refused[name] > 0 for name in guarded) > len(guarded) // 2


def test_a_call_during_a_run_is_refused_and_works_after_it():
    gas = periodic_gas()
    started = threading.Event()
    result = {}

    def long_run():
        started.set()
        result["r"] = gas.run(collisions=10**9)

    th = threading.Thread(target=long_run)
    th.start()
    started.wait()
    try:
        _wait_until_running(gas)
        for call in (lambda: gas.positions, gas.copy, gas.to_bytes, gas.stats,
                     lambda: setattr(gas, "tc", 0.0), lambda: repr(gas)):
            with pytest.raises(RuntimeError, match="already running in another thread"):
                call()
        assert len(gas) == gas.n == 1500  # pure Python: no need to refuse
    finally:
        gas.interrupt()
        th.join()
    assert result["r"].reason == "interrupted"
    assert np.all(np.isfinite(gas.positions)) and gas.copy().state_hash() == gas.state_hash()


def _wait_until_running(gas, deadline=10.0):
    end = time.time() + deadline
    while time.time() < end:
        try:
            gas.time
        except RuntimeError:
            return
        time.sleep(0.0002)
    raise AssertionError("the run never began")


@pytest.mark.parametrize("runner", ["worker", "main"])
def test_interrupt_stops_a_run_as_soon_as_it_is_seen_running(runner):
    """edmd_run clears the request when it starts: an interrupt() that came after run() began
    but before the library did was lost, and the run went on for its 10^9 collisions."""
    gas = periodic_gas(n=400)
    for _ in range(15):
        result = {}

        def run():
            result["r"] = gas.run(collisions=10**9)

        def stop():
            _wait_until_running(gas)
            gas.interrupt()

        th = run_beside(stop, run) if runner == "worker" else run_beside(run, stop)
        th.join(timeout=20)
        try:
            assert not th.is_alive() and result["r"].reason == "interrupted"
        finally:
            while th.is_alive():  # never leave a runaway run behind
                gas.interrupt()
                th.join(timeout=0.1)


def test_calls_from_several_threads_take_turns_when_nothing_runs():
    gas = periodic_gas(n=600)
    gas.run(collisions=2000)
    h = gas.state_hash()
    snap = gas.to_bytes()
    errors = []

    def reader():
        try:
            for _ in range(40):
                assert gas.copy().state_hash() == h
                assert gas.to_bytes() == snap
                gas.tc = 0.0
        except BaseException as exc:  # noqa: BLE001
            errors.append(exc)

    threads = [threading.Thread(target=reader) for _ in range(3)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert errors == []


def test_the_running_thread_may_use_the_gas_in_on_sample_but_not_run_it():
    gas = periodic_gas(n=300)
    seen = []

    def on_sample(g):
        seen.append((g.time, g.copy().state_hash(), g.stats().n_events))
        g.restitution = 1.0
        with pytest.raises(RuntimeError, match="already running"):
            g.run(events=1)

    r = gas.run(until=0.05, sample_every=0.01, on_sample=on_sample)
    assert r.n_samples == len(seen) == 5
