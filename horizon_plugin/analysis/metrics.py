"""The numbers a turn is judged by, computed from a log's columns (the reader API's arrays)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import HorizonOutput, regime_name
from horizon_plugin.log import LogData

__all__ = [
    "ANALYSIS_TOPICS",
    "HEADING_MARKS_DEG",
    "LimitCycle",
    "RunMetrics",
    "Series",
    "differences",
    "fit_circle",
    "index_after_heading",
    "limit_cycle",
    "regime_history",
    "rollout_index",
    "run_metrics",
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


@dataclass(frozen=True)
class RunMetrics:
    """One run's numbers (rad, s; degrees only in the ``*_deg`` names)."""

    name: str
    source: str
    bank_at_1s_deg: float
    time_to_bank_s: float
    steady_bank_deg: float
    peak_sideslip_deg: float
    E_1s_rad: float
    E_10s_rad: float
    tilt_after_turn_rad: dict[str, float]
    roll_error_after_deg: dict[str, float]
    pitch_error_after_deg: dict[str, float]
    peak_roll_error_deg: float
    peak_roll_error_t_s: float
    peak_pitch_error_deg: float
    peak_pitch_error_t_s: float
    max_tilt_rad: float
    regime_history: list[tuple[str, float]]
    tumbled: bool
    matched_c_rad_s2: float | None = None
    matched_c_method: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """The metrics as a JSON-ready dict (field name to value)."""
        return asdict(self)


def run_metrics(s: Series) -> RunMetrics:
    """Every number of the study's table for one run.

    Returns
    -------
    RunMetrics
        Bank, time to bank, sideslip, tilt and attitude errors at 1 s, 10 s and the heading marks,
        the peaks, the regime history and (for a matched ramp) its c.
    """
    tau = s.tau_s
    bank = steady_bank_rad(s, until_s=turn_end_s(s))
    absroll = np.abs(s.roll_rad)
    reach = np.flatnonzero((tau >= 0) & (absroll >= abs(bank) - math.radians(0.5)))
    t_bank = float(tau[reach[0]]) if reach.size else math.nan
    after = tau >= 0
    e_after, re_after, pe_after = {}, {}, {}
    for mark in HEADING_MARKS_DEG:
        k = index_after_heading(s, mark)
        key = f"{mark:.0f}"
        e_after[key] = float(s.tilt_rad[k]) if k is not None else math.nan
        re_after[key] = math.degrees(s.roll_error_rad[k]) if k is not None else math.nan
        pe_after[key] = math.degrees(s.pitch_error_rad[k]) if k is not None else math.nan
    kr = int(np.argmax(np.abs(s.roll_error_rad)))
    kp = int(np.argmax(np.abs(s.pitch_error_rad)))
    run = s.run
    return RunMetrics(
        name=s.name,
        source=s.source,
        bank_at_1s_deg=math.degrees(abs(value_at(s, s.roll_rad, 1.0))),
        time_to_bank_s=t_bank,
        steady_bank_deg=math.degrees(bank),
        peak_sideslip_deg=math.degrees(float(np.max(np.abs(s.beta_rad[after])))) if after.any() else math.nan,
        E_1s_rad=value_at(s, s.tilt_rad, 1.0),
        E_10s_rad=value_at(s, s.tilt_rad, 10.0),
        tilt_after_turn_rad=e_after,
        roll_error_after_deg=re_after,
        pitch_error_after_deg=pe_after,
        peak_roll_error_deg=math.degrees(float(s.roll_error_rad[kr])),
        peak_roll_error_t_s=float(tau[kr]),
        peak_pitch_error_deg=math.degrees(float(s.pitch_error_rad[kp])),
        peak_pitch_error_t_s=float(tau[kp]),
        max_tilt_rad=float(np.max(s.tilt_rad)),
        regime_history=regime_history(s),
        tumbled=bool(np.any(s.tumbled)),
        matched_c_rad_s2=run.get("c_rad_s2") if s.source == "ramp" else None,
        matched_c_method=run.get("matched_c_method") if s.source == "ramp" else None,
    )


def differences(real: RunMetrics, ramp: RunMetrics) -> dict[str, dict[str, float]]:
    """realistic - ramp for the scalar errors, absolute and relative (to the ramp).

    Parameters
    ----------
    real
        The realistic (JSBSim) run's metrics.
    ramp
        The matched ramp's metrics.

    Returns
    -------
    dict
        For each error's name, ``{"realistic", "ramp", "abs", "rel"}`` (``rel`` is NaN where the
        ramp's value is zero or not finite); units as in the name.
    """
    out: dict[str, dict[str, float]] = {}
    pairs = {
        "E_1s_rad": (real.E_1s_rad, ramp.E_1s_rad),
        "E_10s_rad": (real.E_10s_rad, ramp.E_10s_rad),
        "max_tilt_rad": (real.max_tilt_rad, ramp.max_tilt_rad),
        "peak_roll_error_deg": (real.peak_roll_error_deg, ramp.peak_roll_error_deg),
        "peak_pitch_error_deg": (real.peak_pitch_error_deg, ramp.peak_pitch_error_deg),
    }
    for mark in real.tilt_after_turn_rad:
        pairs[f"E_after_{mark}deg_rad"] = (
            real.tilt_after_turn_rad[mark],
            ramp.tilt_after_turn_rad.get(mark, math.nan),
        )
    for key, (a, b) in pairs.items():
        d = a - b
        rel = d / b if b not in (0.0,) and math.isfinite(b) else math.nan
        out[key] = {"realistic": a, "ramp": b, "abs": d, "rel": rel}
    return out


