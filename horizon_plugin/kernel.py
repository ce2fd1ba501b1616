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

:class:`CompiledGyroHorizon` is a drop-in for :class:`~horizon_plugin.instrument.GyroHorizon`
(same constructor, ``step``, ``reset``, ``spin_axis``, ``tumbled``, ``params``);
:func:`make_instrument` returns it, or the pure-Python reference when numba is not installed or
the environment sets ``HORIZON_PURE_PYTHON=1``. :func:`batch_loop` runs many parameter sets over
one flight's inputs on the same per-step function (:mod:`horizon_plugin.batch`).

Compilation is cached on disk (``cache=True``): numba writes its cache beside this file in
``__pycache__`` when that directory is writable, else in a user-wide directory
(``$NUMBA_CACHE_DIR`` if set, otherwise ``~/.cache/numba`` or the platform's equivalent, through
numba's own fallback), so a second process loads the machine code instead of compiling it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from .instrument import REGIMES, GyroHorizon, HorizonOutput, HorizonParams, _bad_input_message

__all__ = [
    "COMPILED",
    "PURE_PYTHON_ENV",
    "CompiledGyroHorizon",
    "batch_loop",
    "make_instrument",
    "params_array",
    "step_state",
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


def _jit(*sig: str) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """``numba.njit(sig, cache=True)`` when numba is available, else the function itself."""

    def deco(fn: Callable[..., Any]) -> Callable[..., Any]:
        if _njit is None:
            return fn
        if sig:
            return _njit(list(sig), cache=True)(fn)  # type: ignore[no-any-return]
        return _njit(cache=True)(fn)  # type: ignore[no-any-return]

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
_STOP_MARGIN = 1e-6
#: Margin of the batch's "certainly below the largest tilt" test (sine of the angle between them).
_TILT_MARGIN = 1e-12

# parameter layout (float64 array)
P_EPS, P_ALPHA, P_FMIN, P_PLIM, P_RLIM = 0, 1, 2, 3, 4
PARAMS_SIZE = 5


def params_array(params: HorizonParams) -> np.ndarray:
    """The parameters as the kernel reads them: ``[eps_per_s, alpha_rad, min_specific_force_m_s2,
    pitch_limit_rad, roll_limit_rad]``."""
    return np.array(
        [
            params.eps_per_s,
            params.alpha_rad,
            params.min_specific_force_m_s2,
            params.pitch_limit_rad,
            params.roll_limit_rad,
        ],
        dtype=np.float64,
    )


# -- the equations (the reference's, operation for operation) -------------------------------


@_jit()
def _wrap(angle_rad: float) -> float:
    """Wrap an angle to [-pi, pi) (``instrument._wrap``)."""
    if -PI <= angle_rad < PI:
        return angle_rad
    return (angle_rad + PI) % TWO_PI - PI


@_jit()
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
) -> tuple[float, float, float]:
    """ds/dt = Omega x s with Omega = (-r_y, r_x, w); ``tx_rad, ty_rad`` are atan2(sx, sz), atan2(sy, sz)."""
    if erect:
        ex = ax_rad - tx_rad
        ey = ay_rad - ty_rad
        if not -PI <= ex < PI:
            ex = _wrap(ex)
        if not -PI <= ey < PI:
            ey = _wrap(ey)
        rx = eps_per_s * (alpha_rad if ex > alpha_rad else (-alpha_rad if ex < -alpha_rad else ex))
        ry = eps_per_s * (alpha_rad if ey > alpha_rad else (-alpha_rad if ey < -alpha_rad else ey))
    else:
        rx = 0.0
        ry = 0.0
    ox = -ry
    oy = rx
    return (oy * sz - w_rad_s * sy, w_rad_s * sx - ox * sz, ox * sy - oy * sx)


@_jit()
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
) -> tuple[float, float, float]:
    """One RK4 step of ``h_s`` from ``s`` (whose angles ``tx_rad, ty_rad`` are given), inputs linear."""
    wm = 0.5 * (w0_rad_s + w1_rad_s)
    axm = ax0_rad + 0.5 * _wrap(ax1_rad - ax0_rad)
    aym = ay0_rad + 0.5 * _wrap(ay1_rad - ay0_rad)
    axe = ax0_rad + _wrap(ax1_rad - ax0_rad)
    aye = ay0_rad + _wrap(ay1_rad - ay0_rad)
    k1x, k1y, k1z = _rate(sx, sy, sz, tx_rad, ty_rad, w0_rad_s, ax0_rad, ay0_rad, erect, eps_per_s, alpha_rad)
    hh = 0.5 * h_s
    x = sx + hh * k1x
    y = sy + hh * k1y
    z = sz + hh * k1z
    if erect:
        tx = math.atan2(x, z)
        ty = math.atan2(y, z)
    else:
        tx = ty = 0.0
    k2x, k2y, k2z = _rate(x, y, z, tx, ty, wm, axm, aym, erect, eps_per_s, alpha_rad)
    x = sx + hh * k2x
    y = sy + hh * k2y
    z = sz + hh * k2z
    if erect:
        tx = math.atan2(x, z)
        ty = math.atan2(y, z)
    k3x, k3y, k3z = _rate(x, y, z, tx, ty, wm, axm, aym, erect, eps_per_s, alpha_rad)
    x = sx + h_s * k3x
    y = sy + h_s * k3y
    z = sz + h_s * k3z
    if erect:
        tx = math.atan2(x, z)
        ty = math.atan2(y, z)
    k4x, k4y, k4z = _rate(x, y, z, tx, ty, w1_rad_s, axe, aye, erect, eps_per_s, alpha_rad)
    h6 = h_s / 6.0
    nx = sx + h6 * (k1x + 2.0 * (k2x + k3x) + k4x)
    ny = sy + h6 * (k1y + 2.0 * (k2y + k3y) + k4y)
    nz = sz + h6 * (k1z + 2.0 * (k2z + k3z) + k4z)
    n = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
    return nx * n, ny * n, nz * n


