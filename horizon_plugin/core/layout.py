"""Where the data that ship inside the package live, found through the package, never the checkout.

The package's ``data/`` folder is itself a JSBSim root: ``aircraft/`` (the project's A5M4 with
its engine, autopilot, gyro-horizon system and initialization files) and ``scripts/`` (the
scenarios), so ``jsbsim --root <DATA_ROOT> --script scripts/<scenario>.xml`` flies a scenario
with no Python of this project. Beside them: the Foxglove layout, the example sweep config and
the paper's tables. In a checkout these folders are the repository's own top-level folders
(``horizon_plugin/data/aircraft`` links to ``aircraft/``, and so on); in a wheel they are copies.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

__all__ = [
    "AIRCRAFT_DIR",
    "DATA_ROOT",
    "EXAMPLES_DIR",
    "FOXGLOVE_LAYOUT",
    "PAPER_TABLES_CSV",
    "SCRIPTS_DIR",
    "find_shipped",
]

#: The package's JSBSim root (``aircraft/``, ``scripts/``) and other shipped data.
DATA_ROOT = Path(str(files("horizon_plugin") / "data"))
#: The project's aircraft (one folder each, JSBSim's layout).
AIRCRAFT_DIR = DATA_ROOT / "aircraft"
#: The scenario scripts.
SCRIPTS_DIR = DATA_ROOT / "scripts"
#: Example configurations (``examples/sweep.toml``).
EXAMPLES_DIR = DATA_ROOT / "examples"
#: The Foxglove layout for the project's logs.
FOXGLOVE_LAYOUT = DATA_ROOT / "foxglove" / "horizon_layout.json"
#: The founding paper's Tables 2-4.
PAPER_TABLES_CSV = DATA_ROOT / "paper_tables.csv"


def find_shipped(name: str | Path, *roots: Path) -> Path | None:
    """A file named as a user would name it: as given, or inside a root, or in the package's data.

    ``scripts/turn_entry_25deg_1s_case_b.xml`` or ``examples/sweep.toml`` work from any working
    directory: the path is tried as given, then relative to each of ``roots`` (e.g. a user's
    ``--root``), then relative to :data:`DATA_ROOT`, then by its file name in the data's
    ``scripts/`` and ``examples/``. ``None`` if none exists.

    Parameters
    ----------
    name
        The path as the user typed it.
    *roots
        Folders to look in before the package's data.

    Returns
    -------
    Path or None
        The first existing candidate, or ``None``.
    """
    p = Path(name)
    if p.exists():
        return p
    if p.is_absolute():
        return None
    for base in (*roots, DATA_ROOT):
        for cand in (base / p, base / "scripts" / p.name, base / "examples" / p.name):
            if cand.exists():
                return cand
    return None
