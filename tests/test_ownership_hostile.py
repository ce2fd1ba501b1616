"""A study folder's files are the study's only by what it wrote; nothing is written or read through
a link or out of the folder; text from files is escaped on the terminal and in the pages.

Each hostile folder, log or ``study.json`` is built here from one short real study (one module
fixture, copied per test) or from the study of one scenario that fails at once.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import INIT_FILE, SCRIPTS, cli, rewrite_log

from horizon_plugin.analysis.runs import log_ramp
from horizon_plugin.core.doc import Bullet, Bullets, Image, Link, Links, Page, Paragraph, Table, md_text
from horizon_plugin.core.outputs import printable
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.paper import ramp

ENTRY = "turn_entry_25deg_1s_case_b"
USER = {"notes.txt": b"my notes", "mine/data.csv": b"t,x\n0,1\n", "myflight.mcap": b"my flight"}


def one_line(p: subprocess.CompletedProcess[str], status: int, *needles: str) -> None:
    """One line on stderr naming what was wrong, the exit status, no traceback."""
    assert p.returncode == status, (p.returncode, p.stderr)
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    for needle in needles:
        assert needle in p.stderr, p.stderr


def _script(folder: Path, name: str, old: str, new: str) -> Path:
    shutil.copy(INIT_FILE, folder)
    f = folder / name
    f.write_text((SCRIPTS / f"{ENTRY}.xml").read_text().replace(old, new))
    return f


def _start(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "horizon_plugin", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def _wait_for(cond, timeout_s: float = 120.0) -> None:
    deadline = time.time() + timeout_s
    while time.time() < deadline and not cond():
        time.sleep(0.05)
    assert cond(), "timed out"


def _text(path: Path) -> str:
    try:
        return path.read_text()
    except OSError:
        return ""


def _quick(tmp_path: Path) -> Path:
    """A scenario folder whose one script fails at once (no such aircraft): a fast, real study."""
    d = tmp_path / "quick"
    d.mkdir()
    _script(d, "quick.xml", 'aircraft="a5m4"', 'aircraft="nosuchplane"')
    return d


def _add_user_files(out: Path) -> None:
    for rel, data in USER.items():
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        (out / rel).write_bytes(data)


def _user_files_intact(out: Path) -> None:
    for rel, data in USER.items():
        assert (out / rel).read_bytes() == data, rel


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``horizon study`` of the 25 deg case-b entry cut to 25 s (its face at 1 s drawn and animated);
    a user writes ``during.txt`` into the folder while it runs."""
    d = tmp_path_factory.mktemp("owned")
    scripts = d / "scripts"
    scripts.mkdir()
    _script(scripts, f"{ENTRY}.xml", 'end="70.0"', 'end="25.0"')
    out = d / "out"
    proc = _start("study", "--scripts", str(scripts), "--out", str(out))
    _wait_for(lambda: '"running"' in _text(out / ".horizon-study.json"))
    (out / "during.txt").write_text("written while the study ran")
    _stdout, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    return out


def _copy(study: Path, tmp_path: Path) -> Path:
    copy = tmp_path / "copy"
    shutil.copytree(study, copy, symlinks=True)
    return copy


