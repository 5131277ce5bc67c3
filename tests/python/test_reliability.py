"""Reliability: absurd and bad input, failed runs, determinism across processes and
interfaces, threads, checkpoint and restart, damaged snapshots, long-time precision and
inelastic collapse.

Everything here goes through the public Python API, except the absurd-size checks, which call
the C functions through cffi (``pyedmd._ffi.lib``) the way a C caller would; those run in a
child process with a limited address space, so that even a library that forgot a check could
not take the test run down with it (the child would crash, and the test fail).
"""

import concurrent.futures
import os
import pickle
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import pyedmd
from pyedmd import errors
from pyedmd._ffi import lib

from edmd_helpers import fnv1a

# ----------------------------------------------------------------------------------- helpers

_HEADER = 32  # "EDMDSNAP" | u32 version | u32 byte-order mark | u64 payload size | u64 checksum


def periodic_gas(n=400, phi=0.3, seed=7, kT=1.0, **kw):
    """n discs at packing fraction phi in a periodic unit box, from the library's generators."""
    r = pyedmd.packing_radius(n, phi, walls=(False, False, False, False))
    if phi > 0.5:
        pos = pyedmd.lattice_positions(n, r, periodic=True)
    else:
        pos = pyedmd.random_positions(n, r, seed=seed, periodic=True)
    vel = pyedmd.maxwell_velocities(n, kT, seed=seed + 1)
    return pyedmd.Gas(pos, vel, r, periodic=True, **kw)


def walled_gas(n=200, phi=0.3, seed=5, **kw):
    r = pyedmd.packing_radius(n, phi)
    pos = pyedmd.random_positions(n, r, seed=seed)
    vel = pyedmd.isotropic_velocities(n, 1.0, seed=seed + 1)
    return pyedmd.Gas(pos, vel, r, **kw)


def dense_bed(n=100, phi=0.7, xi=0.1, tc=0.0, seed=3):
    """A dense bed of discs in a closed box (triangular lattice, Maxwell velocities), disc-disc
    and wall restitution xi."""
    r = pyedmd.packing_radius(n, phi)
    pos = pyedmd.lattice_positions(n, r)
    vel = pyedmd.maxwell_velocities(n, 1.0, seed=seed)
    return pyedmd.Gas(pos, vel, r, restitution=xi, wall_restitution=xi, tc=tc)


def child_env():
    """Environment for a child Python that imports this very pyedmd and libedmd."""
    env = dict(os.environ)
    env["EDMD_LIBRARY"] = pyedmd.library_path
    env["EDMD_HEADER"] = pyedmd._ffi.header_path
    package_root = os.path.dirname(os.path.dirname(os.path.abspath(pyedmd.__file__)))
    here = os.path.dirname(os.path.abspath(__file__))
    env["PYTHONPATH"] = os.pathsep.join(
        [package_root, here] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    )
    return env


def run_child(code, timeout=300, **env_extra):
    env = child_env()
    env.update(env_extra)
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )
    assert proc.returncode == 0, (
        f"child failed with status {proc.returncode}\nstdout:\n{proc.stdout}\n"
        f"stderr:\n{proc.stderr}"
    )
    return proc.stdout


# ---------------------------------------------------------------------------- absurd sizes

