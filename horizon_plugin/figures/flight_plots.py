"""A flight's figures: against its matched ramps, its attitude over the turn, its tilt plane.

Against its matched ramps (first 2 s, whole flight), indicated and true attitude over the turn,
the tilt plane, and every flight's first two seconds together.

Each takes a :class:`~horizon_plugin.analysis.compare.Pair` (or several). A left turn is drawn mirrored,
decided once from the flight's own bank (:meth:`~horizon_plugin.analysis.compare.Pair.as_right_turn`): the
flight and its ramps alike. Angles in degrees; every time axis is the time from the roll-in start,
with the line at 1 s (:func:`~horizon_plugin.figures.style.mark_one_second`). The ``draw_*`` functions
return the open figure (tests read its lines and legends); the ``*_figure`` functions write it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from horizon_plugin.analysis.matching import METHOD_BANK_1S, METHOD_LSQ

from .style import c_text, legend_above, mark_one_second, pyplot, save, title

if TYPE_CHECKING:
    from horizon_plugin.analysis.compare import Pair
    from horizon_plugin.analysis.series import Series

__all__ = [
    "PAPER_TABLE_FOR",
    "attitude_figure",
    "comparison_figure",
    "draw_attitude",
    "draw_comparison",
    "draw_first_seconds",
    "draw_steady_turn",
    "first_seconds_figure",
    "scenario_figures",
    "steady_turn_figure",
]

#: The comparison's panels: title (with the unit) and the Series column, rad or rad/s.
_PANELS = (
    ("turn rate, deg/s", "turn_rate_rad_s"),
    ("bank, deg", "roll_rad"),
    ("apparent vertical tilt, deg", "apparent_vertical_tilt_rad"),
    ("sideslip, deg", "beta_rad"),
    ("gyro tilt x (lateral), deg", "tilt_x_rad"),
    ("gyro tilt y (fore-aft), deg", "tilt_y_rad"),
    ("roll error (ind. - true), deg", "roll_error_rad"),
    ("pitch error (ind. - true), deg", "pitch_error_rad"),
    ("tilt E, deg", "tilt_rad"),
)

#: The published table that applies to a scenario (bank, case): table number.
PAPER_TABLE_FOR = {(25.0, "a"): 3, (25.0, "b"): 4, (20.0, "a"): 2, (20.0, "b"): 2}

#: What each matched ramp's c was chosen by, as the legends say it.
_METHOD_TEXT = {
    METHOD_LSQ: "c fitted to the flight's turn rate (least squares)",
    METHOD_BANK_1S: "c giving the flight's bank at 1 s",
}
_REAL_STYLE: dict[str, Any] = {"color": "C0", "ls": "-", "lw": 1.7}
#: The ramps' styles: a dashed line, and a dotted one with open markers drawn over it (the two
#: overlap over a whole flight; the markers tell them apart).
_RAMP_STYLES: tuple[dict[str, Any], ...] = (
    {"color": "C1", "ls": "--", "lw": 2.0},
    {"color": "C2", "ls": ":", "lw": 1.6, "marker": "^", "ms": 5, "mfc": "none", "markevery": 0.1},
    {"color": "C3", "ls": "-.", "lw": 1.4, "marker": "s", "ms": 4, "mfc": "none", "markevery": 0.1},
)
#: Points a whole-flight line keeps (the panels are ~400 px wide: unchanged to the eye).
_MAX_POINTS = 2000
_XLABEL = "time from the roll-in start, s"
_MIRROR_NOTE = " (a left turn drawn mirrored: the lateral quantities' signs changed)"


def _span(
    s: Series, values: np.ndarray, window_s: tuple[float, float] | None
) -> tuple[np.ndarray, np.ndarray]:
    """(time from the roll-in start, values) in the window, or thinned over the whole run."""
    if window_s is not None:
        sel = (s.tau_s >= window_s[0]) & (s.tau_s <= window_s[1])
        return s.tau_s[sel], values[sel]
    step = max(1, len(s.tau_s) // _MAX_POINTS)
    return s.tau_s[::step], values[::step]


def _runs(pair: Pair) -> list[tuple[Series, str, dict[str, Any]]]:
    """The pair's runs with their legend text and line style, the flight first."""
    real = "JSBSim flight (realistic roll-in)" if pair.real.source != "ramp" else pair.real.name
    out = [(pair.real, real, _REAL_STYLE)]
    for (method, (rs, _m, mr)), style in zip(pair.ramps.items(), _RAMP_STYLES):
        c = mr.spec.c_rad_s2 if mr is not None else float(rs.run.get("c_rad_s2", math.nan))
        out.append((rs, f"linear ramp, {_METHOD_TEXT.get(method, method)}: {c_text(c)}", style))
    return out


