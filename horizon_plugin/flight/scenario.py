"""Scenarios and where their files are: scripts, initialization files, aircraft, JSBSim roots.

A scenario is a JSBSim script (``<runscript>``) naming an aircraft and an initialization file and
stating its kind (``ap/scenario-kind``: a turn, the default, or an acceleration) and when its
manoeuvre starts (a turn's roll-in at ``ap/roll-in-start-s``, an acceleration's start at
``ap/manoeuvre-start-s``); :data:`SCENARIO_KINDS` is the one place the kind is read. Aircraft are looked up along a search path
(a user's ``--root``, the project's shipped aircraft, JSBSim's stock ones); a script's
initialization file beside the script first, then in the aircraft's folder, where JSBSim itself
looks.
"""

from __future__ import annotations

import contextlib
import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from horizon_plugin.core import layout
from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import UserInputError

from .jsbsim_env import JSBSIM_ROOT

__all__ = [
    "DEFAULT_AIRCRAFT",
    "PROJECT_AIRCRAFT_DIR",
    "PROJECT_SCRIPTS_DIR",
    "SCENARIO_KINDS",
    "UNDECLARED",
    "Scenario",
    "aircraft_search_path",
    "check_root",
    "check_run_size",
    "check_study_size",
    "find_aircraft_dir",
    "initial_speed_altitude",
    "initialization_file",
    "initialization_file_for",
    "parse_script",
    "prepared_script",
    "read_script_tree",
    "resolve_aircraft",
    "resolve_script",
    "scenario_scripts",
    "script_ap_properties",
    "terminates",
]

PROJECT_AIRCRAFT_DIR = layout.AIRCRAFT_DIR
PROJECT_SCRIPTS_DIR = layout.SCRIPTS_DIR
DEFAULT_AIRCRAFT = "a5m4"

#: The kinds of scenario, by the value of ``ap/scenario-kind`` in the script's ``<run>`` (absent: 0),
#: each with the property that states when its manoeuvre starts. A turn has a roll-in (checked to
#: happen, compared with the paper's matched ramp); an acceleration (a speed change or a pull-up in
#: the vertical plane) has none and is analysed for its fore-aft error (``acceleration.py``).
SCENARIO_KINDS: dict[float, tuple[str, str]] = {
    0.0: ("turn", P.AP_ROLL_IN_START.name),
    1.0: ("acceleration", P.AP_MANOEUVRE_START.name),
}
#: Properties only the project's scenarios test (the plugin's trim and arming gates).
PROJECT_GATES = (P.AP_ARMED.name, P.AP_PLUGIN_TRIM.name)
#: The kind of a script that declares none (any JSBSim script): flown as JSBSim flies it, its
#: manoeuvre found from the flight (:mod:`~horizon_plugin.loop.manoeuvres`).
UNDECLARED = "undeclared"


@dataclass(frozen=True)
class Scenario:
    """A JSBSim script as the plugin reads it.

    ``roll_in_start_s`` is the time the manoeuvre starts and the run's analysis counts from: a
    turn's roll-in, or an acceleration scenario's start (the logs' ``roll_in_start_s`` carries it,
    and their run description's ``scenario_kind`` says which); NaN for a script that states none
    (its manoeuvre is found from the flight).
    """

    path: Path
    name: str
    aircraft: str
    initialize: str
    start_s: float
    end_s: float
    dt_s: float
    roll_in_start_s: float
    description: str
    properties: dict[str, float] = field(default_factory=dict)
    #: ``"turn"`` or ``"acceleration"`` (:data:`SCENARIO_KINDS`), or :data:`UNDECLARED`
    kind: str = "turn"

    @property
    def has_roll_in(self) -> bool:
        """Whether the scenario declares a roll-in (it is checked to happen and matched with a ramp)."""
        return self.kind == "turn"

    @property
    def declared(self) -> bool:
        """Whether the script states its manoeuvre (the project's ``ap/*`` properties); else it is
        flown as JSBSim flies it and its manoeuvre is found from the flight."""
        return self.kind != UNDECLARED

    @property
    def flown_from_s(self) -> float:
        """Where the plugin's run starts, s: the script's start, or 0 when the script starts earlier.

        A script's time before 0 is its plain-JSBSim settle (the autopilot flying the shipped trim
        until the engine and speed loop are steady); the plugin's own trim replaces it. A script
        that declares no manoeuvre is flown as JSBSim flies it, from its own start.
        """
        return max(self.start_s, 0.0) if self.declared else self.start_s

    @property
    def mode_case(self) -> str:
        """``"a"`` (constant angle of attack) or ``"b"`` (constant speed), from ap/mode-case-a."""
        return "a" if self.properties.get(P.AP_MODE_CASE_A.name, 0.0) == 1.0 else "b"


