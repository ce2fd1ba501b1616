"""Batch replay: one logged flight through N instrument parameter sets at once.

Every set runs on the compiled instrument step (:func:`batch_loop`: one compiled loop over the
sets and the steps, on the kernel's per-step functions, the ones
:class:`~horizon_plugin.instrument.kernel.CompiledGyroHorizon` steps on), and the inputs that do not depend
on the parameters (apparent vertical angles, heading rate, the RK4's midpoint and end inputs,
attitude and its sines and cosines) are computed once for all sets. With ``record`` each set's
result is a scalar replay's to the last bit. Without it (the sweeps and the benchmark), the sets
run in blocks whose RK4 stages are one vectorised loop over the block, with each stage's
apparent-vertical angles from the step's carried ones by a series instead of ``atan2``: equal
to the scalar replay's to rounding (a few 1e-16 rad over a 120 s flight; tested to 1e-12 rad).
The instrument's geometry exists compiled in :mod:`horizon_plugin.instrument.kernel` (and, branch-free for
the vectorised stages, in :func:`_rate_erect`) and as the pure-Python reference in
:mod:`horizon_plugin.instrument.gyro`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from horizon_plugin.core.samples import FdmSample

from .gyro import HorizonParams, apparent_vertical
from .kernel import (
    P_ALPHA,
    P_COMP_COS,
    P_COMP_SIN,
    P_EPS,
    P_FORE_AFT,
    P_PLIM,
    P_RLIM,
    PI,
    STOP_MARGIN,
    TILT_MARGIN,
    integrate,
    jit,
    latch,
    stops,
    wrap,
)

__all__ = [
    "BatchInputs",
    "BatchResult",
    "batch_loop",
    "prepare",
    "replay_batch",
]


@dataclass(frozen=True)
class BatchInputs:
    """The parameter-independent inputs of every step of a flight."""

    dt_s: float
    t_s: np.ndarray
    turn_rate_rad_s: np.ndarray
    av_x_rad: np.ndarray
    av_y_rad: np.ndarray
    erect: np.ndarray
    roll_rad: np.ndarray
    pitch_rad: np.ndarray
    #: (steps, 3) body specific force, m/s^2: what the pure-Python fallback steps on
    specific_force_body_m_s2: np.ndarray | None = None


def prepare(samples: Sequence[FdmSample], dt_s: float, min_specific_force_m_s2: float) -> BatchInputs:
    """Apparent-vertical angles and the rest, per step (as the scalar step computes them).

    Parameters
    ----------
    samples
        The flight's samples, one per step.
    dt_s
        The step, s.
    min_specific_force_m_s2
        Below this specific force the vanes do not erect (free fall), m/s^2.

    Returns
    -------
    BatchInputs
        The parameter-independent inputs of every step.
    """
    n = len(samples)
    w = np.empty(n)
    avx = np.zeros(n)
    avy = np.zeros(n)
    erect = np.zeros(n, dtype=bool)
    roll = np.empty(n)
    pitch = np.empty(n)
    t = np.empty(n)
    force = np.empty((n, 3))
    for k, s in enumerate(samples):
        f = s.specific_force_body_m_s2
        ax, ay, az, fn = apparent_vertical(f[0], f[1], f[2], s.roll_rad, s.pitch_rad)
        e = fn >= min_specific_force_m_s2 and fn > 0.0
        erect[k] = e
        if e:
            avx[k] = math.atan2(ax, az)
            avy[k] = math.atan2(ay, az)
        w[k] = s.turn_rate_rad_s
        roll[k] = s.roll_rad
        pitch[k] = s.pitch_rad
        t[k] = s.t_s
        force[k] = f
    return BatchInputs(dt_s, t, w, avx, avy, erect, roll, pitch, force)


@dataclass(frozen=True)
class BatchResult:
    """Per parameter set: the tilt at the first step at or after each chosen time, the largest tilt,
    and (if recorded) every step's indication and tilt (steps x N)."""

    params: list[HorizonParams]
    tilt_at_rad: np.ndarray  # (len(times), N)
    times_s: np.ndarray
    max_tilt_rad: np.ndarray
    tumbled: np.ndarray
    indicated_roll_rad: np.ndarray | None
    indicated_pitch_rad: np.ndarray | None
    tilt_rad: np.ndarray | None


