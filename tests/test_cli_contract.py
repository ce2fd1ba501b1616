"""The command line does what it says: --version, help on every option, --native and --root
through the CLI, and a scenario whose roll-in never happens fails in one line."""

from __future__ import annotations

import argparse
import json
import shutil

from helpers import INIT_FILE, REPO, SCRIPTS, cli, horizon

from horizon_plugin import __version__
from horizon_plugin import log as hlog
from horizon_plugin.cli.main import build_parser


def test_version():
    # as a user runs it: ``python -m horizon_plugin`` in a process of its own
    p = horizon("--version")
    assert p.returncode == 0 and p.stdout.strip() == f"horizon_plugin {__version__}"


def test_every_option_of_every_command_has_help():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = [
        f"{name} {'/'.join(a.option_strings) or a.dest}"
        for name, sp in sub.choices.items()
        for a in sp._actions
        if not isinstance(a, argparse._HelpAction) and not a.help
    ]
    assert missing == []
    assert all(c.help for c in sub._choices_actions)


def test_native_is_passed_on_by_the_cli(tmp_path):
    out = tmp_path / "native.mcap"
    p = cli("run", str(SCRIPTS / "turn_entry_25deg_1s_case_b.xml"), "--native", "--out", str(out), "--json")
    assert p.returncode == 0, p.stderr
    run = json.loads(hlog.read_log(out).attachments["run.json"])
    assert run["instrument_implementation"].startswith("native")
    py = cli("run", str(SCRIPTS / "turn_entry_25deg_1s_case_b.xml"), "--duration-s", "7", "--json")
    # the native system and the Python instrument: close, not the same code (test_native.py
    # holds the agreement bound); a --native flag that was dropped would give identical numbers
    e_native, e_py = json.loads(p.stdout)["E_1s_rad"], json.loads(py.stdout)["E_1s_rad"]
    assert e_native != e_py and abs(e_native / e_py - 1) < 0.05


def test_root_flies_a_users_own_aircraft_and_script(tmp_path):
    # a JSBSim root of the user's: the project's aircraft under another name, its own script
    root = tmp_path / "myroot"
    shutil.copytree(REPO / "aircraft" / "a5m4", root / "aircraft" / "myplane")
    (root / "aircraft" / "myplane" / "a5m4.xml").rename(root / "aircraft" / "myplane" / "myplane.xml")
    (root / "scripts").mkdir()
    text = (
        (SCRIPTS / "turn_entry_25deg_1s_case_b.xml")
        .read_text()
        .replace('aircraft="a5m4"', 'aircraft="myplane"')
    )
    (root / "scripts" / "mine.xml").write_text(text.replace('value="25"', 'value="15"'))
    p = cli("run", "scripts/mine.xml", "--root", str(root), "--json", "--duration-s", "8")
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)
    assert 14.0 < obj["bank_at_1s_deg"] < 16.5
    s = cli("study", "--root", str(root), "--out", str(tmp_path / "study"), "--json")
    assert s.returncode == 0, s.stderr
    assert [r["scenario"] for r in json.loads(s.stdout)["summary"]] == ["mine"]
    bad = cli("run", "scripts/mine.xml", "--root", str(tmp_path / "nope"))
    assert bad.returncode == 2 and "--root" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1


def test_a_roll_in_that_never_happens_fails_in_one_line(tmp_path):
    # the bank-tracking scenarios act through the project's autopilot; a stock aircraft lacks it
    out = tmp_path / "t6.mcap"
    p = cli("run", "scripts/turn_entry_25deg_1s_case_b.xml", "--aircraft", "t6texan2", "--out", str(out))
    assert p.returncode == 1
    line = p.stderr.strip()
    assert len(line.splitlines()) == 1 and "roll-in never happened" in line and "horizon_autopilot" in line
    log = hlog.read_log(out)
    assert log.status == "incomplete" and "roll-in never happened" in log.metadata["reason"]
    # the README's stock-aircraft example moves the controls itself, and flies
    ok = cli("run", "scripts/turn_entry_25deg_1s_pilot.xml", "--aircraft", "t6texan2", "--json")
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["bank_at_1s_deg"] > 10.0


def test_a_study_with_nothing_to_fly_fails(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    p = cli("study", "--scripts", str(empty), "--out", str(tmp_path / "s"))
    assert p.returncode == 2 and "no JSBSim scripts" in p.stderr
    assert not (tmp_path / "s").exists()


def test_a_script_with_its_own_initialization_file_beside_it(tmp_path):
    # a copied script-and-initialization pair flies as edited (the copy beside the script wins)
    shutil.copy(SCRIPTS / "turn_entry_25deg_1s_case_b.xml", tmp_path / "s.xml")
    (tmp_path / INIT_FILE.name).write_text(
        INIT_FILE.read_text().replace(
            '<altitude unit="M"> 2000.0 </altitude>', '<altitude unit="M"> 1000.0 </altitude>'
        )
    )
    out = tmp_path / "s.mcap"
    p = cli("run", str(tmp_path / "s.xml"), "--out", str(out), "--duration-s", "2")
    assert p.returncode == 0, p.stderr
    alt = hlog.read_log(out).topic("/fdm")["altitude_m"]
    assert abs(float(alt[0]) - 1000.0) < 5.0
