"""Any JSBSim script flies with the horizon attached: JSBSim's own stock data as a user's root.

The roll-in is found from the flight when the script states none (``manoeuvres.find_roll_in``);
what kind of flight it was is decided from its numbers; a settle that did not hold is a warning;
a script's ``<output>`` files stay inside the run's folder. The flights are real JSBSim runs of
JSBSim's stock scripts and aircraft (``jsbsim.get_default_root_dir()``, copied as a user's root)
and of a script written here with no ``ap/*`` property.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import jsbsim
import numpy as np
import pytest
from helpers import cli, user_script

from horizon_plugin.log import read_log
from horizon_plugin.loop import manoeuvres as M

STOCK = Path(jsbsim.get_default_root_dir())
DT = 1 / 120


@pytest.fixture(scope="module")
def user_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """JSBSim's stock data copied as a user's JSBSim root."""
    root = tmp_path_factory.mktemp("user_root")
    for sub in ("aircraft", "engine", "systems", "scripts"):
        shutil.copytree(STOCK / sub, root / sub)
    return root


def _columns(t: np.ndarray, roll: np.ndarray, **kw: np.ndarray) -> M.FlightColumns:
    z = np.zeros_like(t)
    base = dict(
        t_s=t,
        roll_rad=roll,
        pitch_rad=z,
        heading_rad=z,
        p_rad_s=np.gradient(roll, t),
        q_rad_s=z,
        r_rad_s=z,
        tas_m_s=z + 80.0,
        altitude_m=z + 1000.0,
        specific_force_z_m_s2=z - M.G_M_S2,
        specific_force_norm_m_s2=z + M.G_M_S2,
        roll_error_rad=z,
        pitch_error_rad=z,
        tilt_rad=z,
        tumbled=z,
        terrain_m=0.0,
    )
    base.update(kw)
    return M.FlightColumns(**base)  # type: ignore[arg-type]


def test_roll_in_and_roll_out_found_from_a_bank_profile():
    # a roll at 25 deg/s from t = 5 s to 25 deg, held 20 s, rolled out at -25 deg/s: the roll-in's start
    # is the last sample before the roll at which the roll rate was at most 0.05 deg/s (the central
    # difference at 5.0 s is already half the roll's rate, so the sample before it: one step early)
    t = np.arange(0, 40, DT)
    rate = math.radians(25.0)
    roll = np.clip((t - 5.0) * rate, 0, math.radians(25)) - np.clip((t - 26.0) * rate, 0, math.radians(25))
    t_in = M.find_roll_in(t, roll)
    assert t_in is not None and abs(t_in - 5.0) <= DT + 1e-9
    t_out = M.find_roll_out(t, roll, t_in)
    assert t_out is not None and abs(t_out - 26.0) <= DT + 1e-9
    assert M.find_roll_in(t, np.zeros_like(t)) is None  # level: no roll-in
    assert M.find_roll_in(t, np.where(t > 5, math.radians(12), 0.0) * (t < 5.5)) is None  # 0.5 s: no turn


def test_a_cruise_is_never_a_pull_up_and_a_pull_up_is():
    t = np.arange(0, 60, DT)
    cruise = M.flight_kind(_columns(t, np.zeros_like(t)))
    assert cruise.kind == "cruise" and cruise.roll_in_start_s is None
    assert "cruise" in cruise.sentence() and "pull-up" not in cruise.sentence()
    fz = np.where((t > 10) & (t < 14), -2.0 * M.G_M_S2, -M.G_M_S2)
    pull = M.flight_kind(_columns(t, np.zeros_like(t), specific_force_z_m_s2=fz))
    assert pull.kind == "pull-up" and pull.numbers["max_load_factor_g"] == pytest.approx(2.0)
    # a 5 s speed transient that recovers is no acceleration (the net change is under 5 m/s)
    tas = 80.0 + 2.5 * np.clip(t - 1, 0, 1) - 2.5 * np.clip(t - 30, 0, 1)
    assert M.flight_kind(_columns(t, np.zeros_like(t), tas_m_s=tas)).kind == "cruise"
    accel = M.flight_kind(_columns(t, np.zeros_like(t), tas_m_s=80.0 + 0.5 * t))
    assert accel.kind == "acceleration" and accel.numbers["accel_m_s2"] == pytest.approx(0.5)


def test_the_project_scripts_roll_in_is_found_where_it_declares_it(tmp_path):
    # the declared roll-in (ap/roll-in-start-s = 5 s) against the one found from the same flight
    from horizon_plugin import run_script

    res = run_script("scripts/turn_entry_25deg_1s_case_b.xml", duration_s=12.0)
    assert res.flight is not None and res.flight.kind == "turn entry" and res.flight.source == "declared"
    assert res.settle is not None and res.settle.checked and res.settle.settled, res.settle
    c = res.run  # the run description states the declared start
    assert c["roll_in_start_s"] == 5.0
    # the autopilot's bank command at 5 s moves the ailerons, and the roll follows two frames later
    # (JSBSim's actuator lag): the last quiet frame before it is within two frames of the command
    found = _found_roll_in(tmp_path)
    assert 5.0 <= found <= 5.0 + 2 * DT, found


def _found_roll_in(tmp_path: Path) -> float:
    log = tmp_path / "b.mcap"
    assert (
        cli(
            "run", "scripts/turn_entry_25deg_1s_case_b.xml", "--duration-s", "12", "--out", str(log)
        ).returncode
        == 0
    )
    fdm = read_log(log).topic("/fdm")
    t_in = M.find_roll_in(fdm["t_s"], fdm["roll_rad"])
    assert t_in is not None
    return t_in


def test_a_users_own_script_with_no_project_property_flies_and_its_roll_in_is_found(tmp_path, user_root):
    script = tmp_path / "my_roll_in.xml"
    script.write_text(user_script(end=12, roll_s=4.9958, output=""))
    log = tmp_path / "mine.mcap"
    p = cli("run", str(script), "--root", str(user_root), "--json", "--out", str(log))
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)
    assert obj["flight"]["kind"] == "turn entry" and obj["flight"]["source"] == "flight"
    t_in = obj["roll_in_start_s"]
    # the aileron's ramp starts at the 5 s frame; the roll's rate passes 0.05 deg/s a few frames on
    assert 5.0 <= t_in <= 5.0 + 0.05, t_in
    assert obj["E_1s_rad"] > 0 and math.isfinite(obj["bank_at_1s_deg"])
    # the log carries the found start (its run.json states none), so a replay counts from it
    lg = read_log(log)
    assert lg.run["roll_in_start_s"] is None and lg.roll_in_start_s == t_in
    rp = cli("replay", str(log), "--json")
    assert rp.returncode == 0, rp.stderr
    assert json.loads(rp.stdout)["E_1s_rad"] == obj["E_1s_rad"]
    # --roll-in-start-s overrides the flight's own
    p2 = cli("run", str(script), "--root", str(user_root), "--json", "--roll-in-start-s", "5.5")
    assert p2.returncode == 0, p2.stderr
    o2 = json.loads(p2.stdout)
    assert o2["roll_in_start_s"] == 5.5 and o2["flight"]["source"] == "option"


@pytest.mark.parametrize(
    "name, kinds",
    [
        ("737_cruise.xml", {"cruise"}),  # a level cruise: never a pull-up
        ("Concorde_runway_test.xml", {"ground"}),
        ("ball.xml", {"ballistic"}),
        ("c1723.xml", {"turn entry"}),  # a take-off, then a heading hold's turn
    ],
)
def test_stock_scripts_fly_with_the_horizon_attached(tmp_path, user_root, name, kinds):
    log = tmp_path / "s.mcap"
    args = ["--duration-s", "300"] if name == "ball.xml" else []
    p = cli(
        "run", str(user_root / "scripts" / name), "--root", str(user_root), "--json", "--out", str(log), *args
    )
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)
    assert obj["flight"]["kind"] in kinds, obj["flight"]
    fig = obj["figures"]
    assert math.isfinite(fig["max_tilt_rad"]) and 0 <= fig["max_tilt_at_s"] <= obj["duration_s"] + obj["dt_s"]
    lg = read_log(log)
    assert lg.status == "complete" and json.loads(lg.metadata["flight"])["kind"] == obj["flight"]["kind"]
    if obj["flight"]["kind"] != "turn entry":
        assert obj["roll_in_start_s"] is None and obj["E_1s_rad"] is None  # no E(1 s) without a roll-in
    text = cli("run", str(user_root / "scripts" / name), "--root", str(user_root), *args)
    assert text.returncode == 0 and "the flight:" in text.stdout and "over the flight:" in text.stdout


def test_a_scripts_output_directives_stay_inside_the_run(tmp_path, user_root):
    # JSBSim writes <output name=...> relative to its output path: "../x" and "/abs" would leave it
    outside = tmp_path / "outside"
    outside.mkdir()
    mine = outside / "mine.csv"
    mine.write_text("my data")
    out = (
        f'<output name="{mine}" type="CSV" rate="10"><property>attitude/phi-deg</property></output>'
        '<output name="../../../../../../../../escaped.csv" type="CSV" rate="10">'
        "<property>attitude/phi-deg</property></output>"
    )
    script = tmp_path / "writer.xml"
    script.write_text(user_script(end=2, roll_s=1.0, output=out))
    log = tmp_path / "w.mcap"
    p = cli("run", str(script), "--root", str(user_root), "--json", "--out", str(log))
    assert p.returncode == 0, p.stderr
    assert mine.read_text() == "my data" and not Path("/escaped.csv").exists()
    assert json.loads(p.stdout)["status"] == "complete"
    # JSBSim did write both (their names kept, their folders dropped): inside the run's work folder
    assert sorted(read_log(log).run["jsbsim_outputs"]) == ["escaped.csv", "mine.csv"]


def test_a_badly_settled_flight_is_a_warning_with_its_numbers(tmp_path, user_root):
    # the user's script without JSBSim's trim: the 737 leaves its initial condition sinking (-34 m
    # in the 2 s before the roll-in, measured), its gyro pulled off by the unbalanced forces; the
    # run says so (its JSON, stderr) with the numbers, exit 0. With the trim it is settled.
    hurried = tmp_path / "untrimmed.xml"
    hurried.write_text(
        user_script(end=8, roll_s=4.9958, output="").replace(
            '<set name="simulation/do_simple_trim" value="1"/>', ""
        )
    )
    p = cli("run", str(hurried), "--root", str(user_root), "--json")
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)
    st = obj["settle"]
    assert st["checked"] and not st["settled"] and st["height_change_m"] < -M.SETTLE_HEIGHT_M, st
    assert any("the height changed" in w and "bound 3 m" in w for w in obj["warnings"])
    assert all(f"warning: {w}" in p.stderr for w in obj["warnings"])
    trimmed = tmp_path / "trimmed.xml"
    trimmed.write_text(user_script(end=8, roll_s=4.9958, output=""))
    ok = json.loads(cli("run", str(trimmed), "--root", str(user_root), "--json").stdout)
    assert ok["settle"]["checked"] and abs(ok["settle"]["height_change_m"]) < M.SETTLE_HEIGHT_M


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--speed-kmh", "-5"], "--speed-kmh -5.0: expected a speed"),
        (["--speed-kmh", "nan"], "--speed-kmh nan"),
        (["--altitude-m", "1e9"], "--altitude-m 1000000000.0: expected an altitude"),
        (["--roll-in-start-s", "inf"], "--roll-in-start-s inf: expected a finite time"),
    ],
)
def test_bad_flight_options_are_one_line_errors(args, expected):
    p = cli("run", "scripts/turn_entry_25deg_1s_case_b.xml", *args)
    assert p.returncode == 2 and expected in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr


def test_speed_and_altitude_change_the_projects_turn_on_another_aircraft():
    from horizon_plugin import run_script

    res = run_script(
        "scripts/turn_entry_25deg_1s_case_b.xml",
        aircraft="c172x",
        duration_s=8.0,
        speed_kmh=180.0,
        altitude_m=1500.0,
    )
    assert res.trim is not None
    assert res.trim.tas_m_s * 3.6 == pytest.approx(180.0, abs=0.5) and res.trim.altitude_m == pytest.approx(
        1500.0, abs=5
    )
    assert res.run["speed_kmh"] == 180.0 and res.run["altitude_m"] == 1500.0


def test_a_study_of_a_users_own_flights_says_only_what_they_were(tmp_path, user_root):
    # a roll-in, a cruise (its aileron event never fires) and an untrimmed roll-in, on the stock 737:
    # every sentence about them is true of them (aircraft, speed, kind; no A5M4, no pull-up)
    scripts = tmp_path / "scripts"
    scripts.mkdir()
    (scripts / "roll_in.xml").write_text(user_script(end=12, roll_s=4.9958))
    (scripts / "cruise.xml").write_text(user_script(end=10, roll_s=100.0))
    (scripts / "untrimmed.xml").write_text(
        user_script(end=9, roll_s=4.9958).replace('<set name="simulation/do_simple_trim" value="1"/>', "")
    )
    out = tmp_path / "study"
    p = cli("study", "--root", str(user_root), "--scripts", str(scripts), "--out", str(out), "--json")
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)
    kinds = {f["name"]: f["kind"] for f in obj["flights"]}
    assert kinds == {"roll_in": "turn entry", "cruise": "cruise", "untrimmed": "turn entry"}, kinds
    assert {r["scenario"] for r in obj["summary"]} == {"roll_in", "untrimmed"}
    assert not obj["acceleration"]  # a cruise is never analysed as a pull-up
    report = (out / "report.md").read_text()
    assert "A5M4" not in report and "a pull-up" not in report.lower()  # (the table's note says "or pull-up")
    assert "(the 737 at 823 km/h, 9,144 m)" in report, report[:800]
    assert "| cruise | 737 | a cruise," in report
    settle = report[report.index("## Not settled before the manoeuvre") :]
    assert "untrimmed (737): not settled: the height changed" in settle
    # the trimmed one's height held (its gyro may still carry the 0.05 deg the frames before JSBSim's
    # trim left: measured 0.052 deg, which is then said too)
    assert "roll_in (737): not settled: the height" not in settle
    data = json.loads((out / "study.json").read_text())
    assert [f["name"] for f in data["flights"]] == sorted(kinds)


def test_output_directives_of_a_project_scenario_and_of_an_aircraft_stay_inside(tmp_path):
    # the same for the project's declared scenarios (their script copied with an <output> added) and
    # for an <output> in an aircraft file under --root: the named file outside is never written
    root = tmp_path / "root"
    shutil.copytree(STOCK / "aircraft" / "c172x", root / "aircraft" / "c172x")
    shutil.copytree(STOCK / "engine", root / "engine")
    shutil.copytree(STOCK / "systems", root / "systems")
    victim = tmp_path / "victim.csv"
    victim.write_text("keep me")
    directive = f'<output name="{victim}" type="CSV" rate="10"><property>attitude/phi-deg</property></output>'
    ac = root / "aircraft" / "c172x" / "c172x.xml"
    ac.write_text(ac.read_text().replace("</fdm_config>", f"{directive}\n</fdm_config>"))
    script = tmp_path / "turn.xml"
    text = (Path(__file__).resolve().parent.parent / "scripts" / "turn_entry_25deg_1s_pilot.xml").read_text()
    script.write_text(text.replace("</runscript>", directive.replace("victim", "victim2") + "\n</runscript>"))
    (tmp_path / "victim2.csv").write_text("keep me too")
    init = Path(__file__).resolve().parent.parent / "aircraft" / "a5m4"
    for f in init.glob("init_*.xml"):  # the scenario's initialization file beside its copy
        shutil.copy(f, tmp_path / f.name)
    log = tmp_path / "run" / "turn.mcap"
    log.parent.mkdir()
    p = cli(
        "run",
        str(script),
        "--root",
        str(root),
        "--aircraft",
        "c172x",
        "--speed-kmh",
        "180",
        "--duration-s",
        "2",
        "--out",
        str(log),
    )
    assert p.returncode == 0, p.stderr
    assert victim.read_text() == "keep me" and (tmp_path / "victim2.csv").read_text() == "keep me too"
    # the run description names the files as JSBSim wrote them: inside the run's work folder
    assert {"victim.csv", "victim2.csv"} <= set(read_log(log).run["jsbsim_outputs"])
    assert sorted(p.name for p in tmp_path.rglob("victim*.csv")) == ["victim.csv", "victim2.csv"]


def test_study_and_sweep_fly_the_projects_turn_at_another_speed_and_altitude(tmp_path):
    # --speed-kmh and --altitude-m on study and sweep: the flights' trims are there (the study's
    # records and opening say so; a sweep point's log holds the height)
    repo = Path(__file__).resolve().parent.parent
    scripts = tmp_path / "scripts"
    scripts.mkdir()
    text = (repo / "scripts" / "turn_entry_25deg_1s_pilot.xml").read_text()
    (scripts / "short_pilot.xml").write_text(text.replace('end="70.0"', 'end="9.0"'))
    out = tmp_path / "study"
    p = cli(
        "study",
        "--scripts",
        str(scripts),
        "--out",
        str(out),
        "--speed-kmh",
        "250",
        "--altitude-m",
        "1500",
        "--json",
    )
    assert p.returncode == 0, p.stderr
    (f,) = json.loads(p.stdout)["flights"]
    assert f["tas_kmh"] == pytest.approx(250.0, abs=0.5) and f["altitude_m"] == pytest.approx(1500.0, abs=2)
    assert "(the project's A5M4 at 250 km/h, 1,500 m)" in (out / "report.md").read_text()
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(
        f'[grid]\nkind = "jsbsim"\nscript = "{scripts / "short_pilot.xml"}"\nduration_s = 2.0\n'
        "altitude_m = [1200.0, 2500.0]\n"
    )
    sw = tmp_path / "sweep"
    p = cli("sweep", str(cfg), "--out", str(sw), "-j", "1", "--keep-logs", "--speed-kmh", "260", "--json")
    assert p.returncode == 0, p.stderr
    rows = json.loads(p.stdout)["rows"]
    heights = sorted(float(read_log(r["log"]).topic("/fdm")["altitude_m"][0]) for r in rows)
    assert heights == pytest.approx([1200.0, 2500.0], abs=2)
    speeds = [float(read_log(r["log"]).topic("/fdm")["tas_m_s"][0]) * 3.6 for r in rows]
    assert speeds == pytest.approx([260.0, 260.0], abs=0.5)


def test_native_on_a_script_that_trims_in_flight_says_what_that_does(user_root):
    # JSBSim runs the exported system inside the iterations of a trim a script's event asks for
    # (the stock c1722.xml trims at 0.5 s): the native run says so; the Python instrument's does not
    script = str(user_root / "scripts" / "c1722.xml")
    native = json.loads(
        cli("run", script, "--root", str(user_root), "--native", "--json", "--duration-s", "2").stdout
    )
    python = json.loads(cli("run", script, "--root", str(user_root), "--json", "--duration-s", "2").stdout)
    assert any("inside the trim's iterations" in w for w in native["warnings"])
    assert not any("trim" in w for w in python["warnings"])


def test_a_linearizing_script_writes_where_it_says_and_never_over_a_file(tmp_path, monkeypatch, user_root):
    """JSBSim writes a linearization (``simulation/do_linearization``) to ``<model>_lin.sce`` in the
    current folder: the run says so, and a second run refuses to write over the first's file."""
    monkeypatch.chdir(tmp_path)
    script = user_root / "scripts" / "737_cruise_steady_turn_linearize.xml"
    args = ["run", str(script), "--root", str(user_root), "--duration-s", "1", "--json"]
    first = cli(*args, "--out", str(tmp_path / "a.mcap"))
    assert first.returncode == 0, first.stderr
    written = tmp_path / "737_lin.sce"
    assert written.read_text().startswith("737.x0=")
    assert f"simulation/do_linearization: JSBSim writes its linearization to {written}" in " ".join(
        json.loads(first.stdout)["warnings"]
    )
    before = written.read_bytes()
    second = cli(*args, "--out", str(tmp_path / "b.mcap"))
    assert second.returncode == 2
    assert second.stderr.strip().count("\n") == 0 and str(written) in second.stderr, second.stderr
    assert written.read_bytes() == before and not (tmp_path / "b.mcap").exists()