def replay_batch(
    inputs: BatchInputs, params: Sequence[HorizonParams], times_s: Sequence[float] = (), record: bool = False
) -> BatchResult:
    """Run every parameter set over the flight.

    Parameters
    ----------
    inputs
        The flight's parameter-independent inputs (:func:`prepare`).
    params
        The parameter sets; all must share ``min_specific_force_m_s2`` (it decides ``inputs.erect``).
    times_s
        Times, s, at which to keep each set's tilt (the first step at or after each).
    record
        Keep every step's indicated roll and pitch and tilt, ``(steps, N)`` arrays.

    Notes
    -----
    Each set runs on the compiled instrument step (:func:`batch_loop`, one compiled loop over
    sets and steps; the same loop runs uncompiled where numba is unavailable). With
    ``record`` the results are the scalar replay's to the last bit; without, the RK4 stages run
    vectorised over blocks of sets and equal it to rounding (see the module's docstring).
    """
    if not params:
        raise ValueError("replay_batch needs at least one parameter set")
    optioned = [p for p in params if p.transforms_inputs]
    if optioned:
        o = optioned[0]
        raise ValueError(
            "replay_batch models the paper's instrument and its compensating tilt only (at the CG, "
            f"heading rate only, rotor at speed): got a set with position_m={o.position_m} "
            f"inertial_rotation={o.inertial_rotation} rotor_model={o.rotor_model}; "
            "replay it with replay.replay_rows"
        )
    fmin = {p.min_specific_force_m_s2 for p in params}
    if len(fmin) != 1:
        raise ValueError("replay_batch: all sets must share min_specific_force_m_s2")
    from . import kernel

    n = len(params)
    steps = len(inputs.t_s)
    times = np.asarray(times_s, dtype=float)
    want_row = np.full(steps, -1, dtype=np.int64)
    for i, t in enumerate(times):
        k = int(np.searchsorted(inputs.t_s, t))
        if k < steps:
            want_row[k] = i
    tilt_at = np.full((len(times), n), np.nan)
    max_tilt = np.zeros(n)
    tumbled = np.zeros(n, dtype=bool)
    shape = (steps, n) if record else (0, 0)
    rec_r, rec_p, rec_t = np.empty(shape), np.empty(shape), np.empty(shape)
    batch_loop(
        float(inputs.dt_s),
        np.ascontiguousarray(inputs.turn_rate_rad_s, dtype=np.float64),
        np.ascontiguousarray(inputs.av_x_rad, dtype=np.float64),
        np.ascontiguousarray(inputs.av_y_rad, dtype=np.float64),
        np.ascontiguousarray(inputs.erect, dtype=np.bool_),
        np.ascontiguousarray(inputs.roll_rad, dtype=np.float64),
        np.ascontiguousarray(inputs.pitch_rad, dtype=np.float64),
        np.stack([kernel.params_array(p) for p in params]),
        want_row,
        record,
        tilt_at,
        max_tilt,
        tumbled,
        rec_r,
        rec_p,
        rec_t,
    )
    return BatchResult(
        list(params),
        tilt_at,
        times,
        max_tilt,
        tumbled,
        rec_r if record else None,
        rec_p if record else None,
        rec_t if record else None,
    )


