"""Long runs with a progress bar, periodic checkpoints and a clean Ctrl-C.

:func:`run` is :meth:`pyedmd.Gas.run` in *chunks*: it calls ``gas.run(..., events=K)`` again
and again, with K chosen so that one chunk takes about a quarter of a second, and updates a
`tqdm <https://tqdm.github.io>`_ bar between chunks (events per second, collisions per
second, the simulated time, and the progress of the stop criterion closest to being reached).
Nothing is done per event in Python: the library runs K events per call.

Chunking does not change the dynamics: a run stopped after K events and continued is bitwise
identical to one run (a stop by event count does not synchronise the discs; only stops at a
time do, and those are the sample times the caller asked for anyway). Sampling
(``sample_every`` / ``on_sample``) works as in :meth:`Gas.run`: consecutive chunks with the
same interval sample every multiple of it exactly once.

The bar is shown only when both standard output and standard error are terminals (``progress
='auto'``, the default), so logs, pipes and CI stay quiet; ``progress=True`` / ``False`` force
it. Without tqdm installed there is no bar (the run is the same).

Ctrl-C (KeyboardInterrupt) stops the library at its next check (every 4096 events), leaves the
gas valid at its last event, saves a snapshot to ``checkpoint`` (if given; see
:meth:`pyedmd.Gas.save`) and raises :class:`RunInterrupted`, a KeyboardInterrupt that carries
the gas and the checkpoint path. Whatever ``on_sample`` wrote before stays written.

Units are the gas's: times in the caller's time unit, counts are counts.
"""

from __future__ import annotations

import math
import os
import sys
import time as _time
from dataclasses import dataclass, field

from . import driver

__all__ = ["run", "RunInterrupted", "RunSummary", "progress_enabled", "save_checkpoint"]

