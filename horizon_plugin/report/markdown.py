"""The comparison and the study as markdown: the names of comparison, steady_turn and summary in one place."""

from __future__ import annotations

from horizon_plugin.analysis.effects import OptionRow, options_blocks
from horizon_plugin.core.doc import blocks_markdown

from .comparison import (
    ERRORS_EXPLAINED,
    comparison_body,
    comparison_markdown,
    diff_grid,
    diff_table,
    metrics_grid,
    metrics_table,
    pair_blocks,
)
from .steady_turn import (
    CENTRE_AT_FIXED_POINT_RAD,
    LIMIT_CYCLE_SPAN_TOL_RAD,
    limit_cycle_lines,
    long_turn_blocks,
    long_turn_section,
    steady_blocks,
    steady_section,
)
from .summary import VISIBLE_DEG, summary_grid, summary_markdown, summary_rows, summary_text, verdict

__all__ = [
    "CENTRE_AT_FIXED_POINT_RAD",
    "ERRORS_EXPLAINED",
    "LIMIT_CYCLE_SPAN_TOL_RAD",
    "VISIBLE_DEG",
    "comparison_body",
    "comparison_markdown",
    "diff_grid",
    "diff_table",
    "limit_cycle_lines",
    "long_turn_blocks",
    "long_turn_section",
    "metrics_grid",
    "metrics_table",
    "options_markdown",
    "pair_blocks",
    "steady_blocks",
    "steady_section",
    "summary_grid",
    "summary_markdown",
    "summary_rows",
    "summary_text",
    "verdict",
]

#: :func:`limit_cycle_lines` under its private name, which tests/test_study.py calls.
_limit_cycle_lines = limit_cycle_lines


def options_markdown(rows: list[OptionRow]) -> str:
    """The options' table in markdown (:func:`options_blocks`)."""
    return blocks_markdown(options_blocks(rows))
