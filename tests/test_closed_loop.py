"""Flying by the horizon in cloud: the autopilot on the indicated attitude.

Each on-instrument scenario is flown twice by JSBSim, on the indication and (its twin) on the
true attitude. The checks are the closed loop's own consistency, with margins far outside the
runs' noise:
- the loop holds the *indicated* bank at the commanded 25 deg (to 0.1 deg);
- so the true bank is the command minus the roll error, and the error under-reads the bank;
- the twin holds the true bank;
- the instrument's false climb makes the loop pitch down, so the flight on the instrument loses
  height that the twin does not;
- with the wings shown level after the roll-out, the aircraft still banks and turns.
The native system closes the same loop in plain JSBSim. Its indication agrees with the Python
instrument's to 2e-5 rad (test_native). The loop reads it one frame later: the system runs after the
autopilot in JSBSim's frame, so the autopilot sees the previous frame's output. The flights' summaries
agree to 0.02 deg of bank and pitch, 2 m of height and 0.2 s of roll-out; measured 0.0003 deg, 0.1 m and
0.025 s on the 360 deg turn. The roll-out timing alone moves the bank by up to 0.66 deg for a few frames.
"""

from __future__ import annotations

import pytest
from helpers import SCRIPTS

from horizon_plugin.analysis.closed_loop import (
    closed_loop_markdown,
    closed_loop_rows,
    flies_on_instrument,
    twin_script,
)
from horizon_plugin.study.tasks import fly_series


def _fly(path, native=False):
    _res, s, alt = fly_series(path, native=native)
    return s, alt


@pytest.fixture(scope="module", params=["turn_360_25deg_on_instrument", "turn_180_then_cruise_on_instrument"])
def pair(request, tmp_path_factory):
    path = SCRIPTS / f"{request.param}.xml"
    assert flies_on_instrument(path.read_text())
    twin = twin_script(path, tmp_path_factory.mktemp("twin"))
    assert not flies_on_instrument(twin.read_text())
    on, alt_on = _fly(path)
    tw, alt_tw = _fly(twin)
    return path, on, alt_on, closed_loop_rows(on, alt_on, tw, alt_tw)


def test_flying_on_the_horizon_overbanks_and_loses_height(pair):
    _path, _on, _alt, (on, tw) = pair
    assert on.indicated_bank_deg == pytest.approx(25.0, abs=0.1)
    assert tw.true_bank_deg == pytest.approx(25.0, abs=0.1)
    assert on.true_bank_deg > on.indicated_bank_deg + 2.0  # the horizon under-reads the bank
    assert on.true_pitch_deg < tw.true_pitch_deg - 1.0  # its false climb is flown off: nose down
    assert on.altitude_change_rollout_m < tw.altitude_change_rollout_m - 100.0
    assert abs(tw.altitude_change_rollout_m) < 60.0
    # wings shown level, the aircraft still banked and turning away from the twin's heading
    assert on.true_bank_after_deg > 1.0 and abs(tw.true_bank_after_deg) < 0.1
    assert (
        abs(on.heading_error_rollout_deg) < 5.0 and abs(tw.heading_error_rollout_deg) < 5.0
    )  # rolled out on the compass
    assert (
        on.heading_error_after_deg > on.heading_error_rollout_deg + 5.0
        and abs(tw.heading_error_after_deg) < 1e-9
    )
    text = closed_loop_markdown([on, tw])
    assert "lost" in text and f"{on.true_bank_deg:.1f}" in text


def test_the_native_system_closes_the_same_loop(pair, tmp_path):
    path, _on, _alt, (py, _tw) = pair
    nat, alt_nat = _fly(path, native=True)
    twin = twin_script(path, tmp_path)
    tw, alt_tw = _fly(twin, native=True)
    n, _ = closed_loop_rows(nat, alt_nat, tw, alt_tw)
    assert abs(n.true_bank_deg - py.true_bank_deg) < 0.02 and abs(n.true_pitch_deg - py.true_pitch_deg) < 0.02
    assert abs(n.altitude_change_rollout_m - py.altitude_change_rollout_m) < 2.0
    assert abs(n.rollout_tau_s - py.rollout_tau_s) < 0.2
