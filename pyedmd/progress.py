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

    ``reason`` is the criterion that stopped the run (``'until'``, ``'collisions'``,
    ``'mean_collisions'``, ``'dissipated'``, ``'events'``, ``'no_events'``); ``time`` the
    gas's time at the end (time units); ``elapsed`` wall-clock seconds.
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
    """Save a snapshot of ``gas`` to ``path`` atomically (written to ``path + '.tmp'``, then
    renamed), so an interruption while saving never leaves a truncated checkpoint. Returns
    the path. The snapshot restores with :meth:`pyedmd.Gas.load`."""
    path = os.fsdecode(path)  # a bytes path too (path + '.tmp' below)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    tmp = path + ".tmp"
    gas.save(tmp)
    os.replace(tmp, path)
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
    total_collisions=None,
    total_events=None,
    duration=None,
    progress="auto",
    desc=None,
    checkpoint=None,
    checkpoint_every=None,
    chunk_seconds=CHUNK_SECONDS,
    chunked=None,
    file=None,
) -> RunSummary:
    """Run ``gas`` to the first stop criterion reached, with a progress bar, periodic
    checkpoints and a clean Ctrl-C; return a :class:`RunSummary`.

    Parameters
    ----------
    gas : pyedmd.Gas
    until, duration, collisions, total_collisions, events, total_events, mean_collisions,
    dissipated, sample_every, on_sample
        As in :meth:`pyedmd.Gas.run`. Since creation: ``until`` (a time),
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
    until, collisions, events = gas._from_call(until, collisions, events, total_collisions,
                                               total_events, duration)
    if all(c is None for c in (until, collisions, mean_collisions, dissipated, events)):
        # let Gas.run raise its NoStopError with the usual message
        gas.run(sample_every=sample_every, on_sample=on_sample)
    if checkpoint_every is not None and checkpoint is None:
        raise ValueError("checkpoint_every needs checkpoint (the path to save to)")
    show = progress_enabled(progress)
    if chunked is None:
        chunked = show or checkpoint_every is not None
    kwargs = dict(sample_every=sample_every, on_sample=on_sample)
    start = _time.perf_counter()
    st0 = gas.stats()
    n = len(gas)
    t0 = st0.time
    c0, w0, e0 = st0.n_collisions, st0.n_wall_collisions, st0.n_events
    m0 = 2.0 * c0 / n
    k_initial = st0.initial_kinetic_energy
    d0 = st0.dissipated_energy / k_initial if k_initial > 0 else 0.0
    summary = RunSummary("none", t0, 0, 0, 0, 0, 0.0, 0)

    def fraction(st):
        parts = []
        if until is not None and until > t0:
            parts.append((st.time - t0) / (until - t0))
        if collisions is not None and collisions > 0:
            parts.append((st.n_collisions - c0) / collisions)
        if mean_collisions is not None and mean_collisions > m0:
            parts.append((2.0 * st.n_collisions / n - m0) / (mean_collisions - m0))
        if dissipated is not None and dissipated > d0 and k_initial > 0:
            parts.append((st.dissipated_energy / k_initial - d0) / (dissipated - d0))
        if events is not None and events > 0:
            parts.append((st.n_events - e0) / events)
        return max(parts) if parts else 0.0

    bar = _Bar(show, desc, file)
    last_checkpoint = _time.perf_counter()
    try:
        if not chunked:
            res = gas.run(until=until, collisions=collisions, mean_collisions=mean_collisions,
                          dissipated=dissipated, events=events, **kwargs)
            summary.reason = res.reason
            summary.n_samples = res.n_samples
            summary.n_chunks = 1
        else:
            chunk = FIRST_CHUNK
            while True:
                st = gas.stats()
                left_c = None if collisions is None else collisions - (st.n_collisions - c0)
                left_e = None if events is None else events - (st.n_events - e0)
                if left_c is not None and left_c <= 0:
                    summary.reason = "collisions"
                    break
                if left_e is not None and left_e <= 0:
                    summary.reason = "events"
                    break
                k = chunk if left_e is None else min(chunk, left_e)
                tick = _time.perf_counter()
                res = gas.run(until=until, collisions=left_c, mean_collisions=mean_collisions,
                              dissipated=dissipated, events=k, **kwargs)
                took = _time.perf_counter() - tick
                summary.n_chunks += 1
                summary.n_samples += res.n_samples
                st = gas.stats()
                done_events = st.n_events - e0
                wall = _time.perf_counter() - start
                bar.update(
                    fraction(st),
                    f"t={st.time:.4g}, {_si(done_events / max(wall, 1e-9))} events/s, "
                    f"{_si((st.n_collisions - c0) / max(wall, 1e-9))} coll/s",
                )
                if res.reason != "events" or (left_e is not None and k == left_e):
                    summary.reason = res.reason
                    break
                if res.n_events > 0 and took > 0:
                    rate = res.n_events / took
                    chunk = int(min(MAX_CHUNK, max(MIN_CHUNK, rate * chunk_seconds)))
                if (checkpoint_every is not None
                        and _time.perf_counter() - last_checkpoint >= checkpoint_every):
                    summary.checkpoints.append(save_checkpoint(gas, checkpoint))
                    last_checkpoint = _time.perf_counter()
            bar.update(1.0 if summary.reason not in ("no_events", "interrupted") else
                       fraction(gas.stats()), f"t={gas.time:.4g}, stopped by {summary.reason}")
    except KeyboardInterrupt:
        bar.close()
        path = err = None
        if checkpoint is not None:
            try:
                path = save_checkpoint(gas, checkpoint)
            except Exception as exc:  # the interruption matters more than the checkpoint
                err = str(exc)
        raise RunInterrupted(gas, path, err) from None
    finally:
        bar.close()
    st1 = gas.stats()
    summary.time = st1.time
    summary.n_collisions = st1.n_collisions - c0
    summary.n_wall_collisions = st1.n_wall_collisions - w0
    summary.n_events = st1.n_events - e0
    summary.elapsed = _time.perf_counter() - start
    return summary
