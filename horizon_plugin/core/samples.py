"""What one step of a run carries: the truth and inputs the instrument consumed (``/fdm``).

Both producers, the paper's linear ramp and the JSBSim co-simulation, yield
:class:`FdmSample` objects, so the instrument loop, the logger and everything
downstream treat them alike.
"""

from __future__ import annotations

import math
from typing import NamedTuple

__all__ = [
    "CONTROL_FIELDS",
    "FDM_OPTIONAL",
    "FDM_REQUIRED",
    "FDM_SCALAR_FIELDS",
    "FdmSample",
    "option_inputs",
]

#: The names of ``FdmSample.controls``, in order (normalized pilot or autopilot commands).
CONTROL_FIELDS = ("aileron", "elevator", "rudder", "throttle")


class FdmSample(NamedTuple):
    """Truth and instrument inputs at the end of one step (SI units, body axes FRD).

    ``specific_force_body_m_s2`` has the accelerometer sign: level flight is
    about ``(0, 0, -9.8)``. ``controls`` holds normalized commands
    (aileron, elevator, rudder, throttle), ``None`` for runs without an FDM.
    ``suction_inhg`` is the suction of the instrument's air supply where the aircraft has a
    vacuum system (``systems/vacuum/suction-inhg``), NaN where nothing measures it (the rotor
    option then uses its given suction).
    """

    t_s: float
    roll_rad: float
    pitch_rad: float
    heading_rad: float
    p_rad_s: float
    q_rad_s: float
    r_rad_s: float
    turn_rate_rad_s: float
    specific_force_body_m_s2: tuple[float, float, float]
    tas_m_s: float
    altitude_m: float
    alpha_rad: float
    beta_rad: float
    load_factor: float
    controls: tuple[float, float, float, float] | None = None
    suction_inhg: float = math.nan


#: The /fdm fields a message may lack (JSON) or mark as absent (CDR: ``has_controls``, NaN).
FDM_OPTIONAL = ("controls", "suction_inhg")
#: The /fdm fields every message carries, in schema order (all but the optional ones).
FDM_REQUIRED = tuple(f for f in FdmSample._fields if f not in FDM_OPTIONAL)
#: ... of which these are scalars.
FDM_SCALAR_FIELDS = tuple(f for f in FDM_REQUIRED if f != "specific_force_body_m_s2")


def option_inputs(s: FdmSample) -> dict[str, object]:
    """A sample's inputs for the instrument's options, as the step's keyword arguments.

    The body rates (their derivative differenced over the step), heading, speed and height (no
    wind: the true airspeed is the speed over the ground), and a measured suction (the aircraft's
    vacuum system) where there is one, else ``None`` (the instrument's given suction).

    Parameters
    ----------
    s
        The sample.

    Returns
    -------
    dict
        ``body_rates_rad_s``, ``heading_rad``, ``ground_speed_m_s``, ``altitude_m``, ``suction_inhg``.
    """
    return {
        "body_rates_rad_s": (s.p_rad_s, s.q_rad_s, s.r_rad_s),
        "heading_rad": s.heading_rad,
        "ground_speed_m_s": s.tas_m_s,
        "altitude_m": s.altitude_m,
        "suction_inhg": s.suction_inhg if s.suction_inhg == s.suction_inhg else None,
    }
