"""The study's answer in brief: a bullet per finding, each number and word chosen by its rows.

Each number comes from the rows it describes and each word that states a fact (under- or
over-reads, a climb or a descent, lower or higher, keeps or grows) is chosen by those numbers, so
that no sentence can say what its rows do not show.

``tests/test_report_pages.py`` checks every bullet against the study's CSV and JSON rows.
"""

from __future__ import annotations

import math

import numpy as np

from horizon_plugin.analysis.acceleration import AccelerationAnalysis
from horizon_plugin.analysis.closed_loop import AFTER_ROLLOUT_S, ClosedLoopRow
from horizon_plugin.analysis.compare import Comparison, SensitivityRow, SummaryRow
from horizon_plugin.analysis.series import Series
from horizon_plugin.analysis.textbook import TextbookRow
from horizon_plugin.analysis.vacuum_failure import FailureRow
from horizon_plugin.core.doc import Bullet
from horizon_plugin.instrument.gyro import HorizonParams

from .acceleration import acceleration_answer
from .summary import VISIBLE_DEG

__all__ = [
    "FAST_SET",
    "KEEPS_DEG",
    "PAPER_SET",
    "SLOW_SET",
    "answer_bullets",
    "eps_alpha_1s_rad",
    "first_port_open_s",
    "summary_paragraph",
]

#: The sensitivity's parameter sets the answer sets side by side (``sensitivity.PARAM_SETS``).
FAST_SET = "30 deg in 1 min, alpha 3"
PAPER_SET = "30 deg in 2 min, alpha 3 (paper)"
SLOW_SET = "30 deg in 4 min, alpha 3"
#: A failed horizon whose largest error after the failure is within this of the error at the
#: failure "keeps" it, deg (a tenth of a degree: five times finer than a pilot reads the bar).
KEEPS_DEG = 0.1


def _span(lo: float, hi: float, fmt: str, sep: str = "-") -> str:
    """``lo-hi`` in ``fmt``, or the one value where both print the same."""
    a, b = format(lo, fmt), format(hi, fmt)
    return a if a == b else f"{a}{sep}{b}"


def eps_alpha_1s_rad() -> float:
    """eps alpha x 1 s with the paper's calibration: the tilt a fully open port gives in a second.

    Returns
    -------
    float
        rad.
    """
    p = HorizonParams()
    return p.eps_per_s * p.alpha_rad * 1.0


def first_port_open_s(cmp: Comparison) -> tuple[float, float] | None:
    """When the flights first reach regime IV (a vane port fully open), the earliest and latest.

    Parameters
    ----------
    cmp
        The flights against their ramps.

    Returns
    -------
    (float, float) or None
        s after the roll-in start; ``None`` if no flight reaches it after the roll-in.
    """
    ts = [
        next((t for r, t in p.real_metrics.regime_history if r == "IV" and t >= 0.0), math.nan)
        for p in cmp.pairs
    ]
    ts = [t for t in ts if math.isfinite(t)]
    return (min(ts), max(ts)) if ts else None


def _first_second(rows: list[SummaryRow]) -> Bullet:
    e = [math.degrees(r.E_1s_real_rad) for r in rows]
    d = [r.E_1s_diff_rel for r in rows if math.isfinite(r.E_1s_diff_rel)]
    bound = math.degrees(eps_alpha_1s_rad())
    seen = (
        "as the paper said, too little to see on the instrument"
        if max(e) < VISIBLE_DEG
        else f"more than the {VISIBLE_DEG} deg a pilot reads on the instrument"
    )
    text = f": the horizon is off by {_span(min(e), max(e), '.2f')} deg one second into the roll-in - {seen}."
    if d and max(d) < 0:
        text += f" The paper's linear ramp over-states it, by {_span(-max(d), -min(d), '.0%', ' to ')}."
    elif d and min(d) > 0:
        text += f" The paper's linear ramp under-states it, by {_span(min(d), max(d), '.0%', ' to ')}."
    elif d:
        text += f" The paper's linear ramp differs from it by {_span(min(d), max(d), '+.0%', ' to ')}."
    text += (
        f" {'None' if max(e) <= bound else 'Not every one'} of the roll-ins flown exceeds eps alpha x 1 s "
        f"({bound:.2f} deg with the paper's calibration), the most a port fully open from the start could "
        "give."
    )
    return Bullet(text, "The first second")


def _steady(cmp: Comparison) -> Bullet:
    p = max(cmp.pairs, key=lambda p: abs(p.real_metrics.peak_roll_error_deg))
    m = p.real_metrics
    bank_sign = math.copysign(1.0, m.steady_bank_deg)
    reads = "under-reads" if m.peak_roll_error_deg * bank_sign < 0 else "over-reads"
    shows = "a climb" if m.peak_pitch_error_deg > 0 else "a descent"
    return Bullet(
        f": the error that matters builds afterwards - up to {abs(m.peak_roll_error_deg):.1f} deg of bank "
        f"and {abs(m.peak_pitch_error_deg):.1f} deg of pitch ({p.real.name}, bank error largest "
        f"{m.peak_roll_error_t_s:.0f} s into the turn): the horizon {reads} the bank and shows {shows} "
        f"while the aircraft {_how_it_turned(p.real, m.peak_roll_error_t_s)}.",
        "The steady turn",
    )


