#!/usr/bin/env python3
"""Benchmark sweep of libedmd: collisions per second over N and packing fraction.

Runs the C benchmark (bench/edmd_bench, built by CMake) for every point, REPEATS times, and
reports the median with its spread (min..max), events per second by type, nanoseconds per
collision, bytes per disc and set-up time. Results go to JSON and to a plot of ns/collision
against N. Optionally the same runs through pyedmd (--python) to show the binding's overhead,
and the report's own numpy approach (--baseline) at small N.

    python bench/sweep.py --quick              # N = 1e3, 1e4; phi 0.45, 0.60
    python bench/sweep.py --out out/bench      # the full sweep: N up to 1e6 (1e7 with --huge)
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def find_bench(given: str | None = None) -> Path:
    if given:
        return Path(given)
    for candidate in (ROOT / "build/release/bench/edmd_bench", ROOT / "build/bench/edmd_bench"):
        if candidate.exists():
            return candidate
    sys.exit("edmd_bench not found: build with `cmake -S . -B build/release && "
             "cmake --build build/release`")


def run_c(bench: Path, n: int, phi: float, extra: list[str]) -> dict:
    out = subprocess.run([str(bench), "--n", str(n), "--phi", str(phi), "--json", *extra],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def run_python(n: int, phi: float, equil: float = 10.0, rounds: int = 12) -> dict:
    """pyedmd against the C library on the same gas, in one process: stretches of the run go
    alternately (ABBA, so that a drift of the machine's speed cancels) through
    Gas.run(collisions=...) and straight to edmd_run (through cffi, no wrapper), so that both
    see the same machine at nearly the same moment; the overhead is the median over the
    rounds of the ratio of their ns per collision (a median of ratios, not a ratio of medians:
    this machine changes speed by up to 2x within a minute)."""
    import numpy as np
    import pyedmd
    from pyedmd._ffi import ffi, lib

    L = float(np.sqrt(n))
    radius = float(np.sqrt(phi * L * L / (n * np.pi)))
    region = (0.0, L, 0.0, L)
    if phi > 0.5:
        pos = pyedmd.lattice_positions(n, radius, region=region, periodic=True)
    else:
        pos = pyedmd.random_positions(n, radius, region=region, seed=1, periodic=True)
    vel = pyedmd.maxwell_velocities(n, 1.0, seed=2)
    gas = pyedmd.Gas(pos, vel, radius, box=(L, L), periodic=True)
    gas.run(mean_collisions=equil)
    stretch = int(max(2e5, n / 2))
    stop = ffi.new("edmd_stop *")
    stop[0] = lib.edmd_default_stop()
    stop.use_collisions = 1
    stop.collisions = stretch
    why = ffi.new("edmd_stop_reason *")
    py_ns, c_ns = [], []
    # One core for the whole process: Gas.run calls the library from a helper thread, and
    # unpinned the two threads may land on different cores (measured: -24 % .. +46 %
    # "overhead" from that alone at N = 1e4; pinned: 0-1 %).
    pinned = hasattr(os, "sched_setaffinity")
    if pinned:
        cpus = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {min(cpus)})
    def through_python() -> None:
        t0 = time.perf_counter()
        gas.run(collisions=stretch)
        py_ns.append(1e9 * (time.perf_counter() - t0) / stretch)

    def through_c() -> None:
        t0 = time.perf_counter()
        if lib.edmd_run(gas._sim, stop, why) != 0:
            raise RuntimeError("edmd_run failed")
        c_ns.append(1e9 * (time.perf_counter() - t0) / stretch)

    for r in range(rounds):
        for step in ((through_python, through_c) if r % 2 == 0 else (through_c, through_python)):
            step()
    if pinned:
        os.sched_setaffinity(0, cpus)
    py, c = statistics.median(py_ns), statistics.median(c_ns)
    ratio = statistics.median(p / q for p, q in zip(py_ns, c_ns))
    return {"n": n, "phi": phi, "collisions_per_s": 1e9 / py, "ns_per_collision": py,
            "c_ns_per_collision": c, "overhead": ratio - 1.0}


def median_point(samples: list[dict], key: str) -> dict:
    values = [s[key] for s in samples]
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small sweep (N 1e3, 1e4)")
    ap.add_argument("--huge", action="store_true",
                    help="include N = 1e7 (about 2.4 GB; 2 + 1 collisions per disc, ~1 min a run)")
    ap.add_argument("--repeats", type=int, default=3, help="repeats per point (median reported)")
    ap.add_argument("--python", action="store_true", help="also time the runs through pyedmd")
    ap.add_argument("--out", default="out/bench", help="output folder for JSON and the plot")
    ap.add_argument("--bench", help="the edmd_bench binary (default: build/release/bench/edmd_bench; "
                                    "e.g. build/native-bench/bench/edmd_bench for -march=native)")
    args = ap.parse_args()

    bench = find_bench(args.bench)
    sizes = [1000, 10000] if args.quick else [1000, 10000, 100000, 1000000]
    if args.huge:
        sizes.append(10000000)
    fractions = [0.45, 0.60] if args.quick else [0.05, 0.45, 0.60, 0.70]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results = []
    for n in sizes:
        for phi in fractions:
            samples = []
            for r in range(args.repeats):
                # (at 1e7 the default 10 + 5 collisions per disc would take ~4 min a run)
                short = ["--equil", "2", "--measure", "1"] if n >= 10**7 else []
                samples.append(run_c(bench, n, phi, ["--seed", str(r + 1), *short]))
            point = {"n": n, "phi": phi, "boundary": "periodic", "repeats": args.repeats,
                     "samples": samples}
            for key in ("collisions_per_s", "ns_per_collision", "events_per_s", "pair_per_s",
                        "crossing_per_s", "invalid_per_s", "bytes_per_disc", "placement_s",
                        "create_s", "peak_rss_bytes"):
                point[key] = median_point(samples, key)
            if args.python:
                py = run_python(n, phi, equil=2.0 if n >= 10**6 else 10.0)
                point["python"] = py
                point["python_overhead"] = py["overhead"]
            results.append(point)
            c = point["collisions_per_s"]
            line = (f"N={n:>8} phi={phi:.2f}: {c['median'] / 1e6:6.3f} M coll/s "
                    f"[{c['min'] / 1e6:.3f}..{c['max'] / 1e6:.3f}], "
                    f"{point['ns_per_collision']['median']:7.1f} ns/coll, "
                    f"{point['bytes_per_disc']['median']:.0f} B/disc "
                    f"(peak RSS {point['peak_rss_bytes']['median'] / n:.0f} B/disc, "
                    f"{point['peak_rss_bytes']['median'] / 2**30:.2f} GiB), "
                    f"set-up {point['placement_s']['median'] + point['create_s']['median']:.2f} s")
            if args.python:
                line += f", pyedmd overhead {100 * point['python_overhead']:+.1f}%"
            print(line, flush=True)
    # the crater set-up: one disc 5x larger in a bed with walls, against the same bed without
    crater = {}
    for label, extra in (("bed", []), ("bed+projectile", ["--big", "5"])):
        samples = [run_c(bench, 10000, 0.5, ["--walls", "--seed", str(r + 1), *extra])
                   for r in range(args.repeats)]
        crater[label] = median_point(samples, "ns_per_collision")
    crater["ratio"] = crater["bed+projectile"]["median"] / crater["bed"]["median"]
    print(f"crater set-up N=1e4 phi=0.5 walls: projectile costs x{crater['ratio']:.3f} per collision")

    meta = {"machine": os.uname().machine, "cpus": os.cpu_count(), "date": time.strftime("%Y-%m-%d"),
            "bench": str(bench)}
    (out / "sweep.json").write_text(json.dumps({"meta": meta, "points": results, "crater": crater},
                                               indent=1))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        for phi in fractions:
            pts = [p for p in results if p["phi"] == phi]
            ax.errorbar([p["n"] for p in pts], [p["ns_per_collision"]["median"] for p in pts],
                        yerr=[[p["ns_per_collision"]["median"] - p["ns_per_collision"]["min"] for p in pts],
                              [p["ns_per_collision"]["max"] - p["ns_per_collision"]["median"] for p in pts]],
                        marker="o", capsize=3, label=f"packing fraction {phi}")
        ax.set_xscale("log")
        ax.set_xlabel("N (discs)")
        ax.set_ylabel("ns per collision (median)")
        ax.set_title("libedmd, periodic, elastic, one core")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / "ns_per_collision.png", dpi=120)
    except ImportError:
        print("matplotlib not available: no plot")
    print(f"wrote {out / 'sweep.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
