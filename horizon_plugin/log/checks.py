"""What a log's contents must be before anything is computed from them: the run description's
numbers in range, the numeric fields finite, one message of each per step, and time running
forward by the logged step.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.limits import RANGES
from horizon_plugin.core.samples import FDM_SCALAR_FIELDS
from horizon_plugin.instrument.params import HorizonParams

from .schema import HORIZON_FLOAT_FIELDS, RUN_ATTACHMENT, TOPIC_FDM, TOPIC_HORIZON

__all__ = ["DT_TOLERANCE", "LogError", "TruncatedLogError", "check_columns", "check_run", "check_times"]

#: How far one step of a log's ``t_s`` may differ from its logged ``dt_s``, as a fraction of it.
DT_TOLERANCE = 0.01


class LogError(UserInputError):
    """A log that cannot be read as asked (exit status 2)."""


class TruncatedLogError(LogError):
    """A log cut mid-write or damaged: ``messages`` could be read, up to ``last_time_s``."""

    def __init__(self, message: str, messages: int, last_time_s: float) -> None:
        super().__init__(message)
        self.messages = messages
        self.last_time_s = last_time_s


def _is_number(v: object) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float))


def check_run(p: Path, run: dict[str, Any]) -> None:
    """Check a run description: ``dt_s`` a step in (0, 1] s, ``roll_in_start_s`` finite (or None),
    and the ``instrument`` parameters within :class:`~horizon_plugin.instrument.params.HorizonParams`' ranges.

    Parameters
    ----------
    p
        The log (named in the :class:`LogError` raised for a value that is not).
    run
        Its run description (``run.json``).
    """
    dt = run.get("dt_s")
    _, dt_max_s, _, _ = RANGES["dt_s"]
    if not _is_number(dt) or not (math.isfinite(dt) and 0 < dt <= dt_max_s):
        raise LogError(
            f"{p}: {RUN_ATTACHMENT} dt_s = {dt!r}, expected a step in seconds in (0, {dt_max_s:g}]"
        )
    t0 = run.get("roll_in_start_s", 0.0)
    if t0 is not None and (not _is_number(t0) or not math.isfinite(t0)):
        raise LogError(f"{p}: {RUN_ATTACHMENT} roll_in_start_s = {t0!r}, expected a time in seconds")
    inst = run.get("instrument")
    if inst is None:
        return
    if not isinstance(inst, dict):
        raise LogError(f"{p}: {RUN_ATTACHMENT} instrument = {inst!r}, expected an object of parameters")
    try:
        HorizonParams.from_dict(inst)
    except (TypeError, ValueError) as exc:
        why = str(exc).replace("HorizonParams.", "instrument.")
        raise LogError(f"{p}: {RUN_ATTACHMENT} {why}") from None


def check_columns(p: Path, cols: dict[str, dict[str, np.ndarray]], complete: bool) -> None:
    """/fdm and /horizon as decoded: numeric fields numeric and finite, one message of each per step.

    Parameters
    ----------
    p
        The log, for the messages.
    cols
        Its topics' columns.
    complete
        Whether the log is whole (a cut one may hold one /fdm message more than /horizon).
    """
    wanted = {
        TOPIC_FDM: (*FDM_SCALAR_FIELDS, "specific_force_body_m_s2"),
        TOPIC_HORIZON: ("t_s", *HORIZON_FLOAT_FIELDS),
    }
    for topic, fields in wanted.items():
        c = cols.get(topic)
        if not c:
            continue
        for k in fields:
            v = c.get(k)
            if v is None:
                raise LogError(f"{p}: {topic} has no field {k!r}")
            if v.dtype.kind != "f":
                raise LogError(f"{p}: {topic} field {k} holds {v.dtype.name} values, expected numbers")
            bad = np.flatnonzero(~np.isfinite(v.reshape(v.shape[0], -1)).all(axis=1))
            if bad.size:
                raise LogError(
                    f"{p}: {topic} field {k} is null or not finite in message {int(bad[0])}, "
                    "expected a number"
                )
    if cols.get(TOPIC_FDM) and cols.get(TOPIC_HORIZON):
        n_fdm, n_hor = len(cols[TOPIC_FDM]["t_s"]), len(cols[TOPIC_HORIZON]["t_s"])
        if abs(n_fdm - n_hor) > (0 if complete else 1):
            raise LogError(
                f"{p}: /horizon has {n_hor} messages but /fdm has {n_fdm}, expected one of each per step"
            )


def check_times(p: Path, cols: dict[str, dict[str, np.ndarray]], dt_s: float) -> None:
    """/fdm's and /horizon's ``t_s`` rising by the logged step, each step within
    :data:`DT_TOLERANCE` of ``dt_s``, and the two topics at the same instants.

    Parameters
    ----------
    p
        The log, for the messages.
    cols
        Its topics' columns (checked by :func:`check_columns`).
    dt_s
        The run description's step, s.
    """
    for topic in (TOPIC_FDM, TOPIC_HORIZON):
        t_s = cols.get(topic, {}).get("t_s")
        if t_s is None or t_s.size < 2:
            continue
        step_s = np.diff(t_s)
        back = np.flatnonzero(step_s <= 0)
        if back.size:
            i = int(back[0]) + 1
            raise LogError(
                f"{p}: {topic} t_s goes from {t_s[i - 1]:.6g} s to {t_s[i]:.6g} s at message {i}, "
                "expected time to run forward"
            )
        off = np.flatnonzero(np.abs(step_s - dt_s) > DT_TOLERANCE * dt_s)
        if off.size:
            i = int(off[0]) + 1
            raise LogError(
                f"{p}: {topic} t_s steps by {step_s[i - 1]:.6g} s at message {i}, but {RUN_ATTACHMENT} "
                f"dt_s = {dt_s:.6g} s; expected every step within {DT_TOLERANCE:.0%} of dt_s"
            )
    fdm_t_s = cols.get(TOPIC_FDM, {}).get("t_s")
    hor_t_s = cols.get(TOPIC_HORIZON, {}).get("t_s")
    if fdm_t_s is not None and hor_t_s is not None:
        n = min(fdm_t_s.size, hor_t_s.size)
        apart = np.flatnonzero(np.abs(fdm_t_s[:n] - hor_t_s[:n]) > DT_TOLERANCE * dt_s)
        if apart.size:
            i = int(apart[0])
            raise LogError(
                f"{p}: message {i} of /fdm is at t = {fdm_t_s[i]:.6g} s and of /horizon at "
                f"{hor_t_s[i]:.6g} s, expected the same step"
            )
