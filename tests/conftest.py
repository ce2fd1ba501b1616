"""Shared fixtures: every test runs in its own temporary directory (JSBSim SandBox style), and a
test that leaves files in the repository fails."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from helpers import REPO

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
