"""`horizon paper` as a user runs it (a real subprocess)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from helpers import cli


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return cli(*args)


def test_paper_json_schema():
    p = run("paper", "--json")
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)  # nothing else on stdout
    cases = {(c["c_rad_s2"], c["case"]): c for c in obj["cases"]}
    assert set(cases) == {(0.04, "a"), (0.04, "b"), (0.05, "a"), (0.05, "b")}
    assert cases[(0.04, "b")]["table"] is None
    assert [cases[k]["table"] for k in [(0.04, "a"), (0.05, "a"), (0.05, "b")]] == [2, 3, 4]
    for c in obj["cases"]:
        for key in ("c_rad_s2", "case", "table", "E_1s_rad", "paper_E_1s_rad", "regime_switch_s", "rows"):
            assert key in c
        for r in c["rows"]:
            for key in ("t_s", "regime", "x_rad", "y_rad", "paper_x_rad", "paper_y_rad"):
                assert key in r
    # Table 3 has 12 printed rows (paper_tables.csv)
    assert len(cases[(0.05, "a")]["rows"]) == 12


def test_paper_out_dir(tmp_path: Path):
    p = run("paper", "--out", str(tmp_path / "o"))
    assert p.returncode == 0, p.stderr
    assert "E at 1 s" in p.stdout
    for f in ("paper_rows.csv", "paper_summary.csv", "paper.txt", "paper.json", "paper_xy.png"):
        assert (tmp_path / "o" / f).stat().st_size > 0
    assert (tmp_path / "o" / "paper_xy.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_usage_error_is_one_line_exit_2(tmp_path: Path):
    p = run("paper", "--bogus")
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
    f = tmp_path / "file"
    f.write_text("x")
    p = run("paper", "--out", str(f))
    assert p.returncode == 2 and "not a directory" in p.stderr and "Traceback" not in p.stderr
