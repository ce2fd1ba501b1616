"""A sweep config read into points: the grid and the listed points, defaulted and validated.

A TOML file describes the points::

    [defaults]                # optional: applies to every point
    duration_s = 30.0

    [grid]                    # every combination of the lists (scalars are single values)
    kind = "jsbsim"           # "jsbsim" (a scenario script) or "ramp" (the paper's linear ramp)
    script = ["turn_entry_25deg_1s_case_b.xml"]   # relative to the config file, or to scripts/
    bank_deg = [20, 25]       # jsbsim: rewrites the script's roll-in command
    roll_in_time_s = [1.0]    # jsbsim: the roll-in command's ramp time; ramp: time to the bank
    speed_kmh = [300]         # and altitude_m (absent: the initialization file's)
    case = ["b"]              # a: constant angle of attack, b: constant speed
    aircraft = ["a5m4"]
    eps_per_s = [0.0833333]
    alpha_deg = [2, 3, 5]

    [[point]]                 # and/or explicit points
    kind = "ramp"
    bank_deg = 25
    ...
"""

from __future__ import annotations

import hashlib
import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import orjson

from horizon_plugin.core.errors import UserInputError

from .sweep_files import check_point_steps, read_config

__all__ = ["DEFAULTS", "KEYS", "KINDS", "Point", "load_config"]


KINDS = ("jsbsim", "ramp")
DEFAULTS: dict[str, Any] = {
    "kind": "jsbsim",
    "script": "turn_entry_25deg_1s_case_b.xml",
    "bank_deg": 25.0,
    "roll_in_time_s": 1.0,
    "speed_kmh": 300.0,
    "case": "b",
    "aircraft": "a5m4",
    "eps_per_s": 1.0 / 12.0,
    "alpha_deg": 3.0,
    "duration_s": 30.0,
    "left": False,
}
#: The keys a point may give: the defaulted ones, and the altitude (absent: the initialization file's).
KEYS = {*DEFAULTS, "altitude_m"}


@dataclass(frozen=True)
class Point:
    """A sweep point: its place in the config and its parameters."""

    index: int
    params: dict[str, Any]

    @property
    def id(self) -> str:
        """A stable id from the parameters (not the order), so results key on what was run."""
        blob = orjson.dumps(self.params, option=orjson.OPT_SORT_KEYS)
        return hashlib.sha256(blob).hexdigest()[:16]


def load_config(
    path: str | Path,
    root: Path | None = None,
    max_points: int | None = None,
    defaults: dict[str, Any] | None = None,
    max_steps: int | None = None,
) -> tuple[list[Point], Path]:
    """Parse a sweep config into points (validated; errors name the file and the key).

    Parameters
    ----------
    path
        The TOML config.
    root
        A user's JSBSim root, where the points' scripts are looked for after the config's own folder.
    max_points
        A grid of more than this many points (default :data:`~horizon_plugin.core.limits.MAX_POINTS`) is
        refused before it is expanded.
    defaults
        Values for the points whose config gives none (the command line's ``--speed-kmh``,
        ``--altitude-m``): they replace the built-in defaults, the config's own values win.
    max_steps
        A point of more steps than this (default :data:`~horizon_plugin.core.limits.MAX_STEPS`) is
        refused before any point runs.

    Returns
    -------
    tuple of list of Point and Path
        The points, and the config's folder.
    """
    from horizon_plugin.core.limits import check_points

    p = Path(path)
    data = read_config(p)
    unknown_sections = set(data) - {"defaults", "grid", "point"}
    if unknown_sections:
        raise UserInputError(
            f"{p}: unknown section(s) {sorted(unknown_sections)}; expected defaults, grid, point"
        )
    if not isinstance(data.get("point", []), list):
        raise UserInputError(f"{p}: point must be an array of tables ([[point]] entries)")
    base = dict(DEFAULTS)
    base.update({k: v for k, v in (defaults or {}).items() if v is not None})
    base.update(_check(p, "defaults", data.get("defaults", {})))
    raw: list[dict[str, Any]] = []
    if "grid" in data:
        grid = _check(p, "grid", data["grid"])
        keys = sorted(grid)
        values = [v if isinstance(v, list) else [v] for v in (grid[k] for k in keys)]
        check_points(str(p), math.prod(len(v) for v in values) + len(data.get("point", [])), max_points)
        for combo in itertools.product(*values):
            raw.append(dict(base, **dict(zip(keys, combo))))
    for i, pt in enumerate(data.get("point", [])):
        raw.append(dict(base, **_check(p, f"point[{i}]", pt)))
    if not raw:
        raise UserInputError(f"{p}: no points (expected a [grid] section or [[point]] entries)")
    points = []
    for i, params in enumerate(raw):
        _validate(p, i, params)
        for key in ("bank_deg", "roll_in_time_s", "speed_kmh", "eps_per_s", "alpha_deg", "duration_s"):
            params[key] = float(params[key])
        if params["kind"] == "jsbsim":
            params["script"] = str(_script_path(p.parent, params["script"], root))
        points.append(Point(i, params))
    check_point_steps(p, points, max_steps)
    return points, p.parent


def _check(path: Path, where: str, table: Any) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise UserInputError(f"{path}: [{where}] must be a table")
    bad = set(table) - KEYS
    if bad:
        raise UserInputError(
            f"{path}: [{where}] has unknown key(s) {sorted(bad)}; expected some of {sorted(KEYS)}"
        )
    return dict(table)


def _validate(path: Path, i: int, q: dict[str, Any]) -> None:
    def bad(key: str, expected: str) -> UserInputError:
        return UserInputError(f"{path}: point {i}: {key} = {q[key]!r}, expected {expected}")

    if q["kind"] not in KINDS:
        raise bad("kind", "'jsbsim' or 'ramp'")
    for key in ("script", "aircraft"):
        if not isinstance(q[key], str):
            raise bad(key, "a string (a file name)" if key == "script" else "a string (an aircraft name)")
    if q["case"] not in ("a", "b"):
        raise bad("case", "'a' or 'b'")
    for key, lo, hi in (
        ("bank_deg", 0.0, 80.0),
        ("roll_in_time_s", 0.05, 60.0),
        ("speed_kmh", 50.0, 1500.0),
        ("eps_per_s", 0.0, 10.0),
        ("alpha_deg", 0.01, 45.0),
        ("duration_s", 0.1, 36000.0),
        ("altitude_m", -500.0, 30000.0),  # given or not: absent, the initialization file's
    ):
        if key not in q:
            continue
        v = q[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and lo <= v <= hi):
            raise bad(key, f"a number in [{lo}, {hi}]")
    if not isinstance(q["left"], bool):
        raise bad("left", "true or false")


def _script_path(base: Path, name: str, root: Path | None = None) -> Path:
    from horizon_plugin.core.layout import find_shipped

    cand = base / name
    if cand.is_file():
        return cand.resolve()
    found = find_shipped(name, *([root] if root is not None else []))
    if found is not None and found.is_file():
        return found.resolve()
    return (base / name).resolve()  # reported as a failed point when run
