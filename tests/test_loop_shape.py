"""The shape of the run loop, read from the source: producers open no log, one loop, one sink protocol."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "horizon_plugin"
#: The producers: they yield blocks of rows and know no log format.
PRODUCERS = [*sorted((PACKAGE / "flight").glob("*.py")), PACKAGE / "paper" / "ramp.py"]


def _imported_modules(path: Path) -> list[str]:
    """Every module ``path`` imports (relative imports resolved against its package), wherever in it."""
    package = path.relative_to(PACKAGE.parent).with_suffix("").parts[:-1]
    names = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = list(package[: len(package) - node.level + 1]) if node.level else []
            mod = ".".join([*base, *([node.module] if node.module else [])])
            names.append(mod)
            names += [f"{mod}.{a.name}" for a in node.names]  # ``from horizon_plugin import log``
    return names


def _defs(name: str) -> list[str]:
    """The modules of the package that define a function or method ``name``."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(), str(path))
        if any(isinstance(n, ast.FunctionDef) and n.name == name for n in ast.walk(tree)):
            found.append(str(path.relative_to(PACKAGE)))
    return found


@pytest.mark.parametrize("path", PRODUCERS, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_a_producer_imports_no_log_format(path: Path) -> None:
    bad = [
        m for m in _imported_modules(path) if m == "horizon_plugin.log" or m.startswith("horizon_plugin.log.")
    ]
    assert not bad, f"{path.name} imports {bad}: a producer yields rows, the application opens the log"


def test_the_import_reader_sees_a_log_import() -> None:
    # the check above must catch each spelling of the import it forbids
    src = PACKAGE / "flight" / "_probe.py"
    for text in (
        "from horizon_plugin.log import LogWriter",
        "from ..log import writer",
        "from horizon_plugin import log",
    ):
        try:
            src.write_text(f"def f():\n    {text}\n")
            assert any(m.startswith("horizon_plugin.log") for m in _imported_modules(src)), text
        finally:
            src.unlink()


def test_one_loop_and_one_sink_protocol() -> None:
    assert _defs("drive") == ["loop/runner.py"]
    assert _defs("write_step") == [], "sinks take blocks of rows (write_block), not steps"
    for gone in ("lean_drive", "run_instrument", "instrument_outputs", "_replay_reference"):
        assert _defs(gone) == [], gone
