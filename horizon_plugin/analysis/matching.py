"""The linear ramp that best represents a flight's roll-in (the paper's mu' = c t)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.loop.runner import Collector, drive
from horizon_plugin.paper import model as paper
from horizon_plugin.paper.ramp import RampSpec, ramp_blocks, run_description

from .series import Series, series_from_steps, steady_bank_rad, turn_end_s, value_at

__all__ = ["METHOD_BANK_1S", "METHOD_LSQ", "MatchedRamp", "fit_c_lsq", "fly_matched", "match"]

#: The ways of choosing c.
METHOD_BANK_1S = "bank_at_1s"
METHOD_LSQ = "lsq_turn_rate"


@dataclass(frozen=True)
class MatchedRamp:
    """A ramp matched to a flight: its spec and how c was chosen."""

    spec: RampSpec
    method: str
    c_bank_1s_rad_s2: float
    c_lsq_rad_s2: float
    fit_window_s: float
    steady_bank_deg: float
    speed_m_s: float
    g_m_s2: float

    def description(self) -> dict[str, object]:
        """The fields a matched ramp adds to its log's run description (how c was chosen, from what).

        Returns
        -------
        dict
            The method, both c values (rad/s^2), the fit window (s), and the matched steady bank (deg),
            speed (m/s) and gravity (m/s^2).
        """
        return {
            "matched_c_method": self.method,
            "c_bank_1s_rad_s2": self.c_bank_1s_rad_s2,
            "c_lsq_rad_s2": self.c_lsq_rad_s2,
            "fit_window_s": self.fit_window_s,
            "matched_steady_bank_deg": self.steady_bank_deg,
            "matched_speed_m_s": self.speed_m_s,
            "matched_g_m_s2": self.g_m_s2,
        }


def fit_c_lsq(s: Series, window_s: float) -> float:
    """Least-squares c of mu' = c tau over the roll-in window [0, window_s] (|turn rate|).

    Parameters
    ----------
    s
        The flight.
    window_s
        The end of the fit window, s from the roll-in start.

    Returns
    -------
    float
        c, rad/s^2.

    Raises
    ------
    UserInputError
        Fewer than three samples in the window.
    """
    tau = s.tau_s
    sel = (tau >= 0) & (tau <= window_s)
    if np.count_nonzero(sel) < 3:
        raise UserInputError(f"{s.name}: too few samples in the roll-in window of {window_s:.3f} s to fit c")
    x = tau[sel]
    y = np.abs(s.turn_rate_rad_s[sel])
    return float(np.dot(x, y) / np.dot(x, x))


def match(s: Series, method: str = METHOD_LSQ, duration_s: float | None = None) -> MatchedRamp:
    """The matched ramp of a flight.

    Same speed (the flight's at the roll-in start), same case (the flight's control mode), the
    flight's local gravity (|f| in the lead-in), the same steady bank (mean over the last 10 s of
    the turn), the same lead-in, step and duration. c is chosen

    * ``bank_at_1s``: so the ramp reaches the flight's bank at 1 s after the roll-in start
      (eq. (4) or (6) solved for c), or
    * ``lsq_turn_rate``: by least squares on the flight's turn rate over the roll-in, from its start
      to the time the bank first reaches the steady bank (at least 1 s).

    Parameters
    ----------
    s
        The flight.
    method
        :data:`METHOD_LSQ` or :data:`METHOD_BANK_1S`.
    duration_s
        The ramp's total simulated time, s (default: the flight's).

    Returns
    -------
    MatchedRamp
        The ramp's spec, both values of c and what they were fitted to.

    Raises
    ------
    UserInputError
        An unknown ``method``, or too few samples to fit c.
    """
    case = str(s.run.get("case", "b"))
    if case not in ("a", "b"):
        case = "b"
    bank = steady_bank_rad(s, until_s=turn_end_s(s))
    left = bank < 0
    v0 = value_at(s, s.tas_m_s, 0.0)
    lead = s.t_s < s.roll_in_start_s
    g = (
        float(np.mean(np.linalg.norm(s.specific_force_m_s2[lead], axis=1)))
        if lead.any()
        else paper.G_PAPER_M_S2
    )
    bank1 = abs(value_at(s, s.roll_rad, 1.0))
    c_bank = paper.c_for_bank(math.degrees(bank1), 1.0, case, v0, g)  # type: ignore[arg-type]
    # the roll-in: from its start to the last sample before the bank first reaches the steady bank
    # (at least 1 s, the paper's window)
    reach = np.flatnonzero((s.tau_s >= 0) & (np.abs(s.roll_rad) >= abs(bank) - 1e-12))
    window = max(1.0, float(s.tau_s[reach[0] - 1]) if reach.size and reach[0] > 0 else 1.0)
    c_lsq = fit_c_lsq(s, window)
    c = c_lsq if method == METHOD_LSQ else c_bank
    if method not in (METHOD_LSQ, METHOD_BANK_1S):
        raise UserInputError(f"matching method {method!r}: expected {METHOD_LSQ!r} or {METHOD_BANK_1S!r}")
    dur = float(s.t_s[-1]) if duration_s is None else duration_s
    spec = RampSpec(
        c_rad_s2=c,
        case=case,
        bank_deg=abs(math.degrees(bank)),
        duration_s=dur,
        left=left,
        dt_s=s.dt_s,
        lead_in_s=s.roll_in_start_s,
        v_m_s=v0,
        g_m_s2=g,
    )
    return MatchedRamp(spec, method, c_bank, c_lsq, window, math.degrees(bank), v0, g)


def _matched(s: Series, method: str) -> MatchedRamp:
    """The ramp matched to ``s``, ending where its steady turn ends (before a roll-out)."""
    end = turn_end_s(s)
    return match(s, method, duration_s=end if end < s.t_s[-1] else None)


def fly_matched(
    s: Series, method: str = METHOD_LSQ, params: HorizonParams | None = None
) -> tuple[MatchedRamp, Series]:
    """Fly the matched ramp of a flight through the instrument, in memory (no log).

    The ramp ends where the flight's steady turn ends (before a roll-out).

    Parameters
    ----------
    s
        The flight.
    method
        How c is chosen (see :func:`match`).
    params
        Instrument parameters (default: the paper's).

    Returns
    -------
    tuple of MatchedRamp and Series
        The ramp that was flown and its run, as a log of it would read.
    """
    m = _matched(s, method)
    p = params if params is not None else HorizonParams()
    col = Collector(keep_all=True)
    drive(ramp_blocks(m.spec, p), [col])
    run = {**run_description(m.spec, p), **m.description(), "matched_to": s.name}
    name = f"{s.name} ramp ({method})"
    return m, series_from_steps(name, "ramp", col.fdm, col.out, m.spec.lead_in_s, m.spec.dt_s, run)