# The child limits its address space to what it has plus 256 MiB: any allocation for 10^12
# discs fails for certain, whatever the machine's overcommit policy.
_LIMIT_AS = """
    import resource
    def limit_address_space(extra=256 << 20):
        with open("/proc/self/status") as f:
            vm = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmSize:"))
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        resource.setrlimit(resource.RLIMIT_AS, (vm + extra, hard))
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs /proc and RLIMIT_AS")
def test_absurd_n_through_the_c_api_is_a_clean_allocation_error():
    """N = 10^12 (and 2^64 - 1) given to edmd_create / edmd_place_random with a one-disc
    buffer: the library checks N against its limit (int32 indices) before it allocates or
    reads an array, so it must return EDMD_ENOMEM with a message naming N, never touch the
    buffer, and leave *out NULL."""
    out = run_child(
        _LIMIT_AS
        + """
    from pyedmd._ffi import ffi, lib
    from pyedmd import errors
    limit_address_space()
    pos = ffi.new("double[2]", [0.5, 0.5])
    for n in (10**12, 2**31, 2**64 - 1):
        d = ffi.new("edmd_def *")
        d[0] = lib.edmd_default_def()
        d.n = n
        d.positions = pos
        d.radius = 1e-9
        out = ffi.new("edmd_sim **", ffi.cast("edmd_sim *", 1))
        msg = ffi.new("char[512]")
        code = lib.edmd_create(d, out, msg, 512)
        text = ffi.string(msg).decode()
        assert code == lib.EDMD_ENOMEM, (n, code, text)
        assert out[0] == ffi.NULL
        assert str(n) in text, text
        try:
            errors.check(code, msg)
        except errors.OutOfMemoryError as e:
            assert isinstance(e, MemoryError) and e.name == "EDMD_ENOMEM"
        region = ffi.new("double[4]", [0, 1, 0, 1])
        code = lib.edmd_place_random(n, ffi.NULL, 1e-9, region, 0, 1, pos, msg, 512)
        assert code == lib.EDMD_ENOMEM, (n, code)
        assert list(pos) == [0.5, 0.5]
    print("ok")
    """
    )
    assert out.strip() == "ok"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs /proc and RLIMIT_AS")
def test_allocation_failure_in_create_raises_out_of_memory_and_recovers():
    """A real allocation failure inside edmd_create (2 * 10^6 discs with 64 MiB of address
    space left) raises pyedmd.errors.OutOfMemoryError, a MemoryError, with the library's
    message; the process is fine afterwards and a small gas still works."""
    out = run_child(
        _LIMIT_AS
        + """
    import resource
    import pyedmd
    from pyedmd import errors
    n = 2_000_000
    r = pyedmd.packing_radius(n, 0.3)
    pos = pyedmd.lattice_positions(n, r)
    limit_address_space(64 << 20)
    try:
        pyedmd.Gas(pos, None, r)
    except errors.OutOfMemoryError as e:
        assert isinstance(e, MemoryError) and e.code == pyedmd._ffi.lib.EDMD_ENOMEM
        assert "memory" in str(e), str(e)
    else:
        raise AssertionError("Gas of 2e6 discs in 64 MiB was created")
    resource.setrlimit(resource.RLIMIT_AS, (resource.RLIM_INFINITY, resource.RLIM_INFINITY))
    del pos
    g = pyedmd.Gas([[0.3, 0.5], [0.7, 0.5]], [[1, 0], [-1, 0]], 0.1)
    assert g.run(collisions=1).reason == "collisions"
    print("ok")
    """
    )
    assert out.strip() == "ok"


def test_absurd_n_through_python_is_a_memory_error():
    """Through the Python API N = 10^12 can only be asked for with arrays that do not hold the
    data (a broadcast view) or by the generators: both raise MemoryError (numpy's, when the
    array is made) before anything reaches C; the packing radius, which allocates nothing,
    is computed."""
    huge = np.broadcast_to(np.array([0.5, 0.5]), (10**12, 2))
    with pytest.raises(MemoryError):
        pyedmd.Gas(huge, None, 1e-9)
    with pytest.raises(MemoryError):
        pyedmd.random_positions(10**12, 1e-9)
    with pytest.raises(MemoryError):
        pyedmd.maxwell_velocities(10**12, 1.0, seed=1)
    with pytest.raises((MemoryError, ValueError)):
        pyedmd.lattice_positions(2**64, 1e-12)
    r = pyedmd.packing_radius(10**12, 0.5)
    assert 0 < r < 1e-6


# ------------------------------------------------------------------------ non-finite box


@pytest.mark.parametrize(
    "box", [(np.inf, 1.0), (1.0, np.inf), (np.nan, 1.0), (1.0, -np.inf), (np.nan, np.nan)]
)
def test_non_finite_box_is_rejected_with_its_side_named(box):
    with pytest.raises(errors.NonFiniteError) as info:
        pyedmd.Gas([[0.5, 0.5]], None, 0.1, box=box)
    side = "Lx" if not np.isfinite(box[0]) else "Ly"
    assert side in str(info.value) and "finite" in str(info.value)
    assert info.value.code == lib.EDMD_ENONFINITE


@pytest.mark.parametrize("box", [(0.0, 1.0), (-1.0, 1.0), (1.0, -0.0), (0.15, 1.0)])
def test_degenerate_box_is_a_box_error(box):
    with pytest.raises(errors.BoxError) as info:
        pyedmd.Gas([[0.075, 0.5]], None, 0.1, box=box)
    assert info.value.message


def test_random_placement_in_extreme_regions_returns():
    """Finite but extreme regions and radii give a placement or a clean error, in bounded
    time (a child process, so that a hang fails this test instead of stalling the run)."""
    try:
        out = run_child(
            """
            import pyedmd
            from pyedmd import errors
            for n, r, region in ((1, 1e-10, (0, 1e300, 0, 1)), (53, 0.5, (0, 18, 10, 6e247)),
                                 (3, 1e-300, (0, 1, 0, 1))):
                try:
                    pos = pyedmd.random_positions(n, r, region=region, seed=1)
                    assert pos.shape == (n, 2)
                except errors.EdmdError as e:
                    assert not isinstance(e, errors.OutOfMemoryError), e
            print("ok")
            """,
            timeout=10,
        )
    except subprocess.TimeoutExpired:
        pytest.fail("edmd_place_random did not return within 10 s")
    assert out.strip() == "ok"


def test_non_finite_region_in_the_generators():
    for region in ((0, np.inf, 0, 1), (0, 1, np.nan, 1)):
        with pytest.raises(errors.NonFiniteError):
            pyedmd.random_positions(3, 0.01, region=region, seed=1)
        with pytest.raises(errors.NonFiniteError):
            pyedmd.lattice_positions(3, 0.01, region=region)


# --------------------------------------------------------------- contradictory stop criteria


@pytest.mark.parametrize(
    "kw, needle",
    [
        ({"until": -1.0}, "until"),
        ({"until": float("nan")}, "until"),
        ({"until": float("inf")}, "never"),
        ({"mean_collisions": -1.0}, "mean_collisions"),
        ({"mean_collisions": float("nan")}, "mean_collisions"),
        ({"mean_collisions": float("inf")}, "mean_collisions"),
        ({"dissipated": 1.5}, "dissipated"),
        ({"dissipated": -0.1}, "dissipated"),
        ({"dissipated": float("nan")}, "dissipated"),
        ({"dissipated": 0.5}, "elastic"),  # an elastic gas never dissipates
        ({"until": -1.0, "collisions": 10}, "until"),  # one bad criterion spoils the set
    ],
)
def test_contradictory_stop_criteria_raise_and_leave_the_gas_untouched(kw, needle):
    gas = walled_gas(n=50)
    gas.run(collisions=100)
    before = gas.state_hash()
    with pytest.raises(errors.StopCriterionError) as info:
        gas.run(**kw)
    assert needle in str(info.value)
    assert isinstance(info.value, ValueError) and info.value.code == lib.EDMD_ESTOP
    assert gas.state_hash() == before
    assert gas.run(collisions=10).reason == "collisions"  # and it still runs


def test_dissipating_everything_needs_a_restitution_of_zero():
    gas = walled_gas(n=50, restitution=0.5, wall_restitution=0.5)
    with pytest.raises(errors.StopCriterionError, match="never reached"):
        gas.run(dissipated=1.0)
    assert gas.run(dissipated=0.5).reason == "dissipated"


def test_no_stop_criterion_and_bad_counts():
    gas = walled_gas(n=20)
    with pytest.raises(errors.NoStopError):
        gas.run()
    with pytest.raises(errors.NoStopError):
        gas.run(sample_every=0.1, on_sample=lambda g: None)
    for kw in ({"collisions": -1}, {"events": 2**64}, {"events": 1.5}, {"until": "soon"}):
        with pytest.raises(ValueError, match=next(iter(kw))):
            gas.run(**kw)
    assert gas.time == 0.0


def test_criteria_already_met_stop_at_once():
    gas = walled_gas(n=20)
    h = gas.state_hash()
    for kw, reason in (
        ({"events": 0}, "events"),
        ({"collisions": 0}, "collisions"),
        ({"mean_collisions": 0.0}, "mean_collisions"),
    ):
        res = gas.run(**kw)
        assert res.reason == reason and res.n_events == 0
    assert gas.state_hash() == h


# ------------------------------------------------------------------ a run after a failed one


def test_a_run_after_a_rejected_run_works():
    gas = walled_gas(n=50)
    with pytest.raises(errors.StopCriterionError):
        gas.run(until=-5.0)
    assert gas.run(until=0.5).reason == "until" and gas.time == 0.5


def test_a_collapsed_dense_bed_stays_valid_and_runs_on_once_tc_is_set():
    gas = dense_bed(tc=0.0)
    with pytest.raises(errors.CollapseError):
        gas.run(dissipated=0.999, events=20_000_000)
    state = gas.state_hash()
    # the handle is valid at its last good event: everything reads, and a copy, a snapshot
    # and the original agree
    assert np.all(np.isfinite(gas.positions)) and np.all(np.isfinite(gas.velocities))
    assert gas.max_overlap < 1e-9
    twin = gas.copy()
    back = pyedmd.Gas.from_bytes(gas.to_bytes())
    assert twin.state_hash() == back.state_hash() == state
    # running again without t_c collapses again (or at least never hangs) ...
    probe = gas.copy()
    with pytest.raises(errors.CollapseError):
        probe.run(dissipated=0.999, events=20_000_000)
    # ... and with t_c > 0 the same run completes, in each of the three copies alike
    tc = 1e-3 * _mean_free_time(dense_bed(xi=1.0))
    results = []
    for g in (gas, twin, back):
        g.tc = tc
        results.append((g.run(dissipated=0.999, events=20_000_000).reason, g.state_hash()))
    assert results[0][0] == "dissipated"
    assert results[0] == results[1] == results[2]


# ----------------------------------------------------------------- dtypes, shapes, layouts


def _base_arrays(n=12, seed=4):
    r = 0.03
    pos = pyedmd.random_positions(n, r, seed=seed)
    vel = pyedmd.maxwell_velocities(n, 1.0, seed=seed + 1)
    return pos, vel, r


def _hash_after(pos, vel, r, **kw):
    g = pyedmd.Gas(pos, vel, r, **kw)
    g.run(collisions=200)
    return g.state_hash()


def test_equivalent_array_layouts_give_identical_gases():
    """Fortran order, strided views, reversed (negative strides) views, big-endian and
    read-only arrays, lists: each is the same input as the plain C-contiguous float64 array,
    so the trajectory is bitwise the same."""
    pos, vel, r = _base_arrays()
    ref = _hash_after(pos, vel, r)
    wide = np.zeros((pos.shape[0], 6))
    wide[:, ::3] = pos  # columns 0 and 3: a non-contiguous (N, 2) view
    fortran = np.asfortranarray(pos)
    ro = pos.copy()
    ro.setflags(write=False)
    variants = {
        "fortran": (fortran, np.asfortranarray(vel)),
        "strided": (wide[:, ::3], vel),
        "big-endian": (pos.astype(">f8"), vel.astype(">f8")),
        "read-only": (ro, vel),
        "lists": (pos.tolist(), vel.tolist()),
        "longdouble": (pos.astype(np.longdouble), vel),
    }
    assert not variants["strided"][0].flags.c_contiguous
    for name, (p, v) in variants.items():
        assert _hash_after(p, v, r) == ref, name
    # reversed order: the same discs numbered backwards; positions come back in that order
    rev = pos[::-1]
    assert rev.strides[0] < 0
    g = pyedmd.Gas(rev, vel[::-1], r)
    np.testing.assert_array_equal(g.positions, pos[::-1])
    np.testing.assert_array_equal(g.velocities, vel[::-1])


def test_arrays_are_copied_at_creation():
    pos, vel, r = _base_arrays()
    p, v = pos.copy(), vel.copy()
    g = pyedmd.Gas(p, v, r)
    h = g.state_hash()
    p[:] = np.nan
    v[:] = np.inf
    assert g.state_hash() == h and np.all(np.isfinite(g.positions))


def test_integer_and_float32_arrays_are_converted():
    pos = np.array([[2, 2], [5, 5], [8, 8]])
    g = pyedmd.Gas(pos, np.array([[1, 0], [0, 1], [-1, -1]]), 1, box=(10, 10))
    assert g.positions.dtype == np.float64
    np.testing.assert_array_equal(g.positions, pos)
    f32 = np.array([[0.25, 0.5], [0.75, 0.5]], dtype=np.float32)
    g = pyedmd.Gas(f32, None, np.float32(0.1))
    np.testing.assert_array_equal(g.positions, f32.astype(np.float64))


@pytest.mark.parametrize(
    "kw, needle",
    [
        ({"positions": np.zeros((3, 3))}, "positions"),
        ({"positions": np.zeros(6)}, "positions"),
        ({"positions": np.zeros((3, 2, 1))}, "positions"),
        ({"positions": [["a", "b"]] * 3}, "positions"),
        ({"velocities": np.zeros((2, 2))}, "velocities"),
        ({"velocities": np.zeros((3, 3))}, "velocities"),
        ({"radii": np.full(2, 0.05)}, "radii"),
        ({"radii": np.full((3, 1), 0.05)}, "radii"),
        ({"masses": np.ones(4)}, "masses"),
        ({"masses": "heavy"}, "masses"),
        ({"species": [1.5, 0, 0]}, "species"),
        ({"species": [2**40, 0, 0]}, "species"),
        ({"species": ["a", "b", "c"]}, "species"),
        ({"species": [0, 1]}, "species"),
        ({"box": (1.0, 1.0, 1.0)}, "box"),
        ({"periodic": (True, False, True)}, "periodic"),
        ({"periodic": "xy"}, "periodic"),
        ({"restitution": "elastic"}, "restitution"),
    ],
)
def test_wrong_shapes_and_types_raise_value_errors_naming_the_argument(kw, needle):
    args = {
        "positions": [[0.2, 0.2], [0.5, 0.5], [0.8, 0.8]],
        "velocities": None,
        "radii": 0.05,
    }
    args.update(kw)
    with pytest.raises(ValueError) as info:
        pyedmd.Gas(**args)
    assert needle in str(info.value)


def test_no_discs():
    with pytest.raises(errors.NoDiscsError):
        pyedmd.Gas(np.zeros((0, 2)), None, 0.1)


def test_complex_arrays_are_rejected():
    pos = np.array([[0.25, 0.5], [0.75, 0.5]]) + 0.1j
    with pytest.raises(ValueError, match="positions"):
        pyedmd.Gas(pos, None, 0.1)


def test_none_parameter_names_the_argument():
    with pytest.raises((TypeError, ValueError), match="restitution"):
        pyedmd.Gas([[0.5, 0.5]], None, 0.1, restitution=None)


# ------------------------------------------------------------------------------ determinism

_DETERMINISM_SCRIPT = """
    import pyedmd

    def main():
        r = pyedmd.packing_radius(300, 0.4)
        pos = pyedmd.random_positions(300, r, seed=11)
        vel = pyedmd.maxwell_velocities(300, 1.0, seed=12)
        g = pyedmd.Gas(pos, vel, r, periodic=(True, False), restitution=0.8,
                       wall_restitution=0.9, wall_tangential=0.7, tc=1e-4)
        g.run(collisions=20000)
        g.run(until=g.time + 0.05)
        return f"{g.state_hash()} {g.time!r} {g.n_collisions}"
