"""One step's integration of the spin axis: RK4 with the inputs linear, split at a saturation switch.

The inputs (heading rate and apparent-vertical angles) are interpolated linearly between the
previous step's and this step's values (angles through the wrap), so the instrument is second
order in its sampled inputs. When a vane port opens or closes fully within the step (a regime
switch) the step is split at the switch, located by linear interpolation of the switching
functions ``|e| - alpha``, so the kink of the saturation is not stepped over. Plain Python,
compiled by :mod:`.kernel`.
"""

from __future__ import annotations

import math

from .erection import rate, wrap

__all__ = ["integrate", "rk4"]


def rk4(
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
    options: tuple[bool, float, float, float, float, float, float, float],
) -> tuple[float, float, float]:
    """One RK4 step of ``h_s`` from ``s``, inputs linear; returns the new spin axis (normalised).

    Parameters
    ----------
    sx, sy, sz, tx_rad, ty_rad
        The spin axis and its angles, as :func:`~.erection.rate`'s.
    h_s
        The step, s.
    w0_rad_s, ax0_rad, ay0_rad
        The inputs at the start: heading rate, apparent vertical's angles.
    w1_rad_s, ax1_rad, ay1_rad
        The inputs at the end (in between: linear, angles through the wrap).
    options
        As :func:`~.erection.rate`'s.
    """
    erect = options[0]
    wm = 0.5 * (w0_rad_s + w1_rad_s)
    axm = ax0_rad + 0.5 * wrap(ax1_rad - ax0_rad)
    aym = ay0_rad + 0.5 * wrap(ay1_rad - ay0_rad)
    axe = ax0_rad + wrap(ax1_rad - ax0_rad)
    aye = ay0_rad + wrap(ay1_rad - ay0_rad)
    k1x, k1y, k1z = rate(sx, sy, sz, tx_rad, ty_rad, w0_rad_s, ax0_rad, ay0_rad, options)
    hh = 0.5 * h_s
    x = sx + hh * k1x
    y = sy + hh * k1y
    z = sz + hh * k1z
    if erect:
        tx = math.atan2(x, z)
        ty = math.atan2(y, z)
    else:
        tx = ty = 0.0
    k2x, k2y, k2z = rate(x, y, z, tx, ty, wm, axm, aym, options)
    x = sx + hh * k2x
    y = sy + hh * k2y
    z = sz + hh * k2z
    if erect:
        tx = math.atan2(x, z)
        ty = math.atan2(y, z)
    k3x, k3y, k3z = rate(x, y, z, tx, ty, wm, axm, aym, options)
    x = sx + h_s * k3x
    y = sy + h_s * k3y
    z = sz + h_s * k3z
    if erect:
        tx = math.atan2(x, z)
        ty = math.atan2(y, z)
    k4x, k4y, k4z = rate(x, y, z, tx, ty, w1_rad_s, axe, aye, options)
    h6 = h_s / 6.0
    nx = sx + h6 * (k1x + 2.0 * (k2x + k3x) + k4x)
    ny = sy + h6 * (k1y + 2.0 * (k2y + k3y) + k4y)
    nz = sz + h6 * (k1z + 2.0 * (k2z + k3z) + k4z)
    n = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
    return nx * n, ny * n, nz * n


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

    Parameters
    ----------
    sx, sy, sz, tx_rad, ty_rad
        The spin axis and its angles, as :func:`~.erection.rate`'s.
    h_s
        The step, s.
    w0_rad_s, ax0_rad, ay0_rad
        The previous step's inputs (reset by the caller when the erection switched on or off):
        heading rate, apparent vertical's angles.
    w1_rad_s, ax1_rad, ay1_rad
        This step's inputs.
    erect, eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft
        As :func:`~.erection.rate`'s.

    Returns
    -------
    tuple of float
        The new spin axis and its angles ``atan2(sx, sz)``, ``atan2(sy, sz)``.
    """
    opt = (erect, eps_per_s, alpha_rad, hx_rad_s, hy_rad_s, comp_cos, comp_sin, fore_aft)
    nx, ny, nz = rk4(
        sx, sy, sz, tx_rad, ty_rad, h_s, w0_rad_s, ax0_rad, ay0_rad, w1_rad_s, ax1_rad, ay1_rad, opt
    )
    ntx = math.atan2(nx, nz)
    nty = math.atan2(ny, nz)
    if erect:
        gx0 = abs(wrap(ax0_rad - tx_rad)) - alpha_rad
        gy0 = abs(wrap(ay0_rad - ty_rad)) - alpha_rad
        gx1 = abs(wrap(ax1_rad - ntx)) - alpha_rad
        gy1 = abs(wrap(ay1_rad - nty)) - alpha_rad
        frac = 2.0
        if (gx0 >= 0.0) != (gx1 >= 0.0):
            frac = gx0 / (gx0 - gx1)
        if (gy0 >= 0.0) != (gy1 >= 0.0):
            frac = min(frac, gy0 / (gy0 - gy1))
        if 0.0 < frac < 1.0:
            wf = w0_rad_s + frac * (w1_rad_s - w0_rad_s)
            axf = ax0_rad + frac * wrap(ax1_rad - ax0_rad)
            ayf = ay0_rad + frac * wrap(ay1_rad - ay0_rad)
            mx, my, mz = rk4(
                sx, sy, sz, tx_rad, ty_rad, frac * h_s, w0_rad_s, ax0_rad, ay0_rad, wf, axf, ayf, opt
            )
            mtx = math.atan2(mx, mz)
            mty = math.atan2(my, mz)
            nx, ny, nz = rk4(
                mx, my, mz, mtx, mty, (1.0 - frac) * h_s, wf, axf, ayf, w1_rad_s, ax1_rad, ay1_rad, opt
            )
            ntx = math.atan2(nx, nz)
            nty = math.atan2(ny, nz)
    return nx, ny, nz, ntx, nty
