"""The study's text on the acceleration scenarios: the false climb, the false descent, the pull-up.

Every number is an :class:`~horizon_plugin.analysis.acceleration.AccelerationAnalysis` field (or arithmetic
on them); degrees and km/h only here, where a person reads them.
"""

from __future__ import annotations

import math

from horizon_plugin.analysis.acceleration import MARK_TAU_S, AccelerationAnalysis, AccelerationMark
from horizon_plugin.core.doc import Block, Bullet, Heading, Image, Paragraph, Table, blocks_markdown

__all__ = ["acceleration_answer", "acceleration_blocks", "acceleration_section", "indication_word"]


def _deg(x_rad: float, fmt: str = "+.2f") -> str:
    return "-" if not math.isfinite(x_rad) else format(math.degrees(x_rad), fmt)


def indication_word(pitch_error_rad: float) -> str:
    """What an indicated-minus-true pitch looks like on the instrument.

    Parameters
    ----------
    pitch_error_rad
        Indicated minus true pitch, rad.

    Returns
    -------
    str
        ``"false climb"`` (the horizon bar below the aircraft symbol) or ``"false descent"``.
    """
    return "false climb" if pitch_error_rad > 0 else "false descent"


def _mark(a: AccelerationAnalysis, label: str) -> AccelerationMark | None:
    return next((m for m in a.marks if m.label == label), None)


def acceleration_answer(analyses: list[AccelerationAnalysis]) -> list[Bullet]:
    """The answer-in-brief bullets on the acceleration scenarios.

    Parameters
    ----------
    analyses
        The scenarios' analyses.

    Returns
    -------
    list of Bullet
        One bullet for the level speed changes, one for a pull-up (if flown).
    """
    out: list[Bullet] = []
    level = [a for a in analyses if a.manoeuvre != "pull-up"]
    if level:
        parts = []
        for a in level:
            m10, end = _mark(a, f"{MARK_TAU_S:g} s"), _mark(a, "end of the acceleration")
            at10 = f"{_deg(m10.pitch_error_rad)} deg after {MARK_TAU_S:g} s, " if m10 is not None else ""
            parts.append(
                f"{a.manoeuvre} at {a.accel_speed_m_s2:+.2f} m/s^2 ({a.name}): a "
                f"{indication_word(a.peak_pitch_error_rad)} of "
                f"{at10}{_deg(end.pitch_error_rad if end else math.nan)} deg when the speed change ends"
            )
        law = max(a.law_difference_rad for a in level)
        # the words hold only where every flight's error has its acceleration's sign
        lead = (
            ": the horizon shows a climb while the aircraft accelerates level and a descent while it slows - "
            if all(a.peak_pitch_error_rad * a.accel_speed_m_s2 > 0 for a in level)
            else ": the horizon's pitch error in level speed changes - "
        )
        out.append(
            Bullet(
                lead + "; ".join(parts) + ". The paper's fore-aft erection law on the flight's own "
                f"apparent vertical gives the same within {math.degrees(law):.3f} deg.",
                "Speed changes",
            )
        )
    for a in analyses:
        if a.manoeuvre == "pull-up":
            # "does not tilt": while the path was level, the speed lost along it explains most of the tilt
            lost = (
                math.atan2(abs(a.level_along_path_m_s2), a.level_load_factor * a.g_m_s2)
                if math.isfinite(a.level_fore_aft_rad)
                else math.nan
            )
            cause = (
                "the load factor itself does not tilt the apparent vertical fore-aft (with the path still "
                f"level, at {a.level_load_factor:.2f} g, it leaned {_deg(abs(a.level_fore_aft_rad), '.2f')} "
                f"deg, {_deg(lost, '.2f')} of them from the speed lost along the path); the speed lost in "
                "the pull and the climb does"
                if math.isfinite(lost) and lost > 0.5 * abs(a.level_fore_aft_rad)
                else "the apparent vertical leans fore-aft"
            )
            out.append(
                Bullet(
                    f" ({a.name}, {a.max_load_factor:.2f} g): {cause}: a "
                    f"{indication_word(a.peak_pitch_error_rad)} of {_deg(a.peak_pitch_error_rad)} deg at its "
                    f"largest, {a.peak_pitch_error_tau_s:.0f} s after the pull began.",
                    "A pull-up",
                )
            )
    return out


