"""The instrument's step compiled: :meth:`instrument.GyroHorizon.step` as numba ``@njit`` functions.

The arithmetic is the reference's (``instrument.py``), operation for operation: the rate
``ds/dt = Omega x s`` with the vane erection saturating at ``eps * alpha``, a fourth-order
Runge-Kutta step with the inputs interpolated linearly (angles through the wrap), the step split
at a vane port's saturation switch, the gimbal stops and the tumble latch, the wrap, and the
indicated attitude. The state is plain floats in one ``float64`` array, the parameters another;
this module imports nothing of JSBSim, MCAP or plotting.

Two angles are carried from one step to the next instead of being computed again: the spin
axis's ``atan2(sx, sz)`` and ``atan2(sy, sz)`` (the paper's x and y), computed at the end of
every step for the output. They are the first RK4 stage's angles and the start of the step's
switching functions, the same floating-point values the reference computes again, so results
are unchanged while each step makes two to four fewer ``atan2`` calls.

:class:`~horizon_plugin.instrument.compiled.CompiledGyroHorizon` (a drop-in for the reference; without
numba, or with ``HORIZON_PURE_PYTHON=1``, :func:`~horizon_plugin.instrument.compiled.make_instrument` returns
the reference) steps on :func:`step_state`; the batch replay runs the same per-step functions.
Compilation is cached on disk (``cache=True``): beside this file in ``__pycache__`` when that is
writable, else in numba's user-wide directory (``$NUMBA_CACHE_DIR``, ``~/.cache/numba``), so a
second process loads the machine code instead of compiling it (:data:`LAYOUT` on what the cache
does not see).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from .gyro import HorizonParams

__all__ = [
    "COMPILED",
    "LAYOUT",
    "PARAMS_SIZE",
    "PI",
    "PURE_PYTHON_ENV",
    "P_ALPHA",
    "P_COMP_COS",
    "P_COMP_SIN",
    "P_EPS",
    "P_FORE_AFT",
    "P_PLIM",
    "P_RLIM",
    "STATE_SIZE",
    "STOP_MARGIN",
    "S_X",
    "S_Y",
    "S_Z",
    "TILT_MARGIN",
    "TUMBLED",
    "T_X",
    "T_Y",
    "check_layout",
    "integrate",
    "jit",
    "latch",
    "params_array",
    "step_state",
    "stops",
    "wrap",
]

#: Set this environment variable to ``1`` to force the pure-Python reference (numba is then not imported).
PURE_PYTHON_ENV = "HORIZON_PURE_PYTHON"

_FORCED_PURE = os.environ.get(PURE_PYTHON_ENV, "").strip() not in ("", "0")

_njit: Callable[..., Any] | None = None
if not _FORCED_PURE:
    try:
        from numba import njit as _numba_njit

        _njit = _numba_njit
    except ImportError:  # pragma: no cover - numba is a dependency; this is the documented fallback
        _njit = None

#: True when the step runs compiled (numba imported and not switched off by ``HORIZON_PURE_PYTHON``).
COMPILED = _njit is not None


def jit(*sig: str, error_model: str = "python") -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """``numba.njit(sig, cache=True)`` when numba is available, else the function itself.

    Parameters
    ----------
    *sig
        Numba signatures to compile eagerly (none: lazily, on the first call).
    error_model
        Numba's: ``"python"`` raises on a float division by zero; ``"numpy"`` (the batch's
        vectorised loop only) gives inf or NaN instead, so that LLVM can vectorise the loop.
    """

    def deco(fn: Callable[..., Any]) -> Callable[..., Any]:
        if _njit is None:
            return fn
        if sig:
            return _njit(list(sig), cache=True, error_model=error_model)(fn)  # type: ignore[no-any-return]
        return _njit(cache=True, error_model=error_model)(fn)  # type: ignore[no-any-return]

    return deco


PI = math.pi
TWO_PI = 2.0 * math.pi

# state layout (float64 array)
S_X, S_Y, S_Z = 0, 1, 2  #: spin axis (right, forward, up), unit
T_X, T_Y = 3, 4  #: atan2(sx, sz), atan2(sy, sz) of the spin axis, rad
TUMBLED = 5  #: 1.0 while tumbled
HAS_PREV = 6  #: 1.0 once a step was taken (the previous inputs are valid)
PREV_W, PREV_AX, PREV_AY, PREV_ERECT = 7, 8, 9, 10  #: previous heading rate, apparent vertical, erect
STATE_SIZE = 11

#: Margin of the batch's "certainly inside the gimbal stops" test (sine of pitch, relative tangent of roll).
STOP_MARGIN = 1e-6
#: Margin of the batch's "certainly below the largest tilt" test (sine of the angle between them).
TILT_MARGIN = 1e-12

# parameter layout (float64 array)
P_EPS, P_ALPHA, P_FMIN, P_PLIM, P_RLIM = 0, 1, 2, 3, 4
P_COMP_COS, P_COMP_SIN = 5, 6  #: cosine and sine of the compensating tilt
P_FORE_AFT = 7  #: 1.0 with the fore-aft erection, 0.0 without (lateral erection only)
PARAMS_SIZE = 8

#: Every constant above that compiled code bakes in, in one tuple. numba's cache keys a module's
#: compiled code on that module's own file only, so a module whose compiled functions use these
#: (``compiled``, ``batch``, ``row_step``) restates the tuple as a literal (:func:`check_layout`):
#: a change here then fails there until that file is changed too, which recompiles it.
LAYOUT = (PI, TWO_PI, S_X, S_Y, S_Z, T_X, T_Y, TUMBLED, HAS_PREV, PREV_W, PREV_AX, PREV_AY, PREV_ERECT,
          STATE_SIZE, STOP_MARGIN, TILT_MARGIN, P_EPS, P_ALPHA, P_FMIN, P_PLIM, P_RLIM, P_COMP_COS,
          P_COMP_SIN, P_FORE_AFT, PARAMS_SIZE)  # fmt: skip


def check_layout(module: str, restated: tuple[float, ...]) -> None:
    """Refuse to import ``module`` (ImportError) unless the :data:`LAYOUT` it restates is the kernel's.

    Parameters
    ----------
    module
        The module's name, for the message.
    restated
        :data:`LAYOUT` as a literal in that module's source.
    """
    if restated != LAYOUT:
        raise ImportError(f"{module}: the kernel's layout changed; restate it there as {LAYOUT}")


def params_array(params: HorizonParams) -> np.ndarray:
    """The parameters as the kernel reads them: ``[eps_per_s, alpha_rad, min_specific_force_m_s2,
    pitch_limit_rad, roll_limit_rad, cos(compensating_tilt_rad), sin(compensating_tilt_rad), fore_aft]``."""
    return np.array(
        [
            params.eps_per_s,
            params.alpha_rad,
            params.min_specific_force_m_s2,
            params.pitch_limit_rad,
            params.roll_limit_rad,
            math.cos(params.compensating_tilt_rad),
            math.sin(params.compensating_tilt_rad),
            1.0 if params.fore_aft_erection else 0.0,
        ],
        dtype=np.float64,
    )


# -- the equations (the reference's, operation for operation) -------------------------------


@jit()
def _wrap(angle_rad: float) -> float:
    """Wrap an angle to [-pi, pi) (``instrument._wrap``)."""
    if -PI <= angle_rad < PI:
        return angle_rad
    return (angle_rad + PI) % TWO_PI - PI


#: :func:`_wrap` for the batch's per-step inputs and switching functions.
wrap = _wrap


@jit()
def _rate(
    sx: float,
    sy: float,
    sz: float,
    tx_rad: float,
    ty_rad: float,
    w_rad_s: float,
    ax_rad: float,
    ay_rad: float,
    erect: bool,
    eps_per_s: float,
    alpha_rad: float,
    hx_rad_s: float,
    hy_rad_s: float,
    comp_cos: float,
    comp_sin: float,
    fore_aft: float,
) -> tuple[float, float, float]:
    """ds/dt = Omega x s with Omega = (-r_y + h_x, r_x + h_y, w); ``tx_rad, ty_rad`` are atan2(sx, sz),
    atan2(sy, sz); ``(h_x, h_y)`` the frame's horizontal rotation (the inertial-rotation option, else 0);
    ``comp_cos, comp_sin`` the compensating tilt's cosine and sine: the frame's rotation ``(h_x, h_y, w)``
    is turned about the right axis by it (``GyroHorizon._rate``); ``fore_aft`` 1.0, or 0.0 for lateral
    erection only."""
    if erect:
        ex = ax_rad - tx_rad
        ey = ay_rad - ty_rad
        if not -PI <= ex < PI:
            ex = _wrap(ex)
        if not -PI <= ey < PI:
            ey = _wrap(ey)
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
    elif hx_rad_s != 0.0 or hy_rad_s != 0.0:
        ox += hx_rad_s
        oy += hy_rad_s
    return (oy * sz - w_rad_s * sy, w_rad_s * sx - ox * sz, ox * sy - oy * sx)


@jit()
def _rk4(
    sx: float,
    sy: float,
    sz: float,
    tx_rad: float,
    ty_rad: float,
    h_s: float,
    w0_rad_s: float,
    ax0_rad: float,
    ay0_rad: float,
    w1_rad_s: float,
    ax1_rad: float,
    ay1_rad: float,
    erect: bool,
    eps_per_s: float,
    alpha_rad: float,
    hx_rad_s: float,
    hy_rad_s: float,
    comp_cos: float,
    comp_sin: float,
    fore_aft: float,
) -> tuple[float, float, float]:
    """One RK4 step of ``h_s`` from ``s`` (whose angles ``tx_rad, ty_rad`` are given), inputs linear."""
    wm = 0.5 * (w0_rad_s + w1_rad_s)
    axm = ax0_rad + 0.5 * _wrap(ax1_rad - ax0_rad)
    aym = ay0_rad + 0.5 * _wrap(ay1_rad - ay0_rad)
    axe = ax0_rad + _wrap(ax1_rad - ax0_rad)
    aye = ay0_rad + _wrap(ay1_rad - ay0_rad)
    k1x, k1y, k1z = _rate(
        sx, sy, sz, tx_rad, ty_rad, w0_rad_s, ax0_rad, ay0_rad,
        erect, eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft,
    )  # fmt: skip
    hh = 0.5 * h_s
    x = sx + hh * k1x
    y = sy + hh * k1y
    z = sz + hh * k1z
    if erect:
        tx = math.atan2(x, z)
        ty = math.atan2(y, z)
    else:
        tx = ty = 0.0
    k2x, k2y, k2z = _rate(
        x, y, z, tx, ty, wm, axm, aym,
        erect, eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft,
    )  # fmt: skip
    x = sx + hh * k2x
    y = sy + hh * k2y
    z = sz + hh * k2z
    if erect:
        tx = math.atan2(x, z)
        ty = math.atan2(y, z)
    k3x, k3y, k3z = _rate(
        x, y, z, tx, ty, wm, axm, aym,
        erect, eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft,
    )  # fmt: skip
    x = sx + h_s * k3x
    y = sy + h_s * k3y
    z = sz + h_s * k3z
    if erect:
        tx = math.atan2(x, z)
        ty = math.atan2(y, z)
    k4x, k4y, k4z = _rate(
        x, y, z, tx, ty, w1_rad_s, axe, aye,
        erect, eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft,
    )  # fmt: skip
    h6 = h_s / 6.0
    nx = sx + h6 * (k1x + 2.0 * (k2x + k3x) + k4x)
    ny = sy + h6 * (k1y + 2.0 * (k2y + k3y) + k4y)
    nz = sz + h6 * (k1z + 2.0 * (k2z + k3z) + k4z)
    n = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
    return nx * n, ny * n, nz * n


@jit()
def integrate(
    sx: float,
    sy: float,
    sz: float,
    tx_rad: float,
    ty_rad: float,
    h_s: float,
    w0_rad_s: float,
    ax0_rad: float,
    ay0_rad: float,
    w1_rad_s: float,
    ax1_rad: float,
    ay1_rad: float,
    erect: bool,
    eps_per_s: float,
    alpha_rad: float,
    hx_rad_s: float,
    hy_rad_s: float,
    comp_cos: float,
    comp_sin: float,
    fore_aft: float,
) -> tuple[float, float, float, float, float]:
    """RK4 over the step (``h_s > 0``), split where a vane port's saturation switches.

    ``(w0, ax0, ay0)`` are the previous step's inputs (already reset by the caller when the
    erection switched on or off), ``(w1, ax1, ay1)`` this step's. Returns the new spin axis and
    its angles ``atan2(sx, sz)``, ``atan2(sy, sz)``.
    """
    nx, ny, nz = _rk4(
        sx, sy, sz, tx_rad, ty_rad, h_s, w0_rad_s, ax0_rad, ay0_rad, w1_rad_s, ax1_rad, ay1_rad, erect,
        eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft,
    )  # fmt: skip
    ntx = math.atan2(nx, nz)
    nty = math.atan2(ny, nz)
    if erect:
        gx0 = abs(_wrap(ax0_rad - tx_rad)) - alpha_rad
        gy0 = abs(_wrap(ay0_rad - ty_rad)) - alpha_rad
        gx1 = abs(_wrap(ax1_rad - ntx)) - alpha_rad
        gy1 = abs(_wrap(ay1_rad - nty)) - alpha_rad
        frac = 2.0
        if (gx0 >= 0.0) != (gx1 >= 0.0):
            frac = gx0 / (gx0 - gx1)
        if (gy0 >= 0.0) != (gy1 >= 0.0):
            frac = min(frac, gy0 / (gy0 - gy1))
        if 0.0 < frac < 1.0:
            wf = w0_rad_s + frac * (w1_rad_s - w0_rad_s)
            axf = ax0_rad + frac * _wrap(ax1_rad - ax0_rad)
            ayf = ay0_rad + frac * _wrap(ay1_rad - ay0_rad)
            mx, my, mz = _rk4(
                sx, sy, sz, tx_rad, ty_rad, frac * h_s, w0_rad_s, ax0_rad, ay0_rad, wf, axf, ayf, erect,
                eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft,
            )  # fmt: skip
            nx, ny, nz = _rk4(
                mx, my, mz, math.atan2(mx, mz), math.atan2(my, mz), (1.0 - frac) * h_s, wf, axf, ayf,
                w1_rad_s, ax1_rad, ay1_rad, erect, eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft,
            )  # fmt: skip
            ntx = math.atan2(nx, nz)
            nty = math.atan2(ny, nz)
    return nx, ny, nz, ntx, nty


@jit()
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

    ``cphi, sphi, cth, sth`` are the cosines and sines of the true roll and pitch. At a stop the
    indication is clamped to it and the spin axis dragged with the case. Returns the spin axis,
    its angles, whether a stop was hit, and the indicated roll and pitch.
    """
    # the indicated attitude (instrument.indicated_attitude)
    w_x = cth * sy + sth * sz
    w_z = sth * sy - cth * sz
    u_y = cphi * sx + sphi * w_z
    u_z = -sphi * sx + cphi * w_z
    u_x = max(-1.0, min(1.0, w_x))
    ind_roll = math.atan2(-u_y, -u_z)
    ind_pitch = math.asin(u_x)

    hit_stop = abs(ind_pitch) > pitch_limit_rad or abs(ind_roll) > roll_limit_rad
    if hit_stop:
        ind_pitch = max(-pitch_limit_rad, min(pitch_limit_rad, ind_pitch))
        ind_roll = max(-roll_limit_rad, min(roll_limit_rad, ind_roll))
        # instrument._spin_axis_from_gimbals
        cg = math.cos(ind_pitch)
        g_x = math.sin(ind_pitch)
        g_y = -math.sin(ind_roll) * cg
        g_z = -math.cos(ind_roll) * cg
        v1 = cphi * g_y - sphi * g_z
        v2 = sphi * g_y + cphi * g_z
        h_fwd = cth * g_x + sth * v2
        h_down = -sth * g_x + cth * v2
        sx, sy, sz = v1, h_fwd, -h_down
        tx_rad = math.atan2(sx, sz)
        ty_rad = math.atan2(sy, sz)
    return sx, sy, sz, tx_rad, ty_rad, hit_stop, ind_roll, ind_pitch


