"""One instrument step on a state array: the apparent vertical, the integration, the stops, the latch.

:func:`step_state` is the step of every formulation: run as plain Python by
:class:`~horizon_plugin.instrument.gyro.GyroHorizon` (the reference) and compiled by
:mod:`.kernel` for :class:`~horizon_plugin.instrument.compiled.CompiledGyroHorizon`, the loops and
the batch. The state and the parameters are flat arrays (:mod:`.layout`; a list or a ``float64``
array). Two angles are carried from one step to the next instead of being computed again: the
spin axis's ``atan2(sx, sz)`` and ``atan2(sy, sz)`` (the paper's x and y), computed at the end of
every step for the output; they are the first RK4 stage's angles and the start of the step's
switching functions.
"""

from __future__ import annotations

import math
from typing import Any

from .erection import wrap
from .indication import body_to_heading, latch, stops
from .integration import integrate
from .layout import (
    HAS_PREV,
    P_ALPHA,
    P_COMP_COS,
    P_COMP_SIN,
    P_EPS,
    P_FMIN,
    P_FORE_AFT,
    P_PLIM,
    P_RLIM,
    PI,
    PREV_AX,
    PREV_AY,
    PREV_ERECT,
    PREV_W,
    S_X,
    S_Y,
    S_Z,
    T_X,
    T_Y,
    TUMBLED,
)

__all__ = ["advance", "step_state"]


def advance(
    sx: float,
    sy: float,
    sz: float,
    tx_rad: float,
    ty_rad: float,
    tumbled: bool,
    h_s: float,
    w0_rad_s: float,
    ax0_rad: float,
    ay0_rad: float,
    w1_rad_s: float,
    ax1_rad: float,
    ay1_rad: float,
    erect: bool,
    cphi: float,
    sphi: float,
    cth: float,
    sth: float,
    eps_per_s: float,
    alpha_rad: float,
    pitch_limit_rad: float,
    roll_limit_rad: float,
    hx_rad_s: float,
    hy_rad_s: float,
    comp_cos: float,
    comp_sin: float,
    fore_aft: float,
) -> tuple[float, float, float, float, float, bool, float, float, bool, bool]:
    """The whole step after its inputs: the integration, the gimbal stops and the latch.

    Parameters
    ----------
    sx, sy, sz, tx_rad, ty_rad
        The spin axis and its angles ``atan2(sx, sz)``, ``atan2(sy, sz)``.
    tumbled
        The latch before the step.
    h_s, w0_rad_s, ax0_rad, ay0_rad, w1_rad_s, ax1_rad, ay1_rad, erect
        As :func:`~.integration.integrate`'s.
    cphi, sphi, cth, sth
        The cosines and sines of the true roll and pitch.
    eps_per_s, alpha_rad, pitch_limit_rad, roll_limit_rad
        The erection constant, the saturation angle, the gimbal stops.
    hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft
        As :func:`~.erection.rate`'s.

    Returns
    -------
    tuple
        The new spin axis, its angles, the tumble flag, the indicated roll and pitch, and the two
        saturation flags.
    """
    if h_s > 0.0:
        sx, sy, sz, tx_rad, ty_rad = integrate(
            sx, sy, sz, tx_rad, ty_rad, h_s, w0_rad_s, ax0_rad, ay0_rad, w1_rad_s, ax1_rad, ay1_rad,
            erect, eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft,
        )  # fmt: skip
    sx, sy, sz, tx_rad, ty_rad, hit_stop, ind_roll, ind_pitch = stops(
        sx, sy, sz, tx_rad, ty_rad, cphi, sphi, cth, sth, pitch_limit_rad, roll_limit_rad
    )
    tumbled, x_sat, y_sat = latch(tumbled, hit_stop, erect, tx_rad, ty_rad, ax1_rad, ay1_rad, alpha_rad)
    return sx, sy, sz, tx_rad, ty_rad, tumbled, ind_roll, ind_pitch, x_sat, y_sat