# -- the compiled loop over the sets and the steps --------------------------------------------
#
# The sets run in blocks of BLOCK_SETS, every block through all the steps, and within a step
# over the block's sets (structure of arrays). Without ``record``, the step's Runge-Kutta stages
# run first for the whole block in one loop without calls or raising branches, which LLVM
# vectorises (_rk4_block: the kernel's _rk4 and _rate operation for operation, except each
# stage's angles atan2(x, z) and atan2(y, z), taken from the step's carried ones and the series
# of the small angle between, _stage_angle). A set whose step leaves that path (an angle error
# to wrap, a stage too far from the step's start for the series, a vane port's saturation
# switching within the step, no erection) is stepped again on the kernel's own integrate. Then,
# set by set, the exact carried angles (atan2, as the kernel), the gimbal stops, the latch and
# the tilt. With ``record`` every set steps on the kernel's integrate (the scalar replay's bits).

#: Parameter sets run together through every step (their state stays in the first-level cache).
BLOCK_SETS = 128
#: The stage angle's series is used while the small angle's tangent is below this (error < 1e-30 rad).
SERIES_TAN = 2e-3
#: Rows of the per-step table ``_step_table`` builds.
_W0, _AX0, _AY0, _W1, _AX1, _AY1, _WM, _AXM, _AYM, _AXE, _AYE, _CPHI, _SPHI, _CTH, _STH = range(15)
_TABLE_SIZE = 16


@jit(error_model="numpy")
def _stage_angle(t0_rad: float, x0: float, z0: float, x: float, z: float) -> tuple[float, bool]:
    """``atan2(x, z)`` given ``t0_rad = atan2(x0, z0)`` nearby: ``t0`` plus the angle between the
    two, ``atan(q)`` with ``q`` its tangent (cross over dot product) summed to ``q^9``. False when
    ``|q|`` is not below :data:`SERIES_TAN` or ``t0`` is near the wrap (then use ``atan2``)."""
    c = (x - x0) * z0 - (z - z0) * x0
    d = x * x0 + z * z0
    q = c / d
    q2 = q * q
    t = t0_rad + (q - q * q2 * (1.0 / 3.0 - q2 * (1.0 / 5.0 - q2 * (1.0 / 7.0 - q2 * (1.0 / 9.0)))))
    return t, (abs(c) < SERIES_TAN * d) & (abs(t0_rad) < 3.0)


@jit(error_model="numpy")
def _rate_erect(
    sx: float,
    sy: float,
    sz: float,
    tx_rad: float,
    ty_rad: float,
    w_rad_s: float,
    ax_rad: float,
    ay_rad: float,
    eps_per_s: float,
    alpha_rad: float,
    comp_cos: float,
    comp_sin: float,
    fore_aft: float,
) -> tuple[float, float, float, bool]:
    """The kernel's ``_rate`` erected, without the frame's horizontal rotation, branch-free: the same
    values (the clamp as min/max, the lateral-only and compensating-tilt branches as products by
    1.0 or 0.0), and False where an angle error needs the wrap (then use the kernel)."""
    ex = ax_rad - tx_rad
    ey = ay_rad - ty_rad
    ok = (ex >= -PI) & (ex < PI) & (ey >= -PI) & (ey < PI)
    rx = eps_per_s * min(alpha_rad, max(-alpha_rad, ex))
    ry = eps_per_s * min(alpha_rad, max(-alpha_rad, ey)) * fore_aft
    ox = -ry
    oy = rx - w_rad_s * comp_sin
    w = w_rad_s * comp_cos
    return oy * sz - w * sy, w * sx - ox * sz, ox * sy - oy * sx, ok


