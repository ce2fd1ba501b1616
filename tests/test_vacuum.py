"""The air supply in a JSBSim flight: the A5M4's vacuum pump feeds the rotor option.

The FlightGear-style cases, flown by JSBSim with the rotor option on:

* a pump failure in a turn: the suction (logged in /fdm) falls with the line's 0.5 s lag
  (``Systems/vacuum.xml``), the rotor runs down, and the gyro holds no vertical once its speed is
  below half. For a suction that decays as ``exp(-t / tau_s)`` the first-order rotor's speed is
  ``(tau_d e^(-t/tau_d) - tau_s e^(-t/tau_s)) / (tau_d - tau_s)``, which passes 1/2 at
  ``t = tau_d ln(2 tau_d / (tau_d - tau_s))`` (for ``tau_d >> tau_s``): 208.45 s after the failure
  with ``tau_d`` = 300 s and ``tau_s`` = 0.5 s; checked to two steps (the step's resolution and the
  first-order hold of the rotor's input over a step);
* a cold start (rotor at rest when the flight begins): no erection until the speed passes half,
  at ``tau_up ln 2`` = 41.59 s at the regulated normal suction, to two steps (the flight's
  indication is that of an instrument with no erection at all until then, and departs from it
  there); ``tumbled`` stays latched in the turn after that (it clears only once the gyro has
  re-erected to within alpha of the apparent vertical, which a steady turn never allows);
* the logged suction replays the flight exactly.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import replace

import numpy as np
import pytest
from helpers import INIT_FILE, SCRIPTS

from horizon_plugin import run_script
from horizon_plugin.analysis.replay import replay, replay_rows
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.instrument.rows import outputs_from_rows
from horizon_plugin.log import read_log

FAIL_S = 20.0
PUMP_FAILURE = f"""    <event name="pump failure">
      <condition logic="AND">
        simulation/sim-time-sec ge {FAIL_S}
        ap/armed eq 1
      </condition>
      <set name="systems/vacuum/serviceable" value="0"/>
    </event>
  </run>"""


@pytest.fixture(scope="module")
def pump_failure(tmp_path_factory):
    d = tmp_path_factory.mktemp("vacuum")
    shutil.copy(INIT_FILE, d)
    script = d / "pump_failure.xml"
    script.write_text((SCRIPTS / "turn_360_25deg.xml").read_text().replace("  </run>", PUMP_FAILURE))
    log = d / "pump_failure.mcap"
    res = run_script(script, log, params=HorizonParams(rotor_model=True), keep_all=True)
    return res, log


def test_pump_failure_in_a_turn(pump_failure):
    res, _ = pump_failure
    c = res.collector
    t = np.array([s.t_s for s in c.fdm])
    suction = np.array([s.suction_inhg for s in c.fdm])
    tumbled = np.array([o.tumbled for o in c.out])
    dt = t[1] - t[0]
    before = t < FAIL_S - dt
    # the relief valve's regulated 4.0 inHg before the failure (the lag filter's rounding aside)
    assert np.all(np.abs(suction[before] - 4.0) < 1e-9)
    # after it, the line's lag: 4 exp(-5 s / 0.5 s) = 1.8e-4 inHg five seconds later
    k5 = int(np.searchsorted(t, FAIL_S + 5.0))
    assert suction[k5] == pytest.approx(4.0 * math.exp(-10.0), rel=0.05)
    assert not tumbled[before].any()
    tau_d, tau_s = HorizonParams().run_down_time_s, 0.5
    expected = FAIL_S + tau_d * math.log(2 * tau_d / (tau_d - tau_s))
    first = t[np.argmax(tumbled)]
    assert tumbled.any() and abs(first - expected) <= 2 * dt, (first, expected)
    assert tumbled[t >= first].all()  # the rotor never recovers


def test_pump_failure_replays_exactly_from_the_logged_suction(pump_failure):
    _, log = pump_failure
    fdm = read_log(log).topic("/fdm")
    assert np.nanmax(fdm["suction_inhg"]) == pytest.approx(4.0, abs=1e-9)
    r = replay(log)
    assert r.same_params and r.max_abs_diff_rad == 0.0 and r.regime_mismatches == 0


def test_cold_start_spin_up_in_flight():
    p = HorizonParams(rotor_model=True, initial_rotor_speed_frac=0.0)
    res = run_script(SCRIPTS / "turn_entry_25deg_1s_case_b.xml", params=p, keep_all=True, duration_s=50.0)
    c = res.collector
    t = np.array([s.t_s for s in c.fdm])
    dt = t[1] - t[0]
    tilt = np.array([o.tilt_rad for o in c.out])
    # the same flight through an instrument that never erects (eps = 0): equal until the spin-up
    dead = outputs_from_rows(replay_rows(c.fdm, replace(p, eps_per_s=0.0), dt_s=dt))
    apart = np.flatnonzero(np.abs(tilt - np.array([o.tilt_rad for o in dead])) > 0.0)
    expected = t[0] + p.spin_up_time_s * math.log(2.0)
    assert apart.size and abs(t[apart[0]] - expected) <= 2 * dt, (t[apart[0]], expected)
    assert all(o.tumbled for o in c.out)  # slow, then latched in the turn (see above)