#: Target wall-clock seconds per chunk when a bar or periodic checkpoints need chunks.
CHUNK_SECONDS = 0.25
#: Events in the first chunk (then adapted to the measured event rate).
FIRST_CHUNK = 20_000
MIN_CHUNK = 2_000
MAX_CHUNK = 2**40


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`run`: the gas is valid at its last event.

    Attributes
    ----------
    gas : pyedmd.Gas
        The gas, stopped.
    checkpoint : str or None
        Path of the snapshot saved on interruption (None if none was asked for or saving
        failed; then ``checkpoint_error`` says why).
    checkpoint_error : str or None
    """

    def __init__(self, gas, checkpoint=None, checkpoint_error=None):
        super().__init__("run interrupted")
        self.gas = gas
        self.checkpoint = checkpoint
        self.checkpoint_error = checkpoint_error


@dataclass
class RunSummary:
    """What :func:`run` did (the same fields as :class:`pyedmd.RunResult`, summed over the
    chunks, plus the number of chunks and checkpoints).

    ``reason`` is the quantity whose criterion stopped the run, as
    :attr:`pyedmd.RunResult.reason` (``'until'``, ``'collisions'``, ``'mean_collisions'``,
    ``'dissipated'``, ``'events'``, ``'packing_fraction'``, ``'reduced_pressure'``), or
    ``'no_events'`` or ``'interrupted'``; ``time`` the gas's time at the end (time units);
    ``elapsed`` wall-clock seconds.
    """

    reason: str
    time: float
    n_collisions: int
    n_wall_collisions: int
    n_events: int
    n_samples: int
    elapsed: float
    n_chunks: int = 1
    checkpoints: list = field(default_factory=list)

    @property
    def events_per_second(self) -> float:
        return self.n_events / self.elapsed if self.elapsed > 0 else float("nan")


def progress_enabled(progress="auto") -> bool:
    """Whether a bar is drawn: ``True``/``False`` as given; ``'auto'`` (or None): when stdout
    and stderr are both terminals and tqdm is importable."""
    if progress in (True, False):
        return bool(progress) and _have_tqdm()
    try:
        tty = sys.stdout.isatty() and sys.stderr.isatty()
    except (AttributeError, ValueError):
        tty = False
    return tty and _have_tqdm()


def _have_tqdm() -> bool:
    try:
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return True


def save_checkpoint(gas, path) -> str:
    """Save a snapshot of ``gas`` to ``path`` atomically and durably (written to ``path +
    '.tmp'``, fsynced, renamed, the folder fsynced), so that neither an interruption while
    saving nor a hard kill or power loss afterwards leaves a truncated or vanished
    checkpoint. Returns the path. The snapshot restores with :meth:`pyedmd.Gas.load`."""
    from . import _durable

    path = os.fsdecode(path)  # a bytes path too (path + '.tmp' below)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    tmp = path + ".tmp"
    gas.save(tmp)
    _durable.replace(tmp, path)
    return path


class _Bar:
    """The tqdm bar (or nothing): percent of the stop criterion nearest to completion."""

    def __init__(self, enabled, desc, file=None):
        self.bar = None
        if enabled:
            from tqdm.auto import tqdm

            file = file or sys.stderr
            try:  # a terminal that reports a size of 0 (some ptys) would get no bar at all
                size = os.get_terminal_size(file.fileno())
                columns = size.columns if size.lines > 0 else 0
            except (AttributeError, OSError, ValueError):
                columns = 0
            self.bar = tqdm(
                total=100.0,
                desc=desc or "run",
                unit="%",
                file=file,
                dynamic_ncols=columns > 0,
                ncols=None if columns > 0 else 100,
                nrows=None if columns > 0 else 24,
                leave=True,
                bar_format="{desc}: {percentage:5.1f}%|{bar}| {elapsed}<{remaining}{postfix}",
            )

    def update(self, fraction, postfix):
        if self.bar is None:
            return
        fraction = 0.0 if not math.isfinite(fraction) else min(max(fraction, 0.0), 1.0)
        self.bar.n = 100.0 * fraction
        self.bar.set_postfix_str(postfix, refresh=False)
        self.bar.refresh()

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _si(x):
    for unit, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if abs(x) >= scale:
            return f"{x / scale:.3g}{unit}"
    return f"{x:.3g}"


def run(
    gas,
    until=None,
    collisions=None,
    mean_collisions=None,
    dissipated=None,
    events=None,
    sample_every=None,
    on_sample=None,
    *,
    progress="auto",
    desc=None,
    checkpoint=None,
    checkpoint_every=None,
    on_checkpoint=None,
    chunk_seconds=CHUNK_SECONDS,
    chunked=None,
    file=None,
    **criteria,
) -> RunSummary:
    """Run ``gas`` to the first stop criterion reached, with a progress bar, periodic
    checkpoints and a clean Ctrl-C; return a :class:`RunSummary`.

    Parameters
    ----------
    gas : pyedmd.Gas
    until, collisions, mean_collisions, dissipated, events, sample_every, on_sample
        As in :meth:`pyedmd.Gas.run`.
    **criteria
        The other stop criteria of :meth:`pyedmd.Gas.run`, by the same keywords
        (:class:`pyedmd.driver.Stop`). Since creation: ``until`` (a time),
        ``total_collisions``, ``total_events``, ``mean_collisions`` (2 x collisions / N),
        ``dissipated`` (a fraction of the initial kinetic energy). From this call:
        ``duration`` (a time span), ``collisions``, ``events``. ``sample_every`` is an
        interval (time) at whose multiples ``on_sample(gas)`` is called.
    progress : 'auto', True or False
        Draw a tqdm bar ('auto': only when stdout and stderr are terminals).
    desc : str
        Label of the bar.
    checkpoint : path or None
        Where to save a snapshot on Ctrl-C and every ``checkpoint_every`` seconds.
    checkpoint_every : float or None
        Wall-clock seconds between periodic checkpoints (needs ``checkpoint``).
    on_checkpoint : callable or None
        Called as ``on_checkpoint(gas)`` just before each checkpoint is written (periodic
        or on Ctrl-C): whatever must not lag behind the checkpoint is brought up to date
        there (``edmd run`` writes, flushes and fsyncs its trajectory and thermo log).
    chunk_seconds : float
        Target wall-clock seconds per chunk.
    chunked : bool or None
        Run in chunks of events (None: only when a bar or periodic checkpoints need it;
        otherwise the run is one :meth:`Gas.run` call, which Ctrl-C interrupts just as well).
    file : text stream
        Where the bar is drawn (default stderr).

    Raises
    ------
    RunInterrupted
        On Ctrl-C, after saving the checkpoint.
    """
    stop = driver.Stop(until=until, collisions=collisions, mean_collisions=mean_collisions,
                       dissipated=dissipated, events=events, **criteria)
    if checkpoint_every is not None and checkpoint is None:
        raise ValueError("checkpoint_every needs checkpoint (the path to save to)")
    show = progress_enabled(progress)
    if chunked is None:
        chunked = show or checkpoint_every is not None
    def save(g):
        if on_checkpoint is not None:
            on_checkpoint(g)
        return save_checkpoint(g, checkpoint)

    chunks = _Chunks(gas, stop, _Bar(show, desc, file), chunk_seconds, save,
                     checkpoint_every) if chunked else None
    try:
        res = driver.drive(gas, stop, sample_every, on_sample, chunks)
        if chunks is not None:
            chunks.finish(gas, res.reason)
    except KeyboardInterrupt:
        if chunks is not None:
            chunks.bar.close()
        path = err = None
        if checkpoint is not None:
            try:
                path = save(gas)
            except Exception as exc:  # the interruption matters more than the checkpoint
                err = str(exc)
        raise RunInterrupted(gas, path, err) from None
    finally:
        if chunks is not None:
            chunks.bar.close()
    return RunSummary(res.reason, res.time, res.n_collisions, res.n_wall_collisions,
                      res.n_events, res.n_samples, res.elapsed,
                      chunks.n_chunks if chunks is not None else 1,
                      chunks.checkpoints if chunks is not None else [])


class _Chunks:
    """The event chunks of a run with a bar or periodic checkpoints (see
    :func:`pyedmd.driver.drive`): about ``chunk_seconds`` of wall clock each, the bar drawn
    after each, a checkpoint (``save(gas)``) between two once ``checkpoint_every`` seconds
    have passed."""

    def __init__(self, gas, stop, bar, chunk_seconds, save, checkpoint_every):
        self.st0 = gas._counters()
        self.limits = stop.limits(self.st0, len(gas))
        self.bar, self.chunk_seconds = bar, chunk_seconds
        self.save, self.checkpoint_every = save, checkpoint_every
        self.events = FIRST_CHUNK
        self.n_chunks = 0
        self.checkpoints = []
        self.start = self.last_checkpoint = _time.perf_counter()

    def size(self):
        return self.events

    def after(self, gas, n_events, seconds):
        self.n_chunks += 1
        if n_events > 0 and seconds > 0:
            rate = n_events / seconds
            self.events = int(min(MAX_CHUNK, max(MIN_CHUNK, rate * self.chunk_seconds)))
        self._draw(gas._counters())

    def between(self, gas):
        if (self.checkpoint_every is not None
                and _time.perf_counter() - self.last_checkpoint >= self.checkpoint_every):
            self.checkpoints.append(self.save(gas))
            self.last_checkpoint = _time.perf_counter()

    def _draw(self, st, postfix=None):
        wall = max(_time.perf_counter() - self.start, 1e-9)
        done_events = int(st.n_events) - int(self.st0.n_events)
        done_collisions = int(st.n_collisions) - int(self.st0.n_collisions)
        self.bar.update(
            self.limits.fraction(self.st0, st),
            postfix or f"t={st.time:.4g}, {_si(done_events / wall)} events/s, "
                       f"{_si(done_collisions / wall)} coll/s")

    def finish(self, gas, reason):
        st = gas._counters()
        if reason not in ("no_events", "interrupted"):
            self.bar.update(1.0, f"t={st.time:.4g}, stopped by {reason}")
        else:
            self._draw(st, f"t={st.time:.4g}, stopped by {reason}")
