"""The steady turn and the limit cycle as markdown: the paper's fixed points against the flight."""

from __future__ import annotations

import math

import numpy as np

from horizon_plugin.analysis.compare import LongTurn, Pair, pattern_verdict
from horizon_plugin.analysis.metrics import LimitCycle
from horizon_plugin.core.doc import Block, Bullet, Bullets, Paragraph, Table, blocks_markdown

__all__ = [
    "CENTRE_AT_FIXED_POINT_RAD",
    "LIMIT_CYCLE_SPAN_TOL_RAD",
    "limit_cycle_lines",
    "long_turn_blocks",
    "long_turn_section",
    "steady_blocks",
    "steady_section",
]


#: A fitted centre within this of the saturated fixed point is reported as being at it, rad (a tenth
#: of a degree: 2 % of the 4.56 deg fixed point at 25 deg, five times finer than a pilot reads).
CENTRE_AT_FIXED_POINT_RAD = math.radians(0.1)
#: The last revolution's tilt range agrees with the analytic limit cycle's within this, rad
#: (the acceptance bound: +-0.15 deg).
LIMIT_CYCLE_SPAN_TOL_RAD = math.radians(0.15)


def _bank_limitdeg_cell(st_bank_deg: float, omega_rad_s: float, eps_per_s: float) -> float:
    """The bank at which Omega = eps at the same speed (level coordinated turn: Omega ~ tan(bank))."""
    return math.degrees(math.atan(math.tan(math.radians(abs(st_bank_deg))) * eps_per_s / omega_rad_s))


def limit_cycle_lines(lc: LimitCycle) -> list[str]:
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
            "- saturated regime (III) fixed point of the paper's equations: x = y = eps alpha / Omega = "
            f"{deg(st.fixed_point_saturated_rad):.2f} deg; it exists because Omega < eps = {eps:.4f} /s (at "
            f"this speed, a bank below {_bank_limitdeg_cell(st.bank_deg, st.turn_rate_rad_s, eps):.1f} deg)",
            "- its limit cycle: every pass through regime IV (|y| < alpha) shrinks the orbit about the "
            "fixed point until it just touches y = alpha, radius eps alpha / Omega - alpha = "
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
        lines += limit_cycle_lines(lc)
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
    """The steady turn of a flight in markdown (:func:`steady_blocks`)."""
    blocks = steady_blocks(pair)
    return blocks_markdown(blocks) + "\n" if blocks else ""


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
        "revolution",
        "from (s after the roll-in start)",
        "radius (deg)",
        "centre x (deg)",
        "centre y (deg)",
    )
    bullets = (Bullet(first), *(Bullet(x.removeprefix("- ")) for x in limit_cycle_lines(lc)))
    return [Paragraph(intro), Bullets(bullets), Table(head, rows)]


def long_turn_section(lt: LongTurn) -> str:
    """The study's limit-cycle section in markdown (:func:`long_turn_blocks`)."""
    return blocks_markdown(long_turn_blocks(lt)) + "\n"
