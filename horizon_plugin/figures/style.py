"""What every figure shares: matplotlib on Agg, the angle and c units, the 1 s marker, legends, saving.

matplotlib is imported lazily; the marker is at 1 s after the roll-in start; legends are kept out
of the data.

Angles are drawn in degrees in every figure of the study, ``compare`` and ``sweep`` (the paper's
reproduction, ``horizon paper``, keeps the paper's mrad and urad: its tilts are micro-radians).
Each drawing function returns its open :class:`matplotlib.figure.Figure`, laid out as it will be
written (fixed margins: no ``tight_layout``, which measures every tick label), so that a test can
read the plotted lines and the legends' places from it; the ``*_figure`` functions save and close it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "ANGLE_UNIT",
    "C_UNIT",
    "ONE_SECOND_GID",
    "ONE_SECOND_LABEL",
    "c_text",
    "legend_above",
    "mark_one_second",
    "pyplot",
    "save",
    "title",
]

#: The angle unit of the study's figures (axis titles say it).
ANGLE_UNIT = "deg"
#: The unit of the ramp rate c.
C_UNIT = "rad/s\u00b2"
#: ``gid`` of the vertical line at 1 s after the roll-in start (the instant the paper's question is about).
ONE_SECOND_GID = "t_1s"
#: Its legend entry.
ONE_SECOND_LABEL = "1 s after the roll-in start"


def pyplot() -> Any:
    """matplotlib's pyplot on the Agg backend (imported on first use).

    Returns
    -------
    module
        ``matplotlib.pyplot``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def c_text(c_rad_s2: float) -> str:
    """``c = 0.0304 rad/s²``: a ramp rate with its unit.

    Parameters
    ----------
    c_rad_s2
        The ramp rate, rad/s^2.

    Returns
    -------
    str
        The text.
    """
    return f"c = {c_rad_s2:.4g} {C_UNIT}"


def title(ax: Any, text: str, fontsize: float = 10) -> None:
    """An axes' title at a fixed place (matplotlib otherwise measures every tick to place it).

    Parameters
    ----------
    ax
        The axes.
    text
        The title.
    fontsize
        Its size, pt.
    """
    ax.set_title(text, fontsize=fontsize, y=1.0, pad=4)


def mark_one_second(ax: Any, tau_s: float = 1.0) -> Any:
    """The vertical line at ``tau_s`` after the roll-in start (gid :data:`ONE_SECOND_GID`).

    Parameters
    ----------
    ax
        An axes whose x axis is the time from the roll-in start, s.
    tau_s
        Where, s.

    Returns
    -------
    matplotlib.lines.Line2D
        The line.
    """
    return ax.axvline(
        tau_s, color="0.3", ls=(0, (4, 2, 1, 2)), lw=0.9, zorder=1, gid=ONE_SECOND_GID, label=ONE_SECOND_LABEL
    )


def legend_above(
    fig: Any, handles: Sequence[Any], labels: Sequence[str], y: float, ncol: int, fontsize: float = 9
) -> Any:
    """A figure legend centred above the axes, its bottom edge at ``y`` (figure fraction).

    The figure's margins must leave the room (``subplots_adjust(top=...)`` below ``y``).

    Parameters
    ----------
    fig
        The figure.
    handles, labels
        The legend's entries.
    y
        Its bottom edge, figure fraction.
    ncol
        Columns.
    fontsize
        Text size, pt.

    Returns
    -------
    matplotlib.legend.Legend
        The legend.
    """
    return fig.legend(
        handles,
        labels,
        loc="lower center",
        bbox_to_anchor=(0.5, y),
        ncol=ncol,
        fontsize=fontsize,
        frameon=False,
        handlelength=3.2,
        columnspacing=1.6,
    )


def save(fig: Any, path: Path, dpi: int = 100, close: bool = True) -> Path:
    """Write a figure as PNG (zlib level 1: ~1.3x larger, several times faster) and close it.

    Parameters
    ----------
    fig
        The figure, laid out.
    path
        The file.
    dpi
        Resolution, dots per inch.
    close
        Close the figure (a long study must not hold every figure); ``False`` to draw in it again.

    Returns
    -------
    Path
        ``path``.
    """
    fig.savefig(path, dpi=dpi, pil_kwargs={"compress_level": 1})
    if close:
        pyplot().close(fig)
    return path
