"""The founding paper's published numbers and their reproduction.

Tables 2-4 (``data/paper_tables.csv``, from the original text), the errors at 1 s, the c values
the paper printed, and the model's reproduction of each (:func:`reproduce`), row by row, with
the tolerance each comparison is held to and the misprint or inconsistency that explains each
difference larger than it (``docs/paper.md``).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from importlib import resources

from .model import CASES, PAPER_PRINTED_C, Case, PaperSolution, c_for_bank, linear_ramp_model, solve

__all__ = [
    "PAPER_E_1S",
    "PAPER_TABLE_OF_CASE",
    "TABLE_ROWS_OF_CASE",
    "TOL_E_REL",
    "TOL_X_REL",
    "TOL_Y_REL",
    "CaseReproduction",
    "PaperReproduction",
    "PaperRow",
    "RowComparison",
    "arc",
    "c_values",
    "explain",
    "paper_rows",
    "reproduce",
    "reproduce_case",
]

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

    Parameters
    ----------
    table
        The paper's table (2, 3 or 4).
    t_s
        The row's time, s.
    regime
        The model's regime at that time.
    which
        ``"x"`` or ``"y"``.
    rel_diff
        (model - paper) / paper.

    Returns
    -------
    str or None
        The explanation, or ``None`` when the difference is within tolerance or unexplained.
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
