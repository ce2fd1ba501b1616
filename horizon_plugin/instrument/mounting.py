"""Where the instrument sits and what rotation it senses: pure math for the instrument's options.

Two input transforms of :class:`~horizon_plugin.instrument.gyro.GyroHorizon`, each off by
default (the paper's idealised instrument: a point at the centre of gravity, in a frame turning
with the heading rate only):

* **Location** (:func:`specific_force_at`): the specific force at the instrument's position
  ``r`` (body axes forward-right-down, metres from the CG) is the CG's plus the acceleration of
  that point relative to the CG, ``f = f_cg + w_dot x r + w x (w x r)`` (body rates ``w``).
* **Inertial rotation** (:func:`frame_rate`): the rotor holds its axis in inertial space, so the
  heading frame turns, relative to it, with the Earth's rate and the transport rate (the local
  level frame turning as the aircraft moves over the curved Earth) besides the heading rate.

The physics and its approximations are written out in ``docs/instrument_options.md``. This
module imports nothing but :mod:`math`.
"""

from __future__ import annotations

import math

__all__ = [
    "A5M4_EYEPOINT_M",
    "A5M4_PANEL_M",
    "EARTH_RATE_RAD_S",
    "WGS84_A_M",
    "WGS84_E2",
    "frame_rate",
    "located_inputs",
    "rotor_erection",
    "rotor_speed",
    "specific_force_at",
]

#: The Earth's rotation rate relative to inertial space, rad/s (WGS 84: 7.292115e-5).
EARTH_RATE_RAD_S = 7.292115e-5
#: WGS 84 semi-major axis, m.
WGS84_A_M = 6378137.0
#: WGS 84 first eccentricity squared.
WGS84_E2 = 6.69437999014e-3

#: The A5M4's EYEPOINT from its CG, body axes (forward, right, down), m. From ``a5m4.xml``
#: (structural frame x aft, z up): EYEPOINT (3.10, 0, 0.75) m; the loaded CG JSBSim computes from
#: the empty-weight CG (2.16, 0, -0.10) and the point masses and fuel is (2.183, 0, -0.076) m
#: (``inertia/cg-x-in``, ``inertia/cg-z-in`` after ``run_ic`` with the shipped initial
#: conditions). The eye is thus 0.917 m *behind* and 0.826 m above the CG.
A5M4_EYEPOINT_M = (-0.917, 0.0, -0.826)
#: The A5M4's instrument panel (the horizon's face) from its CG, body axes, m: an estimate, the
#: EYEPOINT moved 0.60 m forward and 0.15 m down (a fighter's panel at arm's length, below the eye;
#: no drawing of the A5M4's cockpit was at hand). Documented in ``docs/instrument_options.md``.
A5M4_PANEL_M = (-0.317, 0.0, -0.676)


def specific_force_at(
    f_m_s2: tuple[float, float, float],
    rates_rad_s: tuple[float, float, float],
    accel_rad_s2: tuple[float, float, float],
    r_m: tuple[float, float, float],
) -> tuple[float, float, float]:
    """The specific force at a point ``r`` from the CG: ``f_cg + w_dot x r + w x (w x r)``.

    Parameters
    ----------
    f_m_s2
        Specific force at the CG, body axes (forward, right, down), accelerometer sign, m/s^2.
    rates_rad_s
        Body rates ``(p, q, r)``, rad/s.
    accel_rad_s2
        Body angular accelerations ``(p_dot, q_dot, r_dot)``, rad/s^2.
    r_m
        The point from the CG, body axes (forward, right, down), m.

    Returns
    -------
    tuple of float
        The specific force at the point, body axes, m/s^2.
    """
    p, q, r = rates_rad_s
    pd, qd, rd = accel_rad_s2
    x, y, z = r_m
    # w x r
    cx = q * z - r * y
    cy = r * x - p * z
    cz = p * y - q * x
    return (
        f_m_s2[0] + (qd * z - rd * y) + (q * cz - r * cy),
        f_m_s2[1] + (rd * x - pd * z) + (r * cx - p * cz),
        f_m_s2[2] + (pd * y - qd * x) + (p * cy - q * cx),
    )


