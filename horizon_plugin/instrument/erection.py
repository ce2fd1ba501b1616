"""The spin axis's rate: the frame's rotation and the vanes' erection toward the apparent vertical.

The state is the spin axis ``s`` (right, forward, up) in the paper's frame, a level frame turning
with the heading. Its rate is ``ds/dt = Omega x s`` with ``Omega = (-r_y + h_x, r_x + h_y, w)``:
``w`` the heading rate (the paper's ``-mu' y`` and ``+mu' x``), ``r = eps sat_alpha(e)`` the
erection, where ``e`` is the angle from the spin axis to the apparent vertical about each housing
axis, saturating at ``eps * alpha``, and ``(h_x, h_y)`` the frame's horizontal rotation (the
inertial-rotation option, else 0). Plain Python, compiled by :mod:`.kernel`.
"""

from __future__ import annotations

from .layout import PI, TWO_PI

__all__ = ["rate", "wrap"]


def wrap(angle_rad: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    if -PI <= angle_rad < PI:
        return angle_rad
    return (angle_rad + PI) % TWO_PI - PI


def rate(
    sx: float,
    sy: float,
    sz: float,
    tx_rad: float,
    ty_rad: float,
    w_rad_s: float,
    ax_rad: float,
    ay_rad: float,
    options: tuple[bool, float, float, float, float, float, float, float],
) -> tuple[float, float, float]:
    """The spin axis's rate ``ds/dt = Omega x s``.

    Parameters
    ----------
    sx, sy, sz
        The spin axis (right, forward, up), unit.
    tx_rad, ty_rad
        Its angles ``atan2(sx, sz)``, ``atan2(sy, sz)``.
    w_rad_s
        The heading rate.
    ax_rad, ay_rad
        The apparent vertical's angles (as ``tx_rad, ty_rad``).
    options
        ``(erect, eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft)``:
        ``erect`` False with no specific force (no erection); the erection constant and the angle
        at which a vane port saturates; the frame's horizontal rotation (the inertial-rotation
        option, else 0); the compensating tilt's cosine and sine (the case, vanes and bar follow
        the heading and the rotor is tilted forward in it by delta, so the case's axis sees the
        frame's rotation ``(h_x, h_y, w)`` turned about the right axis by delta); ``fore_aft``
        1.0, or 0.0 for lateral erection only.

    Returns
    -------
    tuple of float
        ``ds/dt``, 1/s.
    """
    erect, eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft = options
    if erect:
        ex = ax_rad - tx_rad
        ey = ay_rad - ty_rad
        if not -PI <= ex < PI:
            ex = wrap(ex)
        if not -PI <= ey < PI:
            ey = wrap(ey)
        rx = eps_per_s * (alpha_rad if ex > alpha_rad else (-alpha_rad if ex < -alpha_rad else ex))
        ry = eps_per_s * (alpha_rad if ey > alpha_rad else (-alpha_rad if ey < -alpha_rad else ey))
        if fore_aft != 1.0:  # the fore-aft erection switched off (lateral erection only)
            ry *= fore_aft
    else:
        rx = 0.0
        ry = 0.0
    ox = -ry
    oy = rx
    if comp_sin != 0.0:  # the compensating tilt: the frame's rotation seen about the tilted rotor
        ox += hx_rad_s
        oy += hy_rad_s * comp_cos - w_rad_s * comp_sin
        w_rad_s = hy_rad_s * comp_sin + w_rad_s * comp_cos
    elif hx_rad_s != 0.0 or hy_rad_s != 0.0:  # the inertial-rotation option's horizontal frame rate
        ox += hx_rad_s
        oy += hy_rad_s
    return (oy * sz - w_rad_s * sy, w_rad_s * sx - ox * sz, ox * sy - oy * sx)