def step_state(
    state: Any,
    params: Any,
    dt_s: float,
    turn_rate_rad_s: float,
    specific_force_x_m_s2: float,
    specific_force_y_m_s2: float,
    specific_force_z_m_s2: float,
    roll_rad: float,
    pitch_rad: float,
    hx_rad_s: float,
    hy_rad_s: float,
) -> tuple[float, ...]:
    """One step of the instrument on ``state`` (updated in place) with ``params``.

    Parameters
    ----------
    state
        The state (:data:`~.layout.STATE_SIZE` values, :mod:`.layout`'s order).
    params
        The parameters (:func:`~.layout.params_values`).
    dt_s, turn_rate_rad_s, specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2
        As :meth:`~horizon_plugin.instrument.gyro.GyroHorizon.step`'s; the heading rate already
        corrected by the caller for the frame's vertical rotation.
    roll_rad, pitch_rad
        The true roll and pitch at the end of the step.
    hx_rad_s, hy_rad_s
        The frame's horizontal rotation of the inertial-rotation option (``-w_f`` right and
        forward, held over the step; 0 for the paper's frame).

    Returns
    -------
    tuple of 14 floats
        ``(status, indicated_roll_rad, indicated_pitch_rad, roll_error_rad, pitch_error_rad,
        tilt_rad, tilt_x_rad, tilt_y_rad, apparent_vertical_tilt_rad, regime_index, tumbled,
        sx, sy, sz)``; ``status`` is 1.0 (and the state untouched) for an input that is not
        finite or a negative ``dt_s``, 0.0 otherwise; ``regime_index`` is
        ``2 * x_saturated + y_saturated``.
    """
    if (
        not (
            math.isfinite(dt_s)
            and math.isfinite(turn_rate_rad_s)
            and math.isfinite(specific_force_x_m_s2)
            and math.isfinite(specific_force_y_m_s2)
            and math.isfinite(specific_force_z_m_s2)
            and math.isfinite(roll_rad)
            and math.isfinite(pitch_rad)
        )
        or dt_s < 0
    ):
        return (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    cphi = math.cos(roll_rad)
    sphi = math.sin(roll_rad)
    cth = math.cos(pitch_rad)
    sth = math.sin(pitch_rad)
    # the apparent vertical (indication.apparent_vertical)
    ax_c, ay_c, az_c = body_to_heading(
        specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2, cphi, sphi, cth, sth
    )
    fn = math.sqrt(ax_c * ax_c + ay_c * ay_c + az_c * az_c)
    erect = fn >= params[P_FMIN] and fn > 0.0
    if erect:
        av_x = math.atan2(ax_c, az_c)
        av_y = math.atan2(ay_c, az_c)
        av_tilt = math.atan2(math.sqrt(ax_c * ax_c + ay_c * ay_c), az_c)
    else:
        av_x = av_y = av_tilt = 0.0
    if state[HAS_PREV] == 0.0 or (state[PREV_ERECT] != 0.0) != erect:
        w0, ax0, ay0 = turn_rate_rad_s, av_x, av_y
    else:
        w0, ax0, ay0 = state[PREV_W], state[PREV_AX], state[PREV_AY]
    sx, sy, sz, tx, ty, tumbled, ind_roll, ind_pitch, x_sat, y_sat = advance(
        state[S_X], state[S_Y], state[S_Z], state[T_X], state[T_Y], state[TUMBLED] != 0.0, dt_s,
        w0, ax0, ay0, turn_rate_rad_s, av_x, av_y, erect, cphi, sphi, cth, sth,
        params[P_EPS], params[P_ALPHA], params[P_PLIM], params[P_RLIM], hx_rad_s, hy_rad_s,
        params[P_COMP_COS], params[P_COMP_SIN], params[P_FORE_AFT],
    )  # fmt: skip
    state[S_X] = sx
    state[S_Y] = sy
    state[S_Z] = sz
    state[T_X] = tx
    state[T_Y] = ty
    state[TUMBLED] = 1.0 if tumbled else 0.0
    state[HAS_PREV] = 1.0
    state[PREV_W] = turn_rate_rad_s
    state[PREV_AX] = av_x
    state[PREV_AY] = av_y
    state[PREV_ERECT] = 1.0 if erect else 0.0
    roll_err = ind_roll - roll_rad
    if not -PI <= roll_err < PI:
        roll_err = wrap(roll_err)
    return (
        0.0,
        ind_roll,
        ind_pitch,
        roll_err,
        ind_pitch - pitch_rad,
        math.atan2(math.sqrt(sx * sx + sy * sy), sz),
        tx,
        ty,
        av_tilt,
        float(2 * int(x_sat) + int(y_sat)),
        1.0 if tumbled else 0.0,
        sx,
        sy,
        sz,
    )