def frame_rate(
    latitude_rad: float, heading_rad: float, ground_speed_m_s: float, altitude_m: float
) -> tuple[float, float, float]:
    """The local level frame's rotation relative to inertial space, in the heading frame.

    Earth rate plus transport rate, ``w_ie + w_en``, without the heading rate (which the
    instrument already takes as its input). The velocity over the ground is taken along the
    heading, level (no wind, no climb); the latitude is held fixed over the run.

    Parameters
    ----------
    latitude_rad
        Geodetic latitude, rad.
    heading_rad
        True heading, rad.
    ground_speed_m_s
        Speed over the ground, m/s.
    altitude_m
        Height above the ellipsoid, m.

    Returns
    -------
    right, forward, up
        Components of the rotation rate along the heading frame's axes, rad/s.
    """
    sl = math.sin(latitude_rad)
    cl = math.cos(latitude_rad)
    d = 1.0 - WGS84_E2 * sl * sl
    r_n = WGS84_A_M / math.sqrt(d) + altitude_m  # prime vertical (east-west) radius
    r_m = WGS84_A_M * (1.0 - WGS84_E2) / (d * math.sqrt(d)) + altitude_m  # meridian radius
    sp = math.sin(heading_rad)
    cp = math.cos(heading_rad)
    v_n = ground_speed_m_s * cp
    v_e = ground_speed_m_s * sp
    # NED components: Earth rate (W cos L, 0, -W sin L) + transport (vE/RN, -vN/RM, -vE tan L/RN)
    n = EARTH_RATE_RAD_S * cl + v_e / r_n
    e = -v_n / r_m
    dn = -EARTH_RATE_RAD_S * sl - v_e * math.tan(latitude_rad) / r_n
    return (-n * sp + e * cp, n * cp + e * sp, -dn)


def located_inputs(
    prev_rates: tuple[float, float, float] | None,
    dt_s: float,
    rates: tuple[float, float, float] | None,
    accel: tuple[float, float, float] | None,
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The body rates and angular accelerations the location option uses (shared with the kernel's wrapper).

    Parameters
    ----------
    prev_rates
        The rates of the previous step (``None`` before the first).
    dt_s
        The step, s.
    rates
        The step's body rates, rad/s (``None``: zero).
    accel
        The step's angular accelerations, rad/s^2 (``None``: differenced from the rates).

    Returns
    -------
    rates, accel
        As floats.
    """
    w = (0.0, 0.0, 0.0) if rates is None else (float(rates[0]), float(rates[1]), float(rates[2]))
    if not all(math.isfinite(v) for v in w):
        raise ValueError(f"instrument input body_rates_rad_s = {rates!r}: expected finite numbers")
    if accel is not None:
        a = (float(accel[0]), float(accel[1]), float(accel[2]))
        if not all(math.isfinite(v) for v in a):
            raise ValueError(f"instrument input body_accel_rad_s2 = {accel!r}: expected finite numbers")
    elif prev_rates is None or dt_s <= 0.0:
        a = (0.0, 0.0, 0.0)
    else:
        a = ((w[0] - prev_rates[0]) / dt_s, (w[1] - prev_rates[1]) / dt_s, (w[2] - prev_rates[2]) / dt_s)
    return w, a


def rotor_speed(speed_frac: float, suction_ratio: float, dt_s: float, up_s: float, down_s: float) -> float:
    """The rotor's speed after ``dt_s``: first order toward the suction's steady speed.

    The air turbine's steady speed is taken proportional to the suction (``suction_ratio`` of
    normal: full speed at normal suction); the speed approaches it with the time constant
    ``up_s`` when rising and ``down_s`` when falling, exactly for a suction held over the step.

    Parameters
    ----------
    speed_frac
        The speed at the step's start, fraction of full.
    suction_ratio
        The suction over the normal suction.
    dt_s
        The step, s.
    up_s, down_s
        The spin-up and run-down time constants, s.

    Returns
    -------
    float
        The speed at the step's end, fraction of full.
    """
    target = suction_ratio
    tau = up_s if target > speed_frac else down_s
    return target + (speed_frac - target) * math.exp(-dt_s / tau)


def rotor_erection(eps_per_s: float, suction_ratio: float, speed_frac: float, min_speed_frac: float) -> float:
    """The erection constant for the rotor's speed and the suction: jet torque over angular momentum.

    The vanes' air jets' torque is taken proportional to the suction and the rotor's angular
    momentum to its speed, so ``eps = eps_normal * suction_ratio / speed_frac``; below
    ``min_speed_frac`` the gyro holds no vertical and there is no erection (0).

    Parameters
    ----------
    eps_per_s
        The erection constant at normal suction and full speed, 1/s.
    suction_ratio
        The suction over the normal suction.
    speed_frac
        The rotor's speed, fraction of full.
    min_speed_frac
        The speed below which the gyro holds no vertical.

    Returns
    -------
    float
        The erection constant, 1/s.
    """
    if speed_frac < min_speed_frac:
        return 0.0
    return eps_per_s * suction_ratio / speed_frac