"""


def test_same_inputs_and_seed_are_bitwise_identical_across_processes():
    namespace = {}
    exec(textwrap.dedent(_DETERMINISM_SCRIPT), namespace)
    mine = namespace["main"]()
    outs = {
        run_child(_DETERMINISM_SCRIPT + "\n    print(main())", PYTHONHASHSEED=str(seed)).strip()
        for seed in (0, 1, 2)
    }
    assert outs == {mine}


def _example_binary():
    env = os.environ.get("EDMD_EXAMPLE_GAS")
    if env:
        return env
    libdir = os.path.dirname(os.path.abspath(pyedmd.library_path))
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    for cand in (
        os.path.join(libdir, "..", "examples", "edmd_example_gas"),
        os.path.join(os.path.dirname(libdir), "build", "examples", "edmd_example_gas"),
        # the build of scripts/run-tests.sh, when pyedmd is the installed package
        os.path.join(repo, "build", "release", "examples", "edmd_example_gas"),
    ):
        if os.path.isfile(cand) and os.access(cand, os.X_OK):
            return os.path.normpath(cand)
    return None


def test_c_example_and_python_give_the_same_trajectory():
    """examples/gas.c (C interface) and the same recipe in Python (packing radius 0.3 with
    four walls, random placement with `seed`, isotropic speed 1 with seed + 1, run to a mean
    number of collisions) end in the same state hash. Needs the example program next to the
    library's build (or EDMD_EXAMPLE_GAS)."""
    exe = _example_binary()
    if exe is None:
        pytest.skip("the C example edmd_example_gas was not found (set EDMD_EXAMPLE_GAS)")
    n, seed, mean = 500, 9, 12.0
    proc = subprocess.run([exe, str(n), str(seed), str(mean)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    line = next(line for line in proc.stdout.splitlines() if line.startswith("state hash"))
    c_hash = int(line.split()[-1], 16)
    r = pyedmd.packing_radius(n, 0.3)
    g = pyedmd.Gas(
        pyedmd.random_positions(n, r, seed=seed),
        pyedmd.isotropic_velocities(n, 1.0, seed=seed + 1),
        r,
    )
    g.run(mean_collisions=mean)
    assert g.state_hash() == c_hash


def test_copies_and_reruns_are_bitwise_identical():
    a = periodic_gas(n=500, restitution=0.9, tc=1e-4)
    b = periodic_gas(n=500, restitution=0.9, tc=1e-4)
    c = a.copy()
    for g in (a, b, c):
        g.run(collisions=30_000)
    assert a.state_hash() == b.state_hash() == c.state_hash()
    np.testing.assert_array_equal(a.positions, b.positions)


# ---------------------------------------------------------------------------------- threads


def _thread_job(k):
    g = periodic_gas(n=1500, phi=0.35 + 0.05 * (k % 3), seed=100 + k,
                     restitution=1.0 if k % 2 else 0.95, tc=0.0 if k % 2 else 1e-4)
    g.run(collisions=300_000)
    return g.state_hash(), g.n_collisions, g.time


def test_gases_in_threads_match_serial_runs():
    jobs = 6
    t0 = time.perf_counter()
    serial = [_thread_job(k) for k in range(jobs)]
    t_serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(max_workers=3) as pool:
        threaded = list(pool.map(_thread_job, range(jobs)))
    t_threaded = time.perf_counter() - t0
    assert threaded == serial
    # for the record (not asserted): the speed-up the released GIL allows on this machine
    print(f"\n{jobs} gases: serial {t_serial:.2f} s, 3 threads {t_threaded:.2f} s "
          f"({os.cpu_count()} CPUs)")


def test_the_gil_is_released_during_a_run():
    """Iterations of the main thread's Python loop that happen strictly inside the time a
    worker thread spends in gas.run(): with the GIL held by the C call there would be none."""
    gas = periodic_gas(n=4000, phi=0.4)
    span = {}

    def work():
        span["start"] = time.perf_counter()
        gas.run(collisions=1_500_000)
        span["end"] = time.perf_counter()

    th = threading.Thread(target=work)
    th.start()
    ticks = []
    while th.is_alive():
        ticks.append(time.perf_counter())
        sum(range(200))
    th.join()
    margin = 0.02
    inside = [t for t in ticks if span["start"] + margin < t < span["end"] - margin]
    assert span["end"] - span["start"] > 4 * margin, "run too short to judge"
    assert len(inside) > 100
    print(f"\n{len(inside)} main-thread iterations while the worker was in gas.run() "
          f"({span['end'] - span['start']:.2f} s)")


def test_one_gas_cannot_run_in_two_threads_at_once():
    gas = periodic_gas(n=4000, phi=0.4)
    started = threading.Event()
    result = {}

    def long_run():
        started.set()
        result["r"] = gas.run(collisions=2_000_000)

    th = threading.Thread(target=long_run)
    th.start()
    started.wait()
    time.sleep(0.05)
    try:
        if th.is_alive():
            with pytest.raises(RuntimeError, match="already running"):
                gas.run(collisions=10)
    finally:
        gas.interrupt()
        th.join()
    assert result["r"].reason in ("interrupted", "collisions")


# ----------------------------------------------------------------------- checkpoint, restart


@pytest.mark.parametrize(
    "make",
    [
        lambda: periodic_gas(n=300, restitution=0.9, tc=1e-4),
        lambda: walled_gas(n=300, restitution=0.8, wall_restitution=0.7, wall_tangential=0.5),
        lambda: periodic_gas(n=8192, phi=0.3),  # N >= 8192: discs are renumbered by cell
    ],
    ids=["periodic-inelastic", "walls-rough", "reordered"],
)
@pytest.mark.parametrize("how", ["bytes", "file", "pickle", "copy"])
def test_restart_mid_run_continues_bitwise(make, how, tmp_path):
    """Run A straight through; run B, checkpoint it mid-run, restore, continue: same state,
    bit for bit, after a collision-count leg, an until leg and an events leg."""
    a, b = make(), make()
    legs = [
        {"collisions": 40_000},
        {"until": None},  # filled in: some time ahead
        {"events": 50_000},
    ]
    a.run(collisions=20_000)
    b.run(collisions=20_000)
    if how == "bytes":
        b = pyedmd.Gas.from_bytes(b.to_bytes())
    elif how == "file":
        path = tmp_path / "mid.edmd"
        b.save(path)
        del b
        b = pyedmd.Gas.load(path)
    elif how == "pickle":
        b = pickle.loads(pickle.dumps(b))
    else:
        b = b.copy()
    assert a.state_hash() == b.state_hash()
    for leg in legs:
        if "until" in leg:
            leg = {"until": a.time + 0.37}
        ra, rb = a.run(**leg), b.run(**leg)
        assert (ra.reason, ra.n_collisions, ra.n_events) == (rb.reason, rb.n_collisions,
                                                             rb.n_events)
        assert a.state_hash() == b.state_hash()
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.collision_counts, b.collision_counts)
    assert a.stats().dissipated_energy == b.stats().dissipated_energy
    assert a.stats().virial == b.stats().virial


def test_restart_across_processes_and_past_a_rebase(tmp_path):
    """Checkpoint here, continue in another process far past the point where internal times
    are rebased (> 1024 mean free times), compare with the uninterrupted run here."""
    path = tmp_path / "ckpt.edmd"
    a = periodic_gas(n=60, phi=0.3, seed=21)
    a.run(collisions=5_000)
    a.save(path)
    a.run(collisions=200_000)
    a.run(until=a.time * 1.5)
    out = run_child(
        f"""
        import pyedmd
        g = pyedmd.Gas.load({str(path)!r})
        g.run(collisions=200_000)
        g.run(until=g.time * 1.5)
        print(g.state_hash(), repr(g.time))
        """
    )
    assert out.split() == [str(a.state_hash()), repr(a.time)]
    assert a.time > 1024 * _mean_free_time(a)


def test_snapshot_of_a_collapsed_gas_restarts_with_tc():
    gas = dense_bed()
    with pytest.raises(errors.CollapseError):
        gas.run(dissipated=0.999, events=20_000_000)
    back = pyedmd.Gas.from_bytes(gas.to_bytes())
    for g in (gas, back):
        g.tc = 1e-3 * _mean_free_time(dense_bed(xi=1.0))
        g.run(dissipated=0.99, events=20_000_000)
    assert gas.state_hash() == back.state_hash()


def test_snapshot_of_a_long_thin_box_round_trips():
    gas = pyedmd.Gas([[0.5, 0.5]], [[1.0, 0.3]], 0.01, box=(1e4, 1.0))
    back = pyedmd.Gas.from_bytes(gas.to_bytes())
    assert back.state_hash() == gas.state_hash()


# ------------------------------------------------------------------------ damaged snapshots


@pytest.fixture(scope="module")
def snapshot():
    g = walled_gas(n=4, phi=0.2, restitution=0.9)
    g.run(collisions=20)
    return g.to_bytes()


def test_every_truncation_is_a_corrupt_snapshot(snapshot):
    for size in range(len(snapshot)):
        with pytest.raises(errors.CorruptSnapshotError) as info:
            pyedmd.Gas.from_bytes(snapshot[:size])
        assert info.value.message and info.value.code == lib.EDMD_ECORRUPT


def test_every_flipped_byte_is_detected(snapshot):
    """A change of any one byte (here: of its lowest or highest bit) gives a SnapshotError:
    the header fields are checked and FNV-1a changes with every byte of the payload."""
    for at in range(len(snapshot)):
        for bit in (0x01, 0x80):
            damaged = bytearray(snapshot)
            damaged[at] ^= bit
            with pytest.raises(errors.SnapshotError) as info:
                pyedmd.Gas.from_bytes(bytes(damaged))
            assert isinstance(info.value, ValueError) and info.value.message


def _with_header_field(snapshot, offset, fmt_bytes):
    data = bytearray(snapshot)
    data[offset:offset + len(fmt_bytes)] = fmt_bytes
    return bytes(data)


def test_header_damage_gives_the_specific_error(snapshot):
    version = int.from_bytes(snapshot[8:12], sys.byteorder)
    newer = _with_header_field(snapshot, 8, (version + 1).to_bytes(4, sys.byteorder))
    with pytest.raises(errors.SnapshotVersionError) as info:
        pyedmd.Gas.from_bytes(newer)
    assert str(version + 1) in str(info.value) and "version" in str(info.value)
    swapped = _with_header_field(snapshot, 12, snapshot[12:16][::-1])
    with pytest.raises(errors.SnapshotVersionError, match="byte order"):
        pyedmd.Gas.from_bytes(swapped)
    with pytest.raises(errors.CorruptSnapshotError, match="EDMDSNAP"):
        pyedmd.Gas.from_bytes(b"XDMDSNAP" + snapshot[8:])
    with pytest.raises(errors.CorruptSnapshotError, match="padded"):
        pyedmd.Gas.from_bytes(snapshot + b"\0")
    with pytest.raises(errors.CorruptSnapshotError, match="checksum"):
        pyedmd.Gas.from_bytes(snapshot[:-1] + bytes([snapshot[-1] ^ 1]))


def test_checksum_is_fnv1a_of_the_payload(snapshot):
    """Documents the format the loader trusts: the stored checksum is FNV-1a of the payload
    (so the checks above are exhaustive for accidental damage, not for deliberate edits)."""
    assert int.from_bytes(snapshot[24:32], sys.byteorder) == fnv1a(snapshot[_HEADER:])
    assert int.from_bytes(snapshot[16:24], sys.byteorder) == len(snapshot) - _HEADER


def test_damaged_files(snapshot, tmp_path):
    good = tmp_path / "good.edmd"
    good.write_bytes(snapshot)
    assert pyedmd.Gas.load(good).n == 4
    for name, data in (("empty", b""), ("half", snapshot[: len(snapshot) // 2]),
                       ("text", b"hello\n" * 100)):
        path = tmp_path / name
        path.write_bytes(data)
        with pytest.raises(errors.CorruptSnapshotError):
            pyedmd.Gas.load(path)
    with pytest.raises(errors.FileError):
        pyedmd.Gas.load(tmp_path / "missing.edmd")
    with pytest.raises(errors.FileError):
        pyedmd.Gas.load(tmp_path)  # a directory
    gas = pyedmd.Gas.load(good)
    with pytest.raises(errors.FileError) as info:
        gas.save(tmp_path / "no" / "such" / "dir.edmd")
    assert isinstance(info.value, OSError) and "no" in str(info.value)


def test_from_bytes_accepts_any_bytes_like(snapshot):
    h = pyedmd.Gas.from_bytes(snapshot).state_hash()
    for data in (bytearray(snapshot), memoryview(snapshot), np.frombuffer(snapshot, np.uint8)):
        assert pyedmd.Gas.from_bytes(data).state_hash() == h


# ---------------------------------------------------------------- precision over long times


def _mean_free_time(gas):
    """Mean time between two collisions of one disc, so far: t N / (2 collisions)."""
    if gas.n_collisions == 0:
        gas = gas.copy()
        gas.run(collisions=20 * gas.n)
    return gas.time * gas.n / (2.0 * gas.n_collisions)


def test_long_run_keeps_overlaps_below_1e9():
    """A small periodic gas run to 10^5 mean free times (the soak benchmark, bench/soak.c
    --precision, goes to 10^6): the largest overlap stays below 1e-9 of a contact distance,
    energy is conserved to round-off, and an `until` far out is met exactly."""
    gas = periodic_gas(n=20, phi=0.3, seed=3)
    e0 = gas.kinetic_energy
    # one mean free time per collision of a disc: 10^5 of them is 2 * collisions / N = 10^5
    gas.run(mean_collisions=1e5)
    assert 2 * gas.n_collisions >= 1e5 * gas.n
    assert gas.max_overlap < 1e-9
    assert abs(gas.kinetic_energy - e0) / e0 < 1e-10
    t_end = gas.time + 123.456
    assert gas.run(until=t_end).reason == "until"
    assert gas.time == t_end
    assert gas.max_overlap < 1e-9
    # the final state is still a valid input: no disc overlaps another beyond round-off
    again = pyedmd.Gas(gas.positions, gas.velocities, gas.radii, periodic=True)
    assert again.n == gas.n


# ------------------------------------------------------------------------ inelastic collapse


def test_dense_bed_collapses_with_a_clear_error_in_bounded_time():
    gas = dense_bed(tc=0.0)
    t0 = time.perf_counter()
    with pytest.raises(errors.CollapseError) as info:
        # the events criterion is only a safety net: collapse must come long before it
        gas.run(dissipated=0.999, events=20_000_000)
    elapsed = time.perf_counter() - t0
    err = info.value
    assert isinstance(err, RuntimeError) and err.code == lib.EDMD_ECOLLAPSE
    assert "collapse" in err.message and "t_c" in err.message
    assert gas.n_events < 20_000_000
    print(f"\ncollapse after {gas.n_collisions} collisions, {elapsed:.3f} s")


def test_dense_bed_with_tc_completes():
    tc = 1e-3 * _mean_free_time(dense_bed(xi=1.0))
    gas = dense_bed(tc=tc)
    res = gas.run(dissipated=0.999, events=20_000_000)
    assert res.reason == "dissipated"
    assert gas.n_tc_elastic > 0
    assert gas.max_overlap < 1e-9
    st = gas.stats()
    assert abs(st.kinetic_energy + st.dissipated_energy - st.initial_kinetic_energy) < (
        1e-9 * st.initial_kinetic_energy
    )
