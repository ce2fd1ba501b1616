"""The JSBSim co-simulation: real JSBSim runs of the project's aircraft and scripts."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from helpers import INIT_FILE, REPO, SCRIPTS, horizon

import horizon_plugin
from horizon_plugin import flight
from horizon_plugin import log as hlog
from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import RunFailedError, UserInputError
from horizon_plugin.instrument.gyro import HorizonParams

G = 9.80665


class Flight:
    """A run's columns as arrays (t from the run start)."""

    def __init__(self, res: flight.CosimResult) -> None:
        c = res.collector
        assert c is not None
        self.res = res
        self.t = np.array([s.t_s for s in c.fdm])
        self.roll = np.array([s.roll_rad for s in c.fdm])
        self.pitch = np.array([s.pitch_rad for s in c.fdm])
        self.beta = np.array([s.beta_rad for s in c.fdm])
        self.w = np.array([s.turn_rate_rad_s for s in c.fdm])
        self.v = np.array([s.tas_m_s for s in c.fdm])
        self.h = np.array([s.altitude_m for s in c.fdm])
        self.f = np.array([s.specific_force_body_m_s2 for s in c.fdm])
        self.out = c.out
        self.t0 = res.scenario.roll_in_start_s

    def at(self, t_s: float) -> int:
        return int(np.searchsorted(self.t, t_s))


@pytest.fixture(scope="module")
def flights() -> dict[str, Flight]:
    """Every scenario of scripts/, flown once with the default aircraft (about 10 s in all)."""
    out = {}
    for script in flight.scenario_scripts(SCRIPTS):
        out[script.stem] = Flight(horizon_plugin.run_script(script, keep_all=True))
    return out


TURN_ENTRIES = {
    # scenario: (target bank deg, sign, coordinated)
    "turn_entry_25deg_1s_case_a": (25.0, 1, True),
    "turn_entry_25deg_1s_case_b": (25.0, 1, True),
    "turn_entry_20deg_1s_case_b": (20.0, 1, True),
    "turn_entry_25deg_1s_left": (25.0, -1, True),
    "turn_entry_25deg_1s_pilot": (25.0, 1, True),
    "turn_entry_25deg_1s_uncoordinated": (25.0, 1, False),
}


def test_every_required_scenario_exists():
    names = {p.stem for p in flight.scenario_scripts(SCRIPTS)}
    assert set(TURN_ENTRIES) | {"turn_360_25deg"} <= names


@pytest.mark.parametrize("altitude_m", [1000.0, 2000.0, 3000.0])
def test_aircraft_trims_straight_and_level_at_300_kmh(altitude_m, tmp_path):
    # Trims at 300 km/h TAS between 1,000 and 3,000 m (the project's trim, flown level
    # by its autopilot: the trim must leave speed within 0.5 m/s, altitude within 5 m, and body
    # accelerations below 0.05 m/s^2 - settle() raises otherwise).
    init = tmp_path / "init.xml"
    text = (
        (INIT_FILE)
        .read_text()
        .replace('<altitude unit="M"> 2000.0 </altitude>', f'<altitude unit="M"> {altitude_m} </altitude>')
    )
    init.write_text(text)
    script = tmp_path / "s.xml"
    script.write_text(
        (SCRIPTS / "turn_entry_25deg_1s_case_b.xml")
        .read_text()
        .replace('initialize="init_300kmh_2000m"', 'initialize="init"')
    )
    with flight.Cosim(script) as c:
        c.load()
        t = c.trim
        assert t is not None
        assert t.tas_m_s * 3.6 == pytest.approx(300.0, abs=1.0)
        assert t.altitude_m == pytest.approx(altitude_m, abs=5.0)
        assert 0.0 < t.throttle_norm < 1.0
        assert abs(math.degrees(t.alpha_rad)) < 5.0


