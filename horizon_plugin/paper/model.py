"""The founding paper, reproduced.

Sasaki, Iwana and Miyasaka, *On the error of the Sperry artificial horizon at
the beginning of a turn*, Aeronautical Research Institute, Tokyo. This module
owns the paper's idealized turn entry (turn rate ``mu' = c t``, bank from
eqs. (1), (4)/(5) and (6)), its 2-D regime I-IV equations (Table 1), their
high-accuracy solution with the regime switches located as events, the series
solutions (10)/(11) of regime I. The published Tables 2-4, the errors at 1 s and the
reproduction of them are :mod:`horizon_plugin.paper.tables`. Equation numbers are the paper's.

The misprints corrected here are listed in ``docs/paper.md`` (PAPER_NOTES.md's
list, numbered the same).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

__all__ = [
    "ALPHA_PAPER_RAD",
    "CASES",
    "EPS_PAPER_PER_S",
    "G_PAPER_M_S2",
    "PAPER_PRINTED_C",
    "V_PAPER_M_S",
    "Case",
    "PaperModel",
    "PaperSolution",
    "RegimeSegment",
    "bank_rad",
    "c_for_bank",
    "linear_ramp_model",
    "series_regime_i",
    "solve",
    "speed_m_s",
]

Case = Literal["a", "b"]

#: Level-flight speed of the paper, 300 km/h, in m/s.
V_PAPER_M_S = 300.0 / 3.6
#: The paper's gravity, m/s^2.
G_PAPER_M_S2 = 9.8
#: The paper's erection constant (30 deg in 2 minutes), 1/s.
EPS_PAPER_PER_S = 1.0 / 12.0
#: alpha, not printed; 3 deg from the regime-IV slope eps*alpha = 0.00436 rad/s (PAPER_NOTES.md).
ALPHA_PAPER_RAD = math.radians(3.0)

#: c printed in the paper ("c no kettei"), rad/s^2: (bank_deg, time_s, case) -> c.
PAPER_PRINTED_C = {(25.0, 1.0, "a"): 0.0522, (25.0, 1.0, "b"): 0.0548, (20.0, 1.0, "a"): 0.0402}

CASES: tuple[tuple[float, Case], ...] = ((0.04, "a"), (0.04, "b"), (0.05, "a"), (0.05, "b"))


# -- the turn entry -------------------------------------------------------
def bank_rad(
    t_s: float | np.ndarray,
    c_rad_s2: float,
    case: Case,
    v_m_s: float = V_PAPER_M_S,
    g_m_s2: float = G_PAPER_M_S2,
) -> float | np.ndarray:
    """Bank angle of the linear-ramp turn entry, rad.

    Case ``a`` (constant angle of attack, speed V/sqrt(cos theta)), eq. (5):
    cos theta = (-k + sqrt(k^2 + 4)) / 2 with k = (c V t / g)^2.
    Case ``b`` (constant speed), eq. (6): tan theta = V c t / g.

    Parameters
    ----------
    t_s
        Time from the roll-in start, s (a number or an array).
    c_rad_s2, case
        The ramp rate c of mu' = c t, rad/s^2, and the case, ``"a"`` or ``"b"``.
    v_m_s, g_m_s2
        The level-flight speed V, m/s, and gravity, m/s^2.

    Returns
    -------
    float or numpy.ndarray
        The bank, rad, shaped as ``t_s``.
    """
    u = c_rad_s2 * v_m_s * np.asarray(t_s, dtype=float) / g_m_s2
    if case == "a":
        k = u * u
        cos_theta = 0.5 * (-k + np.sqrt(k * k + 4.0))
        out = np.sign(u) * np.arccos(np.clip(cos_theta, -1.0, 1.0))
    elif case == "b":
        out = np.arctan(u)
    else:
        raise ValueError(f"case: got {case!r}, expected 'a' or 'b'")
    return float(out) if np.ndim(out) == 0 else out


def speed_m_s(bank: float, case: Case, v_m_s: float = V_PAPER_M_S) -> float:
    """Flight speed at a bank angle: V / sqrt(cos theta) in case a (eq. 2), V in case b.

    Parameters
    ----------
    bank, case
        The bank theta, rad, and the case, ``"a"`` or ``"b"``.
    v_m_s
        The level-flight speed V, m/s.

    Returns
    -------
    float
        The speed, m/s.
    """
    if case == "a":
        return v_m_s / math.sqrt(math.cos(bank))
    return v_m_s


def c_for_bank(
    bank_deg: float,
    time_s: float,
    case: Case,
    v_m_s: float = V_PAPER_M_S,
    g_m_s2: float = G_PAPER_M_S2,
) -> float:
    """The ramp rate c that reaches ``bank_deg`` in ``time_s``, rad/s^2.

    Case a, eq. (4): c t = (g / V) sqrt(cos theta) tan theta.
    Case b, eq. (6): c t = (g / V) tan theta.

    Parameters
    ----------
    bank_deg, time_s, case
        The bank to reach, deg, the time to reach it from the roll-in start, s, and the case.
    v_m_s, g_m_s2
        The level-flight speed V, m/s, and gravity, m/s^2.

    Returns
    -------
    float
        c, rad/s^2.
    """
    th = math.radians(bank_deg)
    if case == "a":
        return g_m_s2 / (v_m_s * time_s) * math.sqrt(math.cos(th)) * math.tan(th)
    if case == "b":
        return g_m_s2 / (v_m_s * time_s) * math.tan(th)
    raise ValueError(f"case: got {case!r}, expected 'a' or 'b'")


# -- the 2-D model ----------------------------------------------------------
def _sat(u: float, alpha: float) -> float:
    return alpha if u > alpha else (-alpha if u < -alpha else u)


@dataclass(frozen=True)
class PaperModel:
    """The paper's 2-D equations (Table 1) for one turn entry.

    ``dx/dt = Jx/M - mu' y``, ``dy/dt = -Jy/M + mu' x`` with
    ``Jx/M = eps sat(theta - x)``, ``Jy/M = eps sat(y)`` (saturation at alpha,
    read with |.| for negative arguments). ``turn_rate`` and ``bank`` are
    functions of time; :func:`linear_ramp_model` builds the paper's.
    """

    turn_rate_rad_s: Callable[[float], float]
    bank_rad: Callable[[float], float]
    eps_per_s: float = EPS_PAPER_PER_S
    alpha_rad: float = ALPHA_PAPER_RAD

    def rhs(
        self, t: float, xy: np.ndarray, x_sat: bool | None = None, y_sat: bool | None = None
    ) -> list[float]:
        """The right-hand side; with fixed saturation flags, the regime's own (smooth) equations.

        Parameters
        ----------
        t
            Time from the roll-in start, s.
        xy
            The tilts (x, y), rad.
        x_sat, y_sat
            Hold the ports' saturation at these (a regime's equations); ``None``: decide from the state.

        Returns
        -------
        list of float
            dx/dt, dy/dt, rad/s.
        """
        x, y = float(xy[0]), float(xy[1])
        mu = self.turn_rate_rad_s(t)
        ex = self.bank_rad(t) - x
        eps, alpha = self.eps_per_s, self.alpha_rad
        if x_sat is None:
            jx = eps * _sat(ex, alpha)
        else:
            jx = eps * (math.copysign(alpha, ex) if x_sat else ex)
        if y_sat is None:
            jy = eps * _sat(y, alpha)
        else:
            jy = eps * (math.copysign(alpha, y) if y_sat else y)
        return [jx - mu * y, -jy + mu * x]

    def saturation(self, t: float, x: float, y: float) -> tuple[bool, bool]:
        """Which vane ports are fully open (x, y) at a state.

        Parameters
        ----------
        t
            Time from the roll-in start, s.
        x, y
            The tilts, rad.

        Returns
        -------
        tuple of bool
            The lateral and the fore-aft port fully open.
        """
        return abs(self.bank_rad(t) - x) >= self.alpha_rad, abs(y) >= self.alpha_rad


def linear_ramp_model(
    c_rad_s2: float,
    case: Case,
    eps_per_s: float = EPS_PAPER_PER_S,
    alpha_rad: float = ALPHA_PAPER_RAD,
    v_m_s: float = V_PAPER_M_S,
    g_m_s2: float = G_PAPER_M_S2,
    bank_limit_rad: float | None = None,
) -> PaperModel:
    """The paper's turn entry: mu' = c t, bank from eq. (5) or (6).

    With ``bank_limit_rad`` the ramp stops at that bank and the turn goes on
    steady (mu' = g tan(theta) / V1), the continuation "beyond the first second".

    Parameters
    ----------
    c_rad_s2, case
        The ramp rate c, rad/s^2, and the case, ``"a"`` or ``"b"``.
    eps_per_s, alpha_rad
        The erection constant, 1/s, and the saturation angle, rad.
    v_m_s, g_m_s2
        The level-flight speed V, m/s, and gravity, m/s^2.
    bank_limit_rad
        The steady turn's bank, rad (``None``: the ramp goes on).

    Returns
    -------
    PaperModel
        The turn rate and bank as functions of time, with the instrument's constants.
    """
    t_end = math.inf
    if bank_limit_rad is not None:
        # the time at which the ramp reaches the bank: c t_end = c_for_bank(bank, 1 s)
        t_end = c_for_bank(math.degrees(bank_limit_rad), 1.0, case, v_m_s, g_m_s2) / c_rad_s2

    def mu(t: float) -> float:
        return c_rad_s2 * min(t, t_end)

    def theta(t: float) -> float:
        return float(bank_rad(min(t, t_end), c_rad_s2, case, v_m_s, g_m_s2))

    return PaperModel(mu, theta, eps_per_s, alpha_rad)


@dataclass(frozen=True)
class RegimeSegment:
    """One stretch of the solution in one regime."""

    regime: str
    t_start_s: float
    t_end_s: float


@dataclass(frozen=True)
class PaperSolution:
    """The 2-D model solved on [0, t_end], with dense output per regime segment."""

    segments: tuple[RegimeSegment, ...]
    _dense: tuple[object, ...] = field(repr=False)

    def __call__(self, t_s: float | np.ndarray) -> np.ndarray:
        """x, y (rad) at the given times: shape (2,) or (2, n)."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        out = np.empty((2, t.size))
        for i, ti in enumerate(t):
            k = len(self.segments) - 1
            for j, seg in enumerate(self.segments):
                if ti <= seg.t_end_s:
                    k = j
                    break
            out[:, i] = self._dense[k](ti)  # type: ignore[operator]
        return out[:, 0] if np.ndim(t_s) == 0 else out

    @property
    def switch_times_s(self) -> tuple[float, ...]:
        """Times at which the regime changed."""
        return tuple(seg.t_start_s for seg in self.segments[1:])

    def regime_at(self, t_s: float) -> str:
        """The regime in force at a time (the later one at a switch)."""
        for seg in reversed(self.segments):
            if t_s >= seg.t_start_s:
                return seg.regime
        return self.segments[0].regime


def solve(model: PaperModel, t_end_s: float, rtol: float = 1e-12, atol: float = 1e-16) -> PaperSolution:
    """Integrate the 2-D model from x = y = 0 at t = 0, regime by regime.

    Within a regime the equations are smooth; the boundaries |theta - x| = alpha
    and |y| = alpha are located as terminal events of an 8th-order Runge-Kutta
    integration (DOP853) and the integration restarts there in the new regime.

    Parameters
    ----------
    model, t_end_s
        The model, and the end of the integration, s.
    rtol, atol
        The integrator's relative and absolute (rad) tolerances.

    Returns
    -------
    PaperSolution
        The regime segments with their dense output.
    """
    from scipy.integrate import solve_ivp  # here, not with the module: scipy takes ~0.3 s to import

    from horizon_plugin.instrument.gyro import REGIME_OF_INDEX, regime_name

    t0 = 0.0
    state = np.zeros(2)
    segments: list[RegimeSegment] = []
    dense: list[object] = []
    alpha = model.alpha_rad
    # at t = 0 exactly theta - x = 0: regime I
    x_sat, y_sat = False, False
    for _ in range(10_000):

        def ev_x(t: float, z: np.ndarray) -> float:
            return abs(model.bank_rad(t) - z[0]) - alpha

        def ev_y(t: float, z: np.ndarray) -> float:
            return abs(z[1]) - alpha

        # a port opens fully as |e| - alpha rises through 0, closes as it falls:
        # only the crossing that leaves the current regime ends the segment, so
        # a restart exactly on the boundary does not re-trigger it.
        ev_x.terminal = True  # type: ignore[attr-defined]
        ev_y.terminal = True  # type: ignore[attr-defined]
        ev_x.direction = -1.0 if x_sat else 1.0  # type: ignore[attr-defined]
        ev_y.direction = -1.0 if y_sat else 1.0  # type: ignore[attr-defined]

        def rhs(t: float, z: np.ndarray, _xs: bool = x_sat, _ys: bool = y_sat) -> list[float]:
            return model.rhs(t, z, _xs, _ys)

        sol = solve_ivp(
            rhs,
            (t0, t_end_s),
            state,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            dense_output=True,
            events=(ev_x, ev_y),
        )
        if sol.status < 0:  # pragma: no cover - solver failure is a bug
            raise RuntimeError(f"paper model integration failed: {sol.message}")
        t1 = float(sol.t[-1])
        segments.append(RegimeSegment(regime_name(REGIME_OF_INDEX[2 * x_sat + y_sat]), t0, t1))
        dense.append(sol.sol)
        if sol.status == 0 or t1 >= t_end_s:
            break
        state = sol.y[:, -1].copy()
        if sol.t_events[0].size:
            x_sat = not x_sat
        if sol.t_events[1].size:
            y_sat = not y_sat
        t0 = t1
    return PaperSolution(tuple(segments), tuple(dense))


def series_regime_i(
    t_s: float | np.ndarray,
    c_rad_s2: float,
    case: Case,
    eps_per_s: float = EPS_PAPER_PER_S,
    v_m_s: float = V_PAPER_M_S,
    g_m_s2: float = G_PAPER_M_S2,
) -> tuple[np.ndarray, np.ndarray]:
    """The paper's series solution of regime I, eqs. (10) (case a) and (11) (case b).

    With beta = V c / g:
    x = e^(-eps t) (eps beta / 2) t^2 (1 + 2/3 eps t + eps^2 t^2 / 4)              (10)
    x = e^(-eps t) (eps beta / 2) t^2 (1 + 2/3 eps t + t^2 (3 eps^2 - 2 beta^2)/12)  (11)
    y = e^(-eps t) c eps beta t^4 / 8   (both; the paper prints eps beta t^4 / 8,
    misprint 3 of docs/paper.md).

    Parameters
    ----------
    t_s, c_rad_s2, case
        Time from the roll-in start, s, the ramp rate c, rad/s^2, and the case.
    eps_per_s, v_m_s, g_m_s2
        The erection constant, 1/s, the level-flight speed V, m/s, and gravity, m/s^2.

    Returns
    -------
    tuple of numpy.ndarray
        x and y, rad.
    """
    t = np.asarray(t_s, dtype=float)
    eps = eps_per_s
    beta = v_m_s * c_rad_s2 / g_m_s2
    decay = np.exp(-eps * t)
    if case == "a":
        bracket = 1.0 + 2.0 / 3.0 * eps * t + eps**2 * t**2 / 4.0
    elif case == "b":
        bracket = 1.0 + 2.0 / 3.0 * eps * t + t**2 / 12.0 * (3.0 * eps**2 - 2.0 * beta**2)
    else:
        raise ValueError(f"case: got {case!r}, expected 'a' or 'b'")
    x = decay * eps * beta / 2.0 * t**2 * bracket
    y = decay * c_rad_s2 * eps * beta * t**4 / 8.0
    return x, y