@jit(error_model="numpy")
def _rk4_block(
    n: int,
    state: np.ndarray,
    new: np.ndarray,
    off_path: np.ndarray,
    par: np.ndarray,
    h_s: float,
    row: np.ndarray,
) -> None:
    """One erected RK4 step of ``h_s`` for the first ``n`` sets of a block (one vectorised loop).

    ``state`` rows 0-4 are each set's spin axis and its carried angles, ``new`` receives the new
    spin axis (rows 0-2), ``off_path`` is set where the set must be stepped on the kernel instead;
    ``par`` rows are eps, alpha, comp_cos, comp_sin, fore_aft; ``row`` the step's inputs
    (:func:`_step_table`).
    """
    hh = 0.5 * h_s
    h6 = h_s / 6.0
    w0, ax0, ay0 = row[_W0], row[_AX0], row[_AY0]
    w1 = row[_W1]
    wm, axm, aym, axe, aye = row[_WM], row[_AXM], row[_AYM], row[_AXE], row[_AYE]
    for j in range(n):
        sx, sy, sz, tx0, ty0 = state[0, j], state[1, j], state[2, j], state[3, j], state[4, j]
        eps, alpha, cc, cs, fa = par[0, j], par[1, j], par[2, j], par[3, j], par[4, j]
        k1x, k1y, k1z, ok = _rate_erect(sx, sy, sz, tx0, ty0, w0, ax0, ay0, eps, alpha, cc, cs, fa)
        x, y, z = sx + hh * k1x, sy + hh * k1y, sz + hh * k1z
        tx, oka = _stage_angle(tx0, sx, sz, x, z)
        ty, okb = _stage_angle(ty0, sy, sz, y, z)
        k2x, k2y, k2z, ok2 = _rate_erect(x, y, z, tx, ty, wm, axm, aym, eps, alpha, cc, cs, fa)
        ok = ok & oka & okb & ok2
        x, y, z = sx + hh * k2x, sy + hh * k2y, sz + hh * k2z
        tx, oka = _stage_angle(tx0, sx, sz, x, z)
        ty, okb = _stage_angle(ty0, sy, sz, y, z)
        k3x, k3y, k3z, ok3 = _rate_erect(x, y, z, tx, ty, wm, axm, aym, eps, alpha, cc, cs, fa)
        ok = ok & oka & okb & ok3
        x, y, z = sx + h_s * k3x, sy + h_s * k3y, sz + h_s * k3z
        tx, oka = _stage_angle(tx0, sx, sz, x, z)
        ty, okb = _stage_angle(ty0, sy, sz, y, z)
        k4x, k4y, k4z, ok4 = _rate_erect(x, y, z, tx, ty, w1, axe, aye, eps, alpha, cc, cs, fa)
        ok = ok & oka & okb & ok4
        nx = sx + h6 * (k1x + 2.0 * (k2x + k3x) + k4x)
        ny = sy + h6 * (k1y + 2.0 * (k2y + k3y) + k4y)
        nz = sz + h6 * (k1z + 2.0 * (k2z + k3z) + k4z)
        m = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
        new[0, j] = nx * m
        new[1, j] = ny * m
        new[2, j] = nz * m
        off_path[j] = not ok


@jit()
def _step_table(
    turn_rate_rad_s: np.ndarray,
    av_x_rad: np.ndarray,
    av_y_rad: np.ndarray,
    erect: np.ndarray,
    roll_rad: np.ndarray,
    pitch_rad: np.ndarray,
) -> np.ndarray:
    """Per step, what no set changes: the RK4's inputs (the previous ones reset where the erection
    switched, the midpoint and end angles through the wrap, as the kernel's) and the attitude's
    cosines and sines, one row of ``_TABLE_SIZE`` per step."""
    steps = turn_rate_rad_s.shape[0]
    table = np.zeros((steps, _TABLE_SIZE))
    w0 = ax0 = ay0 = 0.0
    prev_erect = False
    for k in range(steps):
        w1, ax1, ay1, e = turn_rate_rad_s[k], av_x_rad[k], av_y_rad[k], erect[k]
        if k == 0 or prev_erect != e:
            w0, ax0, ay0 = w1, ax1, ay1
        r = table[k]
        r[_W0], r[_AX0], r[_AY0], r[_W1], r[_AX1], r[_AY1] = w0, ax0, ay0, w1, ax1, ay1
        r[_WM] = 0.5 * (w0 + w1)
        r[_AXM] = ax0 + 0.5 * wrap(ax1 - ax0)
        r[_AYM] = ay0 + 0.5 * wrap(ay1 - ay0)
        r[_AXE] = ax0 + wrap(ax1 - ax0)
        r[_AYE] = ay0 + wrap(ay1 - ay0)
        r[_CPHI], r[_SPHI] = math.cos(roll_rad[k]), math.sin(roll_rad[k])
        r[_CTH], r[_STH] = math.cos(pitch_rad[k]), math.sin(pitch_rad[k])
        w0, ax0, ay0, prev_erect = w1, ax1, ay1, e
    return table