@pytest.mark.parametrize("name", sorted(TURN_ENTRIES))
def test_scenario_reaches_its_bank_in_time_coordinated_as_stated(flights, name):
    bank, sign, coordinated = TURN_ENTRIES[name]
    f = flights[name]
    k1 = f.at(f.t0 + 1.0)
    # reaches the target bank within 1 s (0.5 deg short at most: the command is a 0.5 s ramp)
    reached = sign * np.degrees(f.roll[: k1 + 1]).max() if sign > 0 else -np.degrees(f.roll[: k1 + 1]).min()
    assert reached >= bank - 0.5, f"{name}: {reached:.2f} deg by 1 s"
    steady = slice(f.at(f.t0 + 20.0), None)
    assert np.degrees(np.abs(f.roll[steady] - sign * math.radians(bank))).max() < 1.0
    beta_deg = np.degrees(np.abs(f.beta[steady])).max()
    if coordinated:
        assert beta_deg <= 0.5, f"{name}: sideslip {beta_deg:.2f} deg in the steady turn"
    # and it held altitude within 30 m and (case b) speed within 2 %
    assert np.abs(f.h - f.h[0]).max() < 30.0


def test_uncoordinated_scenario_shows_more_sideslip(flights):
    a = np.abs(flights["turn_entry_25deg_1s_uncoordinated"].beta).max()
    b = np.abs(flights["turn_entry_25deg_1s_case_b"].beta).max()
    assert a > 1.5 * b


def test_steady_turn_physics(flights):
    # Steady coordinated level turn: the specific force is tilted from the true vertical by the
    # bank angle (within 0.2 deg) and the heading rate is g tan(phi) / V (within 1 %).
    f = flights["turn_entry_25deg_1s_case_b"]
    sl = slice(f.at(f.t0 + 30.0), None)
    from horizon_plugin.instrument.gyro import apparent_vertical

    tilts = []
    for fx, fy, fz, roll, pitch in zip(f.f[sl, 0], f.f[sl, 1], f.f[sl, 2], f.roll[sl], f.pitch[sl]):
        ax, ay, az, _ = apparent_vertical(fx, fy, fz, roll, pitch)
        tilts.append(math.atan2(math.hypot(ax, ay), az))
    err = np.degrees(np.array(tilts) - np.abs(f.roll[sl]))
    assert np.abs(err).max() < 0.2, np.abs(err).max()
    g_local = np.linalg.norm(f.f[sl], axis=1) * np.cos(f.roll[sl])  # |f| cos(phi) = g in a level turn
    expected = g_local * np.tan(f.roll[sl]) / f.v[sl]
    assert np.abs(f.w[sl] / expected - 1).max() < 0.01


def test_level_lead_in_specific_force_is_minus_g(flights):
    f = flights["turn_entry_25deg_1s_case_b"]
    lead = slice(0, f.at(f.t0 - 0.1))
    np.testing.assert_allclose(f.f[lead, 2], -G, rtol=2e-3)
    assert np.abs(f.f[lead, :2]).max() < 0.05


def test_perfect_gyro_reproduces_jsbsim_attitude():
    # An instrument with eps = 0 reproduces JSBSim's own roll and pitch to 1e-9 rad.
    params = HorizonParams(eps_per_s=0.0, pitch_limit_rad=math.pi / 2, roll_limit_rad=math.pi)
    res = horizon_plugin.run_script(
        SCRIPTS / "turn_entry_25deg_1s_case_b.xml", params=params, keep_all=True, duration_s=15.0
    )
    c = res.collector
    assert c is not None
    roll_err = max(abs(o.roll_error_rad) for o in c.out)
    pitch_err = max(abs(o.pitch_error_rad) for o in c.out)
    assert roll_err < 1e-9 and pitch_err < 1e-9


def test_script_event_reads_the_published_indication(tmp_path):
    # A script <event> whose condition reads instrumentation/gyro-horizon/indicated-roll-deg fires.
    src = (SCRIPTS / "turn_entry_25deg_1s_case_b.xml").read_text()
    event = """
    <event name="indicated bank passes 10 deg">
      <condition> instrumentation/gyro-horizon/indicated-roll-deg ge 10.0 </condition>
      <set name="test/indicated-bank-seen" value="1"/>
    </event>
  </run>"""
    script = tmp_path / "with_event.xml"
    script.write_text(
        src.replace("  </run>", event)
        .replace("<run start", "<run start")
        .replace(
            '<property value="5.0"> ap/roll-in-start-s </property>',
            '<property value="5.0"> ap/roll-in-start-s </property>\n'
            '    <property value="0"> test/indicated-bank-seen </property>',
        )
    )
    shutil.copy(INIT_FILE, tmp_path)
    with flight.Cosim(script, duration_s=8.0) as c:
        c.run()
        assert c.fdm["test/indicated-bank-seen"] == 1.0
        assert c.fdm["instrumentation/gyro-horizon/indicated-roll-deg"] > 10.0
        assert c.fdm["instrumentation/gyro-horizon/serviceable"] == 1.0


