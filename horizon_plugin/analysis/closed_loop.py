"""Flying by the erring horizon: a scenario flown on the indicated attitude beside its true-attitude twin.

A pilot in cloud holds the bank and pitch that the gyro horizon shows. The project's autopilot
does the same with ``ap/on-instrument`` = 1: its bank and pitch holds read the instrument's
published ``indicated-roll-rad`` and ``indicated-pitch-rad`` instead of the true attitude
(``aircraft/a5m4/Systems/horizon_autopilot.xml``). The instrument's error then feeds back into
the flight.

:func:`twin_script` writes the same scenario with the loop on the true attitude.
:func:`closed_loop_rows` compares the two flights. It reports the bank and pitch actually flown
in the steady turn, and the altitude gained or lost at the roll-out and a minute after it. It
also reports the heading error at the roll-out and a minute after it, against the heading the
twin settles on, and the bank flown while the horizon shows wings level.
"""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core import properties as P
from horizon_plugin.core.doc import Block, Bullet, Bullets, Table, blocks_markdown
from horizon_plugin.core.errors import UserInputError

from .series import Series

__all__ = [
    "AFTER_ROLLOUT_S",
    "ClosedLoopRow",
    "closed_loop_blocks",
    "closed_loop_markdown",
    "closed_loop_rows",
    "flies_on_instrument",
    "twin_script",
]

#: How long after the roll-out the "level" flight is measured, s.
AFTER_ROLLOUT_S = 60.0
#: The bank (deg) under which the flown loop's *own* bank counts as rolled out.
ROLLED_OUT_DEG = 1.0

_ON = re.compile(rf'<set\s+name="{P.AP_ON_INSTRUMENT.name}"\s+value="1"\s*/>')


def flies_on_instrument(script_text: str) -> bool:
    """Whether a scenario script flies on the indicated attitude (sets ``ap/on-instrument`` to 1).

    Parameters
    ----------
    script_text
        The script's XML text.
    """
    return _ON.search(script_text) is not None


def twin_script(script: Path, out_dir: Path) -> Path:
    """The scenario with its loop on the true attitude (``ap/on-instrument`` 0), written to ``out_dir``.

    Parameters
    ----------
    script
        A scenario that flies on the instrument.
    out_dir
        Where to write the twin (same file name); its initialization file is found in the
        aircraft's folder.

    Returns
    -------
    Path
        The twin.
    """
    text = script.read_text()
    if not flies_on_instrument(text):
        raise UserInputError(
            f"{script}: does not set {P.AP_ON_INSTRUMENT.name} to 1 (not flown on the instrument)"
        )
    out = out_dir / script.name
    out.write_text(_ON.sub(f'<set name="{P.AP_ON_INSTRUMENT.name}" value="0"/>', text))
    return out


@dataclass(frozen=True)
class ClosedLoopRow:
    """One flight of a closed-loop pair.

    Parameters
    ----------
    scenario
        The scenario's name.
    flown_on
        ``"indicated attitude"`` or ``"true attitude"``.
    true_bank_deg, indicated_bank_deg, true_pitch_deg, indicated_pitch_deg
        Means over the steady turn (15 s after the roll-in start to 5 s before the roll-out), deg.
    rollout_tau_s
        The roll-out (the loop's held bank back under 1 deg), s from the roll-in start.
    altitude_change_rollout_m, altitude_change_after_m
        Height gained (+) or lost since the roll-in start, at the roll-out and
        :data:`AFTER_ROLLOUT_S` after it, m.
    heading_error_rollout_deg, heading_error_after_deg
        Heading change at the roll-out and :data:`AFTER_ROLLOUT_S` after it, minus the heading
        change the true-attitude twin settles on (its own :data:`AFTER_ROLLOUT_S` after its
        roll-out: the scenario's intended heading as flown), deg.
    true_bank_after_deg
        The true bank :data:`AFTER_ROLLOUT_S` after the roll-out, deg.
    """

    scenario: str
    flown_on: str
    true_bank_deg: float
    indicated_bank_deg: float
    true_pitch_deg: float
    indicated_pitch_deg: float
    rollout_tau_s: float
    altitude_change_rollout_m: float
    altitude_change_after_m: float
    heading_error_rollout_deg: float
    heading_error_after_deg: float
    true_bank_after_deg: float

    def to_dict(self) -> dict[str, Any]:
        """The row as the study's CSV and JSON hold it."""
        return asdict(self)


def _rollout(s: Series, held: np.ndarray) -> int:
    """The first step, 15 s into the turn, where the loop's held bank is back under 1 deg."""
    k = np.flatnonzero((s.tau_s > 15.0) & (np.abs(np.degrees(held)) < ROLLED_OUT_DEG))
    if not k.size:
        raise UserInputError(
            f"{s.name}: the flight never rolls out (its held bank never returns under 1 deg)"
        )
    return int(k[0])