def _paper_points(bank_deg: float, case: str) -> tuple[int, float, np.ndarray, np.ndarray, np.ndarray] | None:
    """The published table for a scenario: its number, c, and the rows' t, x and y (rad)."""
    from horizon_plugin.paper.tables import paper_rows

    table = PAPER_TABLE_FOR.get((round(abs(bank_deg)), case))
    if table is None:
        return None
    rows = [r for r in paper_rows() if r.table == table and r.t_s > 0]
    t, x, y = (np.array([getattr(r, k) for r in rows]) for k in ("t_s", "x_rad", "y_rad"))
    return table, rows[0].c_rad_s2, t, x, y


def _comparison_axes(fig: Any | None) -> tuple[Any, np.ndarray]:
    """A new 3 x 3 grid, or ``fig``'s emptied of its lines, texts and legends (its axes, titles and
    ticks kept: drawing the whole flight after the first 2 s costs a fraction of a new figure)."""
    if fig is None:
        fig, axes = pyplot().subplots(3, 3, figsize=(15, 10.5), sharex=True)
        fig.subplots_adjust(left=0.045, right=0.99, bottom=0.055, top=0.855, wspace=0.2, hspace=0.22)
        return fig, axes
    return fig, np.array(_emptied(fig)).reshape(3, 3)


def _emptied(fig: Any) -> list[Any]:
    """``fig``'s axes, emptied of their lines and texts and the figure of its legends."""
    for ax in fig.axes:
        for artist in [*ax.lines, *ax.texts]:
            artist.remove()
    for legend in list(fig.legends):
        legend.remove()
    return list(fig.axes)


def draw_comparison(
    pair: Pair, window_s: tuple[float, float] | None = (-0.2, 2.0), fig: Any | None = None
) -> Any:
    """The flight against its ramps: turn rate, bank, apparent vertical, sideslip, x, y, roll and
    pitch error, E; in a window the paper's published points of the matching table.

    Parameters
    ----------
    pair
        The flight and its matched ramps.
    window_s
        The span drawn, s from the roll-in start; ``None`` for the whole flight.
    fig
        A figure this function drew before, to draw again in (its axes reused); ``None``: a new one.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, laid out, open.
    """
    shown = pair.as_right_turn()
    fig, axes = _comparison_axes(fig)
    runs = _runs(shown)
    for ax, (label, attr) in zip(axes.flat, _PANELS):
        for s, name, style in runs:
            tau, y = _span(s, getattr(s, attr), window_s)
            ax.plot(tau, np.degrees(y), label=name, **style)
        mark_one_second(ax)
        title(ax, label)
        ax.grid(alpha=0.3)
    if window_s is not None:
        ax_x = axes.flat[4]
        pts = _paper_points(pair.real_metrics.steady_bank_deg, str(pair.real.run.get("case", "b")))
        if pts is not None:
            table, c, t, x, y = pts
            lab = f"the paper's Table {table} (its linear ramp, {c_text(c)})"
            ax_x.plot(t, np.degrees(x), "ko", mfc="none", label=lab)
            axes.flat[8].plot(t, np.degrees(np.hypot(x, y)), "ko", mfc="none", label=lab)
    for ax in axes.flat:
        ax.relim()
        ax.autoscale()
    if window_s is not None:
        axes.flat[0].set_xlim(*window_s)
    for ax in axes[-1]:
        ax.set_xlabel(_XLABEL)
    handles, labels = axes.flat[4].get_legend_handles_labels()
    legend_above(fig, handles, labels, y=0.875, ncol=2)
    span = "first 2 s" if window_s is not None else "whole flight"
    fig.suptitle(
        f"{pair.real.name}: realistic roll-in (JSBSim) against the paper's linear ramp, {span}"
        + (_MIRROR_NOTE if pair.left else ""),
        y=0.99,
        va="top",
    )
    return fig


