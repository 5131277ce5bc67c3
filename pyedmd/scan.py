"""Ensembles and parameter scans through any ``concurrent.futures.Executor``.

A scan calls one function for every combination of parameters and every seed, each call
building and running its own gas, and collects what the calls return into a tidy table: one
row per run, with the run's index, its parameters, its seed and its results, so any single
point can be rerun alone (:meth:`ScanResult.rerun`)::

    from pyedmd import scan
    from pyedmd.experiments import crater_impact

    table = scan.run_scan(crater_impact, scan.grid(mass=[1, 5, 25], n=[500]),
                          repeats=4, base_seed=7)
    table.to_dataframe()          # pandas, if installed
    table.rows[3]                 # {'run': 3, 'seed': ..., 'mass': 1, 'n': 500, 'size': ...}
    table.rerun(3)                # the same numbers again, in this process

Executors
---------
* default: a :class:`concurrent.futures.ProcessPoolExecutor` with ``workers`` processes
  (all cores), made for the scan and shut down after it;
* ``workers=1`` (without an executor): serially in this process;
* any executor you pass (kept open): a ``ThreadPoolExecutor`` (fine: the library releases
  the GIL), Dask distributed (``dask.distributed.Client(...).get_executor()``, or the
  ``Client`` itself), ``mpi4py.futures.MPIPoolExecutor``, ...

The function must be picklable for process and cluster executors (defined at module level,
e.g. in :mod:`pyedmd.experiments`), take its parameters and ``seed`` as keyword arguments,
and return a dict of results (or a number, stored as ``value``). Results should be plain
numbers (they become table columns); arrays are kept as they are.

Seeds
-----
With ``seeds=None`` the k-th repeat of every point gets seed :func:`derive_seed` (base_seed,
k): the same seeds for every point (common random numbers: a scan over a parameter compares
the same beds), reproducible from ``base_seed``. Pass ``seeds=[...]`` to choose them, or
``seed_per_point=True`` to give every run its own seed. The seed in each row is the one
passed to the function, so ``fn(**params, seed=row['seed'])`` reproduces the row exactly
(the engine is deterministic: same inputs, same bits).

This is the package's one seed scheme (:mod:`pyedmd.seeds`, where :func:`derive_seed` and
:func:`derive_seeds` live; they are importable from here as well): the experiments of
:mod:`pyedmd.experiments` give their k-th gas (an ensemble member, a bed of a crater scan; a
single run is member 0) the seed ``derive_seed(seed, k)`` of their base seed, and the
source tree's ``validation/`` scripts derive their members' seeds the same way, so one base
seed gives the same gases on the command line, in a scan and in the validation.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import faulthandler
import itertools
import json
import math
import os
import time
import traceback
from dataclasses import dataclass, field

import numpy as np

from .seeds import derive_seed, derive_seeds  # (scan.derive_seed: their public home too)

__all__ = ["grid", "derive_seed", "derive_seeds", "run_scan", "run_ensemble", "run_calls",
           "ScanResult", "RunError"]


def grid(**axes) -> list:
    """The Cartesian product of parameter values as a list of dicts, in row-major order (the
    last axis varies fastest): ``grid(a=[1, 2], b=[3, 4])`` ->
    ``[{'a': 1, 'b': 3}, {'a': 1, 'b': 4}, {'a': 2, 'b': 3}, {'a': 2, 'b': 4}]``. A scalar
    value is a one-point axis."""
    names = list(axes)
    values = [v if isinstance(v, (list, tuple, np.ndarray, range)) else [v]
              for v in axes.values()]
    return [dict(zip(names, combo)) for combo in itertools.product(*values)]


class RunError(RuntimeError):
    """A run of a scan failed; ``row`` holds its parameters and seed."""

    def __init__(self, message, row):
        super().__init__(message)
        self.row = row


def _call(fn, args, kwargs):
    """Run one call (in a worker): returns (result, seconds, error text or None)."""
    start = time.perf_counter()
    try:
        out = fn(*args, **kwargs)
    except Exception:
        return None, time.perf_counter() - start, traceback.format_exc()
    return out, time.perf_counter() - start, None


def _split(call):
    """A call as (args, kwargs): a dict is keywords, a tuple or list positional arguments."""
    if isinstance(call, dict):
        return (), call
    if isinstance(call, (tuple, list)):
        return tuple(call), {}
    return (call,), {}


def _pool(workers):
    """The default executor: a process pool whose workers have faulthandler on, so that a
    crash in the C library prints the worker's Python stack to stderr."""
    return cf.ProcessPoolExecutor(max_workers=workers, initializer=faulthandler.enable)


