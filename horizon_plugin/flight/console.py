"""JSBSim's C++ console output: captured, so ``--json`` prints only JSON, and read for one-line errors."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Callable, Iterator

__all__ = ["captured_output", "last_jsbsim_message"]


@contextlib.contextmanager
def captured_output(enabled: bool = True) -> Iterator[Callable[[], str]]:
    """Send JSBSim's C++ stdout/stderr to a temporary file; yields a function returning it.

    JSBSim prints from C++ (banners, warnings, errors), which Python's ``sys.stdout`` does not
    see; ``--json`` must print nothing but JSON, so file descriptors 1 and 2 are redirected.
    """
    if not enabled:
        yield lambda: ""
        return
    sys.stdout.flush()
    sys.stderr.flush()
    tmp = tempfile.TemporaryFile(mode="w+b")  # noqa: SIM115 - closed in the finally below
    saved = (os.dup(1), os.dup(2))
    os.dup2(tmp.fileno(), 1)
    os.dup2(tmp.fileno(), 2)

    def text() -> str:
        with contextlib.suppress(OSError):
            os.fsync(tmp.fileno())
        tmp.seek(0)
        return tmp.read().decode(errors="replace")

    try:
        yield text
    finally:
        with contextlib.suppress(Exception):
            sys.stdout.flush()
        _flush_c_stdio()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
        tmp.close()


def _flush_c_stdio() -> None:
    """Flush C's stdio buffers (where JSBSim's std::cout output waits) into the redirected descriptors."""
    import ctypes

    with contextlib.suppress(Exception):
        ctypes.CDLL(None).fflush(None)


def last_jsbsim_message(text: str) -> str:
    """The most telling line of JSBSim's console output (for a one-line error)."""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    keys = ("error", "could not", "cannot", "not found", "unable", "failed", "exception", "unknown")
    for ln in reversed(lines):
        low = ln.lower()
        if any(k in low for k in keys):
            return ln.replace("\x1b[0m", "").replace("\x1b[1m", "").replace("\x1b[31m", "")
    return lines[-1] if lines else ""