# -- what the study wrote, and only that ------------------------------------------------------
def test_the_manifest_records_each_file_the_study_wrote_with_its_size_and_hash(study):
    import hashlib

    m = json.loads((study / ".horizon-study.json").read_text())
    assert m["state"] == "complete" and set(m["written"]) == set(m["files"])
    for rel, e in m["written"].items():
        data = (study / rel).read_bytes()
        assert e == {"size_bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}, rel
    assert "report.md" in m["files"] and f"logs/{ENTRY}.mcap" in m["files"]
    # the file a user wrote while the study ran is not the study's
    assert "during.txt" not in m["files"] and "during.txt" in m["foreign"]
    assert not (study / ".horizon-study.journal").exists()


def test_the_next_study_keeps_a_file_written_while_the_last_ran(study, tmp_path):
    out = _copy(study, tmp_path)
    p = cli("study", "--scripts", str(_quick(tmp_path)), "--out", str(out))
    assert p.returncode == 1 and "scenario quick failed" in p.stderr, p.stderr
    assert (out / "during.txt").read_text() == "written while the study ran"
    assert not (out / f"logs/{ENTRY}.mcap").exists()  # the study's own, unchanged: removed


def test_a_changed_file_is_kept_and_named(study, tmp_path):
    out = _copy(study, tmp_path)
    with open(out / "report.md", "a") as fh:
        fh.write("\nmy notes on the result\n")
    kept = (out / "report.md").read_bytes()
    one_line(
        cli("study", "--scripts", str(_quick(tmp_path)), "--out", str(out)),
        2,
        "report.md is changed since horizon study wrote it",
    )
    assert (out / "report.md").read_bytes() == kept and (out / f"logs/{ENTRY}.mcap").is_file()


def test_a_killed_study_leaves_the_record_of_what_it_wrote(tmp_path):
    # a short scenario finishes (its worker records its log and figures) while a long one flies;
    # the study is killed (SIGKILL, workers too), then the user adds files to the folder
    if (os.cpu_count() or 1) < 2:
        pytest.skip("the study flies its two scenarios side by side only on two cores")
    scripts = tmp_path / "scripts"
    scripts.mkdir()
    _script(scripts, "short.xml", 'end="70.0"', 'end="8.0"')
    _script(scripts, "long.xml", 'end="70.0"', 'end="3000.0"')
    out = tmp_path / "out"
    proc = _start("study", "--scripts", str(scripts), "--out", str(out))
    journal = out / ".horizon-study.journal"
    _wait_for(lambda: "logs/short.mcap" in _text(journal) and (out / "logs/long.mcap.partial").exists(), 300)
    (out / "during.txt").write_text("written while it ran")
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=60)
    assert json.loads((out / ".horizon-study.json").read_text())["state"] == "running"
    _add_user_files(out)
    # the killed run's unfinished log is not proven its own: refused, nothing removed
    quick = _quick(tmp_path)
    one_line(cli("study", "--scripts", str(quick), "--out", str(out)), 2, "logs/long.mcap.partial")
    _user_files_intact(out)
    assert (out / "logs/short.mcap").is_file()
    # with --force: what the killed run recorded is removed, everything else kept and named
    p = cli("study", "--scripts", str(quick), "--out", str(out), "--force")
    assert p.returncode == 1, p.stderr
    _user_files_intact(out)
    assert (out / "during.txt").is_file() and (out / "logs/long.mcap.partial").is_file()
    assert not (out / "logs/short.mcap").exists() and not list(out.glob("short_*.png"))
    assert "kept" in p.stderr and "notes.txt" in p.stderr, p.stderr
    m = json.loads((out / ".horizon-study.json").read_text())
    assert {"notes.txt", "mine/data.csv", "myflight.mcap", "during.txt"} <= set(m["foreign"])
    assert not {"notes.txt", "mine/data.csv", "myflight.mcap", "during.txt"} & set(m["files"])


# -- nothing through a link, nothing out of the folder ----------------------------------------
@pytest.mark.parametrize(
    "sub, mine",
    [
        ("faces", {f"{ENTRY}_1s.png": b"\x89PNG my picture", f"{ENTRY}.gif": b"GIF89a mine"}),
        ("scenarios", {f"{ENTRY}.md": b"# my notes\n"}),
    ],
)
def test_report_writes_nothing_through_a_linked_folder(study, tmp_path, sub, mine):
    out = _copy(study, tmp_path)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    for name, data in mine.items():
        (elsewhere / name).write_bytes(data)
    shutil.rmtree(out / sub)
    (out / sub).symlink_to(elsewhere)
    for force in ([], ["--force"]):
        one_line(cli("report", str(out), *force), 2, f"{sub} is a symbolic link")
    assert {p.name: p.read_bytes() for p in elsewhere.iterdir()} == mine


def test_study_writes_nothing_through_a_link(tmp_path):
    quick, out = _quick(tmp_path), tmp_path / "out"
    assert cli("study", "--scripts", str(quick), "--out", str(out)).returncode == 1
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "quick.mcap").write_bytes(b"my flight")
    (elsewhere / "notes.md").write_bytes(b"my notes")
    shutil.rmtree(out / "logs")
    (out / "logs").symlink_to(elsewhere)
    for force in ([], ["--force"]):
        one_line(
            cli("study", "--scripts", str(quick), "--out", str(out), *force), 2, "logs is a symbolic link"
        )
    (out / "logs").unlink()
    (out / "report.md").unlink()
    (out / "report.md").symlink_to(elsewhere / "notes.md")
    for force in ([], ["--force"]):
        one_line(
            cli("study", "--scripts", str(quick), "--out", str(out), *force), 2, "report.md is a symbolic"
        )
    assert (elsewhere / "quick.mcap").read_bytes() == b"my flight"
    assert (elsewhere / "notes.md").read_bytes() == b"my notes"


def _patch(out: Path, change) -> None:
    data = json.loads((out / "study.json").read_text())
    change(data)
    (out / "study.json").write_text(json.dumps(data))


