"""The study's figures: the summary, the sensitivity, the sweep, the paper's reproduction.

A flight's own figures are :mod:`horizon_plugin.figures.flight_plots`' (re-exported here). Every
function takes plain result objects and a path; matplotlib is imported lazily
(:mod:`horizon_plugin.figures.style`). Angles in degrees, except the paper's reproduction (the
paper's mrad and urad); each ``draw_*`` returns the open figure, each ``*_figure`` writes it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .flight_plots import (
    PAPER_TABLE_FOR,
    attitude_figure,
    comparison_figure,
    draw_attitude,
    draw_comparison,
    draw_first_seconds,
    draw_steady_turn,
    first_seconds_figure,
    scenario_figures,
    steady_turn_figure,
)
from .style import C_UNIT, c_text, legend_above, pyplot, save, title

__all__ = [
    "PAPER_TABLE_FOR",
    "acceleration_figure",
    "attitude_figure",
    "comparison_figure",
    "draw_attitude",
    "draw_comparison",
    "draw_first_seconds",
    "draw_paper",
    "draw_sensitivity",
    "draw_steady_turn",
    "draw_summary",
    "first_seconds_figure",
    "paper_figure",
    "scenario_figures",
    "sensitivity_figure",
    "steady_turn_figure",
    "summary_figure",
    "sweep_figure",
]

if TYPE_CHECKING:
    from horizon_plugin.analysis.compare import SensitivityRow, SummaryRow
    from horizon_plugin.paper.tables import PaperReproduction


def _short(name: str) -> str:
    return name.replace("turn_entry_", "").replace("turn_", "")


def draw_paper(rep: PaperReproduction) -> Any:
    """x(t) and y(t) of the four cases over the first 1.1 s, the paper's points overlaid.

    Parameters
    ----------
    rep
        The paper's reproduction.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, laid out, open.
    """
    from horizon_plugin.instrument.gyro import HorizonParams

    plt = pyplot()
    fig, axes = plt.subplots(2, 4, figsize=(15, 6.8), sharex=True)
    t = np.linspace(0.0, 1.05, 400)
    for j, c in enumerate(rep.cases):
        xy = c.solution(t)
        ax_x, ax_y = axes[0, j], axes[1, j]
        ax_x.plot(t, xy[0] * 1e3, color="C0", label="model (DOP853, regime switches as events)")
        ax_y.plot(t, xy[1] * 1e6, color="C1", label="model, y")
        if c.regime_switch_s is not None:
            for a in (ax_x, ax_y):
                a.axvline(
                    c.regime_switch_s, color="0.6", ls=":", lw=1, label="regime switch" if a is ax_x else None
                )
        rows = [r for r in c.rows if r.t_s > 0]
        src = f"Table {c.table}" if c.table else "Table 2 (paper: b = a)"
        ax_x.plot(
            [r.t_s for r in rows],
            [r.paper_x_rad * 1e3 for r in rows],
            "o",
            mfc="none",
            color="k",
            label="the paper's published points",
        )
        ys = [(r.t_s, r.paper_y_rad * 1e6) for r in rows if r.paper_y_rad > 1e-12]
        ax_y.plot([a for a, _ in ys], [b for _, b in ys], "o", mfc="none", color="k")
        title(
            ax_x,
            f"{c_text(c.c_rad_s2)}, case {c.case}, {src}\n"
            f"E(1 s) = {c.E_1s_rad:.4e} rad (paper {c.paper_E_1s_rad:.3e})",
            fontsize=9,
        )
        ax_y.set_xlabel("time from the roll-in start, s")
        ax_x.grid(alpha=0.3)
        ax_y.grid(alpha=0.3)
    axes[0, 0].set_ylabel("lateral tilt x, mrad")
    axes[1, 0].set_ylabel("fore-aft tilt y, \u00b5rad")
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.08, top=0.8, wspace=0.22, hspace=0.12)
    h, lab = axes[0, 0].get_legend_handles_labels()
    h2, lab2 = axes[1, 0].get_legend_handles_labels()
    legend_above(fig, h + h2, lab + lab2, y=0.875, ncol=4)
    p = HorizonParams()  # the paper's calibration is the instrument's default
    fig.suptitle(
        "Gyro tilt at the beginning of a turn: model vs the paper's Tables 2-4 "
        f"(eps = 1/{1.0 / p.eps_per_s:.0f} 1/s, alpha = {math.degrees(p.alpha_rad):.0f} deg; c in {C_UNIT})",
        y=0.99,
        va="top",
    )
    return fig


def paper_figure(rep: PaperReproduction, path: Path) -> Path:
    """Write :func:`draw_paper`.

    Parameters
    ----------
    rep
        The paper's reproduction.
    path
        The PNG file to write.

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_paper(rep), path, dpi=110)


