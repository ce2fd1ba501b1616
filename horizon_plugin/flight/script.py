"""A scenario script read: its aircraft, initialization file, run window, kind and manoeuvre start.

A scenario is a JSBSim script (``<runscript>``) naming an aircraft and an initialization file and
stating its kind (``ap/scenario-kind``: a turn, the default, or an acceleration) and when its
manoeuvre starts (a turn's roll-in at ``ap/roll-in-start-s``, an acceleration's start at
``ap/manoeuvre-start-s``); :data:`SCENARIO_KINDS` is the one place the kind is read.
"""

from __future__ import annotations

import contextlib
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from horizon_plugin.core import layout
from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import UserInputError

__all__ = [
    "MAX_BANK_CMD_DEG",
    "MAX_SCRIPT_DT_S",
    "MAX_SCRIPT_END_S",
    "PROJECT_GATES",
    "SCENARIO_KINDS",
    "UNDECLARED",
    "Scenario",
    "parse_script",
    "read_script_tree",
    "scenario_scripts",
    "script_ap_properties",
    "terminates",
]

#: The kinds of scenario, by the value of ``ap/scenario-kind`` in the script's ``<run>`` (absent: 0),
#: each with the property that states when its manoeuvre starts. A turn has a roll-in (checked to
#: happen, compared with the paper's matched ramp); an acceleration (a speed change or a pull-up in
#: the vertical plane) has none and is analysed for its fore-aft error
#: (:mod:`horizon_plugin.analysis.acceleration`).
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


def scenario_scripts(folder: str | Path = layout.SCRIPTS_DIR) -> list[Path]:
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
