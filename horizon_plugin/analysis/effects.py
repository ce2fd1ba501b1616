"""How much each of the instrument's options changes a flight: replays of its log.

Each flight's log is replayed (its recorded inputs, no flying again) with the paper's idealised
instrument (a point at the CG, its frame turning with the heading rate) and with each option on
alone; :class:`OptionRow` carries E at 1 s, the tilt after 180 deg of heading change and the
roll error at the roll-out, the study's table of which effects matter (``report.options_markdown``).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from horizon_plugin.core.doc import Block, Bullet, Bullets, Paragraph, Table
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.instrument.mounting import A5M4_EYEPOINT_M, A5M4_PANEL_M
from horizon_plugin.log import iter_fdm_samples, read_log

from .metrics import ANALYSIS_TOPICS, Series, rollout_index, run_metrics, series
from .replay import output_columns, replay_rows

__all__ = [
    "FLIGHT_LATITUDE_RAD",
    "OPTION_SETS",
    "PAPER_INSTRUMENT",
    "OptionRow",
    "option_effects",
    "option_effects_of",
    "option_sets",
    "options_blocks",
]

#: The shipped scenarios' latitude (``init_300kmh_2000m.xml``: 35.68 deg N, Tokyo).
FLIGHT_LATITUDE_RAD = math.radians(35.68)
#: The name of the reference set: the paper's idealised instrument (every option off).
PAPER_INSTRUMENT = "paper's instrument (at the CG, heading rate only)"
#: The option sets of the study's table, each option alone, the reference first.
OPTION_SETS: dict[str, HorizonParams] = {
    PAPER_INSTRUMENT: HorizonParams(),
    "location: the A5M4's panel (estimate)": HorizonParams(position_m=A5M4_PANEL_M),
    "location: the A5M4's EYEPOINT": HorizonParams(position_m=A5M4_EYEPOINT_M),
    "inertial rotation (Earth + transport rate, 35.68 N)": HorizonParams(
        inertial_rotation=True, latitude_rad=FLIGHT_LATITUDE_RAD
    ),
    "rotor still spinning up (80 % of full speed at the start)": HorizonParams(
        rotor_model=True, initial_rotor_speed_frac=0.8
    ),
}


@functools.cache
def option_sets() -> dict[str, HorizonParams]:
    """:data:`OPTION_SETS` and the compensating tilt the model finds best for the 25 deg turn.

    The tilt is :func:`~horizon_plugin.analysis.compensation.optimal_tilt` for the paper's 25 deg turn at
    300 km/h (a minute of turn, to 1e-3 deg), computed once a process.

    Returns
    -------
    dict
        Option sets by name, the reference first.
    """
    from .compensation import (
        optimal_tilt,  # numba's import only when the table is made
    )

    best = optimal_tilt(turn_s=60.0, grid=21, rounds=4).optimal_tilt_rad
    name = f"compensating tilt {math.degrees(best):.2f} deg (the model's best for 25 deg at 300 km/h)"
    return {**OPTION_SETS, name: HorizonParams(compensating_tilt_rad=best)}


@dataclass(frozen=True)
class OptionRow:
    """One flight replayed with one option set.

    Parameters
    ----------
    scenario
        The flight's name.
    option
        The option set's name (a key of :data:`OPTION_SETS`).
    E_1s_rad
        Tilt one second after the roll-in start, rad.
    tilt_180_rad
        Tilt after 180 deg of heading change, rad (NaN if the flight turned less).
    rollout_roll_error_deg
        Roll error at the roll-out, deg (NaN without a roll-out).
    """

    scenario: str
    option: str
    E_1s_rad: float
    tilt_180_rad: float
    rollout_roll_error_deg: float

    def to_dict(self) -> dict[str, Any]:
        """The row as the study's CSV and JSON hold it."""
        return asdict(self)


def option_effects(logs: Iterable[Path], sets: dict[str, HorizonParams] | None = None) -> list[OptionRow]:
    """Replay each flight with each option set: E at 1 s, tilt after 180 deg, roll error at roll-out.

    Parameters
    ----------
    logs
        The flights' logs.
    sets
        Option sets by name (default :func:`option_sets`).

    Returns
    -------
    list of OptionRow
        One row per flight and set, in that order.
    """
    rows = []
    for path in logs:
        log = read_log(path, topics=ANALYSIS_TOPICS)
        rows += option_effects_of(series(log), list(iter_fdm_samples(log)), sets)
    return rows


