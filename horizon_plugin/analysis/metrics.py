"""The numbers a turn is judged by (:class:`RunMetrics`), computed from a run's :class:`Series`."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .cycle_fit import LimitCycle, fit_circle, limit_cycle
from .series import (
    ANALYSIS_TOPICS,
    HEADING_MARKS_DEG,
    Series,
    index_after_heading,
    regime_history,
    rollout_index,
    series,
    series_from_steps,
    steady_bank_rad,
    turn_end_s,
    value_at,
)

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
