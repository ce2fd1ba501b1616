"""The scenarios are JSBSim scripts: the jsbsim package's own runner flies them.

``jsbsim --root <repo> --script scripts/<scenario>.xml`` runs in a subprocess with no
horizon_plugin imported; the native gyro horizon the A5M4 carries publishes
``instrumentation/gyro-horizon/*``, logged by JSBSim's own CSV output.

Which frame a CSV row belongs to: JSBSim writes its output at the end of ``run()``, one row a
frame, with ``simulation/frame`` k (0: the initial condition). The state and the forces in row k
are frame k's; the native horizon's outputs are frame k-1's, since the system runs inside
``run()`` before the forces are summed and steps on the previous frame's state and forces (see
``horizon_plugin/flight/cosim.py`` and ``horizon_plugin/export/native.py``). :func:`fly_plain` moves them
back one row, so every column it returns belongs to the frame of its ``frame`` column.
"""

from __future__ import annotations

import csv
import math
import re
import shutil
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from helpers import INIT_FILE, REPO, SCRIPTS, tool

from horizon_plugin import run_script
from horizon_plugin.export import native
from horizon_plugin.instrument.gyro import HorizonParams

JSBSIM_CLI = Path(sys.executable).parent / "jsbsim"
#: the prefix of the native horizon's outputs, one frame behind the state in JSBSim's output
NATIVE_PREFIX = "instrumentation/gyro-horizon/"
#: the native horizon's input under that prefix (the script sets it: it belongs to its row's frame)
NATIVE_CAGE = NATIVE_PREFIX + "cage"

DIRECTIVE = """<?xml version="1.0"?>
<output name="plain.csv" type="CSV" rate="120">
  <property> simulation/frame </property>
{properties}</output>
"""
#: what the flights below log besides the frame
FLIGHT_PROPERTIES = (
    "attitude/phi-rad",
    "position/h-sl-ft",
    "instrumentation/gyro-horizon/tilt-rad",
    "instrumentation/gyro-horizon/indicated-roll-deg",
)


