"""What the instrument shows: the apparent vertical, the indicated attitude, the gimbal stops, the latch.

The indicated roll and pitch are the aircraft's Euler roll and pitch measured from the gyro's
vertical instead of the true one (the gimbal angles of an outer-roll, inner-pitch horizon). When
the indicated pitch or roll passes its limit the rotor housing hits its stop: the spin axis is
dragged with the case (clamped to the limit) and ``tumbled`` latches; it clears only when the gyro
has re-erected to within ``alpha`` of the apparent vertical with both gimbals inside their limits.
Plain Python, compiled by :mod:`.kernel`.
"""

from __future__ import annotations

import math

from .erection import wrap

__all__ = [
    "apparent_vertical",
    "body_to_heading",
    "indicated",
    "indicated_attitude",
    "latch",
    "spin_axis_from_gimbals",
    "stops",
]


def body_to_heading(
    x: float, y: float, z: float, cphi: float, sphi: float, cth: float, sth: float
) -> tuple[float, float, float]:
    """A body-axes vector (forward, right, down) in the heading frame (right, forward, up).

    The vector is turned to the level frame by ``R2(theta)^T R1(phi)^T``.

    Parameters
    ----------
    x, y, z
        The vector in body axes.
    cphi, sphi, cth, sth
        The cosines and sines of the true roll and pitch.
    """
    v1 = cphi * y - sphi * z
    v2 = sphi * y + cphi * z
    h_fwd = cth * x + sth * v2
    h_down = -sth * x + cth * v2
    return v1, h_fwd, -h_down


def apparent_vertical(
    fx_m_s2: float, fy_m_s2: float, fz_m_s2: float, roll_rad: float, pitch_rad: float
) -> tuple[float, float, float, float]:
    """The apparent vertical in the paper's frame.

    The specific force ``f`` (accelerometer sign, body axes forward-right-down;
    level flight gives ``(0, 0, -g)``) points along the apparent "up". It is
    rotated to the level heading frame by the true pitch and roll.

    Parameters
    ----------
    fx_m_s2, fy_m_s2, fz_m_s2
        The specific force in body axes (forward, right, down), m/s^2.
    roll_rad, pitch_rad
        The true roll and pitch.

    Returns
    -------
    ax, ay, az, norm
        Components (right, forward, up) of ``f`` in the heading frame, m/s^2,
        and its magnitude.
    """
    ax, ay, az = body_to_heading(
        fx_m_s2,
        fy_m_s2,
        fz_m_s2,
        math.cos(roll_rad),
        math.sin(roll_rad),
        math.cos(pitch_rad),
        math.sin(pitch_rad),
    )
    return ax, ay, az, math.sqrt(ax * ax + ay * ay + az * az)


def indicated(
    sx: float, sy: float, sz: float, cphi: float, sphi: float, cth: float, sth: float
) -> tuple[float, float]:
    """:func:`indicated_attitude` from the cosines and sines of the true roll and pitch.

    Parameters
    ----------
    sx, sy, sz
        The spin axis (right, forward, up) in the heading frame, unit.
    cphi, sphi, cth, sth
        The cosines and sines of the true roll and pitch.
    """
    # up in level FRD: (forward, right, down) = (sy, sx, -sz), then R1(phi) R2(theta)
    w_x = cth * sy + sth * sz
    w_z = sth * sy - cth * sz
    u_y = cphi * sx + sphi * w_z
    u_z = -sphi * sx + cphi * w_z
    u_x = max(-1.0, min(1.0, w_x))
    return math.atan2(-u_y, -u_z), math.asin(u_x)


def indicated_attitude(
    sx: float, sy: float, sz: float, roll_rad: float, pitch_rad: float
) -> tuple[float, float]:
    """Roll and pitch of the aircraft measured from the gyro's vertical ``s``.

    The gyro's "up" is expressed in body axes, ``u_b = R1(phi) R2(theta) up_h``,
    and read like the true up vector: pitch = asin(u_x), roll = atan2(-u_y, -u_z).
    For ``s = (0, 0, 1)`` this returns the true Euler roll and pitch exactly.
    These are also the gimbal angles of an outer-roll, inner-pitch horizon.

    Parameters
    ----------
    sx, sy, sz
        The spin axis (right, forward, up) in the heading frame, a unit vector.
    roll_rad, pitch_rad
        The true roll and pitch.

    Returns
    -------
    roll_rad, pitch_rad
        The indicated roll and pitch.
    """
    return indicated(
        sx, sy, sz, math.cos(roll_rad), math.sin(roll_rad), math.cos(pitch_rad), math.sin(pitch_rad)
    )


