"""The code base stays ruff-clean, and the layers keep their boundaries."""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import REPO

PKG = REPO / "horizon_plugin"


def _imports(path: Path) -> set[str]:
    mods: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            mods |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            mods.add(node.module)
    return mods


def test_pure_modules_import_no_io():
    # the instrument's folder whole, the paper's model, the JSBSim system's writer, a step's sample
    pure = [*(PKG / "instrument").glob("*.py"), PKG / "paper" / "model.py", PKG / "export" / "native.py"]
    for path in [*pure, PKG / "core" / "samples.py"]:
        mods = {m.split(".")[0] for m in _imports(path)}
        assert not mods & {"jsbsim", "mcap", "matplotlib", "orjson"}, (path.name, mods)


def test_matplotlib_is_imported_lazily():
    for p in PKG.rglob("*.py"):
        tree = ast.parse(p.read_text())
        for node in tree.body:  # module level only
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                assert not any(n.startswith("matplotlib") for n in names), p.name


@pytest.mark.skipif(
    shutil.which("ruff") is None and not (Path(sys.executable).parent / "ruff").exists(),
    reason="ruff not installed",
)
def test_ruff_clean():
    ruff = shutil.which("ruff") or str(Path(sys.executable).parent / "ruff")
    p = subprocess.run([ruff, "check", str(REPO)], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr


def test_foxglove_layout_refers_to_logged_fields():
    import json

    from horizon_plugin.log import FDM_SCHEMA, HORIZON_SCHEMA

    layout = json.loads((REPO / "foxglove" / "horizon_layout.json").read_text())
    fields = {"/fdm": set(FDM_SCHEMA["properties"]), "/horizon": set(HORIZON_SCHEMA["properties"])}
    paths = [p["value"] for cfg in layout["configById"].values() for p in cfg.get("paths", [])]
    assert paths
    for value in paths:
        topic, field = value.split(".")[0], value.split(".")[1]
        assert field in fields[topic], value
    assert any(k.startswith("3D!") for k in layout["configById"])


def test_public_functions_have_docstrings():
    import inspect

    from horizon_plugin.analysis import matching, metrics
    from horizon_plugin.export import native
    from horizon_plugin.instrument import gyro as instrument
    from horizon_plugin.log import frames, reader, recover, schema, writer
    from horizon_plugin.paper import model as paper
    from horizon_plugin.paper import ramp

    missing = []
    for mod in (instrument, paper, ramp, schema, frames, writer, reader, recover, matching, metrics, native):
        for name, obj in vars(mod).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != mod.__name__:
                continue
            if (inspect.isfunction(obj) or inspect.isclass(obj)) and not inspect.getdoc(obj):
                missing.append(f"{mod.__name__}.{name}")
    assert not missing, missing


def test_ci_runs_the_readmes_test_commands_verbatim():
    # CI must run what a user is told to run: the README's pytest commands, on a fresh venv each
    readme = (REPO / "README.md").read_text().splitlines()
    commands = [ln.strip() for ln in readme if ln.startswith("    python3 -m venv") and "pytest" in ln]
    assert len(commands) == 2, commands  # the newest versions and the oldest allowed
    ci = (REPO / ".ci" / "run").read_text()
    for c in commands:
        assert c in ci, c
    assert "rm -rf .venv .venv-min" in ci  # from scratch, with what pip resolves that day