def read_script_tree(path: str | Path) -> ET.ElementTree[ET.Element]:
    """A script file's XML, or a one-line error naming the file (missing, or malformed).

    Returns
    -------
    xml.etree.ElementTree.ElementTree
        The parsed script.
    """
    p = Path(path)
    if not p.is_file():
        raise UserInputError(f"{p}: no such script file")
    try:
        return ET.parse(p)
    except ET.ParseError as exc:
        raise UserInputError(f"{p}: malformed script XML ({exc})") from None


#: Largest step a script may ask for, s: the instrument and the autopilot are sampled at >= 10 Hz.
MAX_SCRIPT_DT_S = 0.1
#: Latest end time a script may give, s (the step bound of limits.py applies well below it).
MAX_SCRIPT_END_S = 1e12
#: Largest bank the autopilot holds a level turn at, deg.
MAX_BANK_CMD_DEG = 80.0


def _check_run_window(p: Path, start_s: float, end_s: float, dt_s: float) -> None:
    """<run start end dt> within what the plugin flies (one line naming the attribute)."""
    if dt_s > MAX_SCRIPT_DT_S:
        raise UserInputError(
            f'{p}: <run dt="{dt_s:g}"> is too coarse, expected a step in (0, {MAX_SCRIPT_DT_S}] s'
        )
    for attr, v in (("start", start_s), ("end", end_s)):
        if abs(v) > MAX_SCRIPT_END_S:
            raise UserInputError(f'{p}: <run {attr}="{v:g}"> expected a time within {MAX_SCRIPT_END_S:g} s')


def _check_bank_command(p: Path, raw: str | None) -> None:
    """An ap/bank-cmd-deg value the autopilot can hold: a number of at most MAX_BANK_CMD_DEG."""
    try:
        v = float(raw) if raw is not None else 0.0
    except ValueError:
        raise UserInputError(f"{p}: {P.AP_BANK_CMD.name} value {raw!r} is not a number") from None
    if not (math.isfinite(v) and abs(v) <= MAX_BANK_CMD_DEG):
        raise UserInputError(
            f"{p}: {P.AP_BANK_CMD.name} value {raw!r}: expected a bank within +-{MAX_BANK_CMD_DEG:g} deg "
            "(a level turn beyond it is not flyable)"
        )


def parse_script(path: str | Path) -> Scenario:
    """Read a scenario script: its aircraft, initialization, run window, and roll-in start.

    Returns
    -------
    Scenario
        The script as the plugin reads it.
    """
    p = Path(path)
    root = read_script_tree(p).getroot()
    if root.tag != "runscript":
        raise UserInputError(f"{p}: not a JSBSim script (root element <{root.tag}>, expected <runscript>)")
    use = root.find("use")
    if use is None or not use.get("aircraft") or not use.get("initialize"):
        raise UserInputError(f"{p}: no <use aircraft=... initialize=...> element")
    run = root.find("run")
    if run is None:
        raise UserInputError(f"{p}: no <run> element")

    def num(el: ET.Element, attr: str, default: float | None = None) -> float:
        raw = el.get(attr)
        if raw is None:
            if default is None:
                raise UserInputError(f"{p}: <run> has no {attr} attribute")
            return default
        try:
            v = float(raw)
        except ValueError:
            raise UserInputError(f"{p}: <run {attr}={raw!r}> is not a number") from None
        if not math.isfinite(v):
            raise UserInputError(f"{p}: <run {attr}={raw!r}> is not finite")
        return v

    start, end, dt = num(run, "start", 0.0), num(run, "end"), num(run, "dt")
    if not (dt > 0 and end > start):
        raise UserInputError(
            f"{p}: <run> needs dt > 0 and end > start (got dt={dt}, start={start}, end={end})"
        )
    _check_run_window(p, start, end, dt)
    props: dict[str, float] = {}
    for el in run.findall("property"):
        name = (el.text or "").strip()
        try:
            props[name] = float(el.get("value", "0"))
        except ValueError:
            raise UserInputError(
                f"{p}: property {name} has a non-numeric value {el.get('value')!r}"
            ) from None
    for ev in run.iter("event"):
        for s in ev.findall("set"):
            name = s.get("name", "")
            if name == P.AP_BANK_CMD.name:
                _check_bank_command(p, s.get("value"))
            if name == P.AP_MODE_CASE_A.name and s.get("value") is not None:
                with contextlib.suppress(ValueError):
                    props[name] = float(s.get("value", "0"))
    code = props.get(P.AP_SCENARIO_KIND.name, 0.0)
    if code not in SCENARIO_KINDS:
        raise UserInputError(
            f"{p}: {P.AP_SCENARIO_KIND.name} = {code:g} is not a scenario kind (expected "
            + ", ".join(f"{k:g} for {name}" for k, (name, _s) in SCENARIO_KINDS.items())
            + ")"
        )
    kind, start_prop = SCENARIO_KINDS[code]
    # the project's scenarios gate their events on the plugin's own properties: one that does must
    # state its manoeuvre (it is not a script JSBSim alone flies as written)
    gated = any(
        name in (el.text or "") or name == el.get("name", "")
        for el in root.iter()
        if el.tag in ("condition", "set")
        for name in PROJECT_GATES
    )
    declared = P.AP_SCENARIO_KIND.name in props or start_prop in props or gated
    if declared and start_prop not in props:
        what = "roll-in start" if kind == "turn" else f"{kind} start"
        raise UserInputError(
            f'{p}: no {what} time (expected <property value="...">{start_prop}</property> in <run>: a script '
            f"that sets {P.AP_SCENARIO_KIND.name} or tests {' or '.join(PROJECT_GATES)} states its manoeuvre)"
        )
    desc = " ".join((root.findtext("description") or "").split())
    return Scenario(
        p,
        root.get("name", p.stem),
        use.get("aircraft", ""),
        use.get("initialize", ""),
        start,
        end,
        dt,
        props[start_prop] if declared else math.nan,
        desc,
        props,
        kind if declared else UNDECLARED,
    )