def _outcomes(fn, calls, executor, workers, progress, desc):
    """(result, seconds, error text or None) of ``fn`` for every call, in the calls' order:
    serially here when there is no executor and ``workers == 1`` (or one call), else on
    ``executor`` (kept open) or on a process pool made for these calls."""
    calls = [_split(c) for c in calls]
    from .progress import progress_enabled

    bar = None
    if progress_enabled(progress) and calls:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(calls), desc=desc, unit="run")
    results = [None] * len(calls)
    try:
        if executor is None and (workers == 1 or len(calls) <= 1):
            for index, (args, kwargs) in enumerate(calls):
                results[index] = _call(fn, args, kwargs)
                if bar is not None:
                    bar.update(1)
            return results
        own = executor is None
        ex = _pool(workers) if own else executor
        futures = {}
        try:
            for index, (args, kwargs) in enumerate(calls):
                futures[ex.submit(_call, fn, args, kwargs)] = index
            for fut in _as_completed(futures):
                try:
                    results[futures[fut]] = fut.result()
                except cf.process.BrokenProcessPool as exc:
                    raise RuntimeError(
                        f"a worker process died while running {getattr(fn, '__name__', fn)} "
                        "(or a call queued with it): most likely a crash (e.g. a segmentation "
                        "fault) in the C library; the worker's stack, if any, is printed above "
                        "(faulthandler). Rerun with workers=1 to see it in this process.") \
                        from exc
                if bar is not None:
                    bar.update(1)
        except KeyboardInterrupt:
            # Ctrl-C: drop the runs not started; a terminal's Ctrl-C also reaches the
            # pool's workers, whose runs stop at their next check
            for fut in futures:
                fut.cancel()
            if own:
                ex.shutdown(wait=False, cancel_futures=True)
                own = False
            raise
        finally:
            if own:
                ex.shutdown(wait=True)
    finally:
        if bar is not None:
            bar.close()
    return results


def run_calls(fn, calls, *, executor=None, workers=None, progress="auto", desc="runs") -> list:
    """``fn``'s results for every call in ``calls`` (a dict: keyword arguments; a tuple:
    positional ones), in the order of the calls, on the executors of :func:`run_scan`. A
    failed call raises :class:`RunError` (after the others finish) with its traceback.

    The plain runner under :func:`run_scan`, for ensembles whose members differ in more than
    their seed and whose results are not table rows (arrays, states)."""
    outcomes = _outcomes(fn, calls, executor, workers, progress, desc)
    failed = [(c, err) for c, (_, _, err) in zip(calls, outcomes) if err is not None]
    if failed:
        call, err = failed[0]
        raise RunError(f"{len(failed)} of {len(outcomes)} runs failed; the first, "
                       f"{call!r}:\n{err}", call)
    return [out for out, _, _ in outcomes]


