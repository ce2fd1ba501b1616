"""Handling checks of an aircraft flown by the co-simulation: roll rate, stall, Dutch roll (developer tool).

Each check starts from the trimmed level flight of a scenario script (its lead-in) and flies an
open-loop manoeuvre, so the numbers describe the airframe, not the autopilot. The numbers of
aircraft/README.md's validation table: ``python tools/handling.py``; tests/test_handling.py holds
them to the class of the aircraft.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from horizon_plugin.core import properties as P
from horizon_plugin.flight import PROJECT_SCRIPTS_DIR, Cosim, captured_output

BASE_SCRIPT = PROJECT_SCRIPTS_DIR / "turn_entry_25deg_1s_case_b.xml"


@dataclass(frozen=True)
class Handling:
    """The handling numbers of an aircraft at a trim point."""

    max_roll_rate_deg_s: float
    time_to_30deg_bank_s: float
    stall_speed_kmh: float
    cl_max: float
    dutch_roll_period_s: float
    dutch_roll_damping_ratio: float


def _fly(c: Cosim, seconds: float, record: list[P.Prop]) -> np.ndarray:
    """Fly ``seconds`` open-loop; rows of (time, each recorded property in SI)."""
    fdm = c.fdm
    dt = float(fdm.get_delta_t())
    rows = []
    with captured_output(not c.verbose):
        for _ in range(int(round(seconds / dt))):
            fdm.run()
            rows.append([fdm.get_sim_time()] + [P.si(fdm, prop) for prop in record])
    return np.array(rows)


def roll_rate(script: Path = BASE_SCRIPT) -> tuple[float, float]:
    """Full aileron from trimmed flight, rudder and pitch free: max roll rate (deg/s), time to 30 deg."""
    with Cosim(script) as c:
        c.load()
        fdm = c.fdm
        fdm[P.AP_ENGAGED.name] = 0.0
        fdm[P.AILERON_CMD.name] = 1.0
        rec = _fly(c, 2.0, [P.P, P.ROLL])
    t = rec[:, 0] - rec[0, 0]
    k30 = int(np.argmax(np.degrees(rec[:, 2]) >= 30.0))
    return math.degrees(float(rec[:, 1].max())), float(t[k30])


def stall(script: Path = BASE_SCRIPT) -> tuple[float, float]:
    """Throttle closed and altitude held by the elevator until the wing stalls: V at CLmax, CLmax."""
    with Cosim(script) as c:
        c.load()
        fdm = c.fdm
        P.set_si(fdm, P.AP_SPEED_SETPOINT, 30.0 * P.FT_TO_M)  # 30 ft/s: the autothrottle closes the throttle
        rec = _fly(
            c,
            90.0,
            [P.TAS, P.DYNAMIC_PRESSURE, P.WING_AREA, P.FORCE_AERO["z"], P.FORCE_AERO["x"], P.ALPHA],
        )
    qs = rec[:, 2] * rec[:, 3]
    a = rec[:, 6]
    lift = -(rec[:, 4] * np.cos(a) - rec[:, 5] * np.sin(a))  # body z/x aero forces -> lift
    cl = lift / np.where(qs > 1, qs, np.nan)
    k = int(np.nanargmax(cl))
    return float(rec[k, 1] * 3.6), float(cl[k])


def dutch_roll(script: Path = BASE_SCRIPT) -> tuple[float, float]:
    """A rudder pulse with the controls then fixed (autopilot off): period (s) and damping ratio."""
    with Cosim(script) as c:
        c.load()
        fdm = c.fdm
        fdm[P.AP_ENGAGED.name] = 0.0
        r0 = fdm[P.RUDDER_CMD.name]
        fdm[P.RUDDER_CMD.name] = r0 + 0.3
        _fly(c, 0.3, [])
        fdm[P.RUDDER_CMD.name] = r0
        rec = _fly(c, 12.0, [P.BETA])
    t, b = rec[:, 0], rec[:, 1]
    b = b - np.mean(b[-240:])
    peaks = [i for i in range(1, len(b) - 1) if b[i] > b[i - 1] and b[i] >= b[i + 1] and b[i] > 0]
    peaks = [i for i in peaks if b[i] > 0.05 * b[peaks[0]]] if peaks else []
    if len(peaks) < 2:
        return math.nan, math.nan
    period = float(np.mean(np.diff(t[peaks[:4]])))
    delta = float(np.log(b[peaks[0]] / b[peaks[1]]))  # logarithmic decrement
    zeta = delta / math.sqrt(4 * math.pi**2 + delta**2)
    return period, zeta


def check(script: Path = BASE_SCRIPT) -> Handling:
    """All three checks."""
    p, t30 = roll_rate(script)
    vs, clmax = stall(script)
    period, zeta = dutch_roll(script)
    return Handling(p, t30, vs, clmax, period, zeta)


if __name__ == "__main__":  # pragma: no cover - the numbers of aircraft/README.md
    print(check())
