"""Ctrl-C and SIGTERM honoured at step boundaries, so an interrupted log ends on a whole step.

The command line installs :func:`install`; the run loop calls :func:`check` between its blocks
of steps (every simulated second), which raises ``KeyboardInterrupt`` (or :class:`Terminated`)
there instead of wherever the signal landed.

A pool worker (:func:`worker_init`) runs each task inside :func:`task`: a signal that no step
boundary takes within :data:`STEP_WAIT_S` (the task is reading or analysing, not stepping) is
raised where the task is, and a worker whose parent is gone stops within about a second.
"""

from __future__ import annotations

import contextlib
import os
import signal
import time
from collections.abc import Iterator
from typing import Any

__all__ = [
    "Terminated",
    "check",
    "install",
    "restore",
    "stop_children",
    "task",
    "worker_init",
]

#: How long a worker's deferred signal waits for a step boundary before it is raised where the
#: task is, s (a run loop reaches one in milliseconds).
STEP_WAIT_S = 0.2
#: How often a worker looks at its parent and its deferred signal, s.
WATCH_S = 0.05


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that logs in progress are finished and marked incomplete."""


_pending: list[int] = []


class _Worker:
    """A pool worker's state: in a task, when its signal came, whether a step took it."""

    in_task = False
    runs_tasks = False
    signalled_at_s = 0.0
    taken = False
    forced = False
    orphan = False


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
        _Worker.taken = True  # an orderly stop is under way: it is not to be forced
        sig = _pending[0]
        if sig == signal.SIGTERM:
            raise Terminated()
        raise KeyboardInterrupt()


def _watch(parent_pid: int, grace_s: float) -> None:
    """A worker's watch: its parent's death and a deferred signal no step boundary takes."""
    orphaned_at_s = None
    while True:
        time.sleep(WATCH_S)
        now_s = time.monotonic()
        if orphaned_at_s is None and os.getppid() != parent_pid:
            # the parent died (even by SIGKILL): an idle worker goes now; a busy one stops its
            # task (at its next step, its log finished and marked incomplete), then goes
            orphaned_at_s = now_s
            _Worker.orphan = True
            if _Worker.runs_tasks and not _Worker.in_task:
                os._exit(1)
            os.kill(os.getpid(), signal.SIGTERM)
        if (
            _pending
            and _Worker.in_task
            and not (_Worker.taken or _Worker.forced)
            and now_s - _Worker.signalled_at_s > STEP_WAIT_S
        ):
            _Worker.forced = True  # not stepping: the handler raises where the task is
            os.kill(os.getpid(), _pending[0])
        if orphaned_at_s is not None and now_s - orphaned_at_s > grace_s:
            os._exit(1)


def _worker_handler(signum: int, frame: Any) -> None:
    if _Worker.forced and _Worker.in_task and not _Worker.taken:
        _Worker.taken = True
        raise Terminated() if _pending[0] == signal.SIGTERM else KeyboardInterrupt()
    if not _pending:
        _pending.append(signum)
        _Worker.signalled_at_s = time.monotonic()


@contextlib.contextmanager
def task() -> Iterator[None]:
    """A pool worker's task: a deferred signal not taken at a step boundary within
    :data:`STEP_WAIT_S` is raised in it; when the parent is gone the worker exits at its end."""
    _Worker.in_task, _Worker.runs_tasks, _Worker.forced = True, True, False
    try:
        yield
    finally:
        _Worker.in_task = False
        if _Worker.orphan:
            os._exit(1)


def worker_init(grace_s: float = 2.0) -> None:
    """Initializer of pool workers: signals deferred to step boundaries, and death with the parent.

    A worker's run stops at a step boundary on SIGINT or SIGTERM (its log finished, marked
    incomplete) and raises :class:`Terminated` or ``KeyboardInterrupt`` out of the task, so the
    parent can tell interrupted work from failed work; a task that is not stepping (see
    :func:`task`) is stopped where it is. A thread watches the parent: when it is gone the worker
    stops itself (``grace_s`` later at the latest), so no worker outlives it. At
    its exit the worker's objects are frozen out of the interpreter's last garbage collections
    (which would scan every live object of numba, scipy and matplotlib: ~0.3 s a worker; its
    cyclic garbage is the operating system's to reclaim, as any process's at exit).
    """
    import atexit
    import gc
    import threading

    atexit.register(gc.freeze)

    _pending.clear()
    _Worker.taken = False
    for sig in (signal.SIGINT, signal.SIGTERM):
        # in a worker a second signal (the group's and the parent's) must not break the first's
        # orderly stop: each only marks the stop, honoured at the next step boundary
        signal.signal(sig, _worker_handler)
    threading.Thread(target=_watch, args=(os.getppid(), grace_s), daemon=True).start()


def stop_children() -> None:
    """SIGTERM to this process's live child processes (pool workers): they stop at a step boundary."""
    import multiprocessing

    for child in multiprocessing.active_children():
        with contextlib.suppress(OSError):
            child.terminate()