def _table(analyses: list[AccelerationAnalysis]) -> Table:
    head = (
        "scenario",
        "manoeuvre",
        "speed (km/h)",
        "acceleration phase (s)",
        "a from the speed change (m/s^2)",
        "a from the specific force (m/s^2)",
        "atan(a/g) (deg)",
        "apparent vertical, peak (deg)",
        "port saturated from (s)",
        f"pitch error at {MARK_TAU_S:g} s: flown / law / eps alpha t (deg)",
        "at the end of the acceleration: flown / law (deg)",
        "at the end of the run (deg)",
        "largest (deg, at s)",
    )
    rows = []
    for a in analyses:
        m10, end, last = (
            _mark(a, k) for k in (f"{MARK_TAU_S:g} s", "end of the acceleration", "end of the run")
        )
        at10 = (
            f"{_deg(m10.pitch_error_rad)} / {_deg(m10.law_pitch_error_rad)} / "
            f"{_deg(m10.rule_pitch_error_rad)}"
            if m10 is not None
            else "-"
        )
        at_end = f"{_deg(end.pitch_error_rad)} / {_deg(end.law_pitch_error_rad)}" if end is not None else "-"
        row = (
            a.name,
            a.manoeuvre,
            f"{a.tas_start_m_s * 3.6:.0f} -> {a.tas_phase_end_m_s * 3.6:.0f}",
            f"{a.phase_end_s - a.start_s:.1f}",
            f"{a.accel_speed_m_s2:+.3f}",
            f"{a.accel_specific_force_m_s2:+.3f}",
            _deg(a.tilt_predicted_rad),
            _deg(a.apparent_vertical_peak_rad),
            f"{a.tau_saturated_s:.2f}",
            at10,
            at_end,
            _deg(last.pitch_error_rad) if last else "-",
            f"{_deg(a.peak_pitch_error_rad)} at {a.peak_pitch_error_tau_s:.1f}",
        )
        rows.append(row)
    return Table(head, tuple(rows))


def _level_text(a: AccelerationAnalysis) -> str:
    m10, end, last = (_mark(a, k) for k in (f"{MARK_TAU_S:g} s", "end of the acceleration", "end of the run"))
    word = indication_word(a.peak_pitch_error_rad)
    lean = "forward" if a.apparent_vertical_peak_rad > 0 else "aft"
    text = (
        f"The speed went from {a.tas_start_m_s * 3.6:.1f} to {a.tas_phase_end_m_s * 3.6:.1f} km/h in "
        f"{a.phase_end_s - a.start_s:.1f} s: a = {a.accel_speed_m_s2:+.3f} m/s^2 from the speed change, "
        f"{a.accel_specific_force_m_s2:+.3f} m/s^2 from the specific force's forward horizontal component, "
        f"so atan(a/g) = {_deg(a.tilt_predicted_rad)} deg on the phase's mean (g = {a.g_m_s2:.3f} m/s^2, "
        f"measured in the lead-in). The aircraft held its height within {a.altitude_range_m:.1f} m and its "
        f"wings within {math.degrees(a.max_abs_roll_rad):.1f} deg while its true pitch changed by "
        f"{_deg(a.pitch_change_rad)} deg (the angle of attack the new speed needs, a change the gyro, fixed "
        "in space, shows as it is). Through the speed change the true pitch went over "
        f"{_deg(a.true_pitch_range_rad[0])} to {_deg(a.true_pitch_range_rad[1])} deg and the horizon showed "
        f"{_deg(a.indicated_pitch_range_rad[0])} to {_deg(a.indicated_pitch_range_rad[1])} deg. The "
        f"apparent vertical leaned {lean} by up to {_deg(a.apparent_vertical_peak_rad)} deg; from "
        f"{a.tau_saturated_s:.2f} s on it led the gyro by more than alpha and the gyro's top followed at "
        f"eps alpha = {math.degrees(a.saturated_rate_rad_s):.3f} deg/s until {a.tau_unsaturated_s:.1f} s."
    )
    if m10 is not None:
        text += (
            f" At {MARK_TAU_S:g} s the horizon showed {_deg(m10.indicated_pitch_rad)} deg of pitch against "
            f"a true {_deg(m10.true_pitch_rad)} deg: a {indication_word(m10.pitch_error_rad)} of "
            f"{_deg(m10.pitch_error_rad)} deg (the law: {_deg(m10.law_pitch_error_rad)}; the rule of thumb "
            f"eps alpha t gives {_deg(m10.rule_pitch_error_rad)}, larger because the acceleration took "
            f"{a.tau_saturated_s:.2f} s to open the port fully)."
        )
    if end is not None and last is not None:
        text += (
            f" When the speed change ended ({end.tau_s:.1f} s) the {word} was {_deg(end.pitch_error_rad)} "
            f"deg; by the end of the run ({last.tau_s:.1f} s), the apparent vertical then at "
            f"{_deg(last.apparent_vertical_fore_aft_rad)} deg, it had come back to "
            f"{_deg(last.pitch_error_rad)} deg."
        )
    return text


