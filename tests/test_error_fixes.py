"""Every error message's suggested fix works when followed.

Each case runs a command that fails with a one-line error naming a fix, checks the message says
what the case expects, then runs the command again with that fix applied and checks it succeeds.
The commands run from an empty folder, as a user's would (``scripts/...`` names the shipped
scenarios there).
"""

from __future__ import annotations

import contextlib
import json
import subprocess
from pathlib import Path

import helpers
import pytest

RAMP = ["ramp", "--c", "0.05", "--case", "b", "--bank-deg", "25", "--duration-s", "3"]


def horizon(cwd: Path, *args: str, process: bool = False) -> subprocess.CompletedProcess[str]:
    """``horizon ARGS`` run from the folder ``cwd``: in this process (:func:`helpers.cli`), or in a
    process of its own if ``process``."""
    with contextlib.chdir(cwd):
        return helpers.horizon(*args) if process else helpers.cli(*args)


@pytest.fixture
def ramp_log(tmp_path: Path) -> Path:
    p = horizon(tmp_path, *RAMP, "--out", "r.mcap")
    assert p.returncode == 0, p.stderr
    return tmp_path / "r.mcap"


def _fails_then_works(
    cwd: Path, bad: list[str], hint: str, fixed: list[str], process: bool = False
) -> subprocess.CompletedProcess[str]:
    p = horizon(cwd, *bad)
    assert p.returncode in (1, 2) and hint in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    ok = horizon(cwd, *fixed, process=process)
    assert ok.returncode == 0, ok.stderr
    return ok


def test_an_existing_log_pass_force(tmp_path, ramp_log):
    _fails_then_works(
        tmp_path,
        [*RAMP, "--out", "r.mcap"],
        "pass --force to replace it",
        [*RAMP, "--out", "r.mcap", "--force"],
    )


def test_too_many_steps_pass_max_steps(tmp_path):
    long = [*RAMP[:-1], "600", "--out", "long.mcap"]
    _fails_then_works(
        tmp_path,
        [*long, "--max-steps", "100"],
        "pass --max-steps N to allow it",
        [*long, "--max-steps", "80000"],
    )


def test_an_aircraft_without_the_autopilot_fly_the_pilot_scenario(tmp_path):
    # the script's ap/* bank command acts on nothing aboard a stock aircraft; the scenario the
    # message names moves the ailerons itself, and its roll-in happens on the same aircraft
    bad = ["run", "scripts/turn_entry_25deg_1s_case_b.xml", "--aircraft", "t6texan2", "--duration-s", "9"]
    ok = _fails_then_works(
        tmp_path,
        bad,
        "e.g. scripts/turn_entry_25deg_1s_pilot.xml)",
        [
            "run",
            "scripts/turn_entry_25deg_1s_pilot.xml",
            "--aircraft",
            "t6texan2",
            "--duration-s",
            "9",
            "--json",
        ],
    )
    assert json.loads(ok.stdout)["bank_at_1s_deg"] > 10.0


def test_a_speed_the_aircraft_cannot_fly_give_one_it_can(tmp_path):
    # the stock c172x cannot hold level flight at the scenario's 300 km/h; at 180 km/h it can
    bad = ["run", "scripts/turn_entry_25deg_1s_pilot.xml", "--aircraft", "c172x", "--duration-s", "2"]
    _fails_then_works(tmp_path, bad, "with --speed-kmh and --altitude-m", [*bad, "--speed-kmh", "180"])


def test_python_only_options_under_native_drop_native(tmp_path):
    bad = [
        "run",
        "scripts/turn_entry_25deg_1s_case_b.xml",
        "--duration-s",
        "2",
        "--compensating-tilt-deg",
        "3",
    ]
    _fails_then_works(tmp_path, [*bad, "--native"], "(horizon run without --native)", bad)


def test_an_instant_the_flight_never_reaches_pass_at(tmp_path, ramp_log):
    _fails_then_works(
        tmp_path,
        ["frames", "r.mcap", "--at", "100", "--out", "f"],
        "expected an instant the flight reaches",
        ["frames", "r.mcap", "--at", "2", "--out", "f"],
    )


def test_too_many_frames_pass_max_frames(tmp_path, ramp_log):
    args = ["animate", "r.mcap", "--out", "a.gif"]
    _fails_then_works(
        tmp_path, [*args, "--max-frames", "2"], "--max-frames N to allow it", [*args, "--max-frames", "40"]
    )


def test_an_fmu_needs_its_suffix(tmp_path):
    _fails_then_works(
        tmp_path,
        ["export-fmu", "--out", "x.zip"],
        "(e.g. gyro_horizon.fmu)",
        ["export-fmu", "--out", "gyro_horizon.fmu"],
        process=True,  # pythonfmu imports the model's module by its name: a fresh interpreter's
    )


def test_the_inertial_rotation_of_a_ramp_give_latitude(tmp_path):
    bad = [*RAMP, "--out", "i.mcap", "--inertial-rotation"]
    _fails_then_works(tmp_path, bad, "give --latitude-deg", [*bad, "--latitude-deg", "35.7"])


def test_a_roll_in_the_rules_miss_give_its_start(tmp_path):
    # a user's roll to 8.7 deg only (aileron released at 2 deg; the rules find a roll-in past 10 deg):
    # compare has nothing to match until its start is given, then it matches it with the paper's ramp
    from helpers import user_script

    script = tmp_path / "shallow.xml"
    script.write_text(user_script(end=12, roll_s=4.9958, hold_deg=2.0))
    run = ["run", str(script), "--root", jsbsim_root()]
    assert horizon(tmp_path, *run, "--out", "c.mcap").returncode == 0
    p = horizon(tmp_path, "compare", "c.mcap", "--out", "cmp")
    assert p.returncode == 2 and "give its start with horizon run --roll-in-start-s" in p.stderr, p.stderr
    fixed = horizon(tmp_path, *run, "--out", "c2.mcap", "--roll-in-start-s", "5")
    assert fixed.returncode == 0, fixed.stderr
    ok = horizon(tmp_path, "compare", "c2.mcap", "--out", "cmp2")
    assert ok.returncode == 0, ok.stderr


def jsbsim_root() -> str:
    import jsbsim

    return str(jsbsim.get_default_root_dir())
