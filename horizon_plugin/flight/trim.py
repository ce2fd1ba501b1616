"""Trim and settle: straight and level flight found, then flown by the roll-in autopilot.

JSBSim 1.3.3's own trim fails for this piston model (JSBSim issue #1440: the engine's inputs are
not refreshed while the trim iterates, so the throttle has no effect). The project trims on top
of JSBSim: a root find (scipy ``hybr``) over angle of attack, elevator, sideslip, aileron and
rudder that zeroes the lateral and vertical forces and the moments at the requested speed and
altitude, each evaluation refreshing the engine inputs with one ``run()`` and solving the
engine's steady state (``FGPropulsion::GetSteadyState``) before ``run_ic()``; then the
autopilot flies it (:func:`settle`) until the engine's manifold pressure and the throttle have
settled. Stock aircraft use JSBSim's own trim where it works.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import RunFailedError

__all__ = [
    "SETTLE_S",
    "TrimResult",
    "engage_autopilot",
    "jsbsim_trim",
    "set_trimmed_state",
    "settle",
    "trim_level",
]


@dataclass(frozen=True)
class TrimResult:
    """Straight and level trim: the controls and attitude found, and how well."""

    tas_m_s: float
    altitude_m: float
    alpha_rad: float
    beta_rad: float
    elevator_norm: float
    throttle_norm: float
    aileron_norm: float
    rudder_norm: float
    max_residual: float
    evaluations: int
    method: str = "project root find (scipy hybr) over alpha, elevator, throttle, beta, aileron, rudder"

    def to_dict(self) -> dict[str, Any]:
        """The trim as a JSON-ready dict (field name to value, SI units and normalized controls)."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


#: A static trim is converged when every residual is below this: forces / weight, moments / (weight x 1 ft).
TRIM_TOLERANCE = 1e-5
#: ... and usable as the start of :func:`settle` below this.
STATIC_ACCEPT = 0.2


def _equilibrium_residual(fdm: Any) -> list[float]:
    """Body forces and moments (aero + propulsion + gravity) over the weight, with zero rates."""
    # a ratio of forces (and of moments to weight x 1 ft): read in JSBSim's own units
    w = fdm[P.WEIGHT.name]
    th, ph = fdm[P.PITCH.name], fdm[P.ROLL.name]
    gx, gy, gz = -w * math.sin(th), w * math.cos(th) * math.sin(ph), w * math.cos(th) * math.cos(ph)
    out = []
    for axis, grav in (("x", gx), ("y", gy), ("z", gz)):
        out.append((fdm[P.FORCE_AERO[axis].name] + fdm[P.FORCE_PROP[axis].name] + grav) / w)
    for axis in ("l", "m", "n"):
        out.append((fdm[P.MOMENT_AERO[axis].name] + fdm[P.MOMENT_PROP[axis].name]) / w)
    return out


