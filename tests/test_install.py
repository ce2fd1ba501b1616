"""The plugin works where its users are: a wheel in a fresh venv, run from an unrelated folder.

The wheel is built from the checkout and installed with its dependencies (from the package
registry, or pip's cache) into a new virtual environment, and every command of the README runs
from a temporary working directory, so nothing can reach the checkout.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from helpers import REPO


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh venv holding the wheel of the checkout; returns its ``bin`` folder."""
    tmp = tmp_path_factory.mktemp("wheel")
    dist = tmp / "dist"
    # built from a copy: a build in the checkout writes build/ there, beside the other tests' runs
    src = tmp / "src"
    skip = (".git", ".venv*", "build", "*.egg-info", "__pycache__", "node_modules", ".*_cache", "logs")
    shutil.copytree(REPO, src, symlinks=True, ignore=shutil.ignore_patterns(*skip))
    p = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist), str(src)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    (wheel,) = dist.glob("horizon_plugin-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for must in (
        "horizon_plugin/data/aircraft/a5m4/a5m4.xml",
        "horizon_plugin/data/aircraft/a5m4/init_300kmh_2000m.xml",
        "horizon_plugin/data/aircraft/a5m4/Systems/gyro_horizon.xml",
        "horizon_plugin/data/scripts/turn_entry_25deg_1s_case_b.xml",
        "horizon_plugin/data/foxglove/horizon_layout.json",
        "horizon_plugin/data/examples/sweep.toml",
        "horizon_plugin/data/paper_tables.csv",
    ):
        assert must in names, must
    assert any(n.endswith(".dist-info/LICENSE") or "licenses/LICENSE" in n for n in names)
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    py = venv / "bin" / "python"
    p = subprocess.run(
        [str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check", str(wheel)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    return venv / "bin"


def _run(bin_dir: Path, cwd: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    return subprocess.run(
        [str(bin_dir / "horizon"), *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env
    )


def test_installed_package_is_not_the_checkout(installed, tmp_path):
    p = subprocess.run(
        [
            str(installed / "python"),
            "-c",
            "import horizon_plugin.core.layout as l; print(l.DATA_ROOT.resolve())",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=True,
    )
    data_root = Path(p.stdout.strip())
    assert REPO not in data_root.parents and data_root.is_dir()
    assert (data_root / "scripts" / "turn_entry_25deg_1s_case_b.xml").is_file()
    # every shipped scenario, as shipped (the slow study below flies them all from there)
    shipped = sorted(f.name for f in (REPO / "scripts").glob("*.xml"))
    assert sorted(f.name for f in (data_root / "scripts").glob("*.xml")) == shipped
    for name in shipped:
        assert (data_root / "scripts" / name).read_bytes() == (REPO / "scripts" / name).read_bytes(), name


@pytest.mark.slow  # ~40 s; each scenario is flown in the default run by the tests of its kind
def test_installed_study_flies_every_scenario(installed, tmp_path):
    p = _run(installed, tmp_path, "study", "--set", "all", "--out", "study", "--json")
    assert p.returncode == 0, p.stderr[-3000:]
    res = json.loads(p.stdout)
    from horizon_plugin.flight import parse_script

    shipped = sorted(f.stem for f in (REPO / "scripts").glob("*.xml"))
    from horizon_plugin.analysis.closed_loop import flies_on_instrument

    # the summary compares open-loop roll-ins with their ramps; the acceleration scenarios and the
    # flights on the instrument have sections of their own (tests/test_acceleration.py,
    # tests/test_closed_loop.py)
    turns = sorted(
        f.stem
        for f in (REPO / "scripts").glob("*.xml")
        if parse_script(f).has_roll_in and not flies_on_instrument(f.read_text())
    )
    assert sorted(r["scenario"] for r in res["summary"]) == turns and len(turns) < len(shipped)
    assert res["failures"] == []
    on_instrument = {r["scenario"] for r in res["closed_loop"]} | {
        r["scenario"] for r in res["vacuum_failure"]
    }
    assert on_instrument == {
        f.stem for f in (REPO / "scripts").glob("*.xml") if flies_on_instrument(f.read_text())
    }
    out = tmp_path / "study"
    report = (out / "report.md").read_text()
    for name in shipped:
        assert name in report
    # every figure the report links exists
    for line in report.splitlines():
        if "](" in line and ".png" in line:
            target = line.split("](", 1)[1].split(")", 1)[0]
            assert (out / target).is_file(), target
    assert list(tmp_path.iterdir()) == [out]


def test_installed_commands_of_the_readme(installed, tmp_path):
    v = _run(installed, tmp_path, "--version")
    assert v.returncode == 0 and v.stdout.startswith("horizon_plugin ")
    r = _run(
        installed, tmp_path, "run", "scripts/turn_entry_25deg_1s_case_b.xml", "--out", "run.mcap", "--json"
    )
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["bank_at_1s_deg"] > 20.0
    n = _run(installed, tmp_path, "run", "scripts/turn_entry_25deg_1s_case_b.xml", "--native", "--json")
    assert n.returncode == 0, n.stderr
    assert abs(json.loads(n.stdout)["E_1s_rad"] / json.loads(r.stdout)["E_1s_rad"] - 1) < 0.05
    i = _run(installed, tmp_path, "info", "run.mcap", "--json")
    assert i.returncode == 0 and json.loads(i.stdout)["status"] == "complete"
    pp = _run(installed, tmp_path, "paper", "--json")
    assert pp.returncode == 0 and len(json.loads(pp.stdout)["cases"]) == 4
    e = _run(installed, tmp_path, "export-system", "--out", "gyro_horizon.xml")
    assert e.returncode == 0 and (tmp_path / "gyro_horizon.xml").is_file()
    s = _run(installed, tmp_path, "sweep", "examples/sweep.toml", "--out", "sweep", "--json")
    assert s.returncode == 0, s.stderr[-2000:]
    assert json.loads(s.stdout)["failed"] == 0
    b = _run(installed, tmp_path, "bench", "--repeats", "1", "--duration-s", "5", "--json")
    assert b.returncode == 0, b.stderr[-2000:]
    ratios = json.loads(b.stdout)
    # speed is not asserted here (a benchmark's business); the bench ran every variant and reports them
    for key in ("coupled_over_bare", "logged_over_bare", "logged_over_jsbsim_csv", "native_over_bare"):
        assert math.isfinite(ratios[key]) and ratios[key] > 0, key