def closed_loop_rows(
    on_instrument: Series, altitude_on_m: np.ndarray, on_true: Series, altitude_true_m: np.ndarray
) -> list[ClosedLoopRow]:
    """The flight on the indicated attitude against its twin on the true attitude.

    Parameters
    ----------
    on_instrument, on_true
        The two flights (the same scenario, same steps).
    altitude_on_m, altitude_true_m
        Their heights, m, one per step.

    Returns
    -------
    list of ClosedLoopRow
        The flight on the instrument, then the twin.
    """
    rows = []
    for s, alt, held_ind, label in (
        (on_instrument, altitude_on_m, True, "indicated attitude"),
        (on_true, altitude_true_m, False, "true attitude"),
    ):
        ind_roll = s.roll_rad + s.roll_error_rad
        ind_pitch = s.pitch_rad + s.pitch_error_rad
        held = ind_roll if held_ind else s.roll_rad
        ko = _rollout(s, held)
        ka = ko + int(round(AFTER_ROLLOUT_S / s.dt_s))
        if ka >= len(s.t_s):
            raise UserInputError(
                f"{s.name}: the flight ends {s.t_s[-1] - s.t_s[ko]:.1f} s after its roll-out, "
                f"expected at least {AFTER_ROLLOUT_S:.0f} s of level flight to measure"
            )
        k0 = int(np.searchsorted(s.t_s, s.roll_in_start_s))
        turn = (s.tau_s > 15.0) & (s.t_s < s.t_s[ko] - 5.0)
        rows.append((s, alt, label, ko, ka, k0, turn, ind_roll, ind_pitch))
    # the heading the twin settles on after its roll-out: the scenario's intended heading, as flown
    target_deg = float(np.degrees(on_true.heading_change_rad[rows[1][4]]))
    out = []
    for s, alt, label, ko, ka, k0, turn, ind_roll, ind_pitch in rows:
        hdg = np.degrees(s.heading_change_rad)
        out.append(
            ClosedLoopRow(
                scenario=on_instrument.name,
                flown_on=label,
                true_bank_deg=float(np.degrees(np.mean(s.roll_rad[turn]))),
                indicated_bank_deg=float(np.degrees(np.mean(ind_roll[turn]))),
                true_pitch_deg=float(np.degrees(np.mean(s.pitch_rad[turn]))),
                indicated_pitch_deg=float(np.degrees(np.mean(ind_pitch[turn]))),
                rollout_tau_s=float(s.tau_s[ko]),
                altitude_change_rollout_m=float(alt[ko] - alt[k0]),
                altitude_change_after_m=float(alt[ka] - alt[k0]),
                heading_error_rollout_deg=float(hdg[ko] - target_deg),
                heading_error_after_deg=float(hdg[ka] - target_deg),
                true_bank_after_deg=float(math.degrees(s.roll_rad[ka])),
            )
        )
    return out


def closed_loop_blocks(rows: list[ClosedLoopRow]) -> list[Block]:
    """The closed-loop table, each flight on instrument beside its twin.

    Parameters
    ----------
    rows
        :func:`closed_loop_rows`' rows, pairs in order.

    Returns
    -------
    list of Block
        The table and a bullet per pair computed from it.
    """
    head = (
        "scenario",
        "flown on",
        "bank flown (shown), deg",
        "pitch flown (shown), deg",
        "height at roll-out, m",
        f"height {AFTER_ROLLOUT_S:.0f} s later, m",
        f"heading error at roll-out / {AFTER_ROLLOUT_S:.0f} s later, deg",
        "bank flown while 'level', deg",
    )
    cells = []
    for r in rows:
        row = (
            r.scenario,
            r.flown_on,
            f"{r.true_bank_deg:.1f} ({r.indicated_bank_deg:.1f})",
            f"{r.true_pitch_deg:+.1f} ({r.indicated_pitch_deg:+.1f})",
            f"{r.altitude_change_rollout_m:+.0f}",
            f"{r.altitude_change_after_m:+.0f}",
            f"{r.heading_error_rollout_deg:+.1f} / {r.heading_error_after_deg:+.1f}",
            f"{r.true_bank_after_deg:+.2f}",
        )
        cells.append(row)
    bullets = [
        Bullet(
            f"{on.scenario}: flown on the horizon the turn is banked "
            f"{on.true_bank_deg - tw.true_bank_deg:+.1f} deg more and pitched "
            f"{on.true_pitch_deg - tw.true_pitch_deg:+.1f} deg; it has "
            f"{'lost' if on.altitude_change_rollout_m < tw.altitude_change_rollout_m else 'gained'} "
            f"{abs(on.altitude_change_rollout_m - tw.altitude_change_rollout_m):.0f} m against the "
            f"true-attitude flight at the roll-out and flies on banked {on.true_bank_after_deg:+.1f} deg "
            f"with the wings shown level, {on.heading_error_after_deg:+.0f} deg off the intended heading a "
            "minute later."
        )
        for on, tw in zip(rows[::2], rows[1::2])
    ]
    return [Table(head, tuple(cells)), Bullets(tuple(bullets))]


def closed_loop_markdown(rows: list[ClosedLoopRow]) -> str:
    """The closed-loop table in markdown (:func:`closed_loop_blocks`).

    Parameters
    ----------
    rows
        :func:`closed_loop_rows`' rows, pairs in order.

    Returns
    -------
    str
        Markdown: the table and a sentence per pair computed from it.
    """
    return blocks_markdown(closed_loop_blocks(rows))