def test_report_reads_no_log_out_of_the_folder(study, tmp_path):
    out = _copy(study, tmp_path)
    outside = tmp_path / "outside"
    outside.mkdir()
    shutil.copy(out / f"logs/{ENTRY}.mcap", outside / "evil.mcap")
    m_before = (out / ".horizon-study.json").read_bytes()

    def evil(data):
        data["summary"][0]["scenario"] = "../../../outside/evil"

    _patch(out, evil)
    one_line(cli("report", str(out)), 2, "summary", "a file name")
    shutil.copy(study / "study.json", out / "study.json")
    (out / f"logs/{ENTRY}.mcap").unlink()
    (out / f"logs/{ENTRY}.mcap").symlink_to(outside / "evil.mcap")
    one_line(cli("report", str(out)), 2, f"logs/{ENTRY}.mcap is a symbolic link")
    (out / f"logs/{ENTRY}.mcap").unlink()
    shutil.copy(outside / "evil.mcap", out / f"logs/{ENTRY}.mcap")

    def figure(data):
        data["figures"][ENTRY] = ["../outside/x.png"]

    _patch(out, figure)
    one_line(cli("report", str(out)), 2, f"figures.{ENTRY}[0]")
    assert (out / ".horizon-study.json").read_bytes() == m_before  # refused before writing


def _set(key: str, value, index: int | None = 0, field: str | None = None):
    def change(data):
        if field is None:
            data[key] = value
        else:
            data[key][index][field] = value

    return change


#: A row of study.json's textbook (the fixture's flight has none: it is not a full turn).
TEXTBOOK_ROW = {
    **dict.fromkeys(("instrument", "mark", "claim", "reason"), "x"),
    **dict.fromkeys(("tau_s", "heading_change_deg", "true_bank_deg", "roll_error_deg"), 1.0),
    **dict.fromkeys(("pitch_error_deg", "max_tilt_deg"), 1.0),
    "agrees": True,
}


@pytest.mark.parametrize(
    "change, field",
    [
        (_set("summary", "abc", 0, "E_1s_real_rad"), "summary[0].E_1s_real_rad: expected a number"),
        (_set("summary", True, 0, "tilt_180_rad"), "summary[0].tilt_180_rad: expected a number"),
        (_set("summary", 1e308, 0, "E_1s_real_rad"), "summary[0].E_1s_real_rad: expected a number within"),
        (_set("summary", 3, 0, "verdict"), "summary[0].verdict: expected a string"),
        (_set("sensitivity", "fast", 0, "eps_per_s"), "sensitivity[0].eps_per_s"),
        (_set("options", [1], 0, "E_1s_rad"), "options[0].E_1s_rad"),
        (_set("textbook", [{**TEXTBOOK_ROW, "agrees": "yes"}]), "textbook[0].agrees: expected true or false"),
        (_set("textbook", [{**TEXTBOOK_ROW, "mine": 1}]), "textbook[0].mine: not a field"),
        (_set("summary", {"a": 1}), "summary: expected a list"),
        (_set("failures", "ab"), "failures: expected a list"),
        (_set("failures", [["a", "b", "c"]]), "failures[0]: expected a [scenario, why] pair"),
        (_set("failures", [[1, 2]]), "failures[0][0]: expected a string"),
        (_set("failures", {"a": "b"}), "failures: expected a list"),
        (_set("figures", ["x.png"]), "figures: expected an object"),
        (_set("figures", {ENTRY: "x.png"}), f"figures.{ENTRY}: expected a list"),
        (_set("figures", {"/abs": []}), "figures: a scenario's name"),
        (_set("figures", {ENTRY: [f"{ENTRY}_whole.gif"]}), f"figures.{ENTRY}[0]: expected a figure"),
        (_set("flights", "fast", 0, "tas_kmh"), "flights[0].tas_kmh: expected a number"),
        (_set("flights", 7, 0, "aircraft"), "flights[0].aircraft: expected a string"),
        (_set("flights", [{"warnings": "w"}]), "flights[0]: expected a list"),
    ],
)
def test_report_names_the_malformed_field(study, tmp_path, change, field):
    out = _copy(study, tmp_path)
    _patch(out, change)
    one_line(cli("report", str(out)), 2, "study.json", field)


# -- text from files, escaped -----------------------------------------------------------------
HOSTILE = (
    "<script>alert(1)</script> [x](javascript:alert(1)) **b** &lt;\n# a heading\n<img src=x onerror=alert(1)>"
)