def _pull_up_text(a: AccelerationAnalysis) -> str:
    a_h = a.max_load_along_path_m_s2 + a.max_load_turning_m_s2
    with_n = math.atan2(a_h, a.g_m_s2 + a.max_load_vertical_m_s2)
    without_n = math.atan2(a_h, a.g_m_s2)
    end = _mark(a, "end of the acceleration")
    text = (
        f"The load factor along the body's z axis reached {a.max_load_factor:.2f} g "
        f"{a.max_load_factor_tau_s:.2f} s into the pull-up, the flight path then "
        f"{_deg(a.max_load_gamma_rad, '.1f')} deg above the horizon. "
    )
    if math.isfinite(a.level_fore_aft_rad):
        text += (
            "While the path was still within 1 deg of level the load factor rose to "
            f"{a.level_load_factor:.2f} g, yet the apparent vertical's fore-aft tilt stayed within "
            f"{_deg(a.level_fore_aft_rad, '.2f')} deg: a load factor along z lengthens the specific force "
            "(to n g) without tilting it fore-aft, and the vanes, which compare angles, erect no faster "
            "for it; the little tilt there is mostly the speed lost along the path "
            f"({a.level_along_path_m_s2:+.2f} m/s^2 at that moment), divided by about n. "
        )
    text += (
        f"At the largest load factor the horizontal acceleration was {a_h:+.2f} m/s^2 "
        f"({a.max_load_along_path_m_s2:+.2f} from the speed change along the path, "
        f"{a.max_load_turning_m_s2:+.2f} from the path's turning, -V gamma' sin(gamma), the rearward part "
        "of the centripetal (n - 1) g once the path is inclined) and the vertical "
        f"{a.max_load_vertical_m_s2:+.2f} m/s^2: the apparent vertical leaned aft by atan(a_h / (g + a_v)) "
        f"= {_deg(with_n)} deg; the same horizontal acceleration with no vertical one would have leaned it "
        f"{_deg(without_n)} deg: what the load factor does is divide the tilt by about n. Its peak was "
        f"{_deg(a.apparent_vertical_peak_rad)} deg {a.apparent_vertical_peak_tau_s:.1f} s into the pull-up, "
        "as the path steepened and the speed fell."
    )
    text += (
        f" (Off the level, the speed change along the path, {a.accel_speed_m_s2:+.3f} m/s^2 over the "
        f"pull-up, and the horizontal acceleration, {a.accel_specific_force_m_s2:+.3f} m/s^2, differ.)"
    )
    if end is not None:
        text += (
            f" The gyro followed at eps alpha from {a.tau_saturated_s:.2f} s: at the end of the pull-up "
            f"({end.tau_s:.1f} s) the horizon showed {_deg(end.indicated_pitch_rad, '.2f')} deg for a true "
            f"{_deg(end.true_pitch_rad, '.2f')} deg, and in the "
            f"{'climb' if end.true_pitch_rad > 0 else 'descent'}, the speed "
            f"{'falling' if a.tas_end_m_s < a.tas_start_m_s else 'rising'} from {a.tas_start_m_s * 3.6:.0f} "
            f"to {a.tas_end_m_s * 3.6:.0f} km/h, the {indication_word(a.peak_pitch_error_rad)} grew to "
            f"{_deg(a.peak_pitch_error_rad)} deg at {a.peak_pitch_error_tau_s:.1f} s."
        )
    return text