def comparison_figure(pair: Pair, path: Path, window_s: tuple[float, float] | None = (-0.2, 2.0)) -> Path:
    """Write :func:`draw_comparison`.

    Parameters
    ----------
    pair
        The flight and its matched ramps.
    path
        The PNG file to write.
    window_s
        The span drawn, s from the roll-in start; ``None`` for the whole flight.

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_comparison(pair, window_s), path, dpi=80)


def _heading_marks(s: Series) -> list[tuple[float, str]]:
    """(time from the roll-in start, label) of 90, 180, 270, 360 deg of turn and the roll-out."""
    from horizon_plugin.analysis.metrics import HEADING_MARKS_DEG, index_after_heading, rollout_index

    out = []
    for mark in HEADING_MARKS_DEG:
        k = index_after_heading(s, mark)
        if k is not None:
            out.append((float(s.tau_s[k]), f"{mark:.0f}\u00b0"))
    k = rollout_index(s)
    if k is not None:
        out.append((float(s.tau_s[k]), "roll-out"))
    return out


def draw_attitude(pair: Pair, fig: Any | None = None) -> Any:
    """Indicated and true bank and pitch over the whole flight (the horizon against the aircraft).

    Parameters
    ----------
    pair
        The flight (its ramps are not drawn).
    fig
        A figure this function drew before, to draw again in (its axes reused); ``None``: a new one.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, laid out, open: the bank panel first, then the pitch.
    """
    s = pair.as_right_turn().real
    if fig is None:
        fig, (a_bank, a_pitch) = pyplot().subplots(2, 1, figsize=(11, 7.5), sharex=True)
    else:
        a_bank, a_pitch = _emptied(fig)
    marks = _heading_marks(s)
    mirror = "; a left turn, drawn mirrored" if pair.left else ""
    truth = "the aircraft, JSBSim" if s.source == "jsbsim" else f"the aircraft, {s.source}"
    panels = (
        (a_bank, s.roll_rad, s.indicated_roll_rad, f"bank, deg (right wing down positive{mirror})"),
        (a_pitch, s.pitch_rad, s.indicated_pitch_rad, "pitch, deg (nose up positive)"),
    )
    for ax, true, shown, label in panels:
        tau, y_true = _span(s, true, None)
        _, y_shown = _span(s, shown, None)
        ax.plot(tau, np.degrees(y_true), color="k", lw=1.6, label=f"true ({truth})")
        ax.plot(tau, np.degrees(y_shown), color="C3", lw=1.7, ls="--", label="indicated (the gyro horizon)")
        mark_one_second(ax)
        for i, (t_mark, _text) in enumerate(marks):
            ax.axvline(
                t_mark,
                color="0.55",
                lw=0.8,
                ls=":",
                label="heading change since the roll-in" if i == 0 else None,
            )
        title(ax, label)
        ax.grid(alpha=0.3)
        ax.relim()  # a reused axes' limits from these lines alone
        ax.autoscale()
    for t_mark, text in marks:
        a_bank.text(
            t_mark, 0.03, f" {text}", transform=a_bank.get_xaxis_transform(), fontsize=8, color="0.35"
        )
    a_pitch.set_xlabel(_XLABEL)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.08, top=0.86, hspace=0.16)
    handles, labels = a_bank.get_legend_handles_labels()
    legend_above(fig, handles, labels, y=0.885, ncol=2)
    fig.suptitle(
        f"{s.name}: what the horizon shows against the aircraft's attitude",
        y=0.99,
        va="top",
        fontsize=11,
    )
    return fig


def attitude_figure(pair: Pair, path: Path) -> Path:
    """Write :func:`draw_attitude`.

    Parameters
    ----------
    pair
        The flight.
    path
        The PNG file to write.

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_attitude(pair), path, dpi=80)


