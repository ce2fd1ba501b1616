"""The study's summary: one row per flight against its matched ramp, and the paper's verdict on it."""

from __future__ import annotations

import math

from horizon_plugin.analysis.compare import Comparison, SummaryRow
from horizon_plugin.core.doc import Table

from .cells import deg_cell, num_cell

__all__ = [
    "VISIBLE_DEG",
    "summary_grid",
    "summary_markdown",
    "summary_rows",
    "summary_text",
    "verdict",
]

#: The first-second error the paper calls imperceptible: its own 4.1e-3 rad is 0.23 deg; a gyro
#: horizon's bar is read to about half a degree (the paper: "hardly perceptible with the present
#: accuracy of the horizon").
VISIBLE_DEG = 0.5


def verdict(e1_rad: float) -> str:
    """The paper's conclusion tested: is the first-second error too small to see?

    Returns
    -------
    str
        ``holds`` or ``fails``, with the error in deg against :data:`VISIBLE_DEG`.
    """
    deg = math.degrees(e1_rad)
    return (
        f"holds ({deg:.2f} deg < {VISIBLE_DEG} deg)"
        if deg < VISIBLE_DEG
        else f"fails ({deg:.2f} deg >= {VISIBLE_DEG} deg)"
    )


def summary_rows(cmp: Comparison) -> list[SummaryRow]:
    """One summary row per compared flight, against its least-squares matched ramp (if it has one).

    Returns
    -------
    list of SummaryRow
        Per scenario: bank (deg), time to bank (s), peak sideslip (deg), E at 1 s of both (rad) and
        their relative difference, c (rad/s^2), the tilt after 180 deg and the max tilt (rad), the
        verdict.
    """
    rows = []
    for pair in cmp.pairs:
        m = pair.real_metrics
        ramp = pair.ramps.get("lsq_turn_rate") or next(iter(pair.ramps.values()))
        rm = ramp[1]
        rows.append(
            SummaryRow(
                scenario=pair.real.name,
                bank_reached_deg=abs(m.steady_bank_deg),
                bank_at_1s_deg=m.bank_at_1s_deg,
                time_to_bank_s=m.time_to_bank_s,
                peak_sideslip_deg=m.peak_sideslip_deg,
                E_1s_real_rad=m.E_1s_rad,
                E_1s_ramp_rad=rm.E_1s_rad,
                E_1s_diff_rel=(m.E_1s_rad - rm.E_1s_rad) / rm.E_1s_rad if rm.E_1s_rad else math.nan,
                c_lsq_rad_s2=rm.matched_c_rad_s2,
                tilt_180_rad=m.tilt_after_turn_rad.get("180", math.nan),
                max_tilt_rad=m.max_tilt_rad,
                verdict=verdict(m.E_1s_rad),
            )
        )
    return rows


def summary_text(rows: list[SummaryRow]) -> str:
    """The summary rows as a plain-text table for a terminal.

    Returns
    -------
    str
        The table, ending in a newline.
    """
    head = (
        f"{'scenario':<34} {'bank':>6} {'t_bank':>7} {'E1s real':>9} {'E1s ramp':>9} {'diff':>7} "
        f"{'tilt@180':>9}  paper's conclusion"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r.scenario:<34} {r.bank_reached_deg:5.1f}° {num_cell(r.time_to_bank_s, '6.2f')}s "
            f"{r.E_1s_real_rad * 1e3:7.3f}mr {r.E_1s_ramp_rad * 1e3:7.3f}mr "
            f"{num_cell(r.E_1s_diff_rel, '+6.0%')} {deg_cell(r.tilt_180_rad):>8}°  {r.verdict}"
        )
    return "\n".join(lines) + "\n"


def summary_grid(rows: list[SummaryRow]) -> Table:
    """The summary rows as a table.

    Parameters
    ----------
    rows
        :func:`summary_rows`' rows.

    Returns
    -------
    Table
        One row per scenario.
    """
    head = (
        "scenario",
        "bank reached",
        "time to bank",
        "E at 1 s, JSBSim",
        "E at 1 s, ramp (lsq c)",
        "difference",
        "tilt after 180 deg",
        "paper's conclusion (first-second error too small to see)",
    )
    out = [
        (
            r.scenario,
            f"{r.bank_reached_deg:.1f} deg",
            f"{num_cell(r.time_to_bank_s, '.2f')} s",
            f"{r.E_1s_real_rad * 1e3:.3f} mrad ({math.degrees(r.E_1s_real_rad) * 60:.1f}')",
            f"{r.E_1s_ramp_rad * 1e3:.3f} mrad",
            num_cell(r.E_1s_diff_rel, "+.0%"),
            f"{deg_cell(r.tilt_180_rad)} deg",
            r.verdict,
        )
        for r in rows
    ]
    return Table(head, tuple(out))


def summary_markdown(rows: list[SummaryRow]) -> str:
    """The summary rows as a markdown table (:func:`summary_grid`)."""
    return summary_grid(rows).markdown() + "\n"