@jit()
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
    """The saturation flags and the tumble latch: set at a stop, cleared once re-erected within alpha."""
    if hit_stop:
        tumbled = True
    if erect:
        ex = _wrap(ax1_rad - tx_rad)
        ey = _wrap(ay1_rad - ty_rad)
        x_sat = abs(ex) >= alpha_rad
        y_sat = abs(ey) >= alpha_rad
        if tumbled and not (hit_stop or x_sat or y_sat):
            tumbled = False
    else:
        x_sat = False
        y_sat = False
    return tumbled, x_sat, y_sat


@jit()
def _advance(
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
    """The whole step after its inputs: :func:`_integrate`, :func:`_stops`, :func:`_latch`.

    Returns the new spin axis, its angles ``atan2(sx, sz)`` and ``atan2(sy, sz)``, the tumble
    flag, the indicated roll and pitch, and the two saturation flags.
    """
    if h_s > 0.0:
        sx, sy, sz, tx_rad, ty_rad = integrate(
            sx, sy, sz, tx_rad, ty_rad, h_s, w0_rad_s, ax0_rad, ay0_rad, w1_rad_s, ax1_rad, ay1_rad, erect,
            eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft,
        )  # fmt: skip
    sx, sy, sz, tx_rad, ty_rad, hit_stop, ind_roll, ind_pitch = stops(
        sx, sy, sz, tx_rad, ty_rad, cphi, sphi, cth, sth, pitch_limit_rad, roll_limit_rad
    )
    tumbled, x_sat, y_sat = latch(tumbled, hit_stop, erect, tx_rad, ty_rad, ax1_rad, ay1_rad, alpha_rad)
    return sx, sy, sz, tx_rad, ty_rad, tumbled, ind_roll, ind_pitch, x_sat, y_sat


# -- one instrument's step (CompiledGyroHorizon) ---------------------------------------------


@jit(
    "UniTuple(float64, 14)(float64[::1], float64[::1], float64, float64, float64, float64, float64, float64, float64,"
    " float64, float64)"
)
def step_state(
    state: np.ndarray,
    params: np.ndarray,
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
    """One :meth:`GyroHorizon.step` on a state array (see :data:`STATE_SIZE`), updated in place.

    ``hx_rad_s, hy_rad_s`` are the frame's horizontal rotation of the inertial-rotation option
    (``-w_f`` right and forward, held over the step; 0 for the paper's frame), the heading rate
    already corrected by the caller for the frame's vertical rotation.

    Returns
    -------
    tuple of 14 floats
        ``(status, indicated_roll_rad, indicated_pitch_rad, roll_error_rad, pitch_error_rad,
        tilt_rad, tilt_x_rad, tilt_y_rad, apparent_vertical_tilt_rad, regime_index, tumbled,
        sx, sy, sz)``; ``status`` is 1.0 (and the state untouched) for an input that is not
        finite or a negative ``dt_s``, 0.0 otherwise; ``regime_index`` indexes
        :data:`~horizon_plugin.instrument.gyro.REGIME_OF_INDEX`.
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
    # the apparent vertical (instrument.apparent_vertical)
    cphi = math.cos(roll_rad)
    sphi = math.sin(roll_rad)
    cth = math.cos(pitch_rad)
    sth = math.sin(pitch_rad)
    v1 = cphi * specific_force_y_m_s2 - sphi * specific_force_z_m_s2
    v2 = sphi * specific_force_y_m_s2 + cphi * specific_force_z_m_s2
    h_fwd = cth * specific_force_x_m_s2 + sth * v2
    h_down = -sth * specific_force_x_m_s2 + cth * v2
    ax_c = v1
    ay_c = h_fwd
    az_c = -h_down
    fn = math.sqrt(v1 * v1 + h_fwd * h_fwd + h_down * h_down)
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
    sx, sy, sz, tx, ty, tumbled, ind_roll, ind_pitch, x_sat, y_sat = _advance(
        state[S_X], state[S_Y], state[S_Z], state[T_X], state[T_Y], state[TUMBLED] != 0.0, dt_s,
        w0, ax0, ay0, turn_rate_rad_s, av_x, av_y, erect, cphi, sphi, cth, sth,
        params[P_EPS], params[P_ALPHA], params[P_PLIM], params[P_RLIM], hx_rad_s, hy_rad_s, params[P_COMP_COS], params[P_COMP_SIN], params[P_FORE_AFT],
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
        roll_err = _wrap(roll_err)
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