def draw_steady_turn(pair: Pair, fig: Any | None = None) -> Any:
    """The gyro's tilt in the (x, y) plane over the flight, with the fixed points of the paper's equations.

    Parameters
    ----------
    pair
        The flight and its ramps, with a steady turn.
    fig
        A figure this function drew before, to draw again in (its axes reused); ``None``: a new one.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, laid out, open.
    """
    from horizon_plugin.analysis.metrics import value_at

    from .style import ONE_SECOND_GID

    shown = pair.as_right_turn()
    s = shown.real
    if fig is None:
        fig = pyplot().figure(figsize=(10, 6))
        ax = fig.add_axes((0.08, 0.09, 0.5, 0.82))
    else:
        (ax,) = _emptied(fig)
    ax.plot(np.degrees(s.tilt_x_rad), np.degrees(s.tilt_y_rad), color="C0", lw=1.2, label="JSBSim flight")
    for method, (rs, _m, _mr) in shown.ramps.items():
        lab = f"linear ramp, {_METHOD_TEXT.get(method, method)}"
        ax.plot(np.degrees(rs.tilt_x_rad), np.degrees(rs.tilt_y_rad), color="C1", lw=1.0, ls="--", label=lab)
        break
    x1, y1 = (math.degrees(value_at(s, v, 1.0)) for v in (s.tilt_x_rad, s.tilt_y_rad))
    ax.plot(
        [x1],
        [y1],
        "o",
        color="C0",
        ms=6,
        gid=ONE_SECOND_GID,
        label="the flight at 1 s after the roll-in start",
    )
    st = pair.steady
    if st is not None:
        fp = math.degrees(st.fixed_point_saturated_rad)
        ax.plot(
            [fp], [fp], "r*", ms=14, label=f"saturated fixed point x = y = eps alpha / Omega = {fp:.2f} deg"
        )
        lin = (math.degrees(st.linear_steady_x_rad), math.degrees(st.linear_steady_y_rad))
        ax.plot([lin[0]], [lin[1]], "ks", mfc="none", ms=9, label="linear-regime steady state")
        if st.orbit_centre_x_rad is not None and st.orbit_centre_y_rad is not None:
            c = (math.degrees(st.orbit_centre_x_rad), math.degrees(st.orbit_centre_y_rad))
            ax.plot([c[0]], [c[1]], "b+", ms=14, mew=2, label="simulated orbit centre (circle fit)")
    ax.relim()  # a reused axes' limits from these lines alone
    ax.autoscale()
    ax.set_xlabel("lateral tilt x, deg (toward the turn)")
    ax.set_ylabel("fore-aft tilt y, deg")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    title(ax, f"{s.name}: gyro tilt over the whole flight", fontsize=11)
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="center left", bbox_to_anchor=(0.61, 0.5), fontsize=8, frameon=False)
    return fig


