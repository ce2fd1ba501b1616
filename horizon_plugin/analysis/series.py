"""A run's columns as the study reads them (:class:`Series`), from a log or from memory, and lookups."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import HorizonOutput, regime_name
from horizon_plugin.log import LogData

__all__ = [
    "ANALYSIS_TOPICS",
    "HEADING_MARKS_DEG",
    "Series",
    "index_after_heading",
    "regime_history",
    "rollout_index",
    "series",
    "series_from_steps",
    "steady_bank_rad",
    "turn_end_s",
    "value_at",
]

#: the topics the analysis reads (skipping /tf halves the decoding)
ANALYSIS_TOPICS = ("/fdm", "/horizon")

#: heading changes (deg) at which the errors are reported
HEADING_MARKS_DEG = (90.0, 180.0, 270.0, 360.0)


@dataclass(frozen=True)
class Series:
    """The columns of one run that the study uses, time from the run start (SI units, rad)."""

    name: str
    source: str
    t_s: np.ndarray
    roll_rad: np.ndarray
    pitch_rad: np.ndarray
    heading_change_rad: np.ndarray
    turn_rate_rad_s: np.ndarray
    beta_rad: np.ndarray
    tas_m_s: np.ndarray
    specific_force_m_s2: np.ndarray
    tilt_rad: np.ndarray
    tilt_x_rad: np.ndarray
    tilt_y_rad: np.ndarray
    roll_error_rad: np.ndarray
    pitch_error_rad: np.ndarray
    apparent_vertical_tilt_rad: np.ndarray
    regime: np.ndarray
    tumbled: np.ndarray
    roll_in_start_s: float
    dt_s: float
    run: dict[str, Any] = field(repr=False)
    #: the height above sea level, m (``None`` where the run kept none)
    altitude_m: np.ndarray | None = field(default=None, repr=False)

    @property
    def tau_s(self) -> np.ndarray:
        """Time from the roll-in start."""
        return self.t_s - self.roll_in_start_s

    @property
    def indicated_roll_rad(self) -> np.ndarray:
        """The bank the horizon shows: true + (indicated - true)."""
        return self.roll_rad + self.roll_error_rad

    @property
    def indicated_pitch_rad(self) -> np.ndarray:
        """The pitch the horizon shows: true + (indicated - true)."""
        return self.pitch_rad + self.pitch_error_rad


def series(log: LogData, name: str | None = None) -> Series:
    """A log's columns as a :class:`Series`.

    Parameters
    ----------
    log
        A log read with its /fdm and /horizon topics.
    name
        The run's name (default: the log's file stem).

    Returns
    -------
    Series
        The columns, the heading change counted from the roll-in start.
    """
    fdm, hor = log.topic("/fdm"), log.topic("/horizon")
    t = fdm["t_s"]
    hdg = np.unwrap(fdm["heading_rad"])
    k0 = int(np.searchsorted(t, log.roll_in_start_s))
    k0 = min(k0, len(t) - 1)
    return Series(
        name=name or log.path.stem,
        source=str(log.run.get("source")),
        t_s=t,
        roll_rad=fdm["roll_rad"],
        pitch_rad=fdm["pitch_rad"],
        heading_change_rad=hdg - hdg[k0],
        turn_rate_rad_s=fdm["turn_rate_rad_s"],
        beta_rad=fdm["beta_rad"],
        tas_m_s=fdm["tas_m_s"],
        specific_force_m_s2=fdm["specific_force_body_m_s2"],
        tilt_rad=hor["tilt_rad"],
        tilt_x_rad=hor["tilt_x_rad"],
        tilt_y_rad=hor["tilt_y_rad"],
        roll_error_rad=hor["roll_error_rad"],
        pitch_error_rad=hor["pitch_error_rad"],
        apparent_vertical_tilt_rad=hor["apparent_vertical_tilt_rad"],
        regime=hor["regime"],
        tumbled=hor["tumbled"],
        roll_in_start_s=log.roll_in_start_s,
        dt_s=log.dt_s,
        run=log.run,
        altitude_m=fdm.get("altitude_m"),
    )


def value_at(s: Series, values: np.ndarray, tau_s: float) -> float:
    """A column at a time after the roll-in start (linear interpolation; NaN past the end).

    Parameters
    ----------
    s
        The run.
    values
        One of its columns (one value per step).
    tau_s
        Time from the roll-in start, s.

    Returns
    -------
    float
        The interpolated value, NaN outside the run.
    """
    t = s.roll_in_start_s + tau_s
    if not (s.t_s[0] <= t <= s.t_s[-1]):
        return math.nan
    return float(np.interp(t, s.t_s, values))


def index_after_heading(s: Series, change_deg: float) -> int | None:
    """First step at which the heading has changed by ``change_deg`` (either direction).

    Parameters
    ----------
    s
        The run.
    change_deg
        The heading change since the roll-in start, deg.

    Returns
    -------
    int or None
        The step's index, ``None`` if the heading never changes that much.
    """
    hit = np.flatnonzero(np.abs(np.degrees(s.heading_change_rad)) >= change_deg)
    return int(hit[0]) if hit.size else None


def regime_history(s: Series) -> list[tuple[str, float]]:
    """(regime, start time from the roll-in start) for every change of regime.

    Returns
    -------
    list of (str, float)
        The regime's name ("I"-"IV", for text) and its start, s from the roll-in start; the first
        entry is the run's start.
    """
    r = s.regime
    if r.size == 0:
        return []
    change = np.flatnonzero(r[1:] != r[:-1]) + 1
    starts = np.concatenate([[0], change])
    return [(regime_name(int(r[i])), float(s.tau_s[i])) for i in starts]


def rollout_index(s: Series) -> int | None:
    """The first step, later than 5 s into the turn, with the bank back under 5 deg (a roll-out).

    Returns
    -------
    int or None
        The step's index, ``None`` if the run has no roll-out.
    """
    after = np.flatnonzero((s.tau_s > 5.0) & (np.abs(s.roll_rad) <= math.radians(5)))
    return int(after[0]) if after.size else None


def turn_end_s(s: Series) -> float:
    """The end of the steady turn: 2 s before the roll-out if there is one, else the end of the run.

    Returns
    -------
    float
        Time from the run start, s.
    """
    k = rollout_index(s)
    return float(s.t_s[k] - 2.0) if k is not None else float(s.t_s[-1])


def steady_bank_rad(s: Series, tail_s: float = 10.0, until_s: float | None = None) -> float:
    """The mean bank over the last ``tail_s`` seconds (before ``until_s`` if given).

    Parameters
    ----------
    s
        The run.
    tail_s
        Length of the averaging window, s.
    until_s
        End of the window, s from the run start (default: the end of the run).

    Returns
    -------
    float
        The mean roll, rad (signed).
    """
    end = s.t_s[-1] if until_s is None else until_s
    sel = (s.t_s >= end - tail_s) & (s.t_s <= end)
    return float(np.mean(s.roll_rad[sel]))


def series_from_steps(
    name: str,
    source: str,
    fdm: Sequence[FdmSample],
    out: Sequence[HorizonOutput],
    roll_in_start_s: float,
    dt_s: float,
    run: dict[str, Any],
) -> Series:
    """A run held in memory (a collector's samples and outputs) as a :class:`Series`, no log needed.

    Parameters
    ----------
    name
        The run's name.
    source
        What produced it (``"jsbsim"``, ``"ramp"``, ``"replay"``).
    fdm
        The samples, one per step.
    out
        The instrument's outputs, one per sample.
    roll_in_start_s
        The roll-in start, s from the run start.
    dt_s
        The step, s.
    run
        The run description (as a log's ``run.json``).

    Returns
    -------
    Series
        The columns, the heading change counted from the roll-in start.
    """

    def col(values: Iterable[float]) -> np.ndarray:
        return np.fromiter(values, float, len(fdm))

    t = col(f.t_s for f in fdm)
    hdg = np.unwrap(col(f.heading_rad for f in fdm))
    k0 = min(int(np.searchsorted(t, roll_in_start_s)), len(t) - 1)
    return Series(
        name=name,
        source=source,
        t_s=t,
        roll_rad=col(f.roll_rad for f in fdm),
        pitch_rad=col(f.pitch_rad for f in fdm),
        heading_change_rad=hdg - hdg[k0],
        turn_rate_rad_s=col(f.turn_rate_rad_s for f in fdm),
        beta_rad=col(f.beta_rad for f in fdm),
        tas_m_s=col(f.tas_m_s for f in fdm),
        specific_force_m_s2=np.array([f.specific_force_body_m_s2 for f in fdm], float),
        tilt_rad=col(o.tilt_rad for o in out),
        tilt_x_rad=col(o.tilt_x_rad for o in out),
        tilt_y_rad=col(o.tilt_y_rad for o in out),
        roll_error_rad=col(o.roll_error_rad for o in out),
        pitch_error_rad=col(o.pitch_error_rad for o in out),
        apparent_vertical_tilt_rad=col(o.apparent_vertical_tilt_rad for o in out),
        regime=np.array([o.regime for o in out], dtype=np.int64),
        tumbled=np.array([o.tumbled for o in out], bool),
        roll_in_start_s=roll_in_start_s,
        dt_s=dt_s,
        run=run,
        altitude_m=col(f.altitude_m for f in fdm),
    )
