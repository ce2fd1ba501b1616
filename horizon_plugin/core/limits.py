"""Bounds on what a command may be asked to do, checked before it starts.

A value outside its range is refused with the option, the value and the range; a run whose size
would exceed a sane bound (steps, and so log size and time; sweep points) is refused with the
estimate, and each bound has an option that raises it (``--max-steps``, ``--max-points``).
"""

from __future__ import annotations

import argparse
import math
import os

from .errors import UserInputError

__all__ = [
    "MAX_POINTS",
    "MAX_STEPS",
    "check_args",
    "check_points",
    "check_steps",
    "default_jobs",
]


#: Default bound on the steps of one run (about 4.6 h simulated at 120 Hz, ~0.7 GB of log).
MAX_STEPS = 2_000_000
#: Default bound on the points of one sweep.
MAX_POINTS = 10_000
#: Log bytes per step (zstd chunks of /fdm, /horizon and two /tf messages; measured ~330 B).
LOG_BYTES_PER_STEP = 350
#: Largest local worker count accepted for ``-j``.
MAX_JOBS = 256

#: Ranges of the numeric options: attribute -> (low, high, low inclusive, what it is). The
#: instrument's flags' ranges are its parameters' table's (``check_args``' ``more``).
RANGES: dict[str, tuple[float, float, bool, str]] = {
    # (no upper bound on a time, no lower bound on a step: the step count is bounded, --max-steps)
    "duration_s": (0.0, math.inf, False, "a simulated time in seconds"),
    "dt_s": (0.0, 1.0, False, "a step in seconds"),
    "lead_in_s": (0.0, 1e6, True, "a time in seconds"),
    "speed_kmh": (50.0, 1500.0, True, "a speed in km/h"),
    "c": (0.0, 100.0, False, "a ramp rate in rad/s^2"),
    "bank_deg": (0.0, 89.0, False, "a bank in degrees"),
    "speed": (0.0, 1000.0, False, "a playback speed (1 = real time)"),
}
#: Integer options: attribute -> (low, high, what it is).
INT_RANGES: dict[str, tuple[int, int, str]] = {
    "repeats": (1, 1000, "a number of runs"),
    "jobs": (1, MAX_JOBS, "a number of worker processes"),
    "max_steps": (1, 10**12, "a number of steps"),
    "max_points": (1, 10**9, "a number of points"),
    "fps": (1, 50, "a number of frames per second"),
    "max_frames": (1, 10**6, "a number of frames"),
    "max_file_bytes": (1, 2**62, "a file size in bytes"),
}


def _flag(attr: str) -> str:
    return "-j/--jobs" if attr == "jobs" else "--" + attr.replace("_", "-")


def check_args(
    args: argparse.Namespace, more: dict[str, tuple[float, float, bool, str]] | None = None
) -> None:
    """Refuse a numeric option outside its range (one line naming the option, value and range).

    Parameters
    ----------
    args
        The parsed command line.
    more
        Ranges of further options, checked after :data:`RANGES` (attribute -> as there).
    """
    for attr, (lo, hi, lo_incl, what) in {**RANGES, **(more or {})}.items():
        v = getattr(args, attr, None)
        if v is None:
            continue
        ok = math.isfinite(v) and (v >= lo if lo_incl else v > lo) and v <= hi
        if not ok:
            low = f"[{lo:g}" if lo_incl else f"({lo:g}"
            raise UserInputError(f"{_flag(attr)} {v!r}: expected {what} in {low}, {hi:g}]")
    for attr, (ilo, ihi, what) in INT_RANGES.items():
        n = getattr(args, attr, None)
        if n is not None and not (ilo <= n <= ihi):
            raise UserInputError(f"{_flag(attr)} {n}: expected {what} from {ilo} to {ihi}")


def human_bytes(n: float) -> str:
    """``n`` bytes as a short human figure (``1.2 GB``)."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1000 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1000
    return f"{n:.3g} PB"  # pragma: no cover


def check_steps(what: str, span_s: float, dt_s: float, max_steps: int | None) -> int:
    """Refuse a run of more than ``max_steps`` steps (default :data:`MAX_STEPS`); returns the count.

    Parameters
    ----------
    what
        What is run, for the message (a file, ``ramp``).
    span_s, dt_s
        The simulated time and the step, s.
    max_steps
        The bound (``--max-steps``); ``None`` for the default.
    """
    limit = MAX_STEPS if max_steps is None else max_steps
    steps = span_s / dt_s if dt_s > 0 else math.inf
    if not (math.isfinite(steps) and steps <= limit):
        raise UserInputError(
            f"{what}: {span_s:.6g} s at dt = {dt_s:.6g} s is {steps:.3g} steps (a log of about "
            f"{human_bytes(steps * LOG_BYTES_PER_STEP)}), more than the limit of {limit} steps; "
            "pass --max-steps N to allow it"
        )
    return int(steps)


def check_points(what: str, n_points: int, max_points: int | None) -> None:
    """Refuse a sweep of more than ``max_points`` points (default :data:`MAX_POINTS`).

    Parameters
    ----------
    what
        The config, for the message.
    n_points
        The points the grid would expand to.
    max_points
        The bound (``--max-points``); the default if ``None``.
    """
    limit = MAX_POINTS if max_points is None else max_points
    if n_points > limit:
        raise UserInputError(
            f"{what}: the grid has {n_points:.3g} points, more than the limit of {limit}; "
            "pass --max-points N to allow it"
        )


def default_jobs() -> int:
    """Local worker processes when ``-j`` is not given: the machine's cores."""
    return os.cpu_count() or 1
