"""Shared fixtures: every test runs in its own temporary directory (JSBSim SandBox style), a test
that leaves files in the repository fails, and one short study serves every test that reads one."""

from __future__ import annotations

import os

# JSBSim reads JSBSIM_DEBUG once, as it is imported; the flight layer sets it before its import
# (horizon_plugin.flight.jsbsim_env), so a command's own process always has it. Set here too, so that
# the commands run in this process (helpers.cli) find JSBSim as quiet when a test module imports
# jsbsim before the flight layer does
os.environ.setdefault("JSBSIM_DEBUG", "0")

import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest
from helpers import INIT_FILE, REPO, SCRIPTS

__all__ = ["STUDY_ENTRY", "STUDY_TURN", "short_study", "short_study_run"]

#: The short study's scenarios: the 25 deg case-b entry cut to 25 s (its own name kept, so that its
#: face at 1 s is drawn) and the whole 360 deg turn.
STUDY_ENTRY = "turn_entry_25deg_1s_case_b"
STUDY_TURN = "turn_360_25deg"

#: Folders of the checkout a test could write run output into by mistake.
_WATCHED = (REPO, REPO / "logs", REPO / "scripts", REPO / "aircraft", REPO / "horizon_plugin")


#: Tool caches that may appear during a session (ruff's, hypothesis's, Python's).
_CACHES = {"__pycache__", ".ruff_cache", ".hypothesis", ".pytest_cache"}


def _entries() -> set[Path]:
    return {p for d in _WATCHED if d.is_dir() for p in d.iterdir() if p.name not in _CACHES}


@pytest.fixture(autouse=True)
def _sandbox(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """Run each test in a fresh directory; fail it if it left files in the checkout."""
    before = _entries()
    monkeypatch.chdir(tmp_path)
    yield
    stray = sorted(str(p.relative_to(REPO)) for p in _entries() - before)
    assert not stray, f"the test left files in the repository: {stray}"


@pytest.fixture(scope="session")
def short_study_run(tmp_path_factory: pytest.TempPathFactory):
    """The study of :data:`STUDY_ENTRY` (cut to 25 s) and :data:`STUDY_TURN`, run once for the session
    through :func:`horizon_plugin.study.run.run_study`: ``(out, result)``. Tests that change the
    folder work on a copy."""
    from horizon_plugin.flight import scenario_scripts
    from horizon_plugin.study.run import run_study

    d = tmp_path_factory.mktemp("short_study")
    scripts = d / "scripts"
    scripts.mkdir()
    shutil.copy(INIT_FILE, scripts)
    entry = (SCRIPTS / f"{STUDY_ENTRY}.xml").read_text()
    assert 'end="70.0"' in entry
    (scripts / f"{STUDY_ENTRY}.xml").write_text(entry.replace('end="70.0"', 'end="25.0"'))
    shutil.copy(SCRIPTS / f"{STUDY_TURN}.xml", scripts)
    res = run_study(d / "out", scripts=scenario_scripts(scripts), quiet=True)
    assert not res.failures, res.failures
    return res.out, res


@pytest.fixture(scope="session")
def short_study(short_study_run) -> Path:
    """The folder of :func:`short_study_run`'s study (read it; copy it to change it)."""
    return short_study_run[0]
