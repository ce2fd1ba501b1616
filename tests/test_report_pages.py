"""The report that reads in two minutes and the study as one HTML page.

The first page holds the answer, the summary and the faces in under 150 lines; every link and
image of every page resolves; each answer bullet is recomputed here from the study's CSV and JSON
rows and its logs (not from ``answer.py``) and checked word by word; ``horizon report`` rebuilds the
same bytes without flying; ``report.html`` is self-contained, its tables are the row objects' cells,
and headless Chromium loads every image with no error and shows the summary table and a face at
the top of its screenshot (kept as ``report_screenshot.png`` in the study folder).
"""

from __future__ import annotations

import csv
import json
import math
import re
import shutil
import subprocess
import tempfile
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from conftest import STUDY_ENTRY as ENTRY
from conftest import STUDY_TURN as TURN
from helpers import cli

from horizon_plugin import log as hlog
from horizon_plugin.analysis import compare, metrics
from horizon_plugin.analysis.closed_loop import ClosedLoopRow
from horizon_plugin.analysis.compare import SensitivityRow, SummaryRow
from horizon_plugin.analysis.vacuum_failure import FailureRow
from horizon_plugin.core.doc import Image, Page, Table
from horizon_plugin.figures import faces
from horizon_plugin.report import answer
from horizon_plugin.report.browser import find_chromium
from horizon_plugin.report.html import render_html
from horizon_plugin.report.markdown import summary_grid
from horizon_plugin.report.pages import sensitivity_grid

FIRST_PAGE_MAX_LINES = 150


@pytest.fixture(scope="module")
def study(short_study: Path) -> Path:
    """The session's study (conftest's ``short_study``): the 25 deg case-b entry (cut to 25 s, its own
    name kept: its face at 1 s is drawn) and the 360 deg turn (its faces after 90 and 180 deg and at
    the roll-out, animated)."""
    return short_study


def _csv(path: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(open(path)))


def _bullet(report: str, lead: str) -> list[str]:
    found = [line for line in report.splitlines() if line.startswith(f"- **{lead}**")]
    assert found, f"no bullet {lead!r} in the answer"
    return found


def _span(lo: float, hi: float, fmt: str, sep: str = "-") -> str:
    a, b = format(lo, fmt), format(hi, fmt)
    return a if a == b else f"{a}{sep}{b}"