def draw_summary(rows: list[SummaryRow]) -> Any:
    """E at 1 s (the flights against their matched ramps) and the tilt after 180 deg, one bar group
    per scenario, in degrees.

    Parameters
    ----------
    rows
        The study's summary rows (:func:`horizon_plugin.report.summary.summary_rows`).

    Returns
    -------
    matplotlib.figure.Figure
        The figure, laid out, open.
    """
    from horizon_plugin.instrument.gyro import HorizonParams
    from horizon_plugin.paper.tables import PAPER_E_1S

    plt = pyplot()
    names = [_short(r.scenario) for r in rows]
    x = np.arange(len(rows))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(14, 5.6))
    a1.bar(x - 0.2, [math.degrees(r.E_1s_real_rad) for r in rows], 0.4, label="JSBSim flight")
    a1.bar(
        x + 0.2,
        [math.degrees(r.E_1s_ramp_rad) for r in rows],
        0.4,
        label="its matched linear ramp (c fitted to the turn rate)",
    )
    paper_e = math.degrees(PAPER_E_1S[(0.04, "a")][0])
    p = HorizonParams()
    bound = math.degrees(p.eps_per_s * p.alpha_rad)
    a1.axhline(
        paper_e,
        color="k",
        ls=":",
        lw=1.2,
        label=f"the paper, {c_text(0.04)}, case a: {paper_e:.3f} deg (published)",
    )
    a1.axhline(bound, color="r", ls="--", lw=1, label=f"bound eps alpha x 1 s = {bound:.3f} deg")
    a1.set_ylabel("gyro tilt E at 1 s after the roll-in start, deg")
    title(a1, "Error one second after the roll-in start", fontsize=11)
    a2.bar(
        x,
        [math.degrees(r.tilt_180_rad) if not math.isnan(r.tilt_180_rad) else 0 for r in rows],
        0.5,
        color="C3",
        label="JSBSim flight, after 180 deg of turn",
    )
    a2.set_ylabel("gyro tilt E after 180 deg of turn, deg")
    title(a2, "...and after half a turn", fontsize=11)
    for a in (a1, a2):
        a.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
        a.grid(alpha=0.3, axis="y")
    fig.subplots_adjust(left=0.055, right=0.99, bottom=0.21, top=0.8, wspace=0.18)
    h1, l1 = a1.get_legend_handles_labels()
    h2, l2 = a2.get_legend_handles_labels()
    order = [2, 3, 0, 1]  # the bars first, then the lines (matplotlib lists lines first)
    legend_above(fig, [h1[i] for i in order] + h2, [l1[i] for i in order] + l2, y=0.855, ncol=3, fontsize=8.5)
    return fig


def summary_figure(rows: list[SummaryRow], path: Path) -> Path:
    """Write :func:`draw_summary`.

    Parameters
    ----------
    rows
        The study's summary rows (:func:`horizon_plugin.report.summary.summary_rows`).
    path
        The PNG file to write.

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_summary(rows), path)


def draw_sensitivity(table: list[SensitivityRow]) -> Any:
    """E at 1 s and the largest tilt for each instrument parameter set, by scenario, in degrees.

    Parameters
    ----------
    table
        One row per (parameter set, scenario) with ``E_1s_rad`` and ``max_tilt_rad``.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, laid out, open.
    """
    plt = pyplot()
    sets = list(dict.fromkeys(r.param_set for r in table))
    scen = list(dict.fromkeys(r.scenario for r in table))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(14, 5.6))
    width = 0.8 / max(len(sets), 1)
    for i, ps in enumerate(sets):
        vals = {r.scenario: r for r in table if r.param_set == ps}
        xs = np.arange(len(scen)) + i * width - 0.4 + width / 2
        a1.bar(xs, [math.degrees(vals[s].E_1s_rad) for s in scen], width, label=ps)
        a2.bar(xs, [math.degrees(vals[s].max_tilt_rad) for s in scen], width, label=ps)
    for a, lab in (
        (a1, "gyro tilt E at 1 s after the roll-in start, deg"),
        (a2, "largest gyro tilt E over the flight, deg"),
    ):
        a.set_xticks(np.arange(len(scen)), [_short(s) for s in scen], rotation=30, ha="right", fontsize=8)
        a.set_ylabel(lab)
        a.grid(alpha=0.3, axis="y")
    fig.subplots_adjust(left=0.055, right=0.99, bottom=0.21, top=0.8, wspace=0.18)
    h, lab = a1.get_legend_handles_labels()
    legend_above(fig, h, lab, y=0.83, ncol=3, fontsize=8.5)
    fig.suptitle(
        "Sensitivity to the instrument's erection rate and saturation angle (replays of the logged flights)",
        y=0.99,
        va="top",
    )
    return fig


def sensitivity_figure(table: list[SensitivityRow], path: Path) -> Path:
    """Write :func:`draw_sensitivity`.

    Parameters
    ----------
    table
        One row per (parameter set, scenario) with ``E_1s_rad`` and ``max_tilt_rad``.
    path
        The PNG file to write.

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_sensitivity(table), path)


