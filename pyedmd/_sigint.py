"""Hold Ctrl-C back over a few statements that must not be cut in two.

A KeyboardInterrupt can arrive between any two bytecodes of the main thread. Where that would
leave a half-done state (a run's helper thread started but not yet waited for; a trajectory
frame written but not yet recorded as written), the statements run with a SIGINT handler
that only takes note, and a Ctrl-C that came meanwhile is raised as soon as they are done.
(Blocking the signal in the main thread is not enough: the kernel then hands it to another
thread, numpy's for one, and Python still raises it in the main thread.)
"""
from __future__ import annotations

import contextlib
import signal
import threading


#: The signals held back: Ctrl-C, and SIGTERM, which the command line treats alike.
HELD = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def held():
    """Defer SIGINT and SIGTERM for the duration (main thread only; elsewhere a no-op);
    each that came is raised again, to its own handler, at the end."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    came = []
    previous = {s: signal.signal(s, lambda signum, frame: came.append(signum)) for s in HELD}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        for s in dict.fromkeys(came):
            signal.raise_signal(s)