#: A turn is called level while its height stays within this of the roll-in's, m.
LEVEL_TURN_M = 30.0


def _how_it_turned(s: Series, until_tau_s: float) -> str:
    """``turns level``, or the height it climbed or lost from the roll-in to ``until_tau_s`` (s after it)."""
    h = s.altitude_m
    if h is None or not math.isfinite(s.roll_in_start_s):
        return "turns"
    k0, k1 = np.searchsorted(s.t_s, [s.roll_in_start_s, s.roll_in_start_s + until_tau_s])
    k1 = min(int(k1), len(h) - 1)
    dh = float(np.max(np.abs(h[int(k0) : k1 + 1] - h[int(k0)]))) if k1 >= k0 else 0.0
    if dh <= LEVEL_TURN_M:
        return "turns level"
    end = float(h[k1] - h[int(k0)])
    return f"turns, {'climbing' if end > 0 else 'descending'} {abs(end):.0f} m by then"


def _full_turns(cmp: Comparison) -> list[Bullet]:
    out = []
    for pair in cmp.pairs:
        st = pair.steady
        if st is None or st.rollout_t_s is None:
            continue
        rec = (
            f"takes {st.recovery_to_half_deg_s:.0f} s to come back within half a degree of tilt"
            if st.recovery_to_half_deg_s is not None
            else "does not come back within half a degree of tilt before the run ends"
        )
        out.append(
            Bullet(
                f" ({pair.real.name}): at roll-out the horizon still reads {st.rollout_roll_error_deg:+.1f} "
                f"deg of bank and {st.rollout_pitch_error_deg:+.1f} deg of pitch; it {rec}.",
                "After a full turn",
            )
        )
    return out


def _setting(sens: list[SensitivityRow]) -> list[Bullet]:
    peak = {
        name: max((math.degrees(r.max_tilt_rad) for r in sens if r.param_set == name), default=math.nan)
        for name in (FAST_SET, PAPER_SET, SLOW_SET)
    }
    fast, paper, slow = peak[FAST_SET], peak[PAPER_SET], peak[SLOW_SET]
    if math.isnan(fast) or math.isnan(slow):
        return []
    if fast > paper > slow:
        verdict = "the steady-turn error grows with the erection rate"
    elif fast < paper < slow:
        verdict = "the steady-turn error shrinks as the erection rate grows"
    else:
        verdict = "the steady-turn error does not follow the erection rate one way"
    return [
        Bullet(
            f": a horizon that erects twice as fast (30 deg in 1 min) tilts up to {fast:.1f} deg in these "
            f"turns, the paper's (2 min) {paper:.1f} deg, one that erects twice as slowly (4 min) "
            f"{slow:.1f} deg: {verdict}.",
            "The instrument's setting",
        )
    ]


def _closed_loop(loops: list[ClosedLoopRow]) -> list[Bullet]:
    out = []
    for on, tw in zip(loops[::2], loops[1::2]):
        dh = on.altitude_change_rollout_m - tw.altitude_change_rollout_m
        out.append(
            Bullet(
                f" ({on.scenario}): holding {on.indicated_bank_deg:.0f} deg of bank on the instrument the "
                f"aircraft banks {on.true_bank_deg:.1f} deg and pitches {on.true_pitch_deg:+.1f} deg; it is "
                f"{abs(dh):.0f} m {'lower' if dh < 0 else 'higher'} than on the true attitude at the "
                f"roll-out, and {AFTER_ROLLOUT_S:.0f} s of wings-level flight on the horizon leave it "
                f"banked {on.true_bank_after_deg:+.1f} deg, {on.heading_error_after_deg:+.0f} deg off "
                "heading.",
                "Flown on the horizon in cloud",
            )
        )
    return out


def _vacuum(vacuum: list[FailureRow]) -> list[Bullet]:
    out = []
    for fails, works in zip(vacuum[::2], vacuum[1::2]):
        rotor = (
            f"the rotor can no longer hold a vertical {fails.tumbled_after_s:.0f} s after the pump fails"
            if math.isfinite(fails.tumbled_after_s)
            else "the rotor keeps enough speed to the end of the flight"
        )
        kept = (
            f"the indication keeps the turn's {fails.error_at_failure_deg:.1f} deg error"
            if fails.max_error_deg - fails.error_at_failure_deg <= KEEPS_DEG
            else f"the indication's error grows from {fails.error_at_failure_deg:.1f} to "
            f"{fails.max_error_deg:.1f} deg"
        )
        dh = works.altitude_change_m
        pilot = f"spirals {'down' if dh < 0 else 'up'} {abs(dh):.0f} m"
        out.append(
            Bullet(
                f" ({fails.scenario}): {rotor}; {kept}, while with the pump working the pilot flying the "
                f"same horizon {pilot}.",
                "A vacuum failure in cloud",
            )
        )
    return out