def acceleration_blocks(analyses: list[AccelerationAnalysis], figures: dict[str, list[str]]) -> list[Block]:
    """The study's section on the acceleration scenarios (no heading of its own).

    Parameters
    ----------
    analyses
        The scenarios' analyses.
    figures
        Each scenario's figure files, by name.

    Returns
    -------
    list of Block
        The explanation with its computed constants, the table and each scenario's paragraph.
    """
    if not analyses:
        return [Paragraph("No acceleration scenario was flown.")]
    a0 = analyses[0]
    intro = (
        "The vanes feel the apparent vertical, the direction of the specific force. In level flight with a "
        "longitudinal acceleration a the specific force gains a forward horizontal component a beside g: "
        "the apparent vertical leans forward by atan(a/g) (aft for a deceleration). The gyro erects toward "
        "it at eps min(|e|, alpha) about each housing axis, so once atan(a/g) leads the gyro by more than "
        f"alpha (a beyond g tan(alpha) = {a0.saturation_accel_m_s2:.2f} m/s^2) its top leans forward at eps "
        f"alpha = {math.degrees(a0.saturated_rate_rad_s):.3f} deg/s (eps = {a0.eps_per_s:.4f} 1/s, alpha = "
        f"{math.degrees(a0.alpha_rad):.1f} deg): after t seconds about eps alpha t, until it approaches "
        "atan(a/g). The horizon bar is square to the spin axis, so a gyro leaning forward puts the bar "
        "below the aircraft symbol: acceleration shows a false climb, deceleration a false descent "
        "(indicated minus true pitch, below). 'law' is the paper's fore-aft law dy/dt = eps sat(y_a - y) "
        "integrated on each flight's own apparent vertical y_a; the instrument (3-D, exact rotations) "
        f"agrees with it within {max(math.degrees(a.law_difference_rad) for a in analyses):.4f} deg over "
        "every run, and the apparent vertical from the specific force agrees with atan(a_h / (g + a_v)) "
        "from the flight path's kinematics within "
        f"{max(math.degrees(a.kinematic_difference_rad) for a in analyses):.4f} deg."
    )
    parts: list[Block] = [Paragraph(intro), _table(analyses)]
    for a in analyses:
        parts += [Heading(a.name, 3), *(Image(f.rsplit("/", 1)[-1], a.name) for f in figures.get(a.name, []))]
        parts.append(Paragraph(_pull_up_text(a) if a.manoeuvre == "pull-up" else _level_text(a)))
    return parts


def acceleration_section(analyses: list[AccelerationAnalysis], figures: dict[str, list[str]]) -> str:
    """The study's section on the acceleration scenarios in markdown (:func:`acceleration_blocks`).

    Parameters
    ----------
    analyses
        The scenarios' analyses.
    figures
        Each scenario's figure files, by name.

    Returns
    -------
    str
        The explanation with its computed constants, the table and each scenario's paragraph.
    """
    return blocks_markdown(acceleration_blocks(analyses, figures))
