"""The instrument's options on the command line: recorded in the log, replayed, refused with one line.

Sources: the A5M4's panel position is its file's ``HORIZON`` location from the loaded CG
(``mounting.A5M4_PANEL_M``, the same estimate written as body axes; agreement to 1 mm, the CG's
print precision in the mounting module's note); the shipped initial condition's latitude is
35.68 deg N (``init_300kmh_2000m.xml``).
"""

from __future__ import annotations

import json
import math

import pytest
from helpers import SCRIPTS, horizon

from horizon_plugin.instrument.mounting import A5M4_PANEL_M
from horizon_plugin.log import read_log

SCRIPT = str(SCRIPTS / "turn_entry_25deg_1s_case_b.xml")


def _one_line_error(r, *needles: str) -> None:
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    for n in needles:
        assert n in lines[0], lines[0]


def test_ramp_with_a_compensating_tilt_is_recorded_and_replays_exactly(tmp_path):
    log = tmp_path / "comp.mcap"
    r = horizon(
        "ramp",
        "--c",
        "0.05",
        "--case",
        "b",
        "--bank-deg",
        "25",
        "--duration-s",
        "20",
        "--out",
        str(log),
        "--compensating-tilt-deg",
        "4.6",
        "--json",
    )
    assert r.returncode == 0, r.stderr
    inst = read_log(log).run["instrument"]
    assert inst["compensating_tilt_rad"] == pytest.approx(math.radians(4.6), rel=1e-15)
    same = json.loads(horizon("replay", str(log), "--json").stdout)
    assert same["same_params"] and same["max_abs_diff_rad"] == 0.0
    # the option switched off in the replay: the indication moves (20 s of turn: degrees)
    off = json.loads(horizon("replay", str(log), "--compensating-tilt-deg", "0", "--json").stdout)
    assert not off["same_params"] and off["max_abs_diff_rad"] > math.radians(0.5)


def test_run_at_the_aircraft_panel_with_the_flight_latitude(tmp_path):
    log = tmp_path / "panel.mcap"
    r = horizon(
        "run",
        SCRIPT,
        "--duration-s",
        "4",
        "--position",
        "HORIZON",
        "--inertial-rotation",
        "--out",
        str(log),
        "--json",
    )
    assert r.returncode == 0, r.stderr
    run = read_log(log).run
    pos = run["instrument"]["position_m"]
    assert pos == pytest.approx(list(A5M4_PANEL_M), abs=1e-3)
    assert run["instrument_origin"]["position"]["location"] == "HORIZON"
    # the initial condition's 35.68 deg is geocentric (JSBSim's default for <latitude>): geodetic
    # atan(tan(35.68 deg) / (1 - e^2)) = 35.860 deg at the surface (WGS 84 e^2), 0.003 deg more at 2 km
    geodetic = math.atan(math.tan(math.radians(35.68)) / (1 - 6.69437999014e-3))
    assert run["instrument"]["latitude_rad"] == pytest.approx(geodetic, abs=math.radians(0.01))
    rep = json.loads(horizon("replay", str(log), "--json").stdout)
    assert rep["same_params"] and rep["max_abs_diff_rad"] == 0.0


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (("run", SCRIPT, "--position", "NOPE"), ("--position NOPE", "HORIZON", "EYEPOINT")),
        (("run", SCRIPT, "--position", "1,2"), ("--position '1,2'", "X,Y,Z")),
        (("run", SCRIPT, "--suction-inhg", "3"), ("--suction-inhg", "--rotor")),
        (("run", SCRIPT, "--latitude-deg", "30"), ("--latitude-deg", "--inertial-rotation")),
        (("run", SCRIPT, "--rotor", "--rotor-start-frac", "3"), ("--rotor-start-frac", "[0, 2]")),
        (("run", SCRIPT, "--compensating-tilt-deg", "40"), ("--compensating-tilt-deg",)),
        (
            (
                "ramp",
                "--c",
                "0.05",
                "--case",
                "b",
                "--bank-deg",
                "25",
                "--duration-s",
                "5",
                "--position",
                "HORIZON",
            ),
            ("needs an aircraft",),
        ),
        (
            (
                "ramp",
                "--c",
                "0.05",
                "--case",
                "b",
                "--bank-deg",
                "25",
                "--duration-s",
                "5",
                "--inertial-rotation",
            ),
            ("--latitude-deg",),
        ),
        (
            ("run", SCRIPT, "--native", "--compensating-tilt-deg", "3"),
            ("native system", "compensating_tilt_rad"),
        ),
        (("export-system", "--compensating-tilt-deg", "3"), ("native system", "compensating_tilt_rad")),
    ],
)
def test_bad_instrument_options_one_line_and_nothing_written(tmp_path, args, needles):
    out = tmp_path / "x.mcap"
    extra = ("--out", str(out)) if args[0] != "export-system" else ("--out", str(tmp_path / "g.xml"))
    r = horizon(*args, *extra)
    _one_line_error(r, *needles)
    assert list(tmp_path.iterdir()) == []


def test_export_system_at_a_position_carries_the_lever_arm(tmp_path):
    out = tmp_path / "g.xml"
    r = horizon("export-system", "--out", str(out), "--position=-0.317,0,-0.676")
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    assert "internal/fx" in text and "internal/p-prev" in text


def test_compensate_prints_the_optimum():
    r = horizon("compensate", "--bank-deg", "25", "--turn-s", "60", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["optimal_tilt_deg"] == pytest.approx(d["small_angle_tilt_deg"], rel=0.03)
    assert d["max_tilt_rad"] < d["max_tilt_uncompensated_rad"] / 10


def test_compensate_refuses_a_turn_too_slow_for_any_pre_tilt(tmp_path):
    # a 3 deg bank at 300 km/h: eps alpha / Omega = 40.6 deg, past the model's 30 deg limit; the
    # search would stop at the limit, which is no optimum: one line, exit 2
    r = horizon("compensate", "--bank-deg=3", "--turn-s", "30")
    _one_line_error(r, "30 deg", "40.6")
