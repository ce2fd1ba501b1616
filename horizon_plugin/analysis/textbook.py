"""The textbooks' turn-error pattern beside the model's: a 360 deg turn replayed with their calibration.

Flying manuals describe the air-driven horizon's turn error as a pattern. After 90 deg of turn
the horizon shows a climb and an under-read bank. After 180 deg the bank reads about right and
the climb is largest. After 270 deg the bank over-reads. After 360 deg the errors nearly cancel.
The tilts are "of the order of 2 deg", with erection rates of 5-8 deg a minute.

The paper's instrument has a 15 deg a minute erection and erects both fore-aft and laterally.
:func:`textbook_pattern` replays one flown 360 deg turn (its recorded inputs: the same flight)
with the paper's calibration and with the texts' 5 and 8 deg a minute, each with both erections
and with lateral erection only. It checks each statement at 90, 180 and 270 deg of heading change
and at the roll-out. Every row says *agrees* or *differs*, with the reason computed from the
replay.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from horizon_plugin.core.doc import Block, Paragraph, Table, blocks_markdown
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.params import HorizonParams

from .metrics import Series, index_after_heading, rollout_index
from .replay import output_columns, replay_rows

__all__ = [
    "CLAIMS",
    "SIGNIFICANT_DEG",
    "TEXTBOOK_SETS",
    "TextbookRow",
    "textbook_blocks",
    "textbook_markdown",
    "textbook_pattern",
]

#: An error smaller than this (deg) reads as "about right" / "nearly cancel"; larger is a
#: definite climb, under- or over-read (half a degree: what a pilot can read off the horizon bar).
SIGNIFICANT_DEG = 0.5
#: "Of the order of 2 deg": the largest tilt within a factor of two of it.
ORDER_OF_DEG = (1.0, 4.0)

#: The statements checked, by mark.
CLAIMS = {
    "90": "after 90 deg of turn: a climb and an under-read bank",
    "180": "after 180 deg: the bank about right and the largest climb",
    "270": "after 270 deg: an over-read bank",
    "360": "after 360 deg (the roll-out): the errors nearly cancel",
    "size": 'tilts "of the order of 2 deg"',
}


def _sets() -> dict[str, HorizonParams]:
    out: dict[str, HorizonParams] = {}
    for label, minutes in (("15 deg/min (the paper)", 2.0), ("5 deg/min", 6.0), ("8 deg/min", 30.0 / 8.0)):
        p = HorizonParams.from_erection(minutes)
        out[f"{label}, fore-aft and lateral erection"] = p
        out[f"{label}, lateral erection only"] = replace(p, fore_aft_erection=False)
    return out


#: The instruments replayed: the paper's and the texts' erection rates, with both erections and lateral only.
TEXTBOOK_SETS: dict[str, HorizonParams] = _sets()


@dataclass(frozen=True)
class TextbookRow:
    """One statement of the texts against one replay.

    Parameters
    ----------
    instrument
        The replayed instrument's name (a key of :data:`TEXTBOOK_SETS`).
    mark
        ``"90"``, ``"180"``, ``"270"``, ``"360"`` (the roll-out) or ``"size"``.
    claim
        The texts' statement (:data:`CLAIMS`).
    tau_s
        Time from the roll-in start, s (NaN for ``size``).
    heading_change_deg, true_bank_deg
        The heading change and the true bank there, deg.
    roll_error_deg, pitch_error_deg
        Indicated minus true bank and pitch there, deg (``size``: NaN).
    max_tilt_deg
        The largest tilt of the whole turn, deg.
    agrees
        Whether the replay shows what the statement says.
    reason
        Why, from the numbers.
    """

    instrument: str
    mark: str
    claim: str
    tau_s: float
    heading_change_deg: float
    true_bank_deg: float
    roll_error_deg: float
    pitch_error_deg: float
    max_tilt_deg: float
    agrees: bool
    reason: str

    def to_dict(self) -> dict[str, Any]:
        """The row as the study's CSV and JSON hold it."""
        return asdict(self)


def _judge(
    mark: str, roll_err: float, pitch_err: float, bank_sign: float, pitches: dict[str, float], fore_aft: bool
) -> tuple[bool, str]:
    """Whether a mark's statement holds, and the reason (angles in deg)."""
    s = SIGNIFICANT_DEG
    read = roll_err * bank_sign  # < 0: under-read, > 0: over-read
    why_fa = (
        "the fore-aft vanes erect away the tilt the turn carries fore and aft, so it stays inside the turn"
    )
    if mark == "90":
        ok = pitch_err > s and read < -s
        what = (
            f"climb {pitch_err:+.2f} deg, bank {'under' if read < 0 else 'over'}-read by {abs(read):.2f} deg"
        )
        return (
            ok,
            what if ok else f"{what}: {'no definite climb' if pitch_err <= s else 'bank not under-read'}",
        )
    if mark == "180":
        largest = max(pitches, key=lambda k: pitches[k])
        ok = abs(read) <= s and largest == "180"
        what = f"bank error {roll_err:+.2f} deg, climb {pitch_err:+.2f} deg (largest at {largest} deg)"
        if ok:
            return ok, what
        if abs(read) > s and fore_aft:
            return ok, f"{what}: the bank is still {'under' if read < 0 else 'over'}-read; {why_fa}"
        return ok, f"{what}: the climb peaks at {largest} deg"
    if mark == "270":
        ok = read > s
        what = (
            f"bank {'over' if read > 0 else 'under'}-read by {abs(read):.2f} deg, climb {pitch_err:+.2f} deg"
        )
        if ok or not fore_aft:
            return ok, what
        return ok, f"{what}: {why_fa}"
    ok = abs(roll_err) <= s and abs(pitch_err) <= s
    what = f"bank error {roll_err:+.2f} deg, pitch error {pitch_err:+.2f} deg at the roll-out"
    if ok:
        return ok, what
    why = why_fa if fore_aft else "the tilt has not come round to its start"
    return ok, f"{what}: {why}"


