"""The README's layout table, made from the package itself: each layer folder (lowest first) and each
of its modules with its job, the first line of its docstring.

    python tools/layout_table.py          # prints the table (markdown)

``tests/test_architecture.py`` checks that the README holds exactly this table.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PKG = REPO / "horizon_plugin"


def first_line(path: Path) -> str:
    """The first line of a module's docstring (its one job)."""
    doc = ast.get_docstring(ast.parse(path.read_text())) or ""
    return doc.split("\n\n")[0].replace("\n", " ").strip()


def table(folders: tuple[str, ...]) -> str:
    """The layout as markdown: a row per layer folder, then a row per module of it."""
    rows = ["| layer / module | its one job |", "|---|---|"]
    for folder in folders:
        rows.append(f"| **`{folder}/`** | {first_line(PKG / folder / '__init__.py')} |")
        for path in sorted((PKG / folder).glob("*.py")):
            if path.name != "__init__.py":
                rows.append(f"| `{folder}/{path.name}` | {first_line(path)} |")
    return "\n".join(rows) + "\n"


def main() -> None:
    sys.path.insert(0, str(REPO / "tests"))
    from test_architecture import LAYER_FOLDERS

    sys.stdout.write(table(LAYER_FOLDERS))


if __name__ == "__main__":
    main()
