"""The founding paper, reproduced.

Sasaki, Iwana and Miyasaka, *On the error of the Sperry artificial horizon at
the beginning of a turn*, Aeronautical Research Institute, Tokyo. This module
owns the paper's idealized turn entry (turn rate ``mu' = c t``, bank from
eqs. (1), (4)/(5) and (6)), its 2-D regime I-IV equations (Table 1), their
high-accuracy solution with the regime switches located as events, the series
solutions (10)/(11) of regime I, and the published Tables 2-4 and errors at
1 s. Equation numbers are the paper's.

The misprints corrected here are listed in ``docs/paper.md`` (PAPER_NOTES.md's
list, numbered the same).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import resources
from typing import Literal

import numpy as np
from scipy.integrate import solve_ivp

__all__ = [
    "ALPHA_PAPER_RAD",
    "CASES",
    "G_PAPER_M_S2",
    "PAPER_E_1S",
    "TOL_E_REL",
    "TOL_X_REL",
    "TOL_Y_REL",
    "V_PAPER_M_S",
    "CaseReproduction",
    "PaperReproduction",
    "arc",
    "bank_rad",
    "c_for_bank",
    "c_values",
    "linear_ramp_model",
    "paper_rows",
    "reproduce",
    "reproduce_case",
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

#: E at 1 s as published, rad: (c, case) -> (E, as printed). Case b at c = 0.04 is
#: stated to equal case a ("no difference appears in regime I, so none in IV").
PAPER_E_1S = {
    (0.04, "a"): (4.022e-3, '13\'50" (printed 13.50")'),
    (0.04, "b"): (4.022e-3, "13'50\" (stated equal to case a)"),
    (0.05, "a"): (4.111e-3, "14'08\""),
    (0.05, "b"): (4.069e-3, "13'59\""),
}

#: Which published table holds each case (None: the paper printed none).
PAPER_TABLE_OF_CASE = {(0.04, "a"): 2, (0.04, "b"): None, (0.05, "a"): 3, (0.05, "b"): 4}
#: Table 2 is printed for c = 0.04 case a and, by the paper's statement, holds for case b too.
TABLE_ROWS_OF_CASE = {(0.04, "a"): 2, (0.04, "b"): 2, (0.05, "a"): 3, (0.05, "b"): 4}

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
        """The right-hand side; with fixed saturation flags, the regime's own (smooth) equations."""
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
        """Which vane ports are fully open (x, y) at a state."""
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
    from .instrument import regime_name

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
        segments.append(RegimeSegment(regime_name(x_sat, y_sat), t0, t1))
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


# -- the published tables -----------------------------------------------------
@dataclass(frozen=True)
class PaperRow:
    """A row of Tables 2-4 as printed (misprint 7's y at 0.04 s kept as printed)."""

    table: int
    c_rad_s2: float
    case: Case
    regime: str
    t_s: float
    x_rad: float
    y_rad: float


def paper_rows() -> tuple[PaperRow, ...]:
    """The rows of Tables 2-4 (``data/paper_tables.csv``, from the original text).

    Returns
    -------
    tuple of PaperRow
        Every published row, in the file's order.
    """
    text = resources.files("horizon_plugin").joinpath("data/paper_tables.csv").read_text()
    rows = []
    for r in csv.DictReader(text.splitlines()):
        rows.append(
            PaperRow(
                int(r["table"]),
                float(r["c_rad_s2"]),
                r["case"],  # type: ignore[arg-type]
                r["regime"],  # type: ignore[arg-type]
                float(r["t_s"]),
                float(r["x_rad"]),
                float(r["y_rad"]),
            )
        )
    return tuple(rows)


# -- tolerances and explanations ------------------------------------------------
#: Tolerance (relative) where the paper is taken to be right: its x is printed to
#: 3-4 significant digits and the authors' own check integrations "nearly agree";
#: PAPER_NOTES.md finds Table 2 from 0.1 s on within 0.3 % of a faithful integration.
TOL_X_REL = 0.005
#: y is a second-order quantity (~x * mu' t); the series and hand integration of the
#: paper carry it to about 3 digits; 2 % is the bound met by rows without a known slip.
TOL_Y_REL = 0.02
#: E at 1 s (PAPER_NOTES.md: a faithful integration is within 1 % of every value).
TOL_E_REL = 0.01


@dataclass(frozen=True)
class RowComparison:
    """A published row beside the model."""

    t_s: float
    regime: str
    model_regime: str
    x_rad: float
    y_rad: float
    paper_x_rad: float
    paper_y_rad: float
    rel_diff_x: float
    rel_diff_y: float
    within_tolerance: bool
    note: str | None


@dataclass(frozen=True)
class CaseReproduction:
    """One (c, case) of the paper reproduced."""

    c_rad_s2: float
    case: Case
    table: int | None
    E_1s_rad: float
    paper_E_1s_rad: float
    paper_E_1s_printed: str
    E_rel_diff: float
    regime_switch_s: float | None
    rows: tuple[RowComparison, ...]
    solution: PaperSolution = field(repr=False)


@dataclass(frozen=True)
class PaperReproduction:
    """The whole reproduction: the four cases and the values of c."""

    cases: tuple[CaseReproduction, ...]
    c_values: tuple[dict[str, object], ...]


def _rel(model: float, paper: float) -> float:
    return (paper - model) / model if model != 0 else (0.0 if paper == 0 else math.inf)