def steady_turn_figure(pair: Pair, path: Path) -> Path:
    """Write :func:`draw_steady_turn`.

    Parameters
    ----------
    pair
        The flight and its ramps, with a steady turn.
    path
        The PNG file to write.

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_steady_turn(pair), path, dpi=90)


#: The paper's linear ramps drawn over the flights' first seconds: (c in rad/s^2, case, steady bank
#: in deg, the table that prints them), the ramp held at the bank once it gets there.
PAPER_RAMPS = ((0.05, "b", 25.0, 4), (0.04, "a", 20.0, 2))
_LINESTYLES = ("-", "--", "-.", (0, (1, 1)))


def draw_first_seconds(pairs: Sequence[Pair], window_s: tuple[float, float] = (0.0, 2.0)) -> Any:
    """Every flight's tilt E over its first seconds after the roll-in start, with the paper's linear
    ramp (its equations of Table 1 solved, and its published points).

    Parameters
    ----------
    pairs
        The flights (their ramps are not drawn).
    window_s
        The span, s from the roll-in start.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, laid out, open.
    """
    from horizon_plugin.analysis.metrics import value_at
    from horizon_plugin.paper.model import linear_ramp_model, solve
    from horizon_plugin.paper.tables import paper_rows

    plt = pyplot()
    fig = plt.figure(figsize=(12.5, 6.5))
    ax = fig.add_axes((0.065, 0.09, 0.5, 0.83))
    for i, pair in enumerate(pairs):
        s = pair.real
        tau, e = _span(s, s.tilt_rad, window_s)
        e1 = math.degrees(value_at(s, s.tilt_rad, 1.0))
        style = {"color": f"C{i % 10}", "ls": _LINESTYLES[(i // 10 + i) % len(_LINESTYLES)], "lw": 1.5}
        ax.plot(
            tau, np.degrees(e), label=f"{s.name.replace('turn_entry_', '')}: E(1 s) = {e1:.3f} deg", **style
        )
    t = np.linspace(0.0, window_s[1], 201)
    rows = paper_rows()
    for (c, case, bank, table), ls in zip(PAPER_RAMPS, ("-", "--")):
        model = linear_ramp_model(c, case, bank_limit_rad=math.radians(bank))  # type: ignore[arg-type]
        sol = solve(model, float(t[-1]))
        e = np.degrees(np.hypot(*sol(t)))
        e1 = float(np.degrees(np.hypot(*sol(1.0))))
        lab = f"the paper's ramp, {c_text(c)}, case {case}, to {bank:.0f} deg: E(1 s) = {e1:.3f} deg"
        ax.plot(t, e, color="k", lw=2.6 if ls == "-" else 1.8, ls=ls, alpha=0.75, label=lab)
        pts = [r for r in rows if r.table == table and r.t_s > 0]
        ax.plot(
            [r.t_s for r in pts],
            [math.degrees(math.hypot(r.x_rad, r.y_rad)) for r in pts],
            "o" if ls == "-" else "s",
            color="k",
            mfc="none",
            label=f"the paper's Table {table} (published)",
        )
    mark_one_second(ax)
    ax.set_xlim(*window_s)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel(_XLABEL)
    ax.set_ylabel("gyro tilt E from the true vertical, deg")
    ax.grid(alpha=0.3)
    title(ax, "The first two seconds of every scenario against the paper's linear ramp", fontsize=11)
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="center left", bbox_to_anchor=(0.575, 0.5), fontsize=8, frameon=False)
    return fig


def first_seconds_figure(pairs: Sequence[Pair], path: Path) -> Path:
    """Write :func:`draw_first_seconds` (0-2 s).

    Parameters
    ----------
    pairs
        The flights.
    path
        The PNG file to write.

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_first_seconds(pairs), path, dpi=90)


#: The figures :func:`scenario_figures` draws the next flight in (in this process), kept open: a new
#: figure costs its axes, ticks and text layouts again (a third of the figure's time). They never
#: leave this module.
_KEPT: dict[str, Any] = {}


def _kept(kind: str) -> Any | None:
    """The kept figure of this kind, if it is still open (someone may have closed every figure)."""
    fig = _KEPT.get(kind)
    return fig if fig is not None and pyplot().fignum_exists(fig.number) else None


def scenario_figures(pair: Pair, out: Path) -> list[str]:
    """A compared flight's figures: the first 2 s, the whole flight, the attitude, the (x, y) tilt plane.

    Parameters
    ----------
    pair
        The flight and its ramps; the tilt plane is drawn if it has a steady turn.
    out
        The folder to write the PNG files in (``<name>_first2s``, ``_whole``, ``_attitude``, ``_xy``).

    Returns
    -------
    list of str
        The files written.
    """
    name = pair.real.name
    fig = draw_comparison(pair, (-0.2, 2.0), _kept("comparison"))
    figs = [save(fig, out / f"{name}_first2s.png", dpi=80, close=False)]
    figs.append(save(draw_comparison(pair, None, fig), out / f"{name}_whole.png", dpi=80, close=False))
    _KEPT["comparison"] = fig
    att = _KEPT["attitude"] = draw_attitude(pair, _kept("attitude"))
    figs.append(save(att, out / f"{name}_attitude.png", dpi=80, close=False))
    if pair.steady is not None:
        xy = _KEPT["xy"] = draw_steady_turn(pair, _kept("xy"))
        figs.append(save(xy, out / f"{name}_xy.png", dpi=90, close=False))
    return [str(f) for f in figs]
