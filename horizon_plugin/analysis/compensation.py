"""The compensating tilt: the rotor's forward pre-tilt that best cancels a turn's error, from the model.

With the rotor tilted forward in its case by ``delta`` (``HorizonParams.compensating_tilt_rad``)
the case's axis sees the frame's rotation ``Omega`` about an axis tilted by ``delta``; in a turn
this adds ``Omega * delta`` across the heading to the case's drift, against the lateral
erection toward the apparent vertical. In the paper's small-angle equations, with the lateral
vane port saturated (the steady turn's apparent vertical is a bank angle away, far beyond
``alpha``), the case stays on the true vertical when the two balance:

    Omega * delta = eps * alpha,   delta = eps * alpha / Omega.

:func:`optimal_tilt` does not assume this: it flies the turn (the paper's linear-ramp roll-in and
the steady turn) through the instrument for a grid of tilts, refining the grid around the best,
and returns the tilt that minimises the largest tilt of the flight, beside the small-angle
value. Both signs of turn are compensated by the same forward tilt (``Omega`` and the apparent
vertical change sign together), but only at the one turn rate it was chosen for.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.limits import check_steps
from horizon_plugin.instrument.batch import prepare, replay_batch
from horizon_plugin.instrument.params import HorizonParams
from horizon_plugin.paper import model as paper
from horizon_plugin.paper.ramp import RampSpec, samples

__all__ = ["CompensationResult", "optimal_tilt", "small_angle_tilt"]


def small_angle_tilt(params: HorizonParams, turn_rate_rad_s: float) -> float:
    """The small-angle balance ``delta = eps * alpha / Omega`` of a steady turn, rad.

    Parameters
    ----------
    params
        The instrument (its ``eps_per_s`` and ``alpha_rad``).
    turn_rate_rad_s
        The steady turn's rate, rad/s (either sign).

    Returns
    -------
    float
        The forward pre-tilt, rad.
    """
    if not (math.isfinite(turn_rate_rad_s) and turn_rate_rad_s != 0.0):
        raise ValueError(f"turn_rate_rad_s = {turn_rate_rad_s!r}: expected a finite non-zero rate")
    return params.eps_per_s * params.alpha_rad / abs(turn_rate_rad_s)


@dataclass(frozen=True)
class CompensationResult:
    """The compensating tilt for one turn, and what it does.

    Parameters
    ----------
    bank_rad, speed_m_s, turn_rate_rad_s
        The steady turn it was chosen for.
    roll_in_c_rad_s2
        The ramp rate of the roll-in flown, rad/s^2.
    small_angle_tilt_rad
        ``eps * alpha / Omega``, rad.
    optimal_tilt_rad
        The tilt that minimises the largest tilt of the flight, rad (to ``resolution_rad``).
    resolution_rad
        The last grid's spacing, rad.
    max_tilt_rad, max_tilt_uncompensated_rad
        The largest tilt of the flight with the optimal tilt and without one, rad.
    E_1s_rad, E_1s_uncompensated_rad
        The tilt one second after the roll-in start, with and without, rad.
    tilt_end_rad, tilt_end_uncompensated_rad
        The tilt at the end of the turn, with and without, rad.
    """

    bank_rad: float
    speed_m_s: float
    turn_rate_rad_s: float
    roll_in_c_rad_s2: float
    small_angle_tilt_rad: float
    optimal_tilt_rad: float
    resolution_rad: float
    max_tilt_rad: float
    max_tilt_uncompensated_rad: float
    E_1s_rad: float
    E_1s_uncompensated_rad: float
    tilt_end_rad: float
    tilt_end_uncompensated_rad: float

    def to_dict(self) -> dict[str, Any]:
        """The result as a JSON-ready dict."""
        return asdict(self)


def optimal_tilt(
    params: HorizonParams | None = None,
    bank_rad: float = math.radians(25.0),
    speed_m_s: float = paper.V_PAPER_M_S,
    roll_in_c_rad_s2: float = 0.05,
    turn_s: float = 120.0,
    grid: int = 41,
    rounds: int = 4,
    max_steps: int | None = None,
) -> CompensationResult:
    """The forward pre-tilt that minimises the largest tilt of a roll-in and steady turn.

    The flight is the paper's linear ramp (case b, constant speed) to ``bank_rad`` and ``turn_s``
    of steady turn after a 2 s level lead-in; each round replays it (one batch of ``grid``
    tilts) over a bracket that shrinks around the best tilt so far, starting at ``[0, 3 x]`` the
    small-angle value.

    Parameters
    ----------
    params
        The instrument (the paper's if omitted); its own ``compensating_tilt_rad`` is ignored.
    bank_rad
        The steady bank, rad (right; a left turn has the same optimum).
    speed_m_s
        The speed, m/s.
    roll_in_c_rad_s2
        The ramp rate of the turn rate, rad/s^2.
    turn_s
        Steady turn flown after the roll-in starts, s.
    grid
        Tilts per round (>= 5).
    rounds
        Refinements (>= 1).
    max_steps
        The bound on the flight's steps (:func:`horizon_plugin.core.limits.check_steps`; ``None``, the
        default bound).

    Returns
    -------
    CompensationResult
        The optimum and its effect on the roll-in and the turn.

    Raises
    ------
    UserInputError
        The best tilt lies at the model's 30 deg limit (a slow turn), where no optimum is found;
        the ramp does not reach the bank within ``turn_s``; the flight has more than ``max_steps``.
    """
    base = replace(params if params is not None else HorizonParams(), compensating_tilt_rad=0.0)
    if base.transforms_inputs:
        raise ValueError("optimal_tilt: the instrument's other options must be off (the paper's frame)")
    if grid < 5 or rounds < 1:
        raise ValueError(
            f"optimal_tilt: grid = {grid}, rounds = {rounds}: expected grid >= 5 and rounds >= 1"
        )
    spec = RampSpec(
        c_rad_s2=roll_in_c_rad_s2,
        case="b",
        bank_deg=math.degrees(bank_rad),
        duration_s=2.0 + turn_s,
        v_m_s=speed_m_s,
    )
    if not spec.roll_in_time_s < turn_s:
        raise UserInputError(
            f"--c {roll_in_c_rad_s2:g}: the ramp takes {spec.roll_in_time_s:.3g} s to reach the "
            f"{math.degrees(bank_rad):g} deg bank, not within the {turn_s:g} s turn (--turn-s); expected a "
            "turn the ramp reaches"
        )
    check_steps("compensate", spec.duration_s, spec.dt_s, max_steps)
    flight = list(samples(spec))
    inputs = prepare(flight, spec.dt_s, base.min_specific_force_m_s2)
    omega = paper.G_PAPER_M_S2 * math.tan(bank_rad) / speed_m_s
    guess = small_angle_tilt(base, omega)
    times = (spec.lead_in_s + 1.0, float(inputs.t_s[-1]))
    lo, hi = 0.0, min(3.0 * guess, math.pi / 6)
    best = 0.0
    step = hi - lo
    for _ in range(rounds):
        tilts = np.linspace(lo, hi, grid)
        res = replay_batch(inputs, [replace(base, compensating_tilt_rad=float(d)) for d in tilts], times)
        k = int(np.argmin(res.max_tilt_rad))
        best = float(tilts[k])
        step = float(tilts[1] - tilts[0])
        lo, hi = max(0.0, best - step), min(math.pi / 6, best + step)
    if best >= math.pi / 6 - step:
        raise UserInputError(
            f"a {math.degrees(bank_rad):g} deg turn at {speed_m_s * 3.6:g} km/h: the best pre-tilt lies at "
            "or beyond the 30 deg the model allows (small-angle eps alpha / Omega = "
            f"{math.degrees(guess):.1f} deg); a compensating tilt suits a faster turn"
        )
    res = replay_batch(inputs, [base, replace(base, compensating_tilt_rad=best)], times)
    return CompensationResult(
        bank_rad=bank_rad,
        speed_m_s=speed_m_s,
        turn_rate_rad_s=omega,
        roll_in_c_rad_s2=roll_in_c_rad_s2,
        small_angle_tilt_rad=guess,
        optimal_tilt_rad=best,
        resolution_rad=step,
        max_tilt_rad=float(res.max_tilt_rad[1]),
        max_tilt_uncompensated_rad=float(res.max_tilt_rad[0]),
        E_1s_rad=float(res.tilt_at_rad[0, 1]),
        E_1s_uncompensated_rad=float(res.tilt_at_rad[0, 0]),
        tilt_end_rad=float(res.tilt_at_rad[1, 1]),
        tilt_end_uncompensated_rad=float(res.tilt_at_rad[1, 0]),
    )
