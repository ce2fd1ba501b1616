"""The comparison as markdown: each flight's figures, metrics, differences from its ramps and steady turn."""

from __future__ import annotations

from pathlib import Path

from horizon_plugin.analysis.compare import Comparison, Pair
from horizon_plugin.analysis.metrics import RunMetrics
from horizon_plugin.core.doc import Block, Heading, Image, Paragraph, Quote, Table, blocks_markdown

from .cells import deg_cell, num_cell
from .steady_turn import steady_blocks

__all__ = [
    "ERRORS_EXPLAINED",
    "comparison_body",
    "comparison_markdown",
    "diff_grid",
    "diff_table",
    "metrics_grid",
    "metrics_table",
    "pair_blocks",
]


def metrics_grid(rows: list[RunMetrics]) -> Table:
    """Runs' metrics, one row a run (errors in mrad and deg, times in s).

    Parameters
    ----------
    rows
        The runs' metrics.

    Returns
    -------
    Table
        The table.
    """
    head = (
        "run",
        "bank at 1 s",
        "time to bank",
        "E at 1 s (mrad)",
        "E at 10 s (deg)",
        "E after 90 / 180 / 270 / 360 deg (deg)",
        "peak roll error (deg, at s)",
        "peak pitch error (deg, at s)",
        "peak sideslip (deg)",
        "matched c",
        "regimes",
    )
    out = []
    for m in rows:
        after = " / ".join(deg_cell(m.tilt_after_turn_rad.get(k)) for k in ("90", "180", "270", "360"))
        regimes = ", ".join(f"{r}@{t:.2f}" for r, t in m.regime_history[:6])
        c = f"{m.matched_c_rad_s2:.4f} ({m.matched_c_method})" if m.matched_c_rad_s2 is not None else "-"
        row = (
            m.name,
            f"{m.bank_at_1s_deg:.2f}",
            f"{num_cell(m.time_to_bank_s, '.2f')} s",
            num_cell(m.E_1s_rad, ".3f", 1e3),
            deg_cell(m.E_10s_rad),
            after,
            f"{m.peak_roll_error_deg:+.2f} at {m.peak_roll_error_t_s:.1f}",
            f"{m.peak_pitch_error_deg:+.2f} at {m.peak_pitch_error_t_s:.1f}",
            num_cell(m.peak_sideslip_deg, ".2f"),
            c,
            regimes,
        )
        out.append(row)
    return Table(head, tuple(out))


def metrics_table(rows: list[RunMetrics]) -> str:
    """A markdown table of runs' metrics (:func:`metrics_grid`)."""
    return metrics_grid(rows).markdown() + "\n"


def diff_grid(pair: Pair) -> Table:
    """A flight's differences from each matched ramp (realistic - ramp).

    Parameters
    ----------
    pair
        The flight and its ramps.

    Returns
    -------
    Table
        mrad for the tilt, deg for the attitude errors.
    """
    out = []
    for method, d in pair.diffs.items():
        for key, v in d.items():
            unit = "mrad" if key.endswith("_rad") else "deg"
            scale = 1e3 if key.endswith("_rad") else 1.0
            row = (
                key,
                method,
                f"{num_cell(v['realistic'], '.3f', scale)} {unit}",
                f"{num_cell(v['ramp'], '.3f', scale)} {unit}",
                f"{num_cell(v['abs'], '+.3f', scale)} {unit}",
                num_cell(v["rel"], "+.1%"),
            )
            out.append(row)
    head = ("quantity", "method", "realistic", "ramp", "realistic - ramp", "relative")
    return Table(head, tuple(out))


def diff_table(pair: Pair) -> str:
    """A markdown table of a flight's differences from each matched ramp (:func:`diff_grid`)."""
    return diff_grid(pair).markdown() + "\n"


def comparison_markdown(cmp: Comparison, figures: dict[str, list[str]]) -> str:
    """The comparison as a markdown document: per flight its figures, metrics, differences and steady turn.

    Parameters
    ----------
    cmp
        What the comparison found.
    figures
        The figure files of each flight, by flight name (linked by file name).

    Returns
    -------
    str
        The document.
    """
    return "\n".join(
        ["# Realistic roll-ins against the paper's linear ramp", "", comparison_body(cmp, figures)]
    )


#: What a scenario's errors and matched ramps are (the comparison's and the scenario pages' first lines).
ERRORS_EXPLAINED = (
    "Errors are the gyro's tilt from the true vertical (E, the paper's sqrt(x^2 + y^2)) and the "
    "indicated - true roll and pitch. Times are from the roll-in start. The matched ramps fly the "
    "paper's mu' = c t at the flight's speed, case and steady bank; c is fitted to the flight's turn "
    "rate by least squares over the roll-in (lsq_turn_rate) or chosen so the ramp reaches the "
    "flight's bank at 1 s (bank_at_1s)."
)


def pair_blocks(pair: Pair, figures: list[str]) -> list[Block]:
    """One flight against its ramps: its description, figures, metrics, differences and steady turn.

    Parameters
    ----------
    pair
        The flight and its ramps.
    figures
        Its figure files (relative to the folder the pages are in).

    Returns
    -------
    list of Block
        Without a heading.
    """
    out: list[Block] = []
    desc = pair.real.run.get("description")
    if desc:
        out.append(Quote(str(desc)))
    out += [Image(Path(f).name, Path(f).stem) for f in figures]
    rows = [pair.real_metrics] + [m for _s, m, _mr in pair.ramps.values()]
    return [*out, metrics_grid(rows), diff_grid(pair), *steady_blocks(pair)]


def comparison_body(cmp: Comparison, figures: dict[str, list[str]]) -> str:
    """The comparison's text without its title: what the errors are, then a section per flight.

    Parameters
    ----------
    cmp
        What the comparison found.
    figures
        The figure files of each flight, by flight name (linked by file name).

    Returns
    -------
    str
        The markdown.
    """
    blocks: list[Block] = [Paragraph(ERRORS_EXPLAINED)]
    for pair in cmp.pairs:
        blocks += [Heading(pair.real.name), *pair_blocks(pair, figures.get(pair.real.name, []))]
    if cmp.singles and not cmp.pairs:
        blocks.append(metrics_grid([m for _s, m in cmp.singles]))
    return blocks_markdown(blocks) + "\n"