def script_ap_properties(path: Path) -> list[str]:
    """The ``ap/*`` properties a script sets or tests (the project's roll-in autopilot's).

    Returns
    -------
    list of str
        The property names.
    """
    root = ET.parse(path).getroot()
    names = set()
    for el in root.iter():
        if el.tag == "set" and el.get("name", "").startswith(P.AP_PREFIX):
            names.add(el.get("name", ""))
        if el.tag in ("condition", "property") and el.text:
            names.update(tok for tok in el.text.split() if tok.startswith(P.AP_PREFIX))
    return sorted(names)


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


def scenario_scripts(folder: str | Path = PROJECT_SCRIPTS_DIR) -> list[Path]:
    """The scenario scripts of a folder (every ``*.xml`` with a ``<runscript>`` root), sorted.

    Returns
    -------
    list of Path
        The scripts.
    """
    out = []
    for f in sorted(Path(folder).glob("*.xml")):
        with contextlib.suppress(ET.ParseError, OSError):
            if ET.parse(f).getroot().tag == "runscript":
                out.append(f)
    return out


def check_run_size(
    script: str | Path, duration_s: float | None, max_steps: int | None, root: str | None = None
) -> None:
    """Refuse a script whose run would exceed the step bound, before JSBSim starts.

    Parameters
    ----------
    script
        The script as the user named it.
    duration_s
        ``--duration-s``: the run stops after this much simulated time (``None``: the script's end).
    max_steps
        The bound (default :data:`~horizon_plugin.core.limits.MAX_STEPS`).
    root
        A user's JSBSim root.
    """
    from horizon_plugin.core.limits import check_steps

    path = resolve_script(script, check_root(root))
    sc = parse_script(path)
    if not sc.declared and duration_s is None and terminates(path):
        return  # it may end at its terminate event, long before its end: bounded while it flies
    start = sc.flown_from_s
    end_s = sc.end_s if duration_s is None else min(sc.end_s, start + duration_s)
    check_steps(str(path), end_s - start, sc.dt_s, max_steps)


def terminates(path: Path) -> bool:
    """Whether a script has an event that ends the run (``simulation/terminate``) before its ``end``.

    Returns
    -------
    bool
        True if one of its events sets the property.
    """
    return any(
        el.get("name", "") == "simulation/terminate" for el in read_script_tree(path).getroot().iter("set")
    )


def check_study_size(scripts: list[Path] | None, max_steps: int | None) -> None:
    """Refuse a study with a scenario longer than the step bound (a script that does not parse is
    the study's reported failure, not refused here).

    Parameters
    ----------
    scripts
        The study's scripts (``None``: the project's scenarios).
    max_steps
        The bound (default :data:`~horizon_plugin.core.limits.MAX_STEPS`).
    """
    from horizon_plugin.core.limits import check_steps

    for script in scripts if scripts is not None else scenario_scripts():
        try:
            sc = parse_script(script)
        except UserInputError:
            continue
        check_steps(str(script), sc.end_s - sc.flown_from_s, sc.dt_s, max_steps)
