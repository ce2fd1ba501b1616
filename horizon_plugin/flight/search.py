"""Where a scenario's files are: JSBSim roots, aircraft, scripts and initialization files.

Aircraft are looked up along a search path (a user's ``--root``, the project's shipped aircraft,
JSBSim's stock ones); a script's initialization file beside the script first, then in the
aircraft's folder, where JSBSim itself looks.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

from horizon_plugin.core import layout
from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import UserInputError

from .jsbsim_env import JSBSIM_ROOT
from .script import Scenario, parse_script

__all__ = [
    "DEFAULT_AIRCRAFT",
    "PROJECT_AIRCRAFT_DIR",
    "PROJECT_SCRIPTS_DIR",
    "aircraft_search_path",
    "check_root",
    "find_aircraft_dir",
    "initial_speed_altitude",
    "initialization_file",
    "initialization_file_for",
    "prepared_script",
    "resolve_aircraft",
    "resolve_script",
]

PROJECT_AIRCRAFT_DIR = layout.AIRCRAFT_DIR
PROJECT_SCRIPTS_DIR = layout.SCRIPTS_DIR
DEFAULT_AIRCRAFT = "a5m4"


def check_root(root: str | Path | None) -> Path | None:
    """A user's JSBSim root (``--root``): a folder with ``aircraft/`` (and optionally ``engine/``,
    ``systems/``, ``scripts/``), or a one-line error.

    Returns
    -------
    Path or None
        The root, ``None`` if none was given.
    """
    if root is None:
        return None
    r = Path(root)
    if not r.is_dir():
        raise UserInputError(f"--root {root}: no such folder (expected a JSBSim root with aircraft/)")
    if not (r / "aircraft").is_dir() and not (r / "scripts").is_dir():
        raise UserInputError(
            f"--root {root}: neither aircraft/ nor scripts/ in it (expected a JSBSim root: aircraft/, "
            "engine/, systems/, scripts/)"
        )
    return r.resolve()


def aircraft_search_path(root: Path | None = None) -> list[Path]:
    """Where aircraft are looked up, in order: a user's root, the project's, JSBSim's stock ones.

    Returns
    -------
    list of Path
        The folders that hold aircraft folders (``root/aircraft`` only if it exists).
    """
    bases = [root / "aircraft"] if root is not None and (root / "aircraft").is_dir() else []
    return [*bases, PROJECT_AIRCRAFT_DIR, JSBSIM_ROOT / "aircraft"]


def resolve_aircraft(name: str, root: Path | None = None) -> tuple[str, Path]:
    """An aircraft's name and the folder that holds its folder.

    Parameters
    ----------
    name
        A name (looked up in ``root/aircraft`` first, then the project's aircraft, then JSBSim's)
        or the path of an aircraft folder (``some/dir/myplane`` holding ``myplane.xml``).
    root
        A user's JSBSim root, or ``None``.

    Returns
    -------
    tuple of (str, Path)
        The aircraft's name and the folder holding its folder.
    """
    p = Path(name)
    if p.is_dir():
        if not (p / f"{p.name}.xml").is_file():
            raise UserInputError(f"aircraft folder {p}: no {p.name}.xml in it")
        return p.name, p.resolve().parent
    if "/" in name or os.sep in name:
        raise UserInputError(f"aircraft {name!r}: no such aircraft folder")
    return name, find_aircraft_dir(name, root)


def find_aircraft_dir(name: str, root: Path | None = None) -> Path:
    """The folder holding aircraft ``name``, along :func:`aircraft_search_path`.

    Parameters
    ----------
    name
        The aircraft's name (its folder holds ``<name>.xml``).
    root
        A user's JSBSim root, or ``None``.

    Returns
    -------
    Path
        The first folder of the search path with ``name/name.xml`` in it.
    """
    bases = aircraft_search_path(root)
    for base in bases:
        if (base / name / f"{name}.xml").is_file():
            return base
    raise UserInputError(
        f"aircraft {name!r}: not found in " + ", ".join(str(b) for b in bases) + f" (no {name}/{name}.xml)"
    )


def resolve_script(name: str | Path, root: Path | None = None) -> Path:
    """A scenario script as a user names it: a path, or a name in ``root/scripts`` or the package's.

    ``scripts/turn_entry_25deg_1s_case_b.xml`` works from any working directory (the package's
    own scenarios); a path that exists is taken as it is.

    Parameters
    ----------
    name
        The script as the user typed it.
    root
        A user's JSBSim root, or ``None``.

    Returns
    -------
    Path
        The script file.
    """
    found = layout.find_shipped(name, *([root] if root is not None else []))
    if found is None or not found.is_file():
        where = f" (nor in {root / 'scripts'})" if root is not None else ""
        raise UserInputError(
            f"{name}: no such script file{where}; the project's scenarios are in {PROJECT_SCRIPTS_DIR}"
        )
    return found


def initialization_file(scenario: Scenario, aircraft_bases: list[Path] | None = None) -> Path:
    """The script's initialization file: beside the script, else in the aircraft's folder.

    JSBSim itself looks in the aircraft's folder (where the project's scenarios keep theirs, so
    that plain JSBSim flies them); a file of that name beside the script is taken first, so that
    a copied and edited script-and-initialization pair flies as edited.

    Parameters
    ----------
    scenario
        The script.
    aircraft_bases
        The folders holding aircraft folders (default: the project's aircraft).

    Returns
    -------
    Path
        The initialization file.
    """
    name = scenario.initialize if scenario.initialize.endswith(".xml") else scenario.initialize + ".xml"
    cands = [scenario.path.parent / name]
    cands += [b / scenario.aircraft / name for b in (aircraft_bases or [PROJECT_AIRCRAFT_DIR])]
    for cand in cands:
        if cand.is_file():
            return cand
    raise UserInputError(
        f"{scenario.path}: initialization file {name} not found in the folder of aircraft "
        f"{scenario.aircraft} (where JSBSim looks) nor beside the script"
    )


def initialization_file_for(script: str | Path, root: Path | None = None) -> Path | None:
    """The initialization file a script names, found where :class:`Cosim` finds it (or ``None``).

    Parameters
    ----------
    script
        The script file.
    root
        A user's JSBSim root, or ``None``.

    Returns
    -------
    Path or None
        The file, ``None`` if the script or the file cannot be found or read.
    """
    try:
        sc = parse_script(script)
        return initialization_file(sc, aircraft_search_path(root))
    except UserInputError:
        return None


def prepared_script(
    scenario: Scenario, aircraft: str, aircraft_base: Path, work: Path, init: Path | None = None
) -> Path:
    """A copy of the script naming the chosen aircraft, its initialization file made reachable.

    JSBSim looks for a script's initialization file in the aircraft's folder; when another
    aircraft (or a copy of the aircraft) flies the script, the copy points at the file by a path
    relative to that folder.

    Parameters
    ----------
    scenario
        The script.
    aircraft
        The aircraft that flies it.
    aircraft_base
        The folder holding the aircraft's folder.
    work
        The folder to write the copy in.
    init
        The initialization file (default: :func:`initialization_file`).

    Returns
    -------
    Path
        The copy.
    """
    tree = ET.parse(scenario.path)
    use = tree.getroot().find("use")
    assert use is not None
    init = init if init is not None else initialization_file(scenario)
    rel = os.path.relpath(init.with_suffix(""), aircraft_base / aircraft)
    use.set("aircraft", aircraft)
    use.set("initialize", rel)
    out = work / scenario.path.name
    tree.write(out)
    return out


def initial_speed_altitude(init: Path) -> tuple[float, float, float]:
    """TAS (m/s), altitude (m) and heading (rad) of an initialization file, for the trim.

    Returns
    -------
    tuple of float
        TAS, m/s, altitude, m, and heading, rad.
    """
    try:
        root = ET.parse(init).getroot()
    except ET.ParseError as exc:
        raise UserInputError(f"{init}: malformed initialization XML ({exc})") from None

    def val(tag: str, conv: dict[str, float], default: float | None = None) -> float:
        el = root.find(tag)
        if el is None or el.text is None:
            if default is None:
                raise UserInputError(f"{init}: no <{tag}> (needed for the trim)")
            return default
        unit = el.get("unit", next(iter(conv)))
        if unit not in conv:
            raise UserInputError(
                f"{init}: <{tag} unit={unit!r}> not understood (expected one of {sorted(conv)})"
            )
        try:
            return float(el.text) * conv[unit]
        except ValueError:
            raise UserInputError(f"{init}: <{tag}> value {el.text.strip()!r} is not a number") from None

    vt = val("vt", {"FT/SEC": P.FT_TO_M, "KTS": 0.514444, "M/SEC": 1.0})
    alt = val("altitude", {"FT": P.FT_TO_M, "M": 1.0})
    psi = val("psi", {"DEG": P.DEG_TO_RAD, "RAD": 1.0}, 0.0)
    return vt, alt, psi