def trim_level(
    fdm: Any, tas_m_s: float, altitude_m: float, heading_rad: float = 0.0, throttle_guess: float = 0.75
) -> TrimResult:
    """Static part of the trim: the attitude and control surfaces of straight and level flight.

    A root find (scipy ``hybr``) over angle of attack, elevator, sideslip, aileron and rudder zeroes
    the lateral and vertical forces and the three moments at the requested speed and altitude with
    the engine at ``throttle_guess``. The throttle is left to :func:`settle`: JSBSim's steady-state
    engine solution does not respond to the throttle here (JSBSim issue #1440), so the fore-aft
    balance is found by flying.

    Parameters
    ----------
    fdm
        The JSBSim FDM, its aircraft loaded.
    tas_m_s
        True airspeed, m/s.
    altitude_m
        Altitude above sea level, m.
    heading_rad
        Heading, rad.
    throttle_guess
        The normalized throttle the engine is held at (0-1).

    Returns
    -------
    TrimResult
        The controls and attitude found, with the largest residual.

    Raises
    ------
    RunFailedError
        The residual stays above the tolerance: the aircraft cannot hold level flight there.
    """
    from scipy.optimize import root

    set_trimmed_state(
        fdm, TrimResult(tas_m_s, altitude_m, 0.0, 0.0, 0.0, throttle_guess, 0.0, 0.0, 0.0, 0), heading_rad
    )
    fdm.run_ic()
    fdm[P.MIXTURE_CMD.name] = 1.0
    fdm[P.ADVANCE_CMD.name] = 1.0
    fdm[P.SET_RUNNING.name] = -1
    prop = fdm.get_propulsion()
    count = [0]

    def evaluate(x: np.ndarray) -> list[float]:
        a, de, b, da, dr = (float(v) for v in x)
        count[0] += 1
        set_trimmed_state(
            fdm, TrimResult(tas_m_s, altitude_m, a, b, de, throttle_guess, da, dr, 0.0, 0), heading_rad
        )
        fdm.run_ic()
        fdm.run()  # refreshes the engine's inputs
        prop.get_steady_state()
        fdm.run_ic()
        return _equilibrium_residual(fdm)[1:]

    best: tuple[float, np.ndarray] | None = None
    for guess in ([0.01, 0.0, 0.0, 0.0, 0.0], [0.05, -0.2, 0.0, 0.0, 0.0], [0.0, 0.1, 0.0, 0.0, 0.0]):
        sol = root(evaluate, np.array(guess), method="hybr")
        resid = float(np.max(np.abs(evaluate(sol.x))))
        if best is None or resid < best[0]:
            best = (resid, sol.x)
        if resid < TRIM_TOLERANCE:
            break
    assert best is not None
    resid, x = best
    evaluate(x)
    a, de, b, da, dr = (float(v) for v in x)
    if not (resid < STATIC_ACCEPT and abs(de) <= 1 and abs(da) <= 1 and abs(dr) <= 1 and abs(a) < 0.3):
        raise RunFailedError(
            f"trim failed at {tas_m_s * 3.6:.1f} km/h, {altitude_m:.0f} m: residual {resid:.3g} of the "
            f"weight (alpha {math.degrees(a):.2f} deg, elevator {de:.3f}); the aircraft cannot hold level "
            "flight there (give a speed and altitude it flies with --speed-kmh and --altitude-m)"
        )
    return TrimResult(
        tas_m_s,
        altitude_m,
        a,
        b,
        de,
        throttle_guess,
        da,
        dr,
        resid,
        count[0],
        "project root find (scipy hybr) over alpha, elevator, beta, aileron, rudder",
    )


def set_trimmed_state(fdm: Any, trim: TrimResult, heading_rad: float) -> None:
    """Initial conditions and controls of a trim (level flight, wings level).

    Parameters
    ----------
    fdm
        The JSBSim FDM.
    trim
        The trim to set.
    heading_rad
        Heading, rad.
    """
    fdm[P.IC_VT.name] = trim.tas_m_s / P.FT_TO_M
    fdm[P.IC_H.name] = trim.altitude_m / P.FT_TO_M
    fdm[P.IC_GAMMA.name] = 0.0
    fdm[P.IC_ALPHA.name] = trim.alpha_rad
    fdm[P.IC_BETA.name] = trim.beta_rad
    fdm[P.IC_PHI.name] = 0.0
    fdm[P.IC_PSI.name] = heading_rad
    fdm[P.IC_P.name] = 0.0
    fdm[P.IC_Q.name] = 0.0
    fdm[P.IC_R.name] = 0.0
    fdm[P.ELEVATOR_CMD.name] = trim.elevator_norm
    fdm[P.THROTTLE_CMD.name] = trim.throttle_norm
    fdm[P.AILERON_CMD.name] = trim.aileron_norm
    fdm[P.RUDDER_CMD.name] = trim.rudder_norm


def jsbsim_trim(fdm: Any, tas_m_s: float, altitude_m: float, heading_rad: float) -> TrimResult | None:
    """JSBSim's own full trim (``do_trim(1)``) at level flight; ``None`` if it fails.

    Parameters
    ----------
    fdm
        The JSBSim FDM, its aircraft loaded.
    tas_m_s
        True airspeed, m/s.
    altitude_m
        Altitude above sea level, m.
    heading_rad
        Heading, rad.

    Returns
    -------
    TrimResult or None
        The trim JSBSim found, ``None`` if it failed.
    """
    set_trimmed_state(
        fdm, TrimResult(tas_m_s, altitude_m, 0.02, 0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 0), heading_rad
    )
    fdm[P.MIXTURE_CMD.name] = 1.0
    fdm[P.SET_RUNNING.name] = -1
    fdm.run_ic()
    try:
        fdm.do_trim(1)
    except Exception:
        return None
    resid = float(np.max(np.abs(_equilibrium_residual(fdm))))
    return TrimResult(
        fdm[P.TAS.name] * P.FT_TO_M,
        fdm[P.ALTITUDE.name] * P.FT_TO_M,
        fdm[P.ALPHA.name],
        fdm[P.BETA.name],
        fdm[P.ELEVATOR_CMD.name],
        fdm[P.THROTTLE_CMD.name],
        fdm[P.AILERON_CMD.name],
        fdm[P.RUDDER_CMD.name],
        resid,
        0,
        "JSBSim trim (full)",
    )