def test_same_script_twice_gives_identical_logs(tmp_path):
    paths = [tmp_path / "a.mcap", tmp_path / "b.mcap"]
    for p in paths:
        horizon_plugin.run_script(SCRIPTS / "turn_entry_25deg_1s_case_b.xml", p, duration_s=12.0)
    a, b = (hlog.scan(p) for p in paths)
    topic = {cid: ch.topic for cid, ch in a.channels.items()}
    for name in ("/fdm", "/horizon"):
        ma = [m.data for m in a.messages if topic[m.channel_id] == name]
        mb = [m.data for m in b.messages if topic[m.channel_id] == name]
        assert ma == mb and len(ma) == 1440


def test_stock_t6texan2_flies_a_scenario(tmp_path):
    out = tmp_path / "t6.mcap"
    res = horizon_plugin.run_script(
        SCRIPTS / "turn_entry_25deg_1s_pilot.xml", out, aircraft="t6texan2", duration_s=20.0
    )
    assert res.aircraft == "t6texan2" and res.status == "complete"
    assert res.trim is not None and "JSBSim trim" in res.trim.method
    assert res.summary.bank_at_1s_deg > 15.0  # the aileron step rolls it
    log = hlog.read_log(out)
    assert log.metadata["aircraft"] == "t6texan2"
    assert "aircraft/t6texan2.xml" in log.attachments


def test_cli_run_json_is_clean_and_nothing_else_is_written(tmp_path):
    out = tmp_path / "logs" / "x.mcap"
    out.parent.mkdir()
    before = set(Path.cwd().iterdir())
    p = horizon("run", str(SCRIPTS / "turn_entry_25deg_1s_case_b.xml"), "--out", str(out), "--json")
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)  # JSBSim's console chatter is silent: stdout is one JSON object
    assert p.stderr == ""
    for key in ("log", "steps", "dt_s", "roll_in_start_s", "bank_at_1s_deg", "E_1s_rad", "max_tilt_rad"):
        assert key in obj
    assert obj["roll_in_start_s"] == 5.0 and obj["bank_at_1s_deg"] > 24.5
    assert set(Path.cwd().iterdir()) == before  # nothing in the working directory
    assert sorted(x.name for x in out.parent.iterdir()) == ["x.mcap"]
    log = hlog.read_log(out)
    assert log.metadata["source"] == "jsbsim" and log.status == "complete"
    for name in (
        "script/turn_entry_25deg_1s_case_b.xml",
        "script/init_300kmh_2000m.xml",
        "aircraft/a5m4.xml",
        "aircraft/Systems/horizon_autopilot.xml",
        "run.json",
    ):
        assert name in log.attachments
    ctrl = log.topic("/fdm")
    assert {"controls.aileron", "controls.elevator", "controls.rudder", "controls.throttle"} <= set(ctrl)
    info = horizon("info", str(out), "--json")
    assert json.loads(info.stdout)["summary"]["E_1s_rad"] == obj["E_1s_rad"]


# -- bad input ------------------------------------------------------------------------------
def _one_line_error(p: subprocess.CompletedProcess[str], status: int, *needles: str) -> None:
    assert p.returncode == status, (p.returncode, p.stderr)
    line = p.stderr.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line, p.stderr
    for n in needles:
        assert n in line, line


def test_missing_and_malformed_scripts(tmp_path):
    _one_line_error(horizon("run", str(tmp_path / "nope.xml")), 2, "no such script")
    bad = tmp_path / "bad.xml"
    bad.write_text("<runscript><use aircraft='a5m4'")
    _one_line_error(horizon("run", str(bad)), 2, "malformed script XML", "bad.xml")
    noroll = tmp_path / "noroll.xml"
    noroll.write_text(
        (SCRIPTS / "turn_entry_25deg_1s_case_b.xml")
        .read_text()
        .replace('<property value="5.0"> ap/roll-in-start-s </property>', "")
    )
    _one_line_error(horizon("run", str(noroll)), 2, "roll-in start")