def textbook_pattern(
    base: Series, samples: Sequence[FdmSample], sets: dict[str, HorizonParams] | None = None
) -> list[TextbookRow]:
    """Replay a flown turn of 270 deg or more with each instrument and check the texts' statements.

    Parameters
    ----------
    base
        The flight as flown (its heading change, bank and timing).
    samples
        Its instrument inputs, one per step.
    sets
        Instruments by name (default :data:`TEXTBOOK_SETS`).

    Returns
    -------
    list of TextbookRow
        Per instrument: the 90, 180, 270 deg marks, the roll-out (``"360"``) and the size.

    Raises
    ------
    ValueError
        The flight turns less than 270 deg or has no roll-out.
    """
    marks = {m: index_after_heading(base, float(m)) for m in ("90", "180", "270")}
    marks["360"] = rollout_index(base)
    missing = [m for m, k in marks.items() if k is None]
    if missing:
        raise ValueError(f"{base.name}: the flight never reaches {missing[0]} deg of turn (or rolls out)")
    rows = []
    for name, params in (sets if sets is not None else TEXTBOOK_SETS).items():
        out = output_columns(replay_rows(samples, params, dt_s=base.dt_s))
        roll = np.degrees(out["roll_error_rad"])
        pitch = np.degrees(out["pitch_error_rad"])
        top = float(np.degrees(np.max(out["tilt_rad"])))
        pitches = {m: float(pitch[k]) for m, k in marks.items()}  # type: ignore[index]
        for m, k in marks.items():
            assert k is not None
            bank = math.degrees(base.roll_rad[k])
            sign = 1.0 if np.sum(base.roll_rad[marks["90"] : marks["270"]]) >= 0 else -1.0  # type: ignore[misc]
            ok, why = _judge(m, float(roll[k]), float(pitch[k]), sign, pitches, params.fore_aft_erection)
            rows.append(
                TextbookRow(
                    name,
                    m,
                    CLAIMS[m],
                    float(base.tau_s[k]),
                    abs(math.degrees(base.heading_change_rad[k])),
                    bank,
                    float(roll[k]),
                    float(pitch[k]),
                    top,
                    ok,
                    why,
                )
            )
        lo, hi = ORDER_OF_DEG
        ok = lo <= top <= hi
        # the saturated erection rate eps alpha, deg/min (the paper's 1/12 s^-1 and 3 deg: 15 deg/min)
        rate = 60.0 * params.eps_per_s * math.degrees(params.alpha_rad)
        why = f"largest tilt {top:.2f} deg with an erection of {rate:.0f} deg/min" + (
            "" if ok else f": {top / 2.0:.1f} times 2 deg"
        )
        rows.append(
            TextbookRow(
                name, "size", CLAIMS["size"], math.nan, math.nan, math.nan, math.nan, math.nan, top, ok, why
            )
        )
    return rows


def textbook_blocks(rows: Sequence[TextbookRow]) -> list[Block]:
    """The side-by-side table: one row per instrument and statement.

    Parameters
    ----------
    rows
        :func:`textbook_pattern`'s rows.

    Returns
    -------
    list of Block
        A paragraph on what the table shows, and the table.
    """
    intro = (
        "The 360 deg turn's recorded inputs replayed with the paper's and the texts' erection rates, "
        "each with fore-aft and lateral erection and with lateral erection only; "
        f"an error under {SIGNIFICANT_DEG} deg counts as none (bank error = indicated minus true, "
        "signed; a right turn under-reads with a negative error)."
    )
    cells = []
    for r in rows:
        num = ("", "") if r.mark == "size" else (f"{r.roll_error_deg:+.2f}", f"{r.pitch_error_deg:+.2f}")
        cells.append((r.instrument, r.claim, *num, "agrees" if r.agrees else "differs", r.reason))
    head = ("instrument", "the texts say", "bank error (deg)", "pitch error (deg)", "", "why")
    return [Paragraph(intro), Table(head, tuple(cells))]


def textbook_markdown(rows: Sequence[TextbookRow]) -> str:
    """The side-by-side table in markdown (:func:`textbook_blocks`).

    Parameters
    ----------
    rows
        :func:`textbook_pattern`'s rows.

    Returns
    -------
    str
        Markdown: a line on what the table shows, and the table.
    """
    return blocks_markdown(textbook_blocks(rows))