def _textbook(book: list[TextbookRow]) -> list[Bullet]:
    by = {(r.instrument, r.mark): r for r in book}
    lateral = sorted({r.instrument for r in book if "lateral erection only" in r.instrument})
    both = sorted({r.instrument for r in book if "fore-aft and lateral" in r.instrument})
    if not (lateral and both):
        return []
    marks = ("90", "180", "270", "360")
    agree_l = all(by[n, m].agrees for n in lateral for m in marks if (n, m) in by)
    fails_b = [m for m in marks[1:] if any((n, m) in by and not by[n, m].agrees for n in both)]
    failing = [by[n, m] for n in both for m in fails_b if (n, m) in by and not by[n, m].agrees]
    under = all(r.roll_error_deg * math.copysign(1.0, r.true_bank_deg or 1.0) < 0 for r in failing)
    paper = (
        f"differs after {', '.join(fails_b)} deg"
        + (" (the bank stays under-read)" if failing and under else "")
        if fails_b
        else "shows it too"
    )
    return [
        Bullet(
            " (a climb and an under-read bank after 90 deg, the bank right after 180, over-read after 270, "
            f"cancelling after 360): {'reproduced at every rate' if agree_l else 'not all reproduced'} by an "
            f"instrument with lateral erection only; the paper's, erecting fore and aft as well, {paper}.",
            "The textbooks' pattern",
        )
    ]


def answer_bullets(
    cmp: Comparison | None,
    rows: list[SummaryRow],
    sens: list[SensitivityRow],
    accel: list[AccelerationAnalysis],
    loops: list[ClosedLoopRow],
    vacuum: list[FailureRow],
    book: list[TextbookRow],
) -> list[Bullet]:
    """The answer in brief, for a pilot, an instrument engineer or a historian, from the numbers.

    Parameters
    ----------
    cmp, rows
        The flights against their ramps, and the summary's rows.
    sens
        The sensitivity's rows.
    accel
        The acceleration scenarios' analyses.
    loops, vacuum
        The flights on the instrument beside their twins, and the pump failure beside its twin.
    book
        The texts' pattern against the replays of the full turn.

    Returns
    -------
    list of Bullet
        One per finding the study made.
    """
    out: list[Bullet] = []
    if rows and cmp is not None and cmp.pairs:
        out += [_first_second(rows), _steady(cmp), *_full_turns(cmp), *_setting(sens)]
    elif not accel and not loops and not vacuum:
        return [
            Bullet("No open-loop turn was flown (`horizon study --set paper` or `--set all` flies them).")
        ]
    return out + acceleration_answer(accel) + _closed_loop(loops) + _vacuum(vacuum) + _textbook(book)


def summary_paragraph(cmp: Comparison | None, rows: list[SummaryRow]) -> str:
    """The sentences under the summary table, each checked on the rows.

    Parameters
    ----------
    cmp
        The flights against their ramps (for when their vane ports first open fully).
    rows
        The summary's rows.

    Returns
    -------
    str
        One paragraph; empty without rows.
    """
    if not rows:
        return ""
    e = [r.E_1s_real_rad for r in rows]
    d = [r.E_1s_diff_rel for r in rows if math.isfinite(r.E_1s_diff_rel)]
    bound = eps_alpha_1s_rad()
    opens = first_port_open_s(cmp) if cmp is not None else None
    when = f" (regime IV, from {_span(*opens, '.2f')} s in these flights)" if opens else " (regime IV)"
    holds = [r for r in rows if math.degrees(r.E_1s_real_rad) < VISIBLE_DEG]
    text = (
        f"E at 1 s ranges over {_span(min(e) * 1e3, max(e) * 1e3, '.2f')} mrad "
        f"({_span(math.degrees(min(e)), math.degrees(max(e)), '.3f')} deg) for the realistic roll-ins"
    )
    text += (
        f"; against the matched ramps the difference is {_span(min(d), max(d), '+.0%', ' to ')}. "
        if d
        else ". "
    )
    text += (
        f"Once a vane port is fully open{when} the lateral tilt grows at eps alpha = "
        f"{math.degrees(bound):.2f} deg/s whatever the roll-in, so E at 1 s cannot much exceed eps alpha x "
        f"1 s = {bound * 1e3:.2f} mrad; "
        + (
            "the realistic roll-ins stay under it because their apparent vertical lags the bank. "
            if max(e) < bound
            else f"{sum(x >= bound for x in e)} of the roll-ins reach it. "
        )
    )
    text += (
        f"The paper's conclusion (under {VISIBLE_DEG} deg) holds for every scenario flown"
        if len(holds) == len(rows)
        else f"The paper's conclusion (under {VISIBLE_DEG} deg) holds for {len(holds)} of the {len(rows)} "
        "scenarios"
    )
    return text + "; the error that matters builds in the steady turn (tilt after 180 deg)."