def option_effects_of(
    base: Series, samples: Sequence[FdmSample], sets: dict[str, HorizonParams] | None = None
) -> list[OptionRow]:
    """One flight (in memory: its series and its instrument inputs) replayed with each option set.

    Parameters
    ----------
    base
        The flight as flown.
    samples
        Its instrument inputs, one per step.
    sets
        Option sets by name (default :func:`option_sets`).

    Returns
    -------
    list of OptionRow
        One row per set, in that order.
    """
    sets = sets if sets is not None else option_sets()
    rows = []
    logged = HorizonParams.from_dict(base.run["instrument"])
    for name, params in sets.items():
        s = base
        if params != logged:
            out = output_columns(replay_rows(samples, params, dt_s=base.dt_s))
            cols = {
                f: out[f]
                for f in ("tilt_rad", "tilt_x_rad", "tilt_y_rad", "roll_error_rad", "pitch_error_rad")
            }
            s = replace(base, regime=out["regime"], **cols)
        m = run_metrics(s)
        k = rollout_index(s)
        rows.append(
            OptionRow(
                scenario=base.name,
                option=name,
                E_1s_rad=m.E_1s_rad,
                tilt_180_rad=m.tilt_after_turn_rad.get("180", math.nan),
                rollout_roll_error_deg=math.degrees(float(s.roll_error_rad[k]))
                if k is not None
                else math.nan,
            )
        )
    return rows


def _rel(new: float, ref: float) -> str:
    return "-" if math.isnan(new) or math.isnan(ref) or ref == 0 else f"{new / ref - 1.0:+.1%}"


def options_blocks(rows: list[OptionRow]) -> list[Block]:
    """The options' table: each option beside the paper's idealised instrument.

    Parameters
    ----------
    rows
        Replays of each flight with each option set, the paper's set among them.

    Returns
    -------
    list of Block
        A paragraph, a bullet per option (computed from the rows) and the table.
    """
    ref = {r.scenario: r for r in rows if r.option == PAPER_INSTRUMENT}
    names = list(dict.fromkeys(r.option for r in rows if r.option != PAPER_INSTRUMENT))
    intro = (
        "Each 25 deg flight's log replayed with one option of the instrument on "
        "(docs/instrument_options.md), beside the paper's idealised instrument (a point at the CG whose "
        "frame turns with the heading rate)."
    )
    bullets = []
    for name in names:
        pairs = [(r, ref[r.scenario]) for r in rows if r.option == name and r.scenario in ref]
        if not pairs:
            continue
        de = [r.E_1s_rad / b.E_1s_rad - 1.0 for r, b in pairs if b.E_1s_rad]
        dt = [math.degrees(r.tilt_180_rad - b.tilt_180_rad) for r, b in pairs]
        dt = [v for v in dt if not math.isnan(v)]
        dr = [r.rollout_roll_error_deg - b.rollout_roll_error_deg for r, b in pairs]
        dr = [v for v in dr if not math.isnan(v)]
        text = f"{name}: E at 1 s {min(de):+.1%} to {max(de):+.1%}"
        if dt:
            text += f"; tilt after 180 deg {min(dt):+.3f} to {max(dt):+.3f} deg"
        if dr:
            text += f"; roll error at the roll-out {min(dr):+.3f} to {max(dr):+.3f} deg"
        bullets.append(Bullet(text + "."))
    head = (
        "scenario",
        "instrument",
        "E at 1 s (mrad)",
        "vs paper's",
        "tilt after 180 deg (deg)",
        "vs paper's",
        "roll error at roll-out (deg)",
        "vs paper's (deg)",
    )
    out = []
    for r in rows:
        b = ref.get(r.scenario, r)
        t180 = "-" if math.isnan(r.tilt_180_rad) else f"{math.degrees(r.tilt_180_rad):.3f}"
        d180 = (
            "-"
            if math.isnan(r.tilt_180_rad) or r is b
            else f"{math.degrees(r.tilt_180_rad - b.tilt_180_rad):+.3f} deg"
        )
        ro = "-" if math.isnan(r.rollout_roll_error_deg) else f"{r.rollout_roll_error_deg:.3f}"
        dro = (
            "-"
            if math.isnan(r.rollout_roll_error_deg) or r is b
            else f"{r.rollout_roll_error_deg - b.rollout_roll_error_deg:+.3f}"
        )
        rel = "-" if r is b else _rel(r.E_1s_rad, b.E_1s_rad)
        out.append((r.scenario, r.option, f"{r.E_1s_rad * 1e3:.3f}", rel, t180, d180, ro, dro))
    return [Paragraph(intro), Bullets(tuple(bullets)), Table(head, tuple(out))]