def fly_plain(
    script: str, tmp_path: Path, properties: tuple[str, ...] = FLIGHT_PROPERTIES
) -> dict[str, np.ndarray]:
    """Fly a shipped scenario with JSBSim's own runner; its CSV output as columns, all of one frame.

    Returns
    -------
    dict
        ``frame`` (JSBSim's ``simulation/frame``), ``t_s`` (the frame's time: the script's start plus
        ``frame`` steps, exact where JSBSim's summed clock is not), and each property by its full
        name; the native horizon's outputs (not its cage, an input) are read from the next row
        (where JSBSim writes them, see the module's docstring), NaN on the last frame.
    """
    (tmp_path / "out.xml").write_text(
        DIRECTIVE.format(properties="".join(f"  <property> {p} </property>\n" for p in properties))
    )
    p = subprocess.run(
        [
            str(JSBSIM_CLI) if JSBSIM_CLI.exists() else shutil.which("jsbsim") or "jsbsim",
            "--root",
            str(REPO),
            "--script",
            f"scripts/{script}",
            "--logdirectivefile",
            str(tmp_path / "out.xml"),
            "--outputpath",
            str(tmp_path),
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    assert "horizon_plugin" not in p.stdout + p.stderr
    rows = list(csv.reader((tmp_path / "plain.csv").open()))
    head = [h.removeprefix("/fdm/jsbsim/") for h in rows[0]]
    data = np.array(rows[1:], dtype=float)
    cols = {h: data[:, i] for i, h in enumerate(head)}
    frame = cols.pop("simulation/frame")
    assert np.array_equal(frame, np.arange(frame.size)), "one row a frame from the initial condition"
    text = (SCRIPTS / script).read_text()
    start_s, dt_s = run_window(text)
    out = {"frame": frame, "t_s": float(start_s) + frame * float(dt_s)}
    for name in properties:
        output = name.startswith(NATIVE_PREFIX) and name != NATIVE_CAGE
        out[name] = np.append(cols[name][1:], np.nan) if output else cols[name]
    return out


def run_window(text: str) -> tuple[Fraction, Fraction]:
    """A script's start and step as exact fractions, s (its dt 0.008333333333333333 is 1/120 s)."""
    m = re.search(r'<run start="([^"]+)" end="[^"]+" dt="([^"]+)">', text)
    assert m is not None
    return Fraction(m.group(1)), Fraction(m.group(2)).limit_denominator(10**6)


EVENT = re.compile(r'<event name="([^"]+)">(.*?)</event>', re.S)
CONDITION = re.compile(r"<condition[^>]*>(.*?)</condition>", re.S)
SET = re.compile(r'<set name="([^"]+)"([^>]*)/>')
TIME_TERM = "simulation/sim-time-sec ge "
#: condition terms true all through a plain run (the plugin's own gates)
PLAIN_RUN_GATES = {"ap/armed eq 1", "ap/plugin-trim eq 0"}
#: timed events left firing a frame late, and why
LEFT_LATE: dict[tuple[str, str], str] = {}


def timed_events(script: Path) -> list[tuple[str, str, list[tuple[str, bool]]]]:
    """A script's events timed by the clock alone (besides :data:`PLAIN_RUN_GATES`).

    Returns
    -------
    list
        Per event: its name, its ``sim-time-sec ge`` threshold as written, and the properties it
        sets with whether each is an ``FG_RAMP``.
    """
    out = []
    for name, body in EVENT.findall(script.read_text()):
        m = CONDITION.search(body)
        terms = {t.strip() for t in m.group(1).splitlines() if t.strip()} if m else set()
        times = [t.removeprefix(TIME_TERM) for t in terms if t.startswith(TIME_TERM)]
        if len(times) == 1 and terms - {TIME_TERM + times[0]} <= PLAIN_RUN_GATES:
            out.append((name, times[0], [(n, "FG_RAMP" in rest) for n, rest in SET.findall(body)]))
    return out


def intended_frame(threshold: str, text: str) -> int:
    """The frame a ``sim-time-sec ge threshold`` event is meant for: the first at or after it in exact
    arithmetic (JSBSim's clock sums dt in floating point)."""
    start_s, dt_s = run_window(text)
    return math.ceil((Fraction(threshold) - start_s) / dt_s)


TIMED = [
    pytest.param(
        script.name,
        name,
        marks=[pytest.mark.xfail(strict=True, reason=LEFT_LATE[script.name, name])]
        if (script.name, name) in LEFT_LATE
        else [],
        id=f"{script.stem}-{name.replace(' ', '_')}",
    )
    for script in sorted(SCRIPTS.glob("*.xml"))
    for name, _t, _sets in timed_events(script)
]


@pytest.fixture(scope="module")
def plain_flight(tmp_path_factory):
    """A shipped script flown in plain JSBSim once, logging what its timed events set."""
    flights: dict[str, dict[str, np.ndarray]] = {}

    def fly(script: str) -> dict[str, np.ndarray]:
        if script not in flights:
            props = {n for _e, _t, sets in timed_events(SCRIPTS / script) for n, _r in sets}
            flights[script] = fly_plain(script, tmp_path_factory.mktemp("events"), tuple(sorted(props)))
        return flights[script]

    return fly


def test_every_time_condition_sits_half_a_step_before_its_frame():
    # tools/write_trim.py's convention (condition_time), in every time term of every script, the
    # ones another term also gates (a roll-out's heading) included
    write_trim = tool("write_trim")
    off = set()
    for script in SCRIPTS.glob("*.xml"):
        text = script.read_text()
        start_s, dt_s = run_window(text)
        for name, body in EVENT.findall(text):
            for threshold in re.findall(TIME_TERM + r"(\S+)", body):
                t_s = start_s + intended_frame(threshold, text) * dt_s
                if threshold != write_trim.condition_time(float(t_s), float(dt_s)):
                    off.add((script.name, name))
    assert off == set(LEFT_LATE)


@pytest.mark.parametrize(("script", "event"), TIMED)
def test_timed_events_fire_on_their_frame_in_plain_jsbsim(plain_flight, script, event):
    # The frame an event fires on, read from the first change of a property it sets: on that frame
    # for a set or a step, on the next for an FG_RAMP (JSBSim's ramp holds the old value on the
    # frame it fires, its time span being 0 there). The frame it is meant for: intended_frame.
    text = (SCRIPTS / script).read_text()
    _name, threshold, sets = next(e for e in timed_events(SCRIPTS / script) if e[0] == event)
    want = intended_frame(threshold, text)
    d = plain_flight(script)
    fired = set()
    for prop, ramp in sets:
        v = d[prop][want - 3 : want + 4]
        changed = np.flatnonzero(v[1:] != v[:-1])
        if changed.size:
            fired.add(want - 3 + int(changed[0]) + 1 - int(ramp))
    assert fired == {want}, (script, event, threshold, sorted(fired))


def test_plain_jsbsim_flies_the_case_b_roll_in_with_the_native_horizon(tmp_path):
    # the acceptance: bank from 2 to 20 deg within 1.2 s, altitude within 100 m,
    # the native horizon's properties present and tilting
    d = fly_plain("turn_entry_25deg_1s_case_b.xml", tmp_path)
    t, bank_deg = d["t_s"], np.degrees(d["attitude/phi-rad"])
    after = t >= 5.0  # roll_in_start_s of the script
    t2 = t[after][np.argmax(bank_deg[after] >= 2.0)]
    t20 = t[after][np.argmax(bank_deg[after] >= 20.0)]
    assert 0 < t20 - t2 <= 1.2, (t2, t20)
    h_m = d["position/h-sl-ft"] * 0.3048
    assert h_m.max() - h_m.min() < 100.0
    assert abs(h_m[0] - 2000.0) < 1.0
    tilt = d["instrumentation/gyro-horizon/tilt-rad"]
    e1 = float(np.interp(6.0, t, tilt))
    # tilting: E at 1 s of the order of the plugin's (3.3e-3 rad) and growing into the turn
    assert 2e-3 < e1 < 5e-3, e1
    assert np.nanmax(tilt[t >= 60]) > math.radians(5.0)
    # erect (caged, then free for 1 s of settled flight) when the roll-in starts
    assert float(np.interp(5.0, t, tilt)) < 2e-4
    assert np.nanmax(np.abs(d["instrumentation/gyro-horizon/indicated-roll-deg"][after])) > 20.0


@pytest.mark.parametrize("native_instrument", [True, False], ids=["native", "python"])
def test_plain_and_plugin_runs_agree_on_E_at_1s(tmp_path, native_instrument):
    # E(1 s) is the tilt on the frame 1 s after the roll-in's (ap/roll-in-start-s = 5.0 s): in the
    # plain run frame 5,520 from -40 s, its native tilt read from the row after (fly_plain); in the
    # plugin's runs frame 720 from 0 (RollInSummary.E_1s_rad at t_s = 6.0 s), whose log pairs each
    # frame's truth with that frame's indication for either instrument (flight/cosim.py).
    # Tolerance 0.1 %: measured +0.042 % against the native run and +0.040 % against the Python
    # instrument; the plain run settles 40 s from the shipped trim instead of trimming, leaving
    # its speed loop 0.012 m/s fast at the roll-in and its gyro, freed 1 s before in that
    # unsettled flight, tilted 4e-5 rad (the gyro +0.026 %, the flight +0.016 %). The timing
    # errors this guards against are 1.1 % each: a roll-in a frame late, a native tilt a frame old.
    script = "turn_entry_25deg_1s_case_b.xml"
    d = fly_plain(script, tmp_path)
    k = intended_frame("6.0", (SCRIPTS / script).read_text())
    assert k == 5520 and d["t_s"][k] == pytest.approx(6.0, abs=1e-12)
    e_plain = float(d["instrumentation/gyro-horizon/tilt-rad"][k])
    e_plugin = run_script(SCRIPTS / script, native=native_instrument).summary.E_1s_rad
    assert abs(e_plain / e_plugin - 1) < 1e-3, (e_plain, e_plugin)


def test_shipped_native_system_is_the_exported_one():
    # aircraft/a5m4/Systems/gyro_horizon.xml is `horizon export-system` with the default parameters
    shipped = (REPO / "aircraft" / "a5m4" / "Systems" / "gyro_horizon.xml").read_text()
    assert shipped == native.system_xml(HorizonParams())


def test_shipped_trim_matches_a_fresh_trim():
    # tools/write_trim.py wrote the plugin's trim into each initialization file the scripts use and
    # the scripts' engage events, and an acceleration scenario's hand-over to the speed loop (an
    # event setting another trim's speed) that trim's throttle; a fresh trim must give the same
    # values to their printed precision
    import re

    write_trim = tool("write_trim")
    trims = write_trim.trims()
    assert set(trims) == {"init_300kmh_2000m", "init_200kmh_2000m"}
    for init_name, (init, _sets) in trims.items():
        text = (INIT_FILE.parent / f"{init_name}.xml").read_text()
        for tag, value in init.items():
            shipped = float(text.split(f'<{tag} unit="DEG">')[1].split("<")[0])
            assert abs(shipped - value) < 1e-3, (init_name, tag, shipped, value)  # printed to 1e-4 deg
    throttle_at = {
        round(v["ap/speed-setpoint-fps"], 2): v["ap/throttle-trim-norm"] for _i, v in trims.values()
    }
    for script in SCRIPTS.glob("*.xml"):
        s = script.read_text()
        sets = trims[write_trim.initialization_of(script)][1]
        for name, value in sets.items():
            shipped = float(s.split(f'<set name="{name}" value="')[1].split('"')[0])
            assert shipped == pytest.approx(value, rel=1e-5, abs=1e-5), (script.name, name)
        for event in re.findall(r'<event name="(?!engage")[^"]*">.*?</event>', s, flags=re.S):
            speed = re.search(r'<set name="ap/speed-setpoint-fps" value="([^"]+)"/>', event)
            throttle = re.search(r'<set name="ap/throttle-trim-norm" value="([^"]+)"/>', event)
            if speed is not None and throttle is not None:
                want = throttle_at[round(float(speed.group(1)), 2)]
                assert float(throttle.group(1)) == pytest.approx(want, rel=1e-5), script.name