@dataclass
class ScanResult:
    """A tidy table: ``rows`` is a list of dicts, one per run, each with ``run`` (index),
    the parameters, ``seed``, the function's results, ``elapsed`` (wall-clock seconds in the
    worker) and, with ``errors='record'``, ``error`` (the traceback, or None).

    ``fn`` is the function that made the rows (for :meth:`rerun`); ``params`` the parameter
    names; ``wall`` the scan's wall-clock seconds.
    """

    rows: list
    fn: object = None
    params: list = field(default_factory=list)
    wall: float = 0.0

    def __len__(self):
        return len(self.rows)

    def __iter__(self):
        return iter(self.rows)

    def __getitem__(self, k):
        return self.rows[k]

    @property
    def columns(self) -> list:
        cols = []
        for row in self.rows:
            for k in row:
                if k not in cols:
                    cols.append(k)
        return cols

    def column(self, name) -> list:
        """The values of one column, in row order (None where a row lacks it)."""
        return [row.get(name) for row in self.rows]

    def point(self, k) -> dict:
        """The parameters and seed of row ``k``: ``fn(**scan.point(k))`` reruns it."""
        row = self.rows[k]
        out = {p: row[p] for p in self.params}
        out["seed"] = row["seed"]
        return out

    def rerun(self, k):
        """Run row ``k`` again in this process and return the function's result."""
        if self.fn is None:
            raise ValueError("this ScanResult does not know its function")
        return self.fn(**self.point(k))

    def to_dataframe(self):
        """A pandas DataFrame (needs pandas, which pyedmd does not require)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_dataframe needs pandas (pip install pandas); the rows are "
                              "in .rows as a list of dicts") from None
        return pd.DataFrame(self.rows, columns=self.columns)

    def group(self, *by, value) -> list:
        """Mean, standard deviation and count of column ``value`` per combination of the
        columns ``by``, as rows ``{by..., 'mean', 'std', 'count'}`` (std with ddof=1, nan for
        one run), in first-appearance order."""
        groups = {}
        for row in self.rows:
            if row.get(value) is None:
                continue
            key = tuple(row[b] for b in by)
            groups.setdefault(key, []).append(float(row[value]))
        out = []
        for key, vals in groups.items():
            a = np.asarray(vals)
            std = float(a.std(ddof=1)) if len(a) > 1 else math.nan
            out.append({**dict(zip(by, key)), "mean": float(a.mean()), "std": std,
                        "count": len(a)})
        return out

    def to_csv(self, path) -> str:
        """Write the rows as CSV (scalar columns; arrays are written as JSON lists)."""
        cols = self.columns
        with open(path, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=cols)
            w.writeheader()
            for row in self.rows:
                w.writerow({k: _plain(row.get(k)) for k in cols})
        return os.fspath(path)

    def to_json(self, path) -> str:
        """Write the rows as a JSON list of objects."""
        with open(path, "w", encoding="utf-8") as f:
            json.dump([{k: _plain(v) for k, v in row.items()} for row in self.rows], f,
                      indent=1)
        return os.fspath(path)


def _plain(v):
    if isinstance(v, np.ndarray):
        return json.dumps(v.tolist()) if v.ndim else v.item()
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, (np.bool_,)):
        return bool(v)
    return v


def run_scan(fn, points, *, repeats=1, seeds=None, base_seed=0, seed_per_point=False,
             executor=None, workers=None, errors="raise", progress="auto",
             desc="scan") -> ScanResult:
    """Call ``fn(**point, seed=seed)`` for every point and seed; return a :class:`ScanResult`.

    Parameters
    ----------
    fn : callable
        Module-level function (picklable) taking the point's parameters and ``seed`` as
        keywords and returning a dict (or a number).
    points : list of dicts, or a dict of lists (then expanded with :func:`grid`)
        The parameter points.
    repeats : int
        Runs per point (ignored when ``seeds`` is given: then one run per seed).
    seeds : list of ints, optional
        The seeds of the repeats of every point.
    base_seed : int
        Base of the derived seeds (see the module docstring).
    seed_per_point : bool
        Derive a different seed for every run (index in the table) instead of the same
        repeat seeds for every point.
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Where the runs go; not shut down. Default: a process pool of ``workers``.
    workers : int, optional
        Processes of the default pool (default: ``os.cpu_count()``); 1 runs serially here.
    errors : 'raise' or 'record'
        A failed run raises :class:`RunError` (after the others finish) or is recorded in
        the row's ``error`` column.
    progress : 'auto', True or False
        A tqdm bar over the runs (see :func:`pyedmd.progress.progress_enabled`).

    Rows come back in the order of (point, repeat), whatever order the runs finish in.
    """
    if isinstance(points, dict):
        points = grid(**points)
    points = [dict(p) for p in points]
    if errors not in ("raise", "record"):
        raise ValueError(f"errors must be 'raise' or 'record', got {errors!r}")
    if seeds is None:
        repeat_seeds = derive_seeds(base_seed, repeats)
    else:
        repeat_seeds = [int(s) for s in seeds]
    params = []
    for p in points:
        for k in p:
            if k == "seed":
                raise ValueError("a point must not set 'seed': use seeds= or base_seed=")
            if k not in params:
                params.append(k)
    jobs = []
    for p in points:
        for r, s in enumerate(repeat_seeds):
            index = len(jobs)
            seed = derive_seed(base_seed, index) if seed_per_point and seeds is None else s
            jobs.append((index, p, r, seed))

    start = time.perf_counter()
    results = _outcomes(fn, [dict(p, seed=seed) for _, p, _, seed in jobs], executor, workers,
                        progress, desc)
    rows = []
    failed = []
    for (index, p, r, seed), (out, elapsed, err) in zip(jobs, results):
        row = {"run": index, **p, "repeat": r, "seed": seed}
        if out is not None and not isinstance(out, dict):
            out = {"value": out}
        if out:
            for k, v in out.items():
                if k in row:
                    k = f"result_{k}"
                row[k] = v
        row["elapsed"] = elapsed
        if errors == "record":
            row["error"] = err
        elif err is not None:
            failed.append((row, err))
        rows.append(row)
    if failed:
        row, err = failed[0]
        raise RunError(f"{len(failed)} of {len(jobs)} runs failed; the first, "
                       f"{ {k: row[k] for k in params + ['seed']} }:\n{err}", row)
    return ScanResult(rows=rows, fn=fn, params=params, wall=time.perf_counter() - start)


def _as_completed(futures):
    """concurrent.futures.as_completed, or Dask's for Dask futures (a Client's submit)."""
    first = next(iter(futures), None)
    if first is not None and not isinstance(first, cf.Future):
        try:
            from dask.distributed import as_completed as dask_as_completed

            return dask_as_completed(list(futures))
        except ImportError:  # pragma: no cover
            pass
    return cf.as_completed(futures)


def run_ensemble(fn, seeds, *, executor=None, workers=None, progress="auto", **params):
    """An ensemble: ``fn(**params, seed=s)`` for each seed in ``seeds`` (a list, or a count of
    seeds derived from 0); returns the :class:`ScanResult` (one row per member)."""
    if isinstance(seeds, int):
        seeds = derive_seeds(0, seeds)
    return run_scan(fn, [params], seeds=list(seeds), executor=executor, workers=workers,
                    progress=progress, desc="ensemble")
