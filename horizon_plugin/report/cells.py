"""Table cells from numbers: a value in a format, or a dash when it is missing or not finite."""

from __future__ import annotations

import math

__all__ = ["deg_cell", "num_cell"]


def num_cell(v: float | None, fmt: str = ".3g", scale: float = 1.0) -> str:
    """A number as a table cell.

    Parameters
    ----------
    v
        The value, or ``None``.
    fmt
        Its format spec.
    scale
        A factor applied before formatting (1e3 for mrad).

    Returns
    -------
    str
        ``v * scale`` in ``fmt``, or ``-`` if ``v`` is missing or not finite.
    """
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v * scale, fmt)


def deg_cell(v: float | None) -> str:
    """An angle in rad as deg with two decimals, or ``-``."""
    return num_cell(None if v is None else math.degrees(v), ".2f")
