"""A vacuum-pump failure in cloud: how long the erring horizon takes to read 5 and 10 deg wrong.

The scenario ``vacuum_failure_in_turn_on_instrument.xml`` flies a steady turn on the indicated
attitude (:mod:`horizon_plugin.analysis.closed_loop`), and the pump fails a minute in
(``systems/vacuum/serviceable``). It is flown with the instrument's rotor option: the suction
falls, the erection stops and the rotor runs down. :func:`failure_rows` compares the flight with
its twin whose pump keeps working (:func:`twin_without_failure`). It reports when the indication
is first off by 5 and 10 deg after the failure: the largest of the bank error, the pitch error
and the tilt. It also reports when the rotor is too slow to hold a vertical (``tumbled``), and
the bank and height the pilot flies meanwhile.

The model has no slow-rotor wander: nothing like pendulosity or bearing friction precesses a
dying rotor. Once the erection has stopped, the spin axis holds its direction in inertial space.
A tilt that the turn had built up then stays and turns round with the heading; it neither grows
nor decays. That drift is what topples a real horizon minutes after a failure, and it is left
out here (docs/instrument_options.md).
"""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core import properties as P
from horizon_plugin.core.doc import Table
from horizon_plugin.core.errors import UserInputError

from .series import Series

__all__ = [
    "THRESHOLDS_DEG",
    "FailureRow",
    "failure_grid",
    "failure_markdown",
    "failure_rows",
    "failure_time_s",
    "twin_without_failure",
]

#: The errors whose first times are reported, deg.
THRESHOLDS_DEG = (5.0, 10.0)

_RUN_DT = re.compile(r'<run\b[^>]*\bdt="([0-9.eE+-]+)"')
_FAIL = re.compile(
    r'(<condition logic="AND">\s*simulation/sim-time-sec ge ([0-9.]+)\s*ap/armed eq 1\s*</condition>\s*)'
    rf'<set name="{P.VACUUM_SERVICEABLE.name}" value="0"/>'
)


def failure_time_s(script_text: str) -> float:
    """The time the scenario fails the pump (its ``systems/vacuum/serviceable`` = 0 event), s.

    The event's condition sits half a step before its frame (so that it fires on that frame
    whatever the float sum of the steps): the time is the first frame at or after it, on the
    script's ``<run dt>`` grid from 0 (rounded to 1e-9 s).

    Parameters
    ----------
    script_text
        The script's XML text.
    """
    m = _FAIL.search(script_text)
    if m is None:
        raise UserInputError(f"the script has no timed event setting {P.VACUUM_SERVICEABLE.name} to 0")
    threshold_s = float(m.group(2))
    dt = _RUN_DT.search(script_text)
    if dt is None:
        return threshold_s
    dt_s = float(dt.group(1))
    return round(math.ceil(threshold_s / dt_s - 1e-6) * dt_s, 9)


def twin_without_failure(script: Path, out_dir: Path) -> Path:
    """The scenario with the pump left working (its failure event sets serviceable to 1), in ``out_dir``.

    Parameters
    ----------
    script
        The failure scenario.
    out_dir
        Where to write the twin (same name).

    Returns
    -------
    Path
        The twin.
    """
    text = script.read_text()
    failure_time_s(text)
    out = out_dir / script.name
    out.write_text(_FAIL.sub(rf'\1<set name="{P.VACUUM_SERVICEABLE.name}" value="1"/>', text))
    return out