def sweep_figure(rows: list[dict[str, Any]], path: Path) -> Path:
    """A sweep's points side by side: E at 1 s and the largest tilt of each finished point, in degrees.

    Parameters
    ----------
    rows
        The rows of the sweep's ``results.csv``.
    path
        The PNG to write.

    Returns
    -------
    Path
        ``path``.
    """
    plt = pyplot()
    ok = [r for r in rows if r["status"] == "ok"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    labels = [f"{r['point']}" for r in ok]
    a1.bar(range(len(ok)), [math.degrees(r["E_1s_rad"]) for r in ok])
    a1.set_ylabel("gyro tilt E at 1 s, deg")
    a2.bar(range(len(ok)), [math.degrees(r["max_tilt_rad"]) for r in ok], color="C3")
    a2.set_ylabel("largest gyro tilt E, deg")
    for a in (a1, a2):
        a.set_xticks(range(len(ok)), labels, fontsize=7)
        a.set_xlabel("point")
        a.grid(alpha=0.3, axis="y")
    failed = len(rows) - len(ok)
    fig.suptitle(f"sweep: {len(ok)} points" + (f", {failed} failed" if failed else ""), y=0.99, va="top")
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.13, top=0.88, wspace=0.22)
    return save(fig, path, dpi=90)


def acceleration_figure(acc: Any, path: Path) -> Path:
    """An acceleration scenario: true and indicated pitch; their difference against the paper's
    fore-aft law; the apparent vertical's fore-aft tilt from the specific force and the kinematics.

    Parameters
    ----------
    acc
        An :class:`~horizon_plugin.analysis.acceleration.AccelerationAnalysis`.
    path
        The PNG file to write.

    Returns
    -------
    Path
        ``path``.
    """
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    step = max(1, len(acc.tau_s) // 2000)
    tau = acc.tau_s[::step]

    def deg(values: np.ndarray) -> np.ndarray:
        return np.degrees(values[::step])

    axes[0].plot(tau, deg(acc.true_pitch_rad), "k-", lw=1.4, label="true pitch")
    axes[0].plot(tau, deg(acc.indicated_pitch_rad), "C0-", lw=1.4, label="indicated pitch (the horizon)")
    axes[0].set_ylabel("pitch, deg")
    axes[1].plot(tau, deg(acc.pitch_error_rad), "C0-", lw=1.6, label="indicated - true (JSBSim + instrument)")
    axes[1].plot(
        tau, deg(acc.law_pitch_error_rad), "C1--", lw=1.4, label="paper's fore-aft law on the flight"
    )
    tilt = acc.tilt_predicted_rad
    during = (tau >= 0.0) & (tau <= acc.phase_end_s - acc.start_s)
    rule = np.where(during, np.sign(tilt) * np.minimum(tau * acc.saturated_rate_rad_s, abs(tilt)), np.nan)
    axes[1].plot(
        tau, np.degrees(rule), "C2:", lw=1.2, label="eps alpha t, at most atan(a/g) (the acceleration)"
    )
    axes[1].set_ylabel("pitch error, deg")
    axes[2].plot(tau, deg(acc.apparent_vertical_fore_aft_rad), "C3-", lw=1.6, label="from the specific force")
    axes[2].plot(
        tau, deg(acc.kinematic_fore_aft_rad), "k:", lw=1.2, label="atan(a_h / (g + a_v)), kinematics"
    )
    axes[2].axhline(
        math.degrees(acc.tilt_predicted_rad), color="C4", ls="--", lw=1.0, label="atan(a/g), mean a"
    )
    axes[2].set_ylabel("apparent vertical, fore-aft, deg")
    axes[2].set_xlabel("time from the manoeuvre's start, s")
    for ax in axes:
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.axvline(acc.phase_end_s - acc.start_s, color="0.6", lw=0.8, ls="--")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(f"{acc.name}: the horizon through the {acc.manoeuvre} (forward / climb positive)")
    fig.subplots_adjust(left=0.1, right=0.97, top=0.94, bottom=0.06, hspace=0.12)
    return save(fig, path, dpi=80)
