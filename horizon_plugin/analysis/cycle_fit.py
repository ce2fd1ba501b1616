"""A steady turn's limit cycle: a circle fitted to each whole revolution of the tilt, against the paper's."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .series import Series

__all__ = ["LimitCycle", "fit_circle", "limit_cycle"]


@dataclass(frozen=True)
class LimitCycle:
    """The steady turn's orbit of the tilt (x, y) about the saturated fixed point, by revolution.

    With the turn rate steady (Omega), the paper's regime-III equations turn (x, y) about the fixed
    point x0 = y0 = eps alpha / Omega, which exists while Omega < eps (y0 > alpha). With
    V = 1/2 |(x, y) - (x0, y0)|^2, dV/dt = eps (x - x0)(sat(theta - x) - alpha) +
    eps (y - y0)(alpha - sat(y)) <= 0, strictly negative while |y| < alpha (regime IV): every pass
    through regime IV shrinks the orbit, which settles on the circle about the fixed point that
    just touches y = alpha, of radius eps alpha / Omega - alpha (the limit cycle). The tilt on it
    spans sqrt(2) x0 -+ that radius.

    Attributes
    ----------
    turn_rate_rad_s, eps_per_s, alpha_rad
        Omega (the mean |heading rate| of the steady turn) and the instrument's parameters.
    period_s
        2 pi / Omega.
    fixed_point_rad
        eps alpha / Omega (x0 = y0).
    radius_analytic_rad
        eps alpha / Omega - alpha, the limit cycle's radius.
    regime_iii_exists
        Omega < eps.
    revolution_start_s
        Start of each whole revolution fitted (time from the run start).
    radius_rad, centre_x_rad, centre_y_rad
        Least-squares circle through the (x, y) of each whole revolution (x taken positive toward
        the turn).
    last_tilt_min_rad, last_tilt_max_rad
        The tilt's range over the last whole revolution.
    """

    turn_rate_rad_s: float
    eps_per_s: float
    alpha_rad: float
    period_s: float
    fixed_point_rad: float
    radius_analytic_rad: float
    regime_iii_exists: bool
    revolution_start_s: tuple[float, ...]
    radius_rad: tuple[float, ...]
    centre_x_rad: tuple[float, ...]
    centre_y_rad: tuple[float, ...]
    last_tilt_min_rad: float
    last_tilt_max_rad: float

    @property
    def tilt_min_analytic_rad(self) -> float:
        """Smallest tilt on the analytic limit cycle, sqrt(2) x0 - radius."""
        return math.sqrt(2.0) * self.fixed_point_rad - self.radius_analytic_rad

    @property
    def tilt_max_analytic_rad(self) -> float:
        """Largest tilt on the analytic limit cycle, sqrt(2) x0 + radius."""
        return math.sqrt(2.0) * self.fixed_point_rad + self.radius_analytic_rad

    @property
    def revolutions(self) -> int:
        """How many whole revolutions were fitted."""
        return len(self.radius_rad)


def fit_circle(x_rad: np.ndarray, y_rad: np.ndarray) -> tuple[float, float, float]:
    """Least-squares (algebraic, Kasa) circle through points: centre x, centre y, radius (rad).

    Parameters
    ----------
    x_rad, y_rad
        The points' coordinates, rad.

    Returns
    -------
    tuple of float
        Centre x, centre y and radius, rad.
    """
    a_mat = np.column_stack([x_rad, y_rad, np.ones_like(x_rad)])
    sol, *_ = np.linalg.lstsq(a_mat, x_rad * x_rad + y_rad * y_rad, rcond=None)
    cx, cy = float(sol[0] / 2), float(sol[1] / 2)
    return cx, cy, math.sqrt(max(float(sol[2]) + cx * cx + cy * cy, 0.0))


def limit_cycle(
    s: Series, start_s: float, end_s: float, turn_rate_rad_s: float, eps_per_s: float, alpha_rad: float
) -> LimitCycle:
    """The orbit of a steady turn, fitted over every whole revolution in [start_s, end_s].

    Parameters
    ----------
    s
        The run.
    start_s, end_s
        The steady turn's span (time from the run start); revolutions of 2 pi / Omega are counted
        from ``start_s``.
    turn_rate_rad_s
        Omega, rad/s (> 0).
    eps_per_s, alpha_rad
        The instrument's erection constant and saturation angle.

    Returns
    -------
    LimitCycle
        The analytic limit cycle beside the fitted revolutions (none if the span is shorter than one).
    """
    omega = abs(turn_rate_rad_s)
    period = 2 * math.pi / omega
    fp = eps_per_s * alpha_rad / omega
    sign = 1.0 if float(np.mean(s.roll_rad[(s.t_s >= start_s) & (s.t_s <= end_s)])) >= 0 else -1.0
    x, y = sign * s.tilt_x_rad, s.tilt_y_rad
    starts, radii, cxs, cys = [], [], [], []
    lo = hi = math.nan
    n_rev = int((end_s - start_s) // period)
    for i in range(n_rev):
        t0 = start_s + i * period
        sel = (s.t_s >= t0) & (s.t_s < t0 + period)
        cx, cy, r = fit_circle(x[sel], y[sel])
        starts.append(t0)
        radii.append(r)
        cxs.append(cx)
        cys.append(cy)
        lo, hi = float(np.min(s.tilt_rad[sel])), float(np.max(s.tilt_rad[sel]))
    return LimitCycle(
        turn_rate_rad_s=omega,
        eps_per_s=eps_per_s,
        alpha_rad=alpha_rad,
        period_s=period,
        fixed_point_rad=fp,
        radius_analytic_rad=fp - alpha_rad,
        regime_iii_exists=omega < eps_per_s,
        revolution_start_s=tuple(starts),
        radius_rad=tuple(radii),
        centre_x_rad=tuple(cxs),
        centre_y_rad=tuple(cys),
        last_tilt_min_rad=lo,
        last_tilt_max_rad=hi,
    )