@dataclass(frozen=True)
class FailureRow:
    """One flight of the failure pair.

    Parameters
    ----------
    scenario, pump
        The scenario, and ``"fails"`` or ``"works"``.
    failure_s
        When the pump fails, s from the run start.
    error_at_failure_deg
        The largest of bank error, pitch error and tilt at the failure, deg.
    first_over_deg
        Per threshold of :data:`THRESHOLDS_DEG`, the time after the failure at which that error
        is first reached, s (NaN if never within the flight; 0 if it already was).
    tumbled_after_s
        Time after the failure at which the instrument first flags ``tumbled`` (NaN if never).
    max_error_deg
        The largest error after the failure, deg.
    true_bank_deg, altitude_change_m
        Mean true bank after the failure, and height at the end minus at the failure.
    """

    scenario: str
    pump: str
    failure_s: float
    error_at_failure_deg: float
    first_over_deg: dict[str, float]
    tumbled_after_s: float
    max_error_deg: float
    true_bank_deg: float
    altitude_change_m: float

    def to_dict(self) -> dict[str, Any]:
        """The row as the study's JSON holds it."""
        return asdict(self)


def _row(s: Series, altitude_m: np.ndarray, failure_s: float, pump: str) -> FailureRow:
    err = np.degrees(np.max(np.abs(np.stack([s.roll_error_rad, s.pitch_error_rad, s.tilt_rad])), axis=0))
    k0 = int(np.searchsorted(s.t_s, failure_s))
    after = slice(k0, None)
    first: dict[str, float] = {}
    for th in THRESHOLDS_DEG:
        hit = np.flatnonzero(err[after] >= th)
        first[f"{th:g}"] = float(s.t_s[k0 + hit[0]] - failure_s) if hit.size else math.nan
    tum = np.flatnonzero(s.tumbled[after])
    return FailureRow(
        scenario=s.name,
        pump=pump,
        failure_s=failure_s,
        error_at_failure_deg=float(err[k0]),
        first_over_deg=first,
        tumbled_after_s=float(s.t_s[k0 + tum[0]] - failure_s) if tum.size else math.nan,
        max_error_deg=float(np.max(err[after])),
        true_bank_deg=float(np.degrees(np.mean(s.roll_rad[after]))),
        altitude_change_m=float(altitude_m[-1] - altitude_m[k0]),
    )


def failure_rows(
    failed: Series,
    altitude_failed_m: np.ndarray,
    working: Series,
    altitude_working_m: np.ndarray,
    failure_s: float,
) -> list[FailureRow]:
    """The flight whose pump fails beside its twin whose pump works.

    Parameters
    ----------
    failed, working
        The two flights.
    altitude_failed_m, altitude_working_m
        Their heights, one per step, m.
    failure_s
        When the pump fails, s from the run start.

    Returns
    -------
    list of FailureRow
        The failure, then the twin.
    """
    return [
        _row(failed, altitude_failed_m, failure_s, "fails"),
        _row(working, altitude_working_m, failure_s, "works"),
    ]


def failure_grid(rows: list[FailureRow]) -> Table:
    """The failure table.

    Parameters
    ----------
    rows
        :func:`failure_rows`' rows.

    Returns
    -------
    Table
        One row per flight of the pair.
    """

    def t(v: float) -> str:
        return "not within the flight" if math.isnan(v) else f"{v:.0f} s"

    head = (
        "pump",
        "error at the failure, deg",
        *(f"error >= {th:g} deg after" for th in THRESHOLDS_DEG),
        "rotor too slow (tumbled) after",
        "largest error, deg",
        "bank flown, deg",
        "height change, m",
    )
    cells = []
    for r in rows:
        row = (
            r.pump,
            f"{r.error_at_failure_deg:.1f}",
            *(t(r.first_over_deg[f"{th:g}"]) for th in THRESHOLDS_DEG),
            t(r.tumbled_after_s),
            f"{r.max_error_deg:.1f}",
            f"{r.true_bank_deg:.1f}",
            f"{r.altitude_change_m:+.0f}",
        )
        cells.append(row)
    return Table(head, tuple(cells))


def failure_markdown(rows: list[FailureRow]) -> str:
    """The failure table in markdown (:func:`failure_grid`).

    Parameters
    ----------
    rows
        :func:`failure_rows`' rows.

    Returns
    -------
    str
        Markdown.
    """
    return failure_grid(rows).markdown()