def test_a_failure_text_is_escaped_in_every_page(study, tmp_path):
    out = _copy(study, tmp_path)
    _patch(out, _set("failures", [["evil_one", HOSTILE]]))
    p = cli("report", str(out))
    assert p.returncode == 0, p.stderr
    md = (out / "report.md").read_text()
    assert "<script>" not in md and "<img" not in md and "[x](javascript:" not in md and "**b**" not in md
    assert "\n# a heading" not in md
    line = next(x for x in md.splitlines() if "evil_one" in x)
    assert line == (
        r"- evil_one: &lt;script>alert(1)&lt;/script> \[x\](javascript:alert(1)) \*\*b\*\* &amp;lt; "
        r"# a heading &lt;img src=x onerror=alert(1)>"
    )
    html = (out / "report.html").read_text()
    assert "<script>alert" not in html and "&lt;script&gt;alert(1)" in html


def test_markdown_escapes_only_what_would_be_markup():
    # plain prose is left as it is (a normal study's pages are byte for byte the same)
    for plain in (
        "turn_360_25deg",
        "holds (0.19 deg < 0.5 deg)",
        "Iwana & Miyasaka",
        "300 -> 300 km/h",
        "|y| < alpha",
    ):
        assert md_text(plain) == plain
    assert md_text("_x_ `c` ~s~ \\") == r"\_x\_ \`c\` \~s\~ \\"
    assert md_text("# h", line_start=True) == r"\# h" and md_text("1. x", line_start=True) == r"1\. x"
    assert md_text("- x", line_start=True) == r"\- x" and md_text("> q", line_start=True) == r"\> q"
    page = Page(
        "scenarios/a b.md",
        "t <b>",
        [
            Paragraph("# not a heading\nnor\r\n> a quote"),
            Bullets((Bullet("<i>", lead="*l*"),)),
            Table(("a|b",), (("[c](d)",),)),
            Image("a (1).png", "[alt]", "<cap>"),
            Links((Link("[t]", "x y.md", "<n>"),)),
        ],
    )
    assert page.markdown() == (
        "# t &lt;b>\n\n"
        "\\# not a heading nor > a quote\n\n"
        "- **\\*l\\***&lt;i>\n\n"
        "| a\\|b |\n|---|\n| \\[c\\](d) |\n\n"
        "![\\[alt\\]](../a%20%281%29.png)\n\n&lt;cap>\n\n"
        "- [\\[t\\]](../x%20y.md): &lt;n>\n"
    )


def test_printable_escapes_control_and_format_characters():
    assert printable("plain é, ü and 25°") == "plain é, ü and 25°"
    assert (
        printable("a\x1b]0;owned\x07b\x1b[2Jc\r\n\u202ed\x9b") == r"a\x1b]0;owned\x07b\x1b[2Jc\r\n\u202ed\x9b"
    )


def test_info_prints_a_logs_strings_escaped(tmp_path):
    seed = tmp_path / "seed.mcap"
    log_ramp(ramp.RampSpec(0.05, "b", 25.0, duration_s=2.0, lead_in_s=0.5), HorizonParams(), seed)
    bad = tmp_path / "bad.mcap"
    rewrite_log(
        seed,
        bad,
        run_patch={"source": "ramp\x1b]0;owned\x07"},
        meta_patch={"title\x1b]2;x\x07": "\x1b[2J\x1b[Hcleared\r", "note": "\u202etxt.exe"},
        extra_attachments=[("evil\x1b[2J.txt", b"x")],
    )
    p = cli("info", str(bad))
    assert p.returncode == 0, p.stderr
    for raw in ("\x1b", "\x07", "\r", "\u202e"):
        assert raw not in p.stdout + p.stderr
    assert r"\x1b[2J\x1b[Hcleared\r" in p.stdout and r"evil\x1b[2J.txt" in p.stdout
    assert r"title\x1b]2;x\x07" in p.stdout and r"\u202etxt.exe" in p.stdout


def test_force_replaces_a_killed_runs_unfinished_log_of_a_scenario_it_flies(tmp_path):
    # a killed study leaves logs/<scenario>.mcap.partial: unproven, so a re-run refuses without
    # --force; with it, the re-run replaces that file of its own output's name and flies the scenario
    scripts = tmp_path / "scripts"
    scripts.mkdir()
    _script(scripts, "short.xml", 'end="70.0"', 'end="8.0"')
    out = tmp_path / "out"
    assert cli("study", "--scripts", str(scripts), "--out", str(out)).returncode == 0
    stale = out / "logs" / "short.mcap.partial"
    stale.write_bytes(b"\x89MCAP0\r\n unfinished")
    one_line(cli("study", "--scripts", str(scripts), "--out", str(out)), 2, "logs/short.mcap.partial")
    p = cli("study", "--scripts", str(scripts), "--out", str(out), "--force")
    assert p.returncode == 0, p.stderr
    assert "replaced the unfinished short.mcap.partial" in p.stderr
    assert not stale.exists() and (out / "logs" / "short.mcap").is_file()
