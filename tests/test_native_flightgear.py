"""The native system under FlightGear's attitude-indicator names, flown by the JSBSim program in a
stock aircraft, and the native rotor and air supply against the Python instrument."""

from __future__ import annotations

import csv
import math
import shutil
import subprocess
import sys
from pathlib import Path

import jsbsim
import numpy as np
import pytest
from helpers import SCRIPTS
from test_native import AGREEMENT_RAD

import horizon_plugin
from horizon_plugin.analysis.replay import replay_rows
from horizon_plugin.core import properties as P
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.export.native import DISPLAY_EXECRATE, write_system
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.instrument.rows import outputs_from_rows

AI = P.FG_ATTITUDE_INDICATOR
#: the JSBSim command-line program the jsbsim wheel installs beside this Python
JSBSIM_PROGRAM = Path(sys.executable).with_name("jsbsim")
DT_S = 1.0 / 120.0
#: the FlightGear-named system always carries the rotor: its Python twin is the rotor option
FG_PARAMS = HorizonParams(rotor_model=True)
#: logged every frame: the Python instrument's inputs, the truth and the system's outputs
LOGGED = (
    P.ROLL.name,
    P.PITCH.name,
    P.HEADING.name,
    P.PSI_DOT.name,
    P.FX_TOTAL.name,
    P.FY_TOTAL.name,
    P.FZ_TOTAL.name,
    P.MASS.name,
    P.VACUUM_SUCTION.name,
    f"{AI}/{P.FG_CAGED_FLAG}",
    f"{AI}/{P.FG_SERVICEABLE}",
    f"{AI}/indicated-roll-deg",
    f"{AI}/indicated-roll-rad",
    f"{AI}/indicated-pitch-deg",
    f"{AI}/tilt-rad",
    f"{AI}/tumbled",
    f"{AI}/{P.FG_SPIN}",
    f"{AI}/{P.FG_TUMBLE_NORM}",
)

#: c172x from reset01 (4,000 ft, 100 kt, heading 200 deg): the engine started and trimmed as the
#: stock c1722.xml does, the stock c172ap autopilot holding the height and heading, the gyro caged
#: until 5 s, then a 90 deg turn to the right at the autopilot's 30 deg bank limit from 10 s
SCRIPT = """<?xml version="1.0"?>
<runscript name="c172x turns with FlightGear's attitude indicator">
  <use aircraft="c172x" initialize="reset01"/>
  <run start="0.0" end="{end_s}" dt="{dt_s!r}">
    <property value="1"> {ai}/caged-flag </property>
    <property value="3.49"> guidance/specified-heading-rad </property>
    <property value="1"> guidance/heading-selector-switch </property>
    <event name="engine start">
      <condition> simulation/sim-time-sec ge 0.25 </condition>
      <set name="fcs/throttle-cmd-norm" value="0.65"/>
      <set name="fcs/mixture-cmd-norm" value="0.87"/>
      <set name="propulsion/magneto_cmd" value="3"/>
      <set name="propulsion/starter_cmd" value="1"/>
    </event>
    <event name="trim">
      <condition> simulation/sim-time-sec ge 0.5 </condition>
      <set name="simulation/do_simple_trim" value="0"/>
    </event>
    <event name="autopilot">
      <condition> simulation/sim-time-sec ge 1.0 </condition>
      <set name="ap/altitude_setpoint" value="4000"/>
      <set name="ap/altitude_hold" value="1"/>
      <set name="ap/roll-attitude-mode" value="1"/>
      <set name="ap/autopilot-roll-on" value="1"/>
    </event>
    <event name="release the gyro">
      <condition> simulation/sim-time-sec ge 5.0 </condition>
      <set name="{ai}/caged-flag" value="0"/>
    </event>
    <event name="turn">
      <condition> simulation/sim-time-sec ge 10.0 </condition>
      <set name="guidance/specified-heading-rad" value="5.06"/>
    </event>
{extra}  </run>
</runscript>
"""