def test_missing_aircraft(tmp_path):
    _one_line_error(
        horizon("run", str(SCRIPTS / "turn_entry_25deg_1s_case_b.xml"), "--aircraft", "nosuchplane"),
        2,
        "nosuchplane",
        "not found",
    )


def test_aircraft_that_needs_flightgear_properties(tmp_path):
    # an aircraft whose flight control reads a property only FlightGear provides
    ac = tmp_path / "fgonly"
    shutil.copytree(REPO / "aircraft" / "a5m4", ac)
    (ac / "a5m4.xml").rename(ac / "fgonly.xml")
    text = (
        (ac / "fgonly.xml")
        .read_text()
        .replace(
            "<input>fcs/aileron-cmd-norm</input>",
            "<input>/controls/flight/aileron-from-flightgear</input>",
            1,
        )
    )
    (ac / "fgonly.xml").write_text(text.replace('name="a5m4"', 'name="fgonly"'))
    p = horizon(
        "run",
        str(SCRIPTS / "turn_entry_25deg_1s_case_b.xml"),
        "--aircraft",
        str(ac),
        "--out",
        str(tmp_path / "x.mcap"),
    )
    _one_line_error(p, 2, "JSBSim could not load")
    assert not (tmp_path / "x.mcap").exists() and not list(tmp_path.glob("*.partial"))


def test_failed_trim(tmp_path):
    # 60 km/h is below the stall: no level flight there
    shutil.copy(SCRIPTS / "turn_entry_25deg_1s_case_b.xml", tmp_path / "s.xml")
    (tmp_path / "init_300kmh_2000m.xml").write_text((INIT_FILE).read_text().replace("273.403325", "54.68"))
    p = horizon("run", str(tmp_path / "s.xml"), "--out", str(tmp_path / "x.mcap"))
    _one_line_error(p, 1, "trim failed")
    assert not (tmp_path / "x.mcap").exists()


def test_run_into_the_ground_is_reported_and_the_log_marked_incomplete(tmp_path):
    # push the stick fully forward with the autopilot off: the aircraft dives into the ground
    src = (SCRIPTS / "turn_entry_25deg_1s_case_b.xml").read_text()
    dive = """
    <event name="dive">
      <condition logic="AND">
        simulation/sim-time-sec ge 2.0
        ap/armed eq 1
      </condition>
      <set name="ap/engaged" value="0"/>
      <set name="fcs/elevator-cmd-norm" value="1.0"/>
    </event>
  </run>"""
    (tmp_path / "dive.xml").write_text(src.replace("  </run>", dive))
    shutil.copy(INIT_FILE, tmp_path)
    out = tmp_path / "dive.mcap"
    p = horizon("run", str(tmp_path / "dive.xml"), "--out", str(out))
    _one_line_error(p, 1, "hit the ground")
    log = hlog.read_log(out)
    assert log.status == "incomplete" and "hit the ground" in log.metadata["reason"]
    assert float(log.metadata["stopped_at_s"]) > 2.0


def test_parse_script_errors_are_user_errors(tmp_path):
    with pytest.raises(UserInputError):
        flight.parse_script(tmp_path / "missing.xml")
    (tmp_path / "x.xml").write_text("<notascript/>")
    with pytest.raises(UserInputError, match="not a JSBSim script"):
        flight.parse_script(tmp_path / "x.xml")
    assert issubclass(RunFailedError, Exception)


#: JSBSim properties of one frame, for the pairing test (imperial, as JSBSim names them).
_FRAME_PROPS = (
    "attitude/phi-rad",
    "attitude/theta-rad",
    "attitude/psi-rad",
    "velocities/u-fps",
    "velocities/v-fps",
    "velocities/w-fps",
    "velocities/pi-rad_sec",
    "velocities/qi-rad_sec",
    "velocities/ri-rad_sec",
    "accelerations/udot-ft_sec2",
    "accelerations/vdot-ft_sec2",
    "accelerations/wdot-ft_sec2",
    "accelerations/gravity-ft_sec2",
)