@jit()  # compiled (or loaded from the cache) on its first call, not when the module loads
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
    """Every parameter set (a row of ``params``, in ``kernel.params_array``'s layout) over every step.

    The per-step inputs are the apparent-vertical angles and the rest as
    :func:`horizon_plugin.instrument.batch.prepare` computes them; the first step only evaluates (dt = 0),
    as the scalar replay does. ``want_row[k]`` is the row of ``tilt_at_rad`` that step ``k``
    fills, or -1. With ``record`` the indication and tilt of every step are written to the
    ``(steps, N)`` arrays ``rec_*``. Outputs are written in place. The sets run in blocks of
    :data:`BLOCK_SETS` (see the comment above :data:`BLOCK_SETS`).
    """
    steps = turn_rate_rad_s.shape[0]
    n_sets = params.shape[0]
    table = _step_table(turn_rate_rad_s, av_x_rad, av_y_rad, erect, roll_rad, pitch_rad)
    b = BLOCK_SETS
    state = np.zeros((5, b))  # spin axis x, y, z and its carried angles atan2(x, z), atan2(y, z)
    new = np.zeros((3, b))
    off_path = np.zeros(b, dtype=np.bool_)
    par = np.zeros((5, b))  # eps, alpha, comp_cos, comp_sin, fore_aft
    lim = np.zeros((4, b))  # pitch and roll limits; sin(pitch limit) and tan(roll limit) with margins
    roll_mode = np.zeros(b, dtype=np.int64)
    top = np.zeros((3, b))  # the largest tilt, and sqrt(sx^2 + sy^2) and sz where it was
    tum = np.zeros(b, dtype=np.bool_)
    for i0 in range(0, n_sets, b):
        n = min(b, n_sets - i0)
        for j in range(n):
            p = params[i0 + j]
            par[0, j], par[1, j], par[2, j] = p[P_EPS], p[P_ALPHA], p[P_COMP_COS]
            par[3, j], par[4, j] = p[P_COMP_SIN], p[P_FORE_AFT]
            plim, rlim = p[P_PLIM], p[P_RLIM]
            # conservative bounds for "certainly inside both gimbal stops" (see below)
            lim[0, j], lim[1, j] = plim, rlim
            lim[2, j] = math.sin(plim) - STOP_MARGIN
            lim[3, j] = math.tan(rlim) * (1.0 - STOP_MARGIN) if rlim <= 1.5 else 0.0
            roll_mode[j] = 1 if rlim >= 0.5 * PI + STOP_MARGIN else (2 if rlim <= 1.5 else 0)
            state[0, j], state[1, j], state[2, j] = 0.0, 0.0, 1.0
            state[3, j], state[4, j] = math.atan2(0.0, 1.0), math.atan2(0.0, 1.0)
            top[0, j], top[1, j], top[2, j] = 0.0, 0.0, 1.0
            tum[j] = False
        for k in range(steps):
            r = table[k]
            e = erect[k]
            w0, ax0, ay0, w1, ax1, ay1 = r[_W0], r[_AX0], r[_AY0], r[_W1], r[_AX1], r[_AY1]
            c_phi, s_phi, c_th, s_th = r[_CPHI], r[_SPHI], r[_CTH], r[_STH]
            if k > 0 and e and not record:
                _rk4_block(n, state, new, off_path, par, dt_s, r)
            row = want_row[k]
            for j in range(n):
                x, y, z, ax_, ay_ = state[0, j], state[1, j], state[2, j], state[3, j], state[4, j]
                alpha = par[1, j]
                if k > 0:
                    kernel_step = not e or record or off_path[j]
                    if not kernel_step:
                        nx, ny, nz = new[0, j], new[1, j], new[2, j]
                        ntx = math.atan2(nx, nz)
                        nty = math.atan2(ny, nz)
                        # the kernel's switching functions: a sign change sends the step to the kernel
                        gx0 = abs(wrap(ax0 - ax_)) - alpha
                        gy0 = abs(wrap(ay0 - ay_)) - alpha
                        gx1 = abs(wrap(ax1 - ntx)) - alpha
                        gy1 = abs(wrap(ay1 - nty)) - alpha
                        kernel_step = (gx0 >= 0.0) != (gx1 >= 0.0) or (gy0 >= 0.0) != (gy1 >= 0.0)
                        x, y, z, ax_, ay_ = nx, ny, nz, ntx, nty
                    if kernel_step:
                        x, y, z, ax_, ay_ = integrate(
                            state[0, j], state[1, j], state[2, j], state[3, j], state[4, j], dt_s,
                            w0, ax0, ay0, w1, ax1, ay1, e, par[0, j], alpha, 0.0, 0.0,
                            par[2, j], par[3, j], par[4, j],
                        )  # fmt: skip
                # The indication is needed only to record it or to find a gimbal stop: a spin axis
                # certainly inside both stops (by a margin far above rounding) skips the atan2 and
                # asin, with the same result (no stop: the spin axis and the latch are unchanged).
                inside = False
                if not record:
                    w_x = c_th * y + s_th * z
                    if abs(w_x) < lim[2, j]:
                        w_z = s_th * y - c_th * z
                        u_y = c_phi * x + s_phi * w_z
                        u_z = -s_phi * x + c_phi * w_z
                        mode = roll_mode[j]
                        if mode == 1:
                            inside = -u_z >= 0.0
                        elif mode == 2:
                            inside = -u_z > 0.0 and abs(u_y) < lim[3, j] * -u_z
                if inside:
                    ind_roll = ind_pitch = 0.0
                    hit = False
                else:
                    x, y, z, ax_, ay_, hit, ind_roll, ind_pitch = stops(
                        x, y, z, ax_, ay_, c_phi, s_phi, c_th, s_th, lim[0, j], lim[1, j]
                    )
                if tum[j] or hit:
                    tum[j], _, _ = latch(tum[j], hit, e, ax_, ay_, ax1, ay1, alpha)
                state[0, j], state[1, j], state[2, j], state[3, j], state[4, j] = x, y, z, ax_, ay_
                # The tilt is needed to record it, at a chosen time, or when it may be a new largest:
                # a tilt certainly below the largest (the sine of the angle between the two, by the
                # cross product, below -1e-12) cannot change it and skips the atan2.
                rho = math.sqrt(x * x + y * y)
                if record or row >= 0 or rho * top[2, j] - z * top[1, j] > -TILT_MARGIN:
                    tilt = math.atan2(rho, z)
                    if tilt > top[0, j]:
                        top[0, j], top[1, j], top[2, j] = tilt, rho, z
                    if row >= 0:
                        tilt_at_rad[row, i0 + j] = tilt
                    if record:
                        rec_roll_rad[k, i0 + j] = ind_roll
                        rec_pitch_rad[k, i0 + j] = ind_pitch
                        rec_tilt_rad[k, i0 + j] = tilt
        for j in range(n):
            max_tilt_rad[i0 + j] = top[0, j]
            tumbled_out[i0 + j] = tum[j]
