"""The study's sensitivity table: each flight replayed with each instrument parameter set, not flown again."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.log import iter_fdm_samples, read_log

from .compare import SensitivityRow
from .metrics import ANALYSIS_TOPICS, Series, run_metrics, series

__all__ = ["PARAM_SETS", "sensitivity", "sensitivity_of"]


#: Instrument parameter sets of the sensitivity study (the paper's calibration in the middle).
PARAM_SETS: dict[str, HorizonParams] = {
    "30 deg in 1 min, alpha 3": HorizonParams.from_erection(1.0, 3.0),
    "30 deg in 2 min, alpha 3 (paper)": HorizonParams.from_erection(2.0, 3.0),
    "30 deg in 4 min, alpha 3": HorizonParams.from_erection(4.0, 3.0),
    "30 deg in 2 min, alpha 2": HorizonParams.from_erection(2.0, 2.0),
    "30 deg in 2 min, alpha 5": HorizonParams.from_erection(2.0, 5.0),
}


def sensitivity(logs: Iterable[Path], sets: dict[str, HorizonParams] = PARAM_SETS) -> list[SensitivityRow]:
    """Replay each flight with each parameter set (no flying again): E at 1 s, tilt after 180 deg, max tilt.

    Parameters
    ----------
    logs
        The flights' logs.
    sets
        Instrument parameter sets by name.

    Returns
    -------
    list of SensitivityRow
        One row per flight and set.
    """
    rows = []
    for path in logs:
        log = read_log(path, topics=ANALYSIS_TOPICS)
        rows += sensitivity_of(series(log), list(iter_fdm_samples(log)), sets)
    return rows


def sensitivity_of(
    base: Series, samples: Sequence[FdmSample], sets: dict[str, HorizonParams] = PARAM_SETS
) -> list[SensitivityRow]:
    """One flight (in memory: its series and the samples the instrument consumed) replayed with each set.

    The sets run together on the compiled batch replay (:func:`horizon_plugin.instrument.batch.replay_batch`,
    equal to the scalar instrument to 1e-12 rad, tested); the numbers are those
    :func:`~horizon_plugin.analysis.metrics.run_metrics` takes from a run (E at 1 s, the tilt after 180 deg
    of turn, the largest tilt, the peak roll and pitch errors).

    Parameters
    ----------
    base
        The flight as flown.
    samples
        Its instrument inputs, one per step.
    sets
        Instrument parameter sets by name.

    Returns
    -------
    list of SensitivityRow
        One row per set.
    """
    from horizon_plugin.instrument.batch import prepare, replay_batch

    from .metrics import index_after_heading, value_at

    rows = []
    logged = HorizonParams.from_dict(base.run["instrument"])
    replayed = [(name, p) for name, p in sets.items() if p != logged]
    by_fmin: dict[float, list[tuple[str, HorizonParams]]] = {}
    for name, p in replayed:  # the batch replay takes sets that share the free-fall threshold
        by_fmin.setdefault(p.min_specific_force_m_s2, []).append((name, p))
    columns: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    for fmin, group in by_fmin.items():
        res = replay_batch(prepare(samples, base.dt_s, fmin), [p for _n, p in group], record=True)
        assert res.tilt_rad is not None and res.indicated_roll_rad is not None
        assert res.indicated_pitch_rad is not None
        for j, (name, _p) in enumerate(group):
            # the instrument's own error arithmetic: indicated - true, the roll wrapped into [-pi, pi)
            roll_err = res.indicated_roll_rad[:, j] - base.roll_rad
            out = ~((roll_err >= -math.pi) & (roll_err < math.pi))
            roll_err[out] = (roll_err[out] + math.pi) % (2.0 * math.pi) - math.pi
            columns[name] = (res.tilt_rad[:, j], roll_err, res.indicated_pitch_rad[:, j] - base.pitch_rad)
    k180 = index_after_heading(base, 180.0)
    for name, params in sets.items():
        if params == logged:  # the logged run itself: no need to replay it
            rows.append(_sens_row(base.name, name, params, run_metrics(base)))
            continue
        tilt, roll_err, pitch_err = columns[name]
        kr, kp = int(np.argmax(np.abs(roll_err))), int(np.argmax(np.abs(pitch_err)))
        rows.append(
            SensitivityRow(
                scenario=base.name,
                param_set=name,
                eps_per_s=params.eps_per_s,
                alpha_deg=math.degrees(params.alpha_rad),
                E_1s_rad=value_at(base, tilt, 1.0),
                tilt_180_rad=float(tilt[k180]) if k180 is not None else math.nan,
                max_tilt_rad=float(np.max(tilt)),
                peak_roll_error_deg=math.degrees(float(roll_err[kr])),
                peak_pitch_error_deg=math.degrees(float(pitch_err[kp])),
            )
        )
    return rows


def _sens_row(scenario: str, name: str, params: HorizonParams, m: Any) -> SensitivityRow:
    return SensitivityRow(
        scenario=scenario,
        param_set=name,
        eps_per_s=params.eps_per_s,
        alpha_deg=math.degrees(params.alpha_rad),
        E_1s_rad=m.E_1s_rad,
        tilt_180_rad=m.tilt_after_turn_rad.get("180", math.nan),
        max_tilt_rad=m.max_tilt_rad,
        peak_roll_error_deg=m.peak_roll_error_deg,
        peak_pitch_error_deg=m.peak_pitch_error_deg,
    )