def explain(table: int, t_s: float, regime: str, which: str, rel_diff: float) -> str | None:
    """The misprint or inconsistency of docs/paper.md that explains a difference, if known.

    Numbers 1-7 are PAPER_NOTES.md's; 8 and 9 were found by this project.
    """
    if table == 4 and which == "y" and abs(t_s - 0.04) < 1e-9 and rel_diff < -0.99:
        return "misprint 7: y at 0.04 s printed 5.66e-19 for 5.66e-10"
    if table == 2 and abs(t_s - 0.05) < 1e-9:
        return "inconsistency 6: Table 2's 0.05 s row is printed to two digits (x 2 % high, y 5 % high)"
    if table == 4 and abs(t_s - 0.125) < 1e-9:
        return (
            "inconsistency 8: Table 4's 0.125 s x (0.000252) is only 1 % above its 0.12 s x, where "
            "x ~ t^2 gives +8.5 %; the model's 0.000276 fits its neighbours"
        )
    if table == 4 and which == "y" and abs(t_s - 0.6) < 1e-9:
        return (
            "inconsistency 9: Table 4's 0.6 s y (1.121e-5) is low against its own 1.0 s row: "
            "y(0.6)/y(1.0) = 0.180 where the model gives 0.203 and Table 3 prints 0.211"
        )
    if table in (3, 4) and regime == "I":
        return (
            "inconsistency 7: regime-I rows of Tables 3 and 4 depart from the paper's own series "
            "(10)/(11) (Table 3: -5 % at 0.05 s, +6-7 % at 0.12-0.124 s; Table 4: 5-15 % low)"
        )
    if table in (3, 4):
        return "inconsistency 7: the regime-I offsets of this table carry into its regime-IV rows"
    return None


def reproduce_case(c_rad_s2: float, case: Case, t_end_s: float = 1.1) -> CaseReproduction:
    """Solve one case and set it beside the published values.

    Parameters
    ----------
    c_rad_s2, case
        The ramp rate c, rad/s^2, and the case, ``"a"`` or ``"b"``.
    t_end_s
        The end of the integration, s.

    Returns
    -------
    CaseReproduction
        E at 1 s beside the published E, the regime switches and the rows of the case's table.
    """
    model = linear_ramp_model(c_rad_s2, case)
    sol = solve(model, t_end_s)
    x1, y1 = sol(1.0)
    e1 = math.hypot(float(x1), float(y1))
    paper_e, printed = PAPER_E_1S[(c_rad_s2, case)]
    table_no = TABLE_ROWS_OF_CASE[(c_rad_s2, case)]
    rows = []
    for pr in paper_rows():
        if pr.table != table_no:
            continue
        xm, ym = (float(v) for v in sol(pr.t_s))
        if pr.t_s == 0.0:
            rx = ry = 0.0
        else:
            rx, ry = _rel(xm, pr.x_rad), _rel(ym, pr.y_rad)
        ok = abs(rx) <= TOL_X_REL and abs(ry) <= TOL_Y_REL
        notes: list[str] = []
        for which, rel, tol in (("x", rx, TOL_X_REL), ("y", ry, TOL_Y_REL)):
            if abs(rel) > tol:
                why = explain(pr.table, pr.t_s, pr.regime, which, rel)
                if why and why not in notes:
                    notes.append(why)
        note = "; ".join(notes) if notes else None
        rows.append(
            RowComparison(
                pr.t_s, pr.regime, sol.regime_at(pr.t_s), xm, ym, pr.x_rad, pr.y_rad, rx, ry, ok, note
            )
        )
    switches = sol.switch_times_s
    return CaseReproduction(
        c_rad_s2,
        case,
        PAPER_TABLE_OF_CASE[(c_rad_s2, case)],
        e1,
        paper_e,
        printed,
        _rel(e1, paper_e),
        switches[0] if switches else None,
        tuple(rows),
        sol,
    )


def c_values() -> tuple[dict[str, object], ...]:
    """c from eqs. (4) and (6) for 25 and 20 deg in 1 s, beside the printed values.

    Returns
    -------
    tuple of dict
        One per (bank, case): the computed and the printed c, rad/s^2, and a note on a misprint.
    """
    out: list[dict[str, object]] = []
    for bank in (25.0, 20.0):
        for case in ("a", "b"):
            printed = PAPER_PRINTED_C.get((bank, 1.0, case))
            note = None
            if bank == 20.0 and printed is not None:
                note = "misprint 5: eq. (4) gives 0.0415 (case a), eq. (6) 0.0428 (case b), not 0.0402"
            out.append(
                {
                    "bank_deg": bank,
                    "time_s": 1.0,
                    "case": case,
                    "c_rad_s2": c_for_bank(bank, 1.0, case),  # type: ignore[arg-type]
                    "paper_c_rad_s2": printed,
                    "note": note,
                }
            )
    return tuple(out)


def reproduce() -> PaperReproduction:
    """The four cases of the paper and the values of c.

    Returns
    -------
    PaperReproduction
        See :func:`reproduce_case` and :func:`c_values`.
    """
    return PaperReproduction(tuple(reproduce_case(c, k) for c, k in CASES), c_values())


def arc(angle_rad: float) -> str:
    """An angle as the paper prints it: arc minutes and seconds (e.g. 13'50").

    Returns
    -------
    str
        Arc minutes and seconds (degrees first from 1 deg on), signed.
    """
    total_s = round(math.degrees(abs(angle_rad)) * 3600.0)
    sign = "-" if angle_rad < 0 else ""
    deg, rem = divmod(total_s, 3600)
    minutes, seconds = divmod(rem, 60)
    head = f"{deg}\u00b0" if deg else ""
    return f"{sign}{head}{minutes}'{seconds:02d}\""