def _event(name: str, t_s: float, prop: str, value: float) -> str:
    return (
        f'    <event name="{name}">\n      <condition> simulation/sim-time-sec ge {t_s} </condition>\n'
        f'      <set name="{prop}" value="{value}"/>\n    </event>\n'
    )


def _fly(tmp_path: Path, *, end_s: float = 40.0, extra: str = "", suction_inhg: float | None = None) -> dict:
    """Fly the stock c172x carrying the FlightGear-named system with the JSBSim program; the log's columns.

    ``suction_inhg``: the aircraft also gets a vacuum system (listed before the horizon) holding
    ``systems/vacuum/suction-inhg`` at that value; ``None``: the stock aircraft, which has none.
    """
    stock = Path(jsbsim.get_default_root_dir())
    root = tmp_path / "root"
    (root / "aircraft").mkdir(parents=True)
    for d in ("engine", "systems"):
        (root / d).symlink_to(stock / d)
    ac = root / "aircraft" / "c172x"
    shutil.copytree(stock / "aircraft" / "c172x", ac)
    (ac / "Systems").mkdir()
    write_system(ac / "Systems" / "attitude_indicator.xml", prefix=AI)
    lines = ""
    if suction_inhg is not None:
        (ac / "Systems" / "vacuum.xml").write_text(
            f'<?xml version="1.0"?>\n<system name="vacuum">\n'
            f'  <property value="{suction_inhg}"> {P.VACUUM_SUCTION.name} </property>\n</system>\n'
        )
        lines += '  <system file="vacuum"/>\n'
    lines += '  <system file="attitude_indicator"/>\n'
    xml = ac / "c172x.xml"
    xml.write_text(xml.read_text().replace("</fdm_config>", lines + "</fdm_config>", 1))
    script = tmp_path / "turn.xml"
    script.write_text(SCRIPT.format(end_s=end_s, dt_s=DT_S, ai=AI, extra=extra))
    directive = tmp_path / "log.xml"
    props = "".join(f"  <property> {name} </property>\n" for name in LOGGED)
    directive.write_text(
        f'<?xml version="1.0"?>\n<output name="ai.csv" type="CSV" rate="{round(1 / DT_S)}">\n'
        f"{props}</output>\n"
    )
    assert JSBSIM_PROGRAM.exists(), f"no JSBSim program at {JSBSIM_PROGRAM}"
    r = subprocess.run(
        [
            str(JSBSIM_PROGRAM),
            "--root",
            str(root),
            "--script",
            str(script),
            "--logdirectivefile",
            str(directive),
            "--outputpath",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        errors="replace",
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    with (tmp_path / "ai.csv").open() as f:
        rows = list(csv.reader(f))
    head = rows[0]
    data = np.array(rows[1:], dtype=float)
    cols = {"t_s": data[:, 0]}
    for name in LOGGED:
        (k,) = [j for j, h in enumerate(head) if h.endswith("/" + name)]
        cols[name] = data[:, k]
    return cols


def _python_twin(c: dict, start: int, params: HorizonParams = FG_PARAMS) -> list:
    """The Python instrument on the flight's frames from ``start``, erect there, as the system freed."""
    lbf_per_slug = [
        c[f.name] / c[P.MASS.name] * (P.LBF_TO_N / P.SLUG_TO_KG) for f in (P.FX_TOTAL, P.FY_TOTAL, P.FZ_TOTAL)
    ]
    suction = c[P.VACUUM_SUCTION.name]
    samples = [
        FdmSample(
            c["t_s"][k],
            c[P.ROLL.name][k],
            c[P.PITCH.name][k],
            c[P.HEADING.name][k],
            0.0,
            0.0,
            0.0,
            c[P.PSI_DOT.name][k],
            (lbf_per_slug[0][k], lbf_per_slug[1][k], lbf_per_slug[2][k]),
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            None,
            suction[k] if suction[k] >= 0.0 else math.nan,
        )
        for k in range(start, len(c["t_s"]))
    ]
    return outputs_from_rows(replay_rows(samples, params, dt_s=DT_S))


def _freed(c: dict) -> int:
    """The first frame the system stepped uncaged: a row's outputs refer to the frame before it."""
    caged = c[f"{AI}/{P.FG_CAGED_FLAG}"]
    return int(np.argmax(caged[1:] == 0.0))


@pytest.fixture(scope="module")
def turn(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("c172x")
    return _fly(
        tmp,
        end_s=40.0,
        extra=_event("cage", 30.0, f"{AI}/{P.FG_CAGED_FLAG}", 1)
        + _event("uncage", 33.0, f"{AI}/{P.FG_CAGED_FLAG}", 0)
        + _event("break", 35.0, f"{AI}/{P.FG_SERVICEABLE}", 0),
    )


def test_stock_c172x_indicates_true_roll_plus_the_python_instruments_error(turn):
    # Each CSV row k holds frame k's attitude and forces and the system's outputs for frame k - 1
    # (it runs inside run() before the forces). The Python instrument replays the same frames,
    # erect at the frame the system was freed, on the suction the stock c172x lacks (so the given
    # 4 inHg, as the system's -1 tells it). Tolerance: test_native's AGREEMENT_RAD (2e-5 rad, the
    # integration schemes' remainder, measured 1.7e-6 on the project's flights) in degrees; the
    # degree outputs come from the display channel, every DISPLAY_EXECRATE-th frame, compared on
    # the frames it ran (the phase where they agree)
    c = turn
    k0 = _freed(c)
    py = _python_twin(c, k0)
    t = c["t_s"]
    end = int(np.searchsorted(t, 29.9))  # before the caging at 30 s
    rows = np.arange(k0 + 1, end)
    frames = rows - 1
    phi = c[P.ROLL.name]
    assert np.degrees(np.abs(phi[frames])).max() > 25.0  # it banks
    expect_deg = np.degrees(phi[frames] + np.array([py[k - k0].roll_error_rad for k in frames]))
    got_deg = c[f"{AI}/indicated-roll-deg"][rows]
    worst = min(
        float(np.max(np.abs(got_deg[ph::DISPLAY_EXECRATE] - expect_deg[ph::DISPLAY_EXECRATE])))
        for ph in range(DISPLAY_EXECRATE)
    )
    assert worst <= math.degrees(AGREEMENT_RAD), f"{worst:.3g} deg"
    # the same every frame in radians, and a turn error well above the bound
    rad = c[f"{AI}/indicated-roll-rad"][rows] - np.array([py[k - k0].indicated_roll_rad for k in frames])
    assert float(np.max(np.abs(rad))) <= AGREEMENT_RAD
    assert np.degrees(np.abs(got_deg - np.degrees(phi[frames]))).max() > 1.0
    # spin and tumble-norm in range: the rotor at full speed on the given suction, the tumble
    # the roll error over 45 deg
    spin, tumble = c[f"{AI}/{P.FG_SPIN}"][rows], c[f"{AI}/{P.FG_TUMBLE_NORM}"][rows]
    assert np.all((spin >= 0.0) & (spin <= 1.0)) and np.all(spin == 1.0)
    assert np.all((tumble >= -1.0) & (tumble <= 1.0)) and np.abs(tumble).max() > 1.0 / 45.0
    assert not np.any(c[f"{AI}/tumbled"][rows])


def test_caged_flag_holds_the_gyro_erect(turn):
    c = turn
    t = c["t_s"]
    caged = (t > 30.1) & (t < 32.9)
    assert np.all(c[f"{AI}/tilt-rad"][caged] == 0.0)
    rows = np.nonzero(caged)[0]
    # erect: the indication is the true attitude (of the frame the row's outputs refer to)
    np.testing.assert_allclose(c[f"{AI}/indicated-roll-rad"][rows], c[P.ROLL.name][rows - 1], atol=1e-12)
    assert c[f"{AI}/tilt-rad"][int(np.searchsorted(t, 29.9))] > 1e-3  # not erect before it


def test_serviceable_0_stops_the_rotor_and_the_gyro_tumbles(turn):
    # FlightGear's gyro stops at once when unserviceable: no erection, tumbled, spin 0
    c = turn
    t = c["t_s"]
    after = t > 35.1
    assert np.all(c[f"{AI}/{P.FG_SPIN}"][after] == 0.0)
    assert np.all(c[f"{AI}/tumbled"][after] == 1.0)
    assert np.all(c[f"{AI}/{P.FG_SPIN}"][(t > 5.0) & (t < 34.9)] == 1.0)


def test_suction_is_read_where_the_aircraft_has_a_vacuum_system(tmp_path):
    # a vacuum system holding half the normal suction: the rotor runs down toward half speed with
    # the run-down time constant, n = 1/2 + 1/2 exp(-t / 300 s) from JSBSim's start (it does not
    # run while caged: FlightGear's caged gyro is not updated), as the Python instrument does
    c = _fly(tmp_path, end_s=20.0, suction_inhg=2.0)
    assert np.all(c[P.VACUUM_SUCTION.name] == 2.0)
    k0 = _freed(c)
    py = _python_twin(c, k0)
    rows = np.arange(k0 + 1, len(c["t_s"]))
    spin = c[f"{AI}/{P.FG_SPIN}"][rows]
    free_s = (rows - 1 - k0) * DT_S
    want_spin = 0.5 + 0.5 * np.exp(-free_s / 300.0)
    # spin is a display output: equal on the frames the display channel ran
    worst = min(
        float(np.max(np.abs(spin[ph::DISPLAY_EXECRATE] - want_spin[ph::DISPLAY_EXECRATE])))
        for ph in range(DISPLAY_EXECRATE)
    )
    assert worst <= 1e-12, worst
    assert spin[-1] < 0.98  # the suction was read, not the given 4 inHg
    got = c[f"{AI}/indicated-roll-rad"][rows]
    want = np.array([py[k - 1 - k0].indicated_roll_rad for k in rows])
    assert float(np.max(np.abs(got - want))) <= AGREEMENT_RAD


def test_native_rotor_agrees_with_python_through_a_pump_failure():
    # the pump fails at 60 s in a turn flown on the instrument; the native system with the rotor
    # option and the Python instrument replayed on the very frames it flew (the loop closes
    # through the native indication, so a separate Python flight would be another flight).
    # Measured: 1.55e-6 rad in indicated roll (at the roll-in start, as without the rotor),
    # 2.6e-7 after the failure, 2.4e-7 in pitch; the rotor too slow to hold a vertical within
    # one display frame of the Python instrument
    p = HorizonParams(rotor_model=True)
    res = horizon_plugin.run_script(
        SCRIPTS / "vacuum_failure_in_turn_on_instrument.xml", params=p, keep_all=True, native=True
    )
    col = res.collector
    assert col is not None
    py = outputs_from_rows(replay_rows(col.fdm, p, dt_s=DT_S))
    n = min(len(py), len(col.out))
    assert n > 30000
    t = np.array([s.t_s for s in col.fdm[:n]])
    for field in ("indicated_roll_rad", "indicated_pitch_rad", "tilt_rad"):
        a = np.array([getattr(o, field) for o in py[:n]])
        b = np.array([getattr(o, field) for o in col.out[:n]])
        worst = float(np.max(np.abs(a - b)))
        assert worst <= AGREEMENT_RAD, f"{field}: {worst:.3g} rad"
    ta = np.array([o.tumbled for o in py[:n]])
    tb = np.array([o.tumbled for o in col.out[:n]])
    assert ta.any() and abs(t[np.argmax(tb)] - t[np.argmax(ta)]) <= DISPLAY_EXECRATE * DT_S


def test_bad_prefix_one_line_and_exit_2(tmp_path):
    for args in (
        ["--prefix", "instrumentation/attitude indicator"],
        ["--suction-property", "systems//vacuum"],
    ):
        r = subprocess.run(
            [
                sys.executable,
                "-m",
                "horizon_plugin",
                "export-system",
                "--out",
                str(tmp_path / "a.xml"),
                *args,
            ],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and args[0] in r.stderr, r.stderr
    assert not (tmp_path / "a.xml").exists()