#: Simulated time the autopilot flies the trimmed aircraft before the scenario starts, s.
SETTLE_S = 90.0


def settle(fdm: Any, trim: TrimResult, duration_s: float) -> TrimResult:
    """Fly the trimmed aircraft with the roll-in autopilot holding speed, altitude and wings level.

    The static trim cannot solve the piston engine's manifold-pressure lag (JSBSim's steady-state
    engine solution keeps its initial manifold pressure); flying settles it.

    Parameters
    ----------
    fdm
        The JSBSim FDM, in the trimmed state.
    trim
        The static trim.
    duration_s
        How long to fly, s.

    Returns
    -------
    TrimResult
        The trim as flown at the end, with its largest residual acceleration over the last second.
    """
    dt = float(fdm.get_delta_t())
    n = int(round(duration_s / dt))
    tail = int(round(1.0 / dt))
    worst = 0.0
    for k in range(n):
        # run() returns False once the sim time passes the script's end, but it still flies; the
        # clock is set back to the script's start afterwards
        fdm.run()
        if k >= n - tail:
            acc = max(abs(fdm[P.UDOT.name]), abs(fdm[P.VDOT.name]), abs(fdm[P.WDOT.name])) * P.FT_TO_M
            worst = max(worst, acc)
    v = fdm[P.TAS.name] * P.FT_TO_M
    h = fdm[P.ALTITUDE.name] * P.FT_TO_M
    if worst > 0.05 or abs(v - trim.tas_m_s) > 0.5 or abs(h - trim.altitude_m) > 5.0:
        raise RunFailedError(
            f"trim failed: after {duration_s:.0f} s of holding level flight the aircraft is at "
            f"{v * 3.6:.1f} km/h, {h:.1f} m with accelerations up to {worst:.3f} m/s^2 (wanted "
            f"{trim.tas_m_s * 3.6:.1f} km/h, {trim.altitude_m:.0f} m)"
        )
    return TrimResult(
        v,
        h,
        fdm[P.ALPHA.name],
        fdm[P.BETA.name],
        fdm[P.ELEVATOR_POS.name],
        fdm[P.THROTTLE_POS.name],
        fdm[P.AILERON_POS.name],
        fdm[P.RUDDER_POS.name],
        worst,
        trim.evaluations,
        trim.method + f", then flown {duration_s:.0f} s with the autopilot holding it",
    )


def engage_autopilot(fdm: Any, trim: TrimResult, case: str = "b") -> bool:
    """Give the project's roll-in autopilot its setpoints and engage it (if the aircraft has it).

    It is engaged in the scenario's control mode (``case``), so the lead-in is flown, and settled,
    by the same control laws as the turn.

    Parameters
    ----------
    fdm
        The JSBSim FDM.
    trim
        The trim whose speed, altitude and throttle become the setpoints.
    case
        ``"a"`` (constant angle of attack) or ``"b"`` (constant speed).

    Returns
    -------
    bool
        Whether the aircraft has the autopilot (and it was engaged).
    """
    pm = fdm.get_property_manager()
    has_ap = pm.hasNode(P.AP_ALT_SETPOINT.name)
    if not has_ap:
        return False
    fdm[P.AP_ALT_SETPOINT.name] = trim.altitude_m / P.FT_TO_M
    fdm[P.AP_SPEED_SETPOINT.name] = trim.tas_m_s / P.FT_TO_M
    fdm[P.AP_THROTTLE_TRIM.name] = trim.throttle_norm
    fdm[P.AP_BANK_CMD.name] = 0.0
    fdm[P.AP_BANK_HOLD.name] = 1.0
    fdm[P.AP_COORDINATION.name] = 1.0
    fdm[P.AP_MODE_CASE_A.name] = 1.0 if case == "a" else 0.0
    fdm[P.AP_ENGAGED.name] = 1.0
    return True
