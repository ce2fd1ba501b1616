"""pythonfmu 0.7.0's FMI library emptied of its interpreter state at process exit (its double free)."""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import sys
from pathlib import Path

from .fmu_interface import MODEL_NAME

__all__ = ["release_at_exit"]

#: The FMU libraries whose pythonfmu state is released when the Python process exits.
_RELEASED_AT_EXIT: set[str] = set()


def release_at_exit(resources: str) -> None:
    """Have the FMU's library drop its interpreter state when this Python process exits.

    pythonfmu 0.7.0's library (which stays loaded once used) frees its static interpreter state at
    process exit and then, in its unload hook, frees it again through the destroyed pointer: a
    double free that corrupts the heap of the master's process (an intermittent abort at exit,
    "corrupted double-linked list"). Calling its exported ``finalizePythonInterpreter`` from an
    ``atexit`` handler empties that state first, so both of those find nothing to free. Done only
    where the host program is a Python interpreter: where pythonfmu started Python itself (a
    master that is not a Python program), that function finalizes Python, which must not happen
    from inside Python's own exit.

    Parameters
    ----------
    resources
        The FMU's unpacked ``resources`` folder (its library is ``../binaries/linux64/``).
    """
    lib = Path(resources).parent / "binaries" / "linux64" / f"{MODEL_NAME}.so"
    if not sys.platform.startswith("linux") or not getattr(sys, "orig_argv", None) or not lib.is_file():
        return
    if str(lib) not in _RELEASED_AT_EXIT:
        _RELEASED_AT_EXIT.add(str(lib))
        atexit.register(_release, str(lib))


def _release(lib: str) -> None:
    """Call the library's ``finalizePythonInterpreter`` (it then holds no state to free twice)."""
    with contextlib.suppress(OSError, AttributeError):  # not loadable, or not pythonfmu's: nothing to do
        ctypes.CDLL(lib).finalizePythonInterpreter()
