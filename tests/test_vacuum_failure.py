"""A vacuum failure in cloud: the pump fails in a turn flown on the horizon.

Flown by JSBSim with the rotor option. The working twin differs only in that event. The rotor
flags the gyro as unable to hold a vertical when the analytic run-down says it should
(test_vacuum: ``tau_d ln(2 tau_d / (tau_d - tau_s))`` = 208.45 s after the failure, to two
steps). The failed horizon keeps the turn's tilt and does not erect it away. Its error therefore
differs from the working twin's. The model has no slow-rotor wander (see
horizon_plugin.analysis.vacuum_failure), so the error stays near the tilt the turn had built when the
pump failed, within the 0.1 deg the Earth-rate option would add.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import SCRIPTS

from horizon_plugin.analysis.vacuum_failure import (
    failure_markdown,
    failure_rows,
    failure_time_s,
    twin_without_failure,
)
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.study.tasks import fly_series

SCRIPT = SCRIPTS / "vacuum_failure_in_turn_on_instrument.xml"


def _fly(path):
    _res, s, alt = fly_series(path, params=HorizonParams(rotor_model=True))
    return s, alt


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    fail_s = failure_time_s(SCRIPT.read_text())
    twin = twin_without_failure(SCRIPT, tmp_path_factory.mktemp("works"))
    a, alt_a = _fly(SCRIPT)
    b, alt_b = _fly(twin)
    return fail_s, a, b, failure_rows(a, alt_a, b, alt_b, fail_s)


def test_the_rotor_runs_down_on_time_and_the_working_twin_never_does(rows):
    fail_s, a, _b, (failed, works) = rows
    assert fail_s == 60.0
    dt = a.dt_s
    assert failed.tumbled_after_s == pytest.approx(300.0 * math.log(2 * 300.0 / 299.5), abs=2 * dt)
    assert math.isnan(works.tumbled_after_s)


def test_the_failed_horizon_holds_the_turns_tilt(rows):
    fail_s, a, b, (failed, works) = rows
    k = int(np.searchsorted(a.t_s, fail_s + 5.0))
    tilt_a = np.degrees(a.tilt_rad[k:])
    # no erection after the failure: the tilt is held (rotating with the heading), to 0.05 deg
    assert np.ptp(tilt_a) < 0.05
    # and it is not the working twin's: that one keeps erecting toward the turn's own balance
    assert float(np.max(np.abs(tilt_a - np.degrees(b.tilt_rad[k : k + tilt_a.size])))) > 0.1
    assert failed.first_over_deg["5"] >= 0.0 and math.isnan(failed.first_over_deg["10"])
    text = failure_markdown([failed, works])
    assert "not within the flight" in text and "| fails |" in text and "| works |" in text
