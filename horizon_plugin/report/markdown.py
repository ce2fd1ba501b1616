"""The comparison and the study as markdown (numbers straight from the result objects)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from horizon_plugin.analysis.compare import Comparison, LongTurn, Pair, SummaryRow, pattern_verdict
from horizon_plugin.analysis.effects import OptionRow, options_blocks
from horizon_plugin.analysis.metrics import LimitCycle, RunMetrics
from horizon_plugin.core.doc import (
    Block,
    Bullet,
    Bullets,
    Heading,
    Image,
    Paragraph,
    Quote,
    Table,
    blocks_markdown,
)

__all__ = [
    "CENTRE_AT_FIXED_POINT_RAD",
    "ERRORS_EXPLAINED",
    "LIMIT_CYCLE_SPAN_TOL_RAD",
    "VISIBLE_DEG",
    "comparison_body",
    "comparison_markdown",
    "diff_grid",
    "diff_table",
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

#: The first-second error the paper calls imperceptible: its own 4.1e-3 rad is 0.23 deg; a gyro
#: horizon's bar is read to about half a degree (the paper: "hardly perceptible with the present
#: accuracy of the horizon").
VISIBLE_DEG = 0.5


def _f(v: float | None, fmt: str = ".3g", scale: float = 1.0) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v * scale, fmt)


def _deg(v: float | None) -> str:
    return _f(None if v is None else math.degrees(v), ".2f")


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
        "run", "bank at 1 s", "time to bank", "E at 1 s (mrad)", "E at 10 s (deg)",
        "E after 90 / 180 / 270 / 360 deg (deg)", "peak roll error (deg, at s)",
        "peak pitch error (deg, at s)", "peak sideslip (deg)", "matched c", "regimes",
    )  # fmt: skip
    out = []
    for m in rows:
        after = " / ".join(_deg(m.tilt_after_turn_rad.get(k)) for k in ("90", "180", "270", "360"))
        regimes = ", ".join(f"{r}@{t:.2f}" for r, t in m.regime_history[:6])
        c = f"{m.matched_c_rad_s2:.4f} ({m.matched_c_method})" if m.matched_c_rad_s2 is not None else "-"
        row = (
            m.name, f"{m.bank_at_1s_deg:.2f}", f"{_f(m.time_to_bank_s, '.2f')} s",
            _f(m.E_1s_rad, ".3f", 1e3), _deg(m.E_10s_rad), after,
            f"{m.peak_roll_error_deg:+.2f} at {m.peak_roll_error_t_s:.1f}",
            f"{m.peak_pitch_error_deg:+.2f} at {m.peak_pitch_error_t_s:.1f}",
            _f(m.peak_sideslip_deg, ".2f"), c, regimes,
        )  # fmt: skip
        out.append(row)
    return Table(head, tuple(out))


def metrics_table(rows: list[RunMetrics]) -> str:
    """A markdown table of runs' metrics (:func:`metrics_grid`).

    Returns
    -------
    str
        The table, ending in a newline.
    """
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
                key, method, f"{_f(v['realistic'], '.3f', scale)} {unit}",
                f"{_f(v['ramp'], '.3f', scale)} {unit}", f"{_f(v['abs'], '+.3f', scale)} {unit}",
                _f(v["rel"], "+.1%"),
            )  # fmt: skip
            out.append(row)
    head = ("quantity", "method", "realistic", "ramp", "realistic - ramp", "relative")
    return Table(head, tuple(out))


def diff_table(pair: Pair) -> str:
    """A markdown table of a flight's differences from each matched ramp (:func:`diff_grid`).

    Returns
    -------
    str
        The table, ending in a newline.
    """
    return diff_grid(pair).markdown() + "\n"


#: A fitted centre within this of the saturated fixed point is reported as being at it, rad (a tenth
#: of a degree: 2 % of the 4.56 deg fixed point at 25 deg, five times finer than a pilot reads).
CENTRE_AT_FIXED_POINT_RAD = math.radians(0.1)
#: The last revolution's tilt range agrees with the analytic limit cycle's within this, rad
#: (the acceptance bound: +-0.15 deg).
LIMIT_CYCLE_SPAN_TOL_RAD = math.radians(0.15)


def _bank_limit_deg(st_bank_deg: float, omega_rad_s: float, eps_per_s: float) -> float:
    """The bank at which Omega = eps at the same speed (level coordinated turn: Omega ~ tan(bank))."""
    return math.degrees(math.atan(math.tan(math.radians(abs(st_bank_deg))) * eps_per_s / omega_rad_s))


def _limit_cycle_lines(lc: LimitCycle) -> list[str]:
    """What the whole revolutions of a steady turn show, each statement checked on them."""
    deg = math.degrees
    if lc.revolutions == 0:
        return []
    radii = ", ".join(f"{deg(r):.2f}" for r in lc.radius_rad)
    out = [
        f"- radius of the orbit, least-squares circle over each whole revolution of {lc.period_s:.1f} s "
        f"({lc.revolutions}): {radii} deg, against the limit cycle's eps alpha / Omega - alpha = "
        f"{deg(lc.radius_analytic_rad):.2f} deg"
    ]
    steps = np.diff(lc.radius_rad)
    if steps.size and bool(np.all(steps < 0)):
        out.append(
            f"- the orbit shrinks every revolution (by {deg(-steps[0]):.2f} deg after the first, "
            f"{deg(-steps[-1]):.3f} deg after the last)"
        )
    cx, cy = lc.centre_x_rad[-1], lc.centre_y_rad[-1]
    off = math.hypot(cx - lc.fixed_point_rad, cy - lc.fixed_point_rad)
    where = (
        "at the saturated fixed point"
        if off < CENTRE_AT_FIXED_POINT_RAD
        else f"{deg(off):.2f} deg from the saturated fixed point"
    )
    out.append(
        f"- last revolution: centre x = {deg(cx):.2f} deg, y = {deg(cy):.2f} deg ({where}, "
        f"x0 = y0 = {deg(lc.fixed_point_rad):.2f} deg), radius {deg(lc.radius_rad[-1]):.2f} deg"
    )
    lo, hi = lc.last_tilt_min_rad, lc.last_tilt_max_rad
    alo, ahi = lc.tilt_min_analytic_rad, lc.tilt_max_analytic_rad
    agree = abs(lo - alo) <= LIMIT_CYCLE_SPAN_TOL_RAD and abs(hi - ahi) <= LIMIT_CYCLE_SPAN_TOL_RAD
    out.append(
        f"- tilt over the last revolution: {deg(lo):.2f} to {deg(hi):.2f} deg; on the limit cycle "
        f"sqrt(2) x0 -+ radius = {deg(alo):.2f} to {deg(ahi):.2f} deg: "
        + (
            f"within {deg(LIMIT_CYCLE_SPAN_TOL_RAD):.2f} deg, the orbit has settled on the limit cycle"
            if agree
            else f"not within {deg(LIMIT_CYCLE_SPAN_TOL_RAD):.2f} deg (off by {deg(lo - alo):+.2f} / "
            f"{deg(hi - ahi):+.2f} deg)"
        )
    )
    return out


def steady_blocks(pair: Pair) -> list[Block]:
    """The steady turn of a flight: the paper's fixed points and limit cycle against the flight.

    Parameters
    ----------
    pair
        The flight and its ramps.

    Returns
    -------
    list of Block
        A paragraph, the bullets and the texts' pattern; empty if the flight has no steady turn.
    """
    st = pair.steady
    if st is None:
        return []
    deg = math.degrees
    eps = float(pair.real.run.get("instrument", {}).get("eps_per_s", 1 / 12))
    intro = (
        f"Steady turn: bank {st.bank_deg:.2f} deg, turn rate Omega = {st.turn_rate_rad_s:.4f} rad/s "
        f"(period 2 pi / Omega = {st.period_s:.1f} s)."
    )
    lines: list[str] = []
    if st.regime_iii_exists:
        lines += [
            f"- saturated regime (III) fixed point of the paper's equations: x = y = eps alpha / Omega = "
            f"{deg(st.fixed_point_saturated_rad):.2f} deg; it exists because Omega < eps = {eps:.4f} /s "
            f"(at this speed, a bank below {_bank_limit_deg(st.bank_deg, st.turn_rate_rad_s, eps):.1f} deg)",
            f"- its limit cycle: every pass through regime IV (|y| < alpha) shrinks the orbit about the fixed "
            f"point until it just touches y = alpha, radius eps alpha / Omega - alpha = "
            f"{deg(st.limit_cycle_radius_rad):.2f} deg, the tilt on it between "
            f"{deg(math.sqrt(2) * st.fixed_point_saturated_rad - st.limit_cycle_radius_rad):.2f} and "
            f"{deg(math.sqrt(2) * st.fixed_point_saturated_rad + st.limit_cycle_radius_rad):.2f} deg",
        ]
    else:
        lines.append(
            f"- no saturated (regime III) state: Omega >= eps = {eps:.4f} /s, so eps alpha / Omega = "
            f"{deg(st.fixed_point_saturated_rad):.2f} deg does not exceed alpha"
        )
    lines.append(
        f"- linear regime (I) steady state: x = theta eps^2 / (eps^2 + Omega^2) = "
        f"{deg(st.linear_steady_x_rad):.2f} deg, y = theta eps Omega / (eps^2 + Omega^2) = "
        f"{deg(st.linear_steady_y_rad):.2f} deg"
        + (
            " (not a state of this turn: theta - x there exceeds alpha, so the ports saturate)"
            if math.radians(abs(st.bank_deg)) - st.linear_steady_x_rad
            >= pair.real.run.get("instrument", {}).get("alpha_rad", math.radians(3))
            else ""
        )
    )
    if st.orbit_centre_x_rad is not None and st.orbit_centre_offset_rad is not None:
        off = st.orbit_centre_offset_rad
        where = (
            f"i.e. at the saturated fixed point ({deg(off):.2f} deg from it)"
            if off < CENTRE_AT_FIXED_POINT_RAD
            else f"{deg(off):.2f} deg from the saturated fixed point"
        )
        lines.append(
            f"- simulated: in regime III the tilt circles a centre at x = "
            f"{deg(st.orbit_centre_x_rad):.2f} deg, y = {deg(st.orbit_centre_y_rad or 0.0):.2f} deg "
            f"(least-squares circle through the regime-III arc), {where}"
        )
    lc = st.limit_cycle
    if lc is not None and lc.revolutions > 0:
        lines += _limit_cycle_lines(lc)
    elif math.isfinite(st.steady_start_s) and math.isfinite(st.period_s):
        lines.append(
            f"- the steady turn lasts {st.steady_end_s - st.steady_start_s:.1f} s, less than one revolution "
            f"({st.period_s:.1f} s): no whole revolution to fit, so this run shows no limit cycle"
        )
    lines.append(f"- largest tilt of the flight: {math.degrees(st.max_tilt_rad):.2f} deg")
    if st.rollout_t_s is not None:
        rec = (
            f"{st.recovery_to_half_deg_s:.1f} s"
            if st.recovery_to_half_deg_s is not None
            else "not within the run"
        )
        lines.append(
            f"- at roll-out ({st.rollout_t_s:.1f} s after the roll-in start): roll error "
            f"{st.rollout_roll_error_deg:+.2f} deg, pitch error {st.rollout_pitch_error_deg:+.2f} deg, tilt "
            f"{math.degrees(st.rollout_tilt_rad or 0):.2f} deg; back under 0.5 deg of tilt after {rec}"
        )
    out: list[Block] = [Paragraph(intro), Bullets(tuple(Bullet(x.removeprefix("- ")) for x in lines))]
    verdicts = pattern_verdict(st)
    if verdicts:
        out += [
            Paragraph(
                "Pattern that flight-instrument texts give for air-driven horizons, against the model:"
            ),
            Table(("text says", "model"), tuple((a, b) for a, b in verdicts)),
        ]
    return out


def steady_section(pair: Pair) -> str:
    """The steady turn of a flight in markdown (:func:`steady_blocks`).

    Returns
    -------
    str
        The section, ending in a newline; empty if the flight has no steady turn.
    """
    blocks = steady_blocks(pair)
    return blocks_markdown(blocks) + "\n" if blocks else ""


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
            f"{r.scenario:<34} {r.bank_reached_deg:5.1f}° {_f(r.time_to_bank_s, '6.2f')}s "
            f"{r.E_1s_real_rad * 1e3:7.3f}mr {r.E_1s_ramp_rad * 1e3:7.3f}mr "
            f"{_f(r.E_1s_diff_rel, '+6.0%')} {_deg(r.tilt_180_rad):>8}°  {r.verdict}"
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
        "scenario", "bank reached", "time to bank", "E at 1 s, JSBSim", "E at 1 s, ramp (lsq c)",
        "difference", "tilt after 180 deg", "paper's conclusion (first-second error too small to see)",
    )  # fmt: skip
    out = [
        (
            r.scenario,
            f"{r.bank_reached_deg:.1f} deg",
            f"{_f(r.time_to_bank_s, '.2f')} s",
            f"{r.E_1s_real_rad * 1e3:.3f} mrad ({math.degrees(r.E_1s_real_rad) * 60:.1f}')",
            f"{r.E_1s_ramp_rad * 1e3:.3f} mrad",
            _f(r.E_1s_diff_rel, "+.0%"),
            f"{_deg(r.tilt_180_rad)} deg",
            r.verdict,
        )
        for r in rows
    ]
    return Table(head, tuple(out))


def summary_markdown(rows: list[SummaryRow]) -> str:
    """The summary rows as a markdown table (:func:`summary_grid`).

    Returns
    -------
    str
        The table, ending in a newline.
    """
    return summary_grid(rows).markdown() + "\n"


def long_turn_blocks(lt: LongTurn) -> list[Block]:
    """The study's limit-cycle section: a matched ramp held at its steady bank for many periods.

    Parameters
    ----------
    lt
        The long ramp and its limit cycle.

    Returns
    -------
    list of Block
        The fixed point and analytic limit cycle, and the circle fitted to each revolution.
    """
    lc = lt.limit_cycle
    sp = lt.spec
    deg = math.degrees
    bank_lim = math.degrees(
        math.atan(math.tan(math.radians(sp.bank_deg)) * lc.eps_per_s / lc.turn_rate_rad_s)
    )
    intro = (
        f"The matched ramp of {lt.matched_to} (least-squares c = {sp.c_rad_s2:.4f} rad/s^2, case {sp.case}, "
        f"{sp.v_m_s * 3.6:.0f} km/h) held at its steady bank of {sp.bank_deg:.1f} deg for "
        f"{sp.duration_s:.0f} s (step {sp.dt_s:g} s): {lc.revolutions} whole revolutions of "
        f"{lc.period_s:.1f} s, Omega = {lc.turn_rate_rad_s:.4f} rad/s."
    )
    first = f"Omega {'<' if lc.regime_iii_exists else '>='} eps = {lc.eps_per_s:.4f} /s: the saturated " + (
        f"(regime III) state exists (at this speed, for a bank below {bank_lim:.1f} deg); fixed point "
        f"x0 = y0 = eps alpha / Omega = {deg(lc.fixed_point_rad):.2f} deg, limit-cycle radius "
        f"eps alpha / Omega - alpha = {deg(lc.radius_analytic_rad):.2f} deg"
        if lc.regime_iii_exists
        else "(regime III) state does not exist"
    )
    rows = tuple(
        (str(i + 1), f"{t0 - sp.lead_in_s:.1f}", f"{deg(r):.3f}", f"{deg(cx):.3f}", f"{deg(cy):.3f}")
        for i, (t0, r, cx, cy) in enumerate(
            zip(lc.revolution_start_s, lc.radius_rad, lc.centre_x_rad, lc.centre_y_rad)
        )
    )
    head = (
        "revolution", "from (s after the roll-in start)", "radius (deg)", "centre x (deg)",
        "centre y (deg)",
    )  # fmt: skip
    bullets = (Bullet(first), *(Bullet(x.removeprefix("- ")) for x in _limit_cycle_lines(lc)))
    return [Paragraph(intro), Bullets(bullets), Table(head, rows)]


def long_turn_section(lt: LongTurn) -> str:
    """The study's limit-cycle section in markdown (:func:`long_turn_blocks`).

    Returns
    -------
    str
        Markdown: the fixed point and analytic limit cycle, and the circle fitted to each revolution.
    """
    return blocks_markdown(long_turn_blocks(lt)) + "\n"


def options_markdown(rows: list[OptionRow]) -> str:
    """The options' table in markdown (:func:`options_blocks`).

    Parameters
    ----------
    rows
        Replays of each flight with each option set, the paper's set among them.

    Returns
    -------
    str
        Markdown: a sentence per option (computed from the rows) and the table.
    """
    return blocks_markdown(options_blocks(rows))