@dataclass(frozen=True)
class LimitCycle:
    """The steady turn's orbit of the tilt (x, y) about the saturated fixed point, by revolution.

    With the turn rate steady (Omega), the paper's regime-III equations turn (x, y) about the fixed
    point x0 = y0 = eps alpha / Omega, which exists while Omega < eps (y0 > alpha). With
    V = 1/2 |(x, y) - (x0, y0)|^2, dV/dt = eps (x - x0)(sat(theta - x) - alpha) +
    eps (y - y0)(alpha - sat(y)) <= 0, strictly negative while |y| < alpha (regime IV): every pass
    through regime IV shrinks the orbit, which settles on the circle about the fixed point that
    just touches y = alpha, of radius eps alpha / Omega - alpha (the limit cycle). The tilt on it
    spans sqrt(2) x0 -+ that radius.

    Attributes
    ----------
    turn_rate_rad_s, eps_per_s, alpha_rad
        Omega (the mean |heading rate| of the steady turn) and the instrument's parameters.
    period_s
        2 pi / Omega.
    fixed_point_rad
        eps alpha / Omega (x0 = y0).
    radius_analytic_rad
        eps alpha / Omega - alpha, the limit cycle's radius.
    regime_iii_exists
        Omega < eps.
    revolution_start_s
        Start of each whole revolution fitted (time from the run start).
    radius_rad, centre_x_rad, centre_y_rad
        Least-squares circle through the (x, y) of each whole revolution (x taken positive toward
        the turn).
    last_tilt_min_rad, last_tilt_max_rad
        The tilt's range over the last whole revolution.
    """

    turn_rate_rad_s: float
    eps_per_s: float
    alpha_rad: float
    period_s: float
    fixed_point_rad: float
    radius_analytic_rad: float
    regime_iii_exists: bool
    revolution_start_s: tuple[float, ...]
    radius_rad: tuple[float, ...]
    centre_x_rad: tuple[float, ...]
    centre_y_rad: tuple[float, ...]
    last_tilt_min_rad: float
    last_tilt_max_rad: float

    @property
    def tilt_min_analytic_rad(self) -> float:
        """Smallest tilt on the analytic limit cycle, sqrt(2) x0 - radius."""
        return math.sqrt(2.0) * self.fixed_point_rad - self.radius_analytic_rad

    @property
    def tilt_max_analytic_rad(self) -> float:
        """Largest tilt on the analytic limit cycle, sqrt(2) x0 + radius."""
        return math.sqrt(2.0) * self.fixed_point_rad + self.radius_analytic_rad

    @property
    def revolutions(self) -> int:
        """How many whole revolutions were fitted."""
        return len(self.radius_rad)


def fit_circle(x_rad: np.ndarray, y_rad: np.ndarray) -> tuple[float, float, float]:
    """Least-squares (algebraic, Kasa) circle through points: centre x, centre y, radius (rad).

    Parameters
    ----------
    x_rad, y_rad
        The points' coordinates, rad.

    Returns
    -------
    tuple of float
        Centre x, centre y and radius, rad.
    """
    a_mat = np.column_stack([x_rad, y_rad, np.ones_like(x_rad)])
    sol, *_ = np.linalg.lstsq(a_mat, x_rad * x_rad + y_rad * y_rad, rcond=None)
    cx, cy = float(sol[0] / 2), float(sol[1] / 2)
    return cx, cy, math.sqrt(max(float(sol[2]) + cx * cx + cy * cy, 0.0))


def limit_cycle(
    s: Series, start_s: float, end_s: float, turn_rate_rad_s: float, eps_per_s: float, alpha_rad: float
) -> LimitCycle:
    """The orbit of a steady turn, fitted over every whole revolution in [start_s, end_s].

    Parameters
    ----------
    s
        The run.
    start_s, end_s
        The steady turn's span (time from the run start); revolutions of 2 pi / Omega are counted
        from ``start_s``.
    turn_rate_rad_s
        Omega, rad/s (> 0).
    eps_per_s, alpha_rad
        The instrument's erection constant and saturation angle.

    Returns
    -------
    LimitCycle
        The analytic limit cycle beside the fitted revolutions (none if the span is shorter than one).
    """
    omega = abs(turn_rate_rad_s)
    period = 2 * math.pi / omega
    fp = eps_per_s * alpha_rad / omega
    sign = 1.0 if float(np.mean(s.roll_rad[(s.t_s >= start_s) & (s.t_s <= end_s)])) >= 0 else -1.0
    x, y = sign * s.tilt_x_rad, s.tilt_y_rad
    starts, radii, cxs, cys = [], [], [], []
    lo = hi = math.nan
    n_rev = int((end_s - start_s) // period)
    for i in range(n_rev):
        t0 = start_s + i * period
        sel = (s.t_s >= t0) & (s.t_s < t0 + period)
        cx, cy, r = fit_circle(x[sel], y[sel])
        starts.append(t0)
        radii.append(r)
        cxs.append(cx)
        cys.append(cy)
        lo, hi = float(np.min(s.tilt_rad[sel])), float(np.max(s.tilt_rad[sel]))
    return LimitCycle(
        turn_rate_rad_s=omega,
        eps_per_s=eps_per_s,
        alpha_rad=alpha_rad,
        period_s=period,
        fixed_point_rad=fp,
        radius_analytic_rad=fp - alpha_rad,
        regime_iii_exists=omega < eps_per_s,
        revolution_start_s=tuple(starts),
        radius_rad=tuple(radii),
        centre_x_rad=tuple(cxs),
        centre_y_rad=tuple(cys),
        last_tilt_min_rad=lo,
        last_tilt_max_rad=hi,
    )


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
