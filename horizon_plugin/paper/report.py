"""The paper's reproduction as text, JSON and CSV (what ``horizon paper`` prints and writes)."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

from .tables import TOL_E_REL, TOL_X_REL, TOL_Y_REL, PaperReproduction, arc

__all__ = ["to_json_obj", "to_text", "write_csv", "write_summary_csv"]


def to_json_obj(rep: PaperReproduction) -> dict[str, Any]:
    """The ``horizon paper --json`` object of the command-line contract.

    Returns
    -------
    dict
        JSON-ready: the tolerances, the c values, and every case with its E at 1 s (rad) beside
        the paper's, its regimes and its published rows beside the model (rad, relative errors).
    """
    cases = []
    for c in rep.cases:
        cases.append(
            {
                "c_rad_s2": c.c_rad_s2,
                "case": c.case,
                "table": c.table,
                "E_1s_rad": c.E_1s_rad,
                "E_1s_arc": arc(c.E_1s_rad),
                "paper_E_1s_rad": c.paper_E_1s_rad,
                "paper_E_1s_printed": c.paper_E_1s_printed,
                "E_rel_diff": c.E_rel_diff,
                "regime_switch_s": c.regime_switch_s,
                "regimes": [
                    {"regime": s.regime, "t_start_s": s.t_start_s, "t_end_s": s.t_end_s}
                    for s in c.solution.segments
                ],
                "rows": [
                    {
                        "t_s": r.t_s,
                        "regime": r.regime,
                        "model_regime": r.model_regime,
                        "x_rad": r.x_rad,
                        "y_rad": r.y_rad,
                        "paper_x_rad": r.paper_x_rad,
                        "paper_y_rad": r.paper_y_rad,
                        "rel_diff_x": r.rel_diff_x,
                        "rel_diff_y": r.rel_diff_y,
                        "within_tolerance": r.within_tolerance,
                        "note": r.note,
                    }
                    for r in c.rows
                ],
            }
        )
    return {
        "tolerances": {"x_rel": TOL_X_REL, "y_rel": TOL_Y_REL, "E_rel": TOL_E_REL},
        "cases": cases,
        "c_values": list(rep.c_values),
    }


def _pct(v: float) -> str:
    return "   inf" if not math.isfinite(v) else f"{100 * v:+6.2f}%"


def to_text(rep: PaperReproduction) -> str:
    """A human side-by-side table of every published row and the errors at 1 s.

    Returns
    -------
    str
        The table, lines ending in a newline.
    """
    out = io.StringIO()
    w = out.write
    w("Sasaki, Iwana & Miyasaka: error of the Sperry horizon at the beginning of a turn\n")
    w("model: eps = 1/12 1/s, alpha = 3 deg, V = 300 km/h, g = 9.8 m/s^2; diff = (paper - model) / model\n")
    tol = f"x {100 * TOL_X_REL:.1f} %, y {100 * TOL_Y_REL:.0f} %, E at 1 s {100 * TOL_E_REL:.0f} %"
    w(f"tolerances: {tol}\n\n")
    for c in rep.cases:
        table = f"Table {c.table}" if c.table else "no table (paper: same as case a; Table 2 shown)"
        mode = "constant angle of attack" if c.case == "a" else "constant speed"
        w(f"c = {c.c_rad_s2} rad/s^2, case {c.case} ({mode}) - {table}\n")
        sw = f"{c.regime_switch_s:.4f} s" if c.regime_switch_s is not None else "none"
        w(f"  regime I -> IV at {sw}\n")
        w(
            f"  {'t_s':>6} {'reg':>4} {'model':>5} {'x model':>11} {'x paper':>11} {'diff':>8}"
            f" {'y model':>11} {'y paper':>11} {'diff':>8}\n"
        )
        notes: list[str] = []
        for r in c.rows:
            mark = " " if r.within_tolerance else "*"
            ref = ""
            if r.note:
                if r.note not in notes:
                    notes.append(r.note)
                ref = f" [{notes.index(r.note) + 1}]"
            dx, dy = _pct(r.rel_diff_x), _pct(r.rel_diff_y)
            w(
                f" {mark}{r.t_s:6.3f} {r.regime:>4} {r.model_regime:>5} {r.x_rad:11.4e} {r.paper_x_rad:11.4e}"
                f" {dx:>8} {r.y_rad:11.4e} {r.paper_y_rad:11.4e} {dy:>8}{ref}\n"
            )
        ok = "ok" if abs(c.E_rel_diff) <= TOL_E_REL else "OUTSIDE TOLERANCE"
        w(
            f"  E at 1 s: model {c.E_1s_rad:.4e} rad ({arc(c.E_1s_rad)}), paper {c.paper_E_1s_rad:.4e} rad"
            f" ({c.paper_E_1s_printed}), diff {_pct(c.E_rel_diff)} {ok}\n"
        )
        for i, n in enumerate(notes, 1):
            w(f"  [{i}] {n}\n")
        w("\n")
    w("c for a bank in 1 s (eqs. 4 and 6):\n")
    for v in rep.c_values:
        printed = v["paper_c_rad_s2"]
        pr = f"{printed:.4f}" if isinstance(printed, float) else "  -   "
        note = f"  {v['note']}" if v["note"] else ""
        w(f"  {v['bank_deg']:4.0f} deg, case {v['case']}: c = {v['c_rad_s2']:.4f} (paper {pr}){note}\n")
    w(
        "(* = outside tolerance; the bracketed note says which misprint or inconsistency explains it;"
        " see docs/paper.md)\n"
    )
    return out.getvalue()


def write_csv(rep: PaperReproduction, path: Path) -> None:
    """Every published row beside the model, one line a row.

    Parameters
    ----------
    rep
        The reproduction.
    path
        The CSV file to write.
    """
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(
            [
                "c_rad_s2",
                "case",
                "table",
                "t_s",
                "regime",
                "model_regime",
                "x_rad",
                "paper_x_rad",
                "rel_diff_x",
                "y_rad",
                "paper_y_rad",
                "rel_diff_y",
                "within_tolerance",
                "note",
            ]
        )
        for c in rep.cases:
            for r in c.rows:
                wr.writerow(
                    [
                        c.c_rad_s2,
                        c.case,
                        c.table if c.table else "",
                        r.t_s,
                        r.regime,
                        r.model_regime,
                        repr(r.x_rad),
                        repr(r.paper_x_rad),
                        repr(r.rel_diff_x),
                        repr(r.y_rad),
                        repr(r.paper_y_rad),
                        repr(r.rel_diff_y),
                        r.within_tolerance,
                        r.note or "",
                    ]
                )


def write_summary_csv(rep: PaperReproduction, path: Path) -> None:
    """E at 1 s and the regime switch, one line a case.

    Parameters
    ----------
    rep
        The reproduction.
    path
        The CSV file to write.
    """
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(
            [
                "c_rad_s2",
                "case",
                "table",
                "E_1s_rad",
                "E_1s_arc",
                "paper_E_1s_rad",
                "paper_E_1s_printed",
                "E_rel_diff",
                "regime_switch_s",
            ]
        )
        for c in rep.cases:
            wr.writerow(
                [
                    c.c_rad_s2,
                    c.case,
                    c.table if c.table else "",
                    repr(c.E_1s_rad),
                    arc(c.E_1s_rad),
                    c.paper_E_1s_rad,
                    c.paper_E_1s_printed,
                    repr(c.E_rel_diff),
                    c.regime_switch_s,
                ]
            )