@_jit()
def _integrate(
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
) -> tuple[float, float, float, float, float]:
    """RK4 over the step (``h_s > 0``), split where a vane port's saturation switches.

    ``(w0, ax0, ay0)`` are the previous step's inputs (already reset by the caller when the
    erection switched on or off), ``(w1, ax1, ay1)`` this step's. Returns the new spin axis and
    its angles ``atan2(sx, sz)``, ``atan2(sy, sz)``.
    """
    nx, ny, nz = _rk4(
        sx, sy, sz, tx_rad, ty_rad, h_s, w0_rad_s, ax0_rad, ay0_rad, w1_rad_s, ax1_rad, ay1_rad, erect,
        eps_per_s, alpha_rad,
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
                eps_per_s, alpha_rad,
            )  # fmt: skip
            nx, ny, nz = _rk4(
                mx, my, mz, math.atan2(mx, mz), math.atan2(my, mz), (1.0 - frac) * h_s, wf, axf, ayf,
                w1_rad_s, ax1_rad, ay1_rad, erect, eps_per_s, alpha_rad,
            )  # fmt: skip
            ntx = math.atan2(nx, nz)
            nty = math.atan2(ny, nz)
    return nx, ny, nz, ntx, nty


@_jit()
def _stops(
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


@_jit()
def _latch(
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


@_jit()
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
) -> tuple[float, float, float, float, float, bool, float, float, bool, bool]:
    """The whole step after its inputs: :func:`_integrate`, :func:`_stops`, :func:`_latch`.

    Returns the new spin axis, its angles ``atan2(sx, sz)`` and ``atan2(sy, sz)``, the tumble
    flag, the indicated roll and pitch, and the two saturation flags.
    """
    if h_s > 0.0:
        sx, sy, sz, tx_rad, ty_rad = _integrate(
            sx, sy, sz, tx_rad, ty_rad, h_s, w0_rad_s, ax0_rad, ay0_rad, w1_rad_s, ax1_rad, ay1_rad, erect,
            eps_per_s, alpha_rad,
        )  # fmt: skip
    sx, sy, sz, tx_rad, ty_rad, hit_stop, ind_roll, ind_pitch = _stops(
        sx, sy, sz, tx_rad, ty_rad, cphi, sphi, cth, sth, pitch_limit_rad, roll_limit_rad
    )
    tumbled, x_sat, y_sat = _latch(tumbled, hit_stop, erect, tx_rad, ty_rad, ax1_rad, ay1_rad, alpha_rad)
    return sx, sy, sz, tx_rad, ty_rad, tumbled, ind_roll, ind_pitch, x_sat, y_sat


# -- one instrument's step (CompiledGyroHorizon) ---------------------------------------------


@_jit(
    "UniTuple(float64, 14)(float64[::1], float64[::1], float64, float64, float64, float64, float64, float64, float64)"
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
) -> tuple[float, ...]:
    """One :meth:`GyroHorizon.step` on a state array (see :data:`STATE_SIZE`), updated in place.

    Returns
    -------
    tuple of 14 floats
        ``(status, indicated_roll_rad, indicated_pitch_rad, roll_error_rad, pitch_error_rad,
        tilt_rad, tilt_x_rad, tilt_y_rad, apparent_vertical_tilt_rad, regime_index, tumbled,
        sx, sy, sz)``; ``status`` is 1.0 (and the state untouched) for an input that is not
        finite or a negative ``dt_s``, 0.0 otherwise; ``regime_index`` indexes
        :data:`~horizon_plugin.instrument.REGIMES`.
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
        params[P_EPS], params[P_ALPHA], params[P_PLIM], params[P_RLIM],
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


class CompiledGyroHorizon:
    """The gyro horizon on the compiled step: a drop-in for :class:`~horizon_plugin.instrument.GyroHorizon`.

    Parameters
    ----------
    params
        Instrument parameters; the paper's defaults if omitted.
    spin_axis
        Initial spin axis (right, forward, up) in the heading frame; erect by default. It is
        normalized.

    Notes
    -----
    Same constructor, :meth:`step`, :meth:`reset`, :attr:`spin_axis` and :attr:`tumbled` as the
    reference, and the same outputs to rounding of the transcendental functions (tested to
    1e-12 rad). Without numba the same functions run interpreted (slowly); use
    :func:`make_instrument` to get the reference there instead.
    """

    __slots__ = ("_p", "_state", "params")

    def __init__(
        self,
        params: HorizonParams | None = None,
        spin_axis: tuple[float, float, float] = (0.0, 0.0, 1.0),
    ) -> None:
        self.params = params if params is not None else HorizonParams()
        self._p = params_array(self.params)
        # the reference's validation and normalization of the spin axis
        sx, sy, sz = GyroHorizon(self.params, spin_axis).spin_axis
        self._state = np.zeros(STATE_SIZE, dtype=np.float64)
        self._state[S_X : S_Z + 1] = (sx, sy, sz)
        self._state[T_X] = math.atan2(sx, sz)
        self._state[T_Y] = math.atan2(sy, sz)

    @property
    def spin_axis(self) -> tuple[float, float, float]:
        """The spin axis (right, forward, up) in the heading frame, unit."""
        s = self._state
        return (float(s[S_X]), float(s[S_Y]), float(s[S_Z]))

    @property
    def tumbled(self) -> bool:
        """True while the gyro is tumbled (latched at a gimbal stop, cleared on re-erection)."""
        return bool(self._state[TUMBLED] != 0.0)

    @tumbled.setter
    def tumbled(self, value: bool) -> None:
        self._state[TUMBLED] = 1.0 if value else 0.0

    def reset(self, spin_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)) -> None:
        """Cage and release the gyro: set the spin axis and clear ``tumbled``."""
        self.__init__(self.params, spin_axis)  # type: ignore[misc]

    def step(
        self,
        dt_s: float,
        turn_rate_rad_s: float,
        specific_force_x_m_s2: float,
        specific_force_y_m_s2: float,
        specific_force_z_m_s2: float,
        roll_rad: float,
        pitch_rad: float,
    ) -> HorizonOutput:
        """Advance the gyro by ``dt_s`` and return what it indicates (:meth:`GyroHorizon.step`).

        Parameters
        ----------
        dt_s
            Step, s (> 0; 0 only re-evaluates the indication).
        turn_rate_rad_s
            True heading rate, rad/s, positive to the right.
        specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2
            Specific force in body axes (forward, right, down), accelerometer sign, at the end
            of the step.
        roll_rad, pitch_rad
            True Euler roll and pitch at the end of the step.

        Raises
        ------
        ValueError
            If an input is NaN or infinite (naming the field), or ``dt_s < 0``: the reference's
            message, and the state is left as it was.
        """
        r = step_state(
            self._state,
            self._p,
            dt_s,
            turn_rate_rad_s,
            specific_force_x_m_s2,
            specific_force_y_m_s2,
            specific_force_z_m_s2,
            roll_rad,
            pitch_rad,
        )
        if r[0] != 0.0:
            raise ValueError(
                _bad_input_message(
                    dt_s,
                    turn_rate_rad_s,
                    specific_force_x_m_s2,
                    specific_force_y_m_s2,
                    specific_force_z_m_s2,
                    roll_rad,
                    pitch_rad,
                )
            )
        return HorizonOutput(
            r[1],
            r[2],
            r[3],
            r[4],
            r[5],
            r[6],
            r[7],
            r[8],
            REGIMES[int(r[9])],
            r[10] != 0.0,
            (r[11], r[12], r[13]),
        )


def make_instrument(
    params: HorizonParams | None = None, spin_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
) -> GyroHorizon | CompiledGyroHorizon:
    """The fastest available gyro horizon: compiled, or the pure-Python reference.

    The reference is returned when numba is not installed or ``HORIZON_PURE_PYTHON=1`` is set.

    Parameters
    ----------
    params
        Instrument parameters; the paper's defaults if omitted.
    spin_axis
        Initial spin axis (right, forward, up) in the heading frame.
    """
    if COMPILED:
        return CompiledGyroHorizon(params, spin_axis)
    return GyroHorizon(params, spin_axis)


# -- many parameter sets over one flight (batch.replay_batch) ---------------------------------


@_jit()  # compiled (or loaded from the cache) on its first call, not when the module loads
def batch_loop(
    dt_s: float,
    turn_rate_rad_s: np.ndarray,
    av_x_rad: np.ndarray,
    av_y_rad: np.ndarray,
    erect: np.ndarray,
    roll_rad: np.ndarray,
    pitch_rad: np.ndarray,
    params: np.ndarray,
    want_row: np.ndarray,
    record: bool,
    tilt_at_rad: np.ndarray,
    max_tilt_rad: np.ndarray,
    tumbled_out: np.ndarray,
    rec_roll_rad: np.ndarray,
    rec_pitch_rad: np.ndarray,
    rec_tilt_rad: np.ndarray,
) -> None:
    """Every parameter set (a row of ``params``, :func:`params_array`'s layout) over every step.

    The per-step inputs are the apparent-vertical angles and the rest as
    :func:`horizon_plugin.batch.prepare` computes them; the first step only evaluates (dt = 0),
    as the scalar replay does. ``want_row[k]`` is the row of ``tilt_at_rad`` that step ``k``
    fills, or -1. With ``record`` the indication and tilt of every step are written to the
    ``(steps, N)`` arrays ``rec_*``. Outputs are written in place.
    """
    steps = turn_rate_rad_s.shape[0]
    n_sets = params.shape[0]
    eps = np.ascontiguousarray(params[:, P_EPS])
    alpha = np.ascontiguousarray(params[:, P_ALPHA])
    plim = np.ascontiguousarray(params[:, P_PLIM])
    rlim = np.ascontiguousarray(params[:, P_RLIM])
    # conservative bounds for "certainly inside both gimbal stops" (see below)
    sin_plim = np.empty(n_sets)
    tan_rlim = np.empty(n_sets)
    roll_mode = np.empty(n_sets, dtype=np.int64)
    for i in range(n_sets):
        sin_plim[i] = math.sin(plim[i]) - _STOP_MARGIN
        tan_rlim[i] = math.tan(rlim[i]) * (1.0 - _STOP_MARGIN) if rlim[i] <= 1.5 else 0.0
        roll_mode[i] = 1 if rlim[i] >= 0.5 * PI + _STOP_MARGIN else (2 if rlim[i] <= 1.5 else 0)
    cphi = np.empty(steps)
    sphi = np.empty(steps)
    cth = np.empty(steps)
    sth = np.empty(steps)
    for k in range(steps):
        cphi[k] = math.cos(roll_rad[k])
        sphi[k] = math.sin(roll_rad[k])
        cth[k] = math.cos(pitch_rad[k])
        sth[k] = math.sin(pitch_rad[k])
    for i in range(n_sets):
        eps_i = eps[i]
        alpha_i = alpha[i]
        plim_i = plim[i]
        rlim_i = rlim[i]
        sin_plim_i = sin_plim[i]
        tan_rlim_i = tan_rlim[i]
        mode = roll_mode[i]
        x, y, z = 0.0, 0.0, 1.0
        ax_ = math.atan2(x, z)
        ay_ = math.atan2(y, z)
        tum = False
        max_tilt = 0.0
        rho_at_max = 0.0  # sqrt(sx^2 + sy^2) and sz where the largest tilt so far was
        sz_at_max = 1.0
        w0 = ax0 = ay0 = 0.0
        prev_erect = False
        for k in range(steps):
            w1 = turn_rate_rad_s[k]
            ax1 = av_x_rad[k]
            ay1 = av_y_rad[k]
            e = erect[k]
            if k == 0 or prev_erect != e:
                w0, ax0, ay0 = w1, ax1, ay1
            if k > 0:
                x, y, z, ax_, ay_ = _integrate(
                    x, y, z, ax_, ay_, dt_s, w0, ax0, ay0, w1, ax1, ay1, e, eps_i, alpha_i
                )
            w0, ax0, ay0, prev_erect = w1, ax1, ay1, e
            c_phi, s_phi, c_th, s_th = cphi[k], sphi[k], cth[k], sth[k]
            # The indication is needed only to record it or to find a gimbal stop: a spin axis
            # certainly inside both stops (by a margin far above rounding) skips the atan2 and
            # asin, with the same result (no stop: the spin axis and the latch are unchanged).
            inside = False
            if not record:
                w_x = c_th * y + s_th * z
                if abs(w_x) < sin_plim_i:
                    w_z = s_th * y - c_th * z
                    u_y = c_phi * x + s_phi * w_z
                    u_z = -s_phi * x + c_phi * w_z
                    if mode == 1:
                        inside = -u_z >= 0.0
                    elif mode == 2:
                        inside = -u_z > 0.0 and abs(u_y) < tan_rlim_i * -u_z
            if inside:
                ind_roll = ind_pitch = 0.0
                hit = False
            else:
                x, y, z, ax_, ay_, hit, ind_roll, ind_pitch = _stops(
                    x, y, z, ax_, ay_, c_phi, s_phi, c_th, s_th, plim_i, rlim_i
                )
            if tum or hit:
                tum, _, _ = _latch(tum, hit, e, ax_, ay_, ax1, ay1, alpha_i)
            # The tilt is needed to record it, at a chosen time, or when it may be a new largest:
            # a tilt certainly below the largest (the sine of the angle between the two, by the
            # cross product, below -1e-12) cannot change it and skips the atan2.
            rho = math.sqrt(x * x + y * y)
            row = want_row[k]
            if record or row >= 0 or rho * sz_at_max - z * rho_at_max > -_TILT_MARGIN:
                tilt = math.atan2(rho, z)
                if tilt > max_tilt:
                    max_tilt = tilt
                    rho_at_max = rho
                    sz_at_max = z
                if row >= 0:
                    tilt_at_rad[row, i] = tilt
                if record:
                    rec_roll_rad[k, i] = ind_roll
                    rec_pitch_rad[k, i] = ind_pitch
                    rec_tilt_rad[k, i] = tilt
        max_tilt_rad[i] = max_tilt
        tumbled_out[i] = tum