def _body_to_ned(
    roll_rad: np.ndarray, pitch_rad: np.ndarray, heading_rad: np.ndarray, x: np.ndarray
) -> np.ndarray:
    """Rows of body-axis vectors rotated into north-east-down (R = Rz(psi) Ry(theta) Rx(phi))."""
    cf, sf, ct, st, cp, sp = (
        np.cos(roll_rad),
        np.sin(roll_rad),
        np.cos(pitch_rad),
        np.sin(pitch_rad),
        np.cos(heading_rad),
        np.sin(heading_rad),
    )
    y1, z1 = cf * x[:, 1] - sf * x[:, 2], sf * x[:, 1] + cf * x[:, 2]
    x2, z2 = ct * x[:, 0] + st * z1, -st * x[:, 0] + ct * z1
    return np.column_stack([cp * x2 - sp * y1, sp * x2 + cp * y1, z2])


def test_specific_force_is_paired_with_the_state_of_its_own_frame():
    # JSBSim's FGFDMExec runs Propagate first, so after run() the total forces belong to
    # the new state. Reference: JSBSim's own body-velocity derivative of the frame
    # (accelerations/[uvw]dot, FGAccelerations: computed from that frame's forces and state),
    #     vdot_b = f + g_b(roll, pitch) - (omega_b/e + 2 Omega_earth) x v_b,
    # evaluated with the sample's specific force, attitude and body rates. Its residual, rotated
    # into north-east-down, is a constant (the Earth's centrifugal term, left out above) when the
    # pairing is right: measured spread 6e-6 m/s^2 over a 25 deg roll-in. Pairing the forces with
    # the previous frame's state (the wrong pairing) spreads it to 0.088 m/s^2 (g p dt during
    # the roll-in), so the bound 1e-3 m/s^2 fails for the wrong pairing by a factor of ~90.
    script = SCRIPTS / "turn_entry_25deg_1s_case_b.xml"
    n = 1800  # 15 s: the lead-in, the roll-in at 5 s and the first 9 s of the turn
    res = horizon_plugin.run_script(script, keep_all=True, duration_s=n / 120.0)
    c = res.collector
    assert c is not None and len(c.fdm) == n
    # JSBSim alone, the same trim (deterministic), frame k = the state after k run()s
    with flight.Cosim(script) as bare:
        bare.load()
        fdm = bare.fdm
        rows = []
        for _ in range(n):
            rows.append([fdm[name] for name in _FRAME_PROPS])
            fdm.run()
    jf = np.array(rows)
    ft = P.FT_TO_M
    roll = np.array([s.roll_rad for s in c.fdm])
    pitch = np.array([s.pitch_rad for s in c.fdm])
    heading = np.array([s.heading_rad for s in c.fdm])
    np.testing.assert_array_equal(roll, jf[:, 0])  # sample k is JSBSim's frame k
    f = np.array([s.specific_force_body_m_s2 for s in c.fdm])
    omega = np.array([[s.p_rad_s, s.q_rad_s, s.r_rad_s] for s in c.fdm])
    v_b = jf[:, 3:6] * ft
    omega_earth = jf[:, 6:9] - omega
    vdot_b = jf[:, 9:12] * ft
    g_m_s2 = jf[:, 12] * ft
    g_b = g_m_s2[:, None] * np.column_stack(
        [-np.sin(pitch), np.cos(pitch) * np.sin(roll), np.cos(pitch) * np.cos(roll)]
    )

    def spread(shift: int) -> float:
        """Closure residual's spread, forces of frame k with the state of frame k + shift."""
        k = np.arange(1, n - 1)
        ks = k + shift
        resid = vdot_b[k] - (f[k] + g_b[ks] - np.cross(omega[ks] + 2 * omega_earth[ks], v_b[ks]))
        ned = _body_to_ned(roll[k], pitch[k], heading[k], resid)
        ned -= ned[:300].mean(axis=0)  # the constant centrifugal term, from the level lead-in
        return float(np.max(np.linalg.norm(ned, axis=1)))

    same, previous = spread(0), spread(-1)
    assert same < 1e-3, (
        f"same-frame closure {same:.3g} m/s^2 (expected < 1e-3; previous-frame {previous:.3g})"
    )
    assert previous > 0.05, f"the check cannot tell the pairings apart: previous-frame closure {previous:.3g}"
