"""Ctrl-C and SIGTERM honoured at step boundaries, so an interrupted log ends on a whole step.

The command line installs :func:`install`; the run loops call :func:`check` between steps (the
general loop every step, the co-simulation's lean loop every simulated second), which
raises ``KeyboardInterrupt`` (or :class:`Terminated`) there instead of wherever the signal landed.
"""

from __future__ import annotations

import contextlib
import signal
from typing import Any

__all__ = [
    "Terminated",
    "check",
    "install",
    "restore",
    "stop_children",
    "worker_init",
]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that logs in progress are finished and marked incomplete."""


_pending: list[int] = []


def _handler(signum: int, frame: Any) -> None:
    if _pending:  # a second signal: stop now
        raise Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()
    _pending.append(signum)


def install() -> dict[int, Any]:
    """Defer SIGINT and SIGTERM to the next step boundary; returns the previous handlers."""
    _pending.clear()
    previous: dict[int, Any] = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        with contextlib.suppress(ValueError):  # not the main thread
            previous[sig] = signal.signal(sig, _handler)
    return previous


def restore(previous: dict[int, Any]) -> None:
    """Put back the signal handlers :func:`install` replaced."""
    for sig, h in previous.items():
        signal.signal(sig, h)
    _pending.clear()


def check() -> None:
    """Raise the deferred interrupt, if one came."""
    if _pending:
        sig = _pending[0]
        if sig == signal.SIGTERM:
            raise Terminated()
        raise KeyboardInterrupt()


def _watch_parent(parent_pid: int, grace_s: float) -> None:
    import os
    import time

    while os.getppid() == parent_pid:
        time.sleep(0.25)
    # the parent died (even by SIGKILL): stop the run in progress at its next step, its log
    # finished and marked incomplete, then go whatever the run is doing
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(grace_s)
    os._exit(1)


def _worker_handler(signum: int, frame: Any) -> None:
    if not _pending:
        _pending.append(signum)


def worker_init(grace_s: float = 10.0) -> None:
    """Initializer of pool workers: signals deferred to step boundaries, and death with the parent.

    A worker's run stops at a step boundary on SIGINT or SIGTERM (its log finished, marked
    incomplete) and raises :class:`Terminated` or ``KeyboardInterrupt`` out of the task, so the
    parent can tell interrupted work from failed work. A thread watches the parent: when it is
    gone the worker stops itself (``grace_s`` later at the latest), so no worker outlives it. At
    its exit the worker's objects are frozen out of the interpreter's last garbage collections
    (which would scan every live object of numba, scipy and matplotlib: ~0.3 s a worker; its
    cyclic garbage is the operating system's to reclaim, as any process's at exit).
    """
    import atexit
    import gc
    import os
    import threading

    atexit.register(gc.freeze)

    _pending.clear()
    for sig in (signal.SIGINT, signal.SIGTERM):
        # in a worker a second signal (the group's and the parent's) must not break the first's
        # orderly stop: each only marks the stop, honoured at the next step boundary
        signal.signal(sig, _worker_handler)
    threading.Thread(target=_watch_parent, args=(os.getppid(), grace_s), daemon=True).start()


def stop_children() -> None:
    """SIGTERM to this process's live child processes (pool workers): they stop at a step boundary."""
    import multiprocessing

    for child in multiprocessing.active_children():
        with contextlib.suppress(OSError):
            child.terminate()