def spin_axis_from_gimbals(
    roll_g_rad: float, pitch_g_rad: float, cphi: float, sphi: float, cth: float, sth: float
) -> tuple[float, float, float]:
    """The spin axis (heading frame) for given gimbal angles, the inverse of :func:`indicated`.

    Builds the body-axes up vector from the gimbal angles and turns it to the heading frame.

    Parameters
    ----------
    roll_g_rad, pitch_g_rad
        The gimbal angles (the indicated roll and pitch).
    cphi, sphi, cth, sth
        The cosines and sines of the true roll and pitch.
    """
    cg = math.cos(pitch_g_rad)
    return body_to_heading(
        math.sin(pitch_g_rad), -math.sin(roll_g_rad) * cg, -math.cos(roll_g_rad) * cg, cphi, sphi, cth, sth
    )


def stops(
    sx: float,
    sy: float,
    sz: float,
    tx_rad: float,
    ty_rad: float,
    cphi: float,
    sphi: float,
    cth: float,
    sth: float,
    pitch_limit_rad: float,
    roll_limit_rad: float,
) -> tuple[float, float, float, float, float, bool, float, float]:
    """The indicated attitude and the gimbal stops.

    At a stop the indication is clamped to it and the spin axis dragged with the case.

    Parameters
    ----------
    sx, sy, sz, tx_rad, ty_rad
        The spin axis and its angles ``atan2(sx, sz)``, ``atan2(sy, sz)``.
    cphi, sphi, cth, sth
        The cosines and sines of the true roll and pitch.
    pitch_limit_rad, roll_limit_rad
        The gimbal stops.

    Returns
    -------
    tuple
        The spin axis, its angles, whether a stop was hit, and the indicated roll and pitch.
    """
    ind_roll, ind_pitch = indicated(sx, sy, sz, cphi, sphi, cth, sth)
    hit_stop = abs(ind_pitch) > pitch_limit_rad or abs(ind_roll) > roll_limit_rad
    if hit_stop:
        ind_pitch = max(-pitch_limit_rad, min(pitch_limit_rad, ind_pitch))
        ind_roll = max(-roll_limit_rad, min(roll_limit_rad, ind_roll))
        sx, sy, sz = spin_axis_from_gimbals(ind_roll, ind_pitch, cphi, sphi, cth, sth)
        tx_rad = math.atan2(sx, sz)
        ty_rad = math.atan2(sy, sz)
    return sx, sy, sz, tx_rad, ty_rad, hit_stop, ind_roll, ind_pitch


def latch(
    tumbled: bool,
    hit_stop: bool,
    erect: bool,
    tx_rad: float,
    ty_rad: float,
    ax1_rad: float,
    ay1_rad: float,
    alpha_rad: float,
) -> tuple[bool, bool, bool]:
    """The saturation flags and the tumble latch: set at a stop, cleared once re-erected within alpha.

    Parameters
    ----------
    tumbled
        The latch before the step.
    hit_stop
        Whether the step hit a gimbal stop.
    erect
        False with no specific force (no erection, no saturation).
    tx_rad, ty_rad
        The spin axis's angles after the step.
    ax1_rad, ay1_rad
        The apparent vertical's angles.
    alpha_rad
        The angle at which a vane port saturates.

    Returns
    -------
    tumbled, x_saturated, y_saturated
        The latch after the step and the two vane ports' saturation.
    """
    if hit_stop:
        tumbled = True
    if erect:
        ex = wrap(ax1_rad - tx_rad)
        ey = wrap(ay1_rad - ty_rad)
        x_sat = abs(ex) >= alpha_rad
        y_sat = abs(ey) >= alpha_rad
        if tumbled and not (hit_stop or x_sat or y_sat):
            tumbled = False
    else:
        x_sat = False
        y_sat = False
    return tumbled, x_sat, y_sat