def test_first_page_is_short_and_holds_the_answer_summary_and_faces(study):
    text = (study / "report.md").read_text()
    lines = text.splitlines()
    assert len(lines) < FIRST_PAGE_MAX_LINES, len(lines)
    heads = [line for line in lines if line.startswith("## ")]
    assert heads[:3] == [
        "## The answer in brief",
        "## Summary",
        "## The horizon drawn: indicated beside true",
    ]
    assert "![summary](summary.png)" in text
    for name in (f"{ENTRY}_1s", f"{TURN}_90deg", f"{TURN}_180deg", f"{TURN}_rollout"):
        assert f"](faces/{name}.png)" in text, name
        assert (study / "faces" / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    assert f"](faces/{TURN}.gif)" in text
    # the detail is linked, not shown: no per-scenario or sensitivity table on the first page
    for page in ("sensitivity.md", "options.md", "limit_cycle.md", "textbook.md"):
        assert f"]({page})" in text and (study / page).is_file(), page
    for name in (ENTRY, TURN):
        assert f"](scenarios/{name}.md)" in text
    assert "| scenario | parameters |" not in text and "| quantity | method |" not in text


def test_every_link_and_image_of_every_page_resolves(study):
    pages = [study / "report.md", *study.glob("*.md"), *(study / "scenarios").glob("*.md")]
    assert len(pages) >= 8
    for page in pages:
        for target in re.findall(r"\]\(([^)]+)\)", page.read_text()):
            assert (page.parent / target).resolve().is_file(), (page.name, target)


def test_the_faces_show_the_logged_attitude_at_their_instants(study):
    # the caption under each face is the logged step's: its bank indicated and true, its error
    log = hlog.read_log(study / "logs" / f"{ENTRY}.mcap", topics=metrics.ANALYSIS_TOPICS)
    s = metrics.series(log)
    k = int(np.argmin(np.abs(s.tau_s - 1.0)))
    hor = log.topic("/horizon")
    cap = (
        f"bank: indicated {math.degrees(hor['indicated_roll_rad'][k]):.2f} deg, "
        f"true {math.degrees(s.roll_rad[k]):.2f} deg, error {math.degrees(s.roll_error_rad[k]):+.2f} deg"
    )
    assert cap in (study / "report.md").read_text()


def test_each_answer_bullet_is_what_its_rows_say(study):
    text = (study / "report.md").read_text()
    rows = {r["scenario"]: r for r in _csv(study / "summary.csv")}
    assert set(rows) == {ENTRY, TURN}
    # the first second: E at 1 s of the summary's rows, the ramps' difference, the eps alpha bound
    e = [math.degrees(float(r["E_1s_real_rad"])) for r in rows.values()]
    d = [float(r["E_1s_diff_rel"]) for r in rows.values()]
    (first,) = _bullet(text, "The first second")
    assert f"off by {_span(min(e), max(e), '.2f')} deg one second" in first
    assert ("too little to see" in first) == (max(e) < 0.5)
    assert all(x < 0 for x in d) and f"over-states it, by {_span(-max(d), -min(d), '.0%', ' to ')}" in first
    bound = math.degrees(1 / 12 * math.radians(3.0))
    assert f"({bound:.2f} deg with the paper's calibration)" in first and max(e) <= bound
    assert first.count("None of the roll-ins flown exceeds") == 1
    # the steady turn: the flight with the largest bank error, from its log
    m = {n: metrics.run_metrics(metrics.series(hlog.read_log(study / "logs" / f"{n}.mcap"))) for n in rows}
    name = max(m, key=lambda n: abs(m[n].peak_roll_error_deg))
    mm = m[name]
    (steady,) = _bullet(text, "The steady turn")
    assert (
        f"up to {abs(mm.peak_roll_error_deg):.1f} deg of bank and "
        f"{abs(mm.peak_pitch_error_deg):.1f} deg of pitch "
        f"({name}, bank error largest {mm.peak_roll_error_t_s:.0f} s into the turn)" in steady
    )
    under = mm.peak_roll_error_deg * mm.steady_bank_deg < 0
    assert ("under-reads the bank" if under else "over-reads the bank") in steady
    assert ("shows a climb" if mm.peak_pitch_error_deg > 0 else "shows a descent") in steady
    # after a full turn: the 360 deg turn's roll-out, from its log
    st = compare.steady_turn(metrics.series(hlog.read_log(study / "logs" / f"{TURN}.mcap")))
    assert st is not None and st.rollout_t_s is not None and st.recovery_to_half_deg_s is not None
    (full,) = _bullet(text, "After a full turn")
    assert (
        f"({TURN}): at roll-out the horizon still reads {st.rollout_roll_error_deg:+.1f} deg of bank" in full
    )
    assert (
        f"{st.rollout_pitch_error_deg:+.1f} deg of pitch; it takes {st.recovery_to_half_deg_s:.0f} s" in full
    )
    # the instrument's setting: the sensitivity's largest tilts by erection rate
    sens = _csv(study / "sensitivity.csv")
    peak = {
        k: max(math.degrees(float(r["max_tilt_rad"])) for r in sens if r["param_set"] == k)
        for k in (answer.FAST_SET, answer.PAPER_SET, answer.SLOW_SET)
    }
    (setting,) = _bullet(text, "The instrument's setting")
    fast, paper, slow = peak.values()
    assert f"tilts up to {fast:.1f} deg" in setting and f"(2 min) {paper:.1f} deg" in setting
    assert f"(4 min) {slow:.1f} deg" in setting
    assert fast > paper > slow and "grows with the erection rate" in setting
    # the textbooks' pattern: the replays' verdicts
    book = _csv(study / "textbook.csv")
    lateral = [r for r in book if "lateral erection only" in r["instrument"] and r["mark"] != "size"]
    both = [
        r for r in book if "fore-aft and lateral" in r["instrument"] and r["mark"] in ("180", "270", "360")
    ]
    (pattern,) = _bullet(text, "The textbooks' pattern")
    assert all(r["agrees"] == "True" for r in lateral) and "reproduced at every rate" in pattern
    failing = sorted({r["mark"] for r in both if r["agrees"] == "False"}, key=int)
    assert f"differs after {', '.join(failing)} deg" in pattern
    assert all(float(r["roll_error_deg"]) < 0 for r in both if r["agrees"] == "False")  # a right turn
    assert "(the bank stays under-read)" in pattern
    # the sentences under the summary table
    opens = [next(t for g, t in mm_.regime_history if g == "IV" and t >= 0) for mm_ in m.values()]
    assert f"regime IV, from {_span(min(opens), max(opens), '.2f')} s in these flights" in text
    assert "holds for every scenario flown" in text


def _summary_row(e1: float, rel: float) -> SummaryRow:
    return SummaryRow("x", 25.0, 25.0, 0.9, 0.5, e1, e1 / (1 + rel), rel, 0.03, 0.1, 0.15, "holds")


def test_the_answers_words_follow_their_numbers():
    # the same bullets on made-up rows whose signs are turned round: each word changes with them
    b = answer.answer_bullets(None, [], [], [], [], [], [])
    assert b[0].text.startswith("No open-loop turn was flown")
    bound = answer.eps_alpha_1s_rad()
    text = answer.summary_paragraph(None, [_summary_row(0.011, 0.1), _summary_row(0.003, 0.2)])
    assert "holds for 1 of the 2 scenarios" in text and "1 of the roll-ins reach it" in text and bound < 0.011
    assert "the difference is +10% to +20%" in text

    def loop(on: str, h: float) -> ClosedLoopRow:
        return ClosedLoopRow("s", on, 29.0, 25.0, -3.0, 0.0, 110.0, h, h, 5.0, 10.0, 2.0)

    (low,) = answer.answer_bullets(
        None, [], [], [], [loop("indicated attitude", -400), loop("true attitude", 0)], [], []
    )
    (high,) = answer.answer_bullets(
        None, [], [], [], [loop("indicated attitude", 50), loop("true attitude", 0)], [], []
    )
    assert "400 m lower than" in low.text and "50 m higher than" in high.text

    def failure(pump: str, tumbled: float, at: float, most: float, dh: float) -> FailureRow:
        return FailureRow("v", pump, 60.0, at, {"5": 0.0, "10": math.nan}, tumbled, most, 24.0, dh)

    (kept,) = answer.answer_bullets(
        None,
        [],
        [],
        [],
        [],
        [failure("fails", 208.0, 6.6, 6.6, -37), failure("works", math.nan, 6.6, 7, -1346)],
        [],
    )
    assert "208 s after the pump fails" in kept.text and "keeps the turn's 6.6 deg error" in kept.text
    assert "spirals down 1346 m" in kept.text
    (grows,) = answer.answer_bullets(
        None,
        [],
        [],
        [],
        [],
        [failure("fails", math.nan, 6.6, 12.0, -37), failure("works", math.nan, 6.6, 7, 20)],
        [],
    )
    assert "keeps enough speed" in grows.text and "grows from 6.6 to 12.0 deg" in grows.text
    assert "spirals up 20 m" in grows.text


def test_sensitivity_bullet_says_when_the_rate_does_not_order_the_error():
    from horizon_plugin.report.answer import _setting  # the bullet alone, on made-up rows

    def row(name: str, tilt_deg: float) -> SensitivityRow:
        return SensitivityRow("x", name, 0.1, 3.0, 0.003, 0.1, math.radians(tilt_deg), -5.0, 5.0)

    (b,) = _setting([row(answer.FAST_SET, 5.0), row(answer.PAPER_SET, 8.0), row(answer.SLOW_SET, 4.0)])
    assert "does not follow the erection rate one way" in b.text


def test_report_rebuilds_the_same_bytes_without_flying(study, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(study, copy)
    before = {p.relative_to(copy): p.read_bytes() for p in copy.rglob("*") if p.is_file()}
    logs = {p: p.stat().st_mtime_ns for p in (copy / "logs").glob("*.mcap")}
    for f in ("report.md", "report.html", "options.md", f"scenarios/{TURN}.md", f"faces/{TURN}_90deg.png"):
        (copy / f).unlink()
    p = cli("report", str(copy))
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("wrote 8 pages; report.html is ")
    after = {p.relative_to(copy): p.read_bytes() for p in copy.rglob("*") if p.is_file()}
    changed = [str(k) for k in before if k.name != ".horizon-study.json" and after.get(k) != before[k]]
    assert not changed, changed
    assert {p: p.stat().st_mtime_ns for p in (copy / "logs").glob("*.mcap")} == logs  # nothing flown
    manifest = json.loads((copy / ".horizon-study.json").read_text())
    assert manifest["state"] == "complete" and "report.html" in manifest["files"]


def test_report_refuses_a_folder_that_is_not_a_study(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    for folder in (tmp_path, tmp_path / "missing"):
        p = cli("report", str(folder))
        assert p.returncode == 2 and p.stdout == ""
        assert len(p.stderr.strip().splitlines()) == 1 and "not a study folder" in p.stderr, p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["notes.txt"]


class _Html(HTMLParser):
    """Every tag's attributes, and the cells of the table with id ``summary-table``."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str]]] = []
        self.summary: list[list[str]] = []
        self._in = 0
        self._cell: list[str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        self.tags.append((tag, a))
        if tag == "table" and a.get("id") == "summary-table":
            self._in = 1
        elif self._in and tag == "tr":
            self.summary.append([])
        elif self._in and tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag: str) -> None:
        if self._in and tag in ("td", "th") and self._cell is not None:
            self.summary[-1].append("".join(self._cell))
            self._cell = None
        elif tag == "table":
            self._in = 0

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.append(data)


def test_the_html_page_is_self_contained_and_its_tables_are_the_rows(study):
    html = (study / "report.html").read_text()
    parsed = _Html()
    parsed.feed(html)
    srcs = [a["src"] for t, a in parsed.tags if "src" in a]
    hrefs = [a["href"] for t, a in parsed.tags if "href" in a]
    assert srcs and all(s.startswith(("data:image/png;base64,", "data:image/gif;base64,")) for s in srcs)
    assert hrefs and all(h.startswith("#") for h in hrefs)
    ids = {a["id"] for _t, a in parsed.tags if "id" in a}
    assert {h[1:] for h in hrefs} <= ids  # every link lands on the page
    text = re.sub(r"(data:image/(png|gif);base64,|'sha256-)[A-Za-z0-9+/=]+", "", html)  # base64 holds '/'
    assert not re.search(r"(?i)(https?:|ftp:|file:|//[a-z0-9])", text), "an external URL"
    assert [t for t, _a in parsed.tags].count("script") == 1
    csp = next(a["content"] for t, a in parsed.tags if a.get("http-equiv") == "Content-Security-Policy")
    assert csp.startswith("default-src 'none'; img-src data:;")
    assert any(a.get("src", "").startswith("data:image/gif") for _t, a in parsed.tags)  # the animation
    assert sum(1 for t, a in parsed.tags if t == "details") >= 2 + 4  # the scenarios and the pages fold
    # the summary table's cells are the summary rows' (through the same Table the markdown uses)
    rows = json.loads((study / "study.json").read_text())["summary"]
    grid = summary_grid([SummaryRow(**r) for r in rows])
    assert parsed.summary == [list(grid.head), *map(list, grid.rows)]
    md = (study / "report.md").read_text()
    assert grid.markdown() in md


def test_render_html_escapes_text_and_embeds_images(tmp_path):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(1, 1), dpi=20)
    fig.savefig(tmp_path / "a.png")
    page = Page("report.md", "t <b>", [Table(("a&b",), (("<i>x</i>",),)), Image("a.png", 'alt "q"')])
    html = render_html([page, Page("sensitivity.md", "s", [sensitivity_grid([])])], tmp_path)
    assert "<i>x</i>" not in html and "&lt;i&gt;x&lt;/i&gt;" in html and "a&amp;b" in html
    assert 'width="20" height="20"' in html and "t &lt;b&gt;" in html


def _chromium_or_skip() -> str:
    chromium = find_chromium()
    if chromium is None:
        pytest.skip("no Chromium on PATH (Debian's chromium package; .ci/run installs it)")
    return chromium


def _share(img: np.ndarray, rect: list[int], rgb: tuple[int, int, int], tol: int = 12) -> float:
    x, y, w, h = rect
    box = img[y : y + h, x : x + w, :3].astype(int)
    return float(np.mean(np.all(np.abs(box - np.array(rgb)) <= tol, axis=-1)))


def test_the_page_in_headless_chromium_loads_and_shows_the_summary_and_a_face(short_study, tmp_path):
    from PIL import Image as PILImage

    _chromium_or_skip()
    study = tmp_path / "study"  # the screenshot goes into the study's folder: into a copy of it
    shutil.copytree(short_study, study, symlinks=True)
    p = cli("report", str(study), "--screenshot", "--json")
    assert p.returncode == 0, p.stderr
    check = json.loads(p.stdout)["browser"]
    html = (study / "report.html").read_text()
    n_img = html.count("<img ")
    assert check["images"] == n_img and check["images_loaded"] == n_img, check
    assert check["errors"] == [] and check["console"] == [], check
    shot = study / "report_screenshot.png"
    assert check["screenshot"] == str(shot) and shot.read_bytes()[:4] == b"\x89PNG"
    img = np.asarray(PILImage.open(shot).convert("RGB"))
    height, width = img.shape[:2]
    assert (width, height) == tuple(check["window_px"])
    # the summary table and the first face are both inside the screenshot (its top)
    table, face = check["summary_table_rect"], check["first_face_rect"]
    for x, y, w, h in (table, face):
        assert x >= 0 and x + w <= width and y >= 0 and y + min(h, 200) <= height, (table, face)
    # where the DOM says the face is, the screenshot has the face's sky and ground
    fx, fy, fw, fh = face
    visible = [fx, fy, fw, min(fh, height - fy)]
    assert _share(img, visible, faces.SKY_RGB) > 0.05 and _share(img, visible, faces.GROUND_RGB) > 0.05
    # and where the table is: its header band, its rules and dark text, and no sky or ground
    tx, ty, tw, th = table
    top = [tx, ty, tw, min(th, height - ty)]
    assert _share(img, top, (238, 242, 246), 3) > 0.05  # thead's background
    assert _share(img, top, (29, 39, 51), 60) > 0.01  # the text
    assert _share(img, top, faces.SKY_RGB) < 0.001 and _share(img, top, faces.GROUND_RGB) < 0.001
    # nothing else in the study folder changed hands: the screenshot is in the manifest
    manifest = json.loads((study / ".horizon-study.json").read_text())
    assert "report_screenshot.png" in manifest["files"]


def test_printing_unfolds_every_section(study, tmp_path):
    chromium = _chromium_or_skip()
    pdf = tmp_path / "report.pdf"
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [
                chromium,
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
                f"--user-data-dir={profile}",
                "--no-pdf-header-footer",
                f"--print-to-pdf={pdf}",
                (study / "report.html").as_uri(),
            ],
            capture_output=True,
            timeout=120,
            check=False,
        )
    pages = len(re.findall(rb"/Type\s*/Page[^s]", pdf.read_bytes()))
    # folded, the page prints on about four sheets; unfolded its 2 scenarios and 4 detail pages need more
    assert pages >= 12, pages
