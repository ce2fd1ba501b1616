"""The JSBSim co-simulation: the only module that imports ``jsbsim``.

JSBSim flies a script; every step the gyro horizon consumes the true heading rate, the specific
force and the attitude, and publishes its indication into the property tree under
``instrumentation/gyro-horizon/`` (so scripts and systems can use it) and into the log.

Which specific force the instrument sees
-----------------------------------------
After ``FGFDMExec.run()`` the state (attitude, rates) is at the new time t_k, but the forces and
accelerations were computed from the state at t_(k-1) (they drive the integration to t_k). The
instrument therefore consumes *consistent pairs*: the state saved after the previous run with
the forces of this run, i.e. the specific force at the CG ``f = F_total / m`` (aerodynamic,
propulsive and ground forces, no gravity) and the attitude and heading rate of the same instant
t_(k-1). Pairing the new attitude with the old forces instead would misplace the apparent
vertical by ``p * dt`` during the roll-in (0.5 deg at 1 rad/s and 120 Hz). The price is that the
published indication refers to t_(k-1), one frame behind JSBSim's state; the log carries the
instant it refers to (``t_s``), so truth and indication are compared at the same time.

Trim
----
JSBSim 1.3.3's own trim fails for this piston model (JSBSim issue #1440: the engine's inputs are
not refreshed while the trim iterates, so the throttle has no effect). The project trims on top
of JSBSim: a root find (scipy ``hybr``) over angle of attack, elevator, throttle, sideslip,
aileron and rudder that zeroes the six body accelerations at the requested speed and altitude
in level flight, each evaluation refreshing the engine inputs with one ``run()`` and solving the
engine's steady state (``FGPropulsion::GetSteadyState``) before ``run_ic()``.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from . import properties as P
from .errors import RunFailedError, UserInputError
from .instrument import GyroHorizon, HorizonOutput, HorizonParams
from .interrupts import check as check_interrupt
from .runner import Collector, RollInSummary, step_instrument
from .samples import FdmSample

os.environ.setdefault("JSBSIM_DEBUG", "0")
import jsbsim

REPO_ROOT = Path(__file__).resolve().parent.parent
PROJECT_AIRCRAFT_DIR = REPO_ROOT / "aircraft"
PROJECT_SCRIPTS_DIR = REPO_ROOT / "scripts"
DEFAULT_AIRCRAFT = "a5m4"
JSBSIM_ROOT = Path(jsbsim.get_default_root_dir())


# -- quiet C++ output --------------------------------------------------------------------
@contextlib.contextmanager
def captured_output(enabled: bool = True) -> Iterator[Callable[[], str]]:
    """Send JSBSim's C++ stdout/stderr to a temporary file; yields a function returning it.

    JSBSim prints from C++ (banners, warnings, errors), which Python's ``sys.stdout`` does not
    see; ``--json`` must print nothing but JSON, so file descriptors 1 and 2 are redirected.
    """
    if not enabled:
        yield lambda: ""
        return
    sys.stdout.flush()
    sys.stderr.flush()
    tmp = tempfile.TemporaryFile(mode="w+b")  # noqa: SIM115 - closed in the finally below
    saved = (os.dup(1), os.dup(2))
    os.dup2(tmp.fileno(), 1)
    os.dup2(tmp.fileno(), 2)

    def text() -> str:
        with contextlib.suppress(OSError):
            os.fsync(tmp.fileno())
        tmp.seek(0)
        return tmp.read().decode(errors="replace")

    try:
        yield text
    finally:
        with contextlib.suppress(Exception):
            sys.stdout.flush()
        _flush_c_stdio()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
        tmp.close()


def _flush_c_stdio() -> None:
    """Flush C's stdio buffers (where JSBSim's std::cout output waits) into the redirected descriptors."""
    import ctypes

    with contextlib.suppress(Exception):
        ctypes.CDLL(None).fflush(None)


def _last_jsbsim_message(text: str) -> str:
    """The most telling line of JSBSim's console output (for a one-line error)."""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    keys = ("error", "could not", "cannot", "not found", "unable", "failed", "exception", "unknown")
    for ln in reversed(lines):
        low = ln.lower()
        if any(k in low for k in keys):
            return ln.replace("\x1b[0m", "").replace("\x1b[1m", "").replace("\x1b[31m", "")
    return lines[-1] if lines else ""


# -- scenarios ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Scenario:
    """A JSBSim script as the plugin reads it."""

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

    @property
    def mode_case(self) -> str:
        """``"a"`` (constant angle of attack) or ``"b"`` (constant speed), from ap/mode-case-a."""
        return "a" if self.properties.get("ap/mode-case-a", 0.0) == 1.0 else "b"


def read_script_tree(path: str | Path) -> ET.ElementTree[ET.Element]:
    """A script file's XML, or a one-line error naming the file (missing, or malformed)."""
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
        raise UserInputError(f"{p}: ap/bank-cmd-deg value {raw!r} is not a number") from None
    if not (math.isfinite(v) and abs(v) <= MAX_BANK_CMD_DEG):
        raise UserInputError(
            f"{p}: ap/bank-cmd-deg value {raw!r}: expected a bank within +-{MAX_BANK_CMD_DEG:g} deg "
            "(a level turn beyond it is not flyable)"
        )


def parse_script(path: str | Path) -> Scenario:
    """Read a scenario script: its aircraft, initialization, run window, and roll-in start."""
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
            if name == "ap/bank-cmd-deg":
                _check_bank_command(p, s.get("value"))
            if name.startswith("ap/mode-case-a") and s.get("value") is not None:
                with contextlib.suppress(ValueError):
                    props[name] = float(s.get("value", "0"))
    if "ap/roll-in-start-s" not in props:
        raise UserInputError(
            f'{p}: no roll-in start time (expected <property value="...">ap/roll-in-start-s'
            "</property> in <run>)"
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
        props["ap/roll-in-start-s"],
        desc,
        props,
    )


def script_ap_properties(path: Path) -> list[str]:
    """The ``ap/*`` properties a script sets or tests (the project's roll-in autopilot's)."""
    root = ET.parse(path).getroot()
    names = set()
    for el in root.iter():
        if el.tag == "set" and el.get("name", "").startswith("ap/"):
            names.add(el.get("name", ""))
        if el.tag in ("condition", "property") and el.text:
            names.update(tok for tok in el.text.split() if tok.startswith("ap/"))
    return sorted(names)


def resolve_aircraft(name: str) -> tuple[str, Path]:
    """An aircraft's name and the folder that holds its folder.

    ``name`` is a name (looked up in the project's ``aircraft/`` first, then in JSBSim's) or the
    path of an aircraft folder (``some/dir/myplane`` holding ``myplane.xml``).
    """
    p = Path(name)
    if p.is_dir():
        if not (p / f"{p.name}.xml").is_file():
            raise UserInputError(f"aircraft folder {p}: no {p.name}.xml in it")
        return p.name, p.resolve().parent
    if "/" in name or os.sep in name:
        raise UserInputError(f"aircraft {name!r}: no such aircraft folder")
    return name, find_aircraft_dir(name)


def find_aircraft_dir(name: str) -> Path:
    """The folder holding aircraft ``name``: the project's ``aircraft/`` first, then JSBSim's."""
    for base in (PROJECT_AIRCRAFT_DIR, JSBSIM_ROOT / "aircraft"):
        if (base / name / f"{name}.xml").is_file():
            return base
    raise UserInputError(
        f"aircraft {name!r}: not found in {PROJECT_AIRCRAFT_DIR} or in JSBSim's aircraft folder "
        f"{JSBSIM_ROOT / 'aircraft'}"
    )


def _initialization_file(scenario: Scenario) -> Path:
    name = scenario.initialize if scenario.initialize.endswith(".xml") else scenario.initialize + ".xml"
    for cand in (scenario.path.parent / name, PROJECT_AIRCRAFT_DIR / scenario.aircraft / name):
        if cand.is_file():
            return cand
    raise UserInputError(f"{scenario.path}: initialization file {name} not found beside the script")


def _prepared_script(scenario: Scenario, aircraft: str, aircraft_base: Path, work: Path) -> Path:
    """A copy of the script naming the chosen aircraft, its initialization file made reachable.

    JSBSim looks for a script's initialization file in the aircraft's folder; the project keeps
    them beside the scripts, so the copy points at it by a path relative to that folder.
    """
    tree = ET.parse(scenario.path)
    use = tree.getroot().find("use")
    assert use is not None
    init = _initialization_file(scenario)
    rel = os.path.relpath(init.with_suffix(""), aircraft_base / aircraft)
    use.set("aircraft", aircraft)
    use.set("initialize", rel)
    out = work / scenario.path.name
    tree.write(out)
    return out


# -- trim ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class TrimResult:
    """Straight and level trim: the controls and attitude found, and how well."""

    tas_m_s: float
    altitude_m: float
    alpha_rad: float
    beta_rad: float
    elevator_norm: float
    throttle_norm: float
    aileron_norm: float
    rudder_norm: float
    max_residual: float
    evaluations: int
    method: str = "project root find (scipy hybr) over alpha, elevator, throttle, beta, aileron, rudder"

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


#: A static trim is converged when every residual is below this: forces / weight, moments / (weight x 1 ft).
TRIM_TOLERANCE = 1e-5
#: ... and usable as the start of :func:`settle` below this.
STATIC_ACCEPT = 0.2


def _equilibrium_residual(fdm: Any) -> list[float]:
    """Body forces and moments (aero + propulsion + gravity) over the weight, with zero rates.

    Summed from the components rather than read from ``accelerations/*``: after
    ``GetSteadyState`` and ``run_ic`` JSBSim's total force still holds the previous thrust.
    """
    w = fdm["inertia/weight-lbs"]
    th, ph = fdm[P.PITCH.name], fdm[P.ROLL.name]
    gx, gy, gz = -w * math.sin(th), w * math.cos(th) * math.sin(ph), w * math.cos(th) * math.cos(ph)
    out = []
    for axis, grav in (("x", gx), ("y", gy), ("z", gz)):
        out.append((fdm[f"forces/fb{axis}-aero-lbs"] + fdm[f"forces/fb{axis}-prop-lbs"] + grav) / w)
    for axis in ("l", "m", "n"):
        out.append((fdm[f"moments/{axis}-aero-lbsft"] + fdm[f"moments/{axis}-prop-lbsft"]) / w)
    return out


def trim_level(
    fdm: Any, tas_m_s: float, altitude_m: float, heading_rad: float = 0.0, throttle_guess: float = 0.75
) -> TrimResult:
    """Static part of the trim: the attitude and control surfaces of straight and level flight.

    A root find (scipy ``hybr``) over angle of attack, elevator, sideslip, aileron and rudder zeroes
    the lateral and vertical forces and the three moments at the requested speed and altitude with
    the engine at ``throttle_guess``. The throttle is left to :func:`settle`: JSBSim's steady-state
    engine solution does not respond to the throttle here (JSBSim issue #1440), so the fore-aft
    balance is found by flying.
    """
    from scipy.optimize import root

    set_trimmed_state(
        fdm, TrimResult(tas_m_s, altitude_m, 0.0, 0.0, 0.0, throttle_guess, 0.0, 0.0, 0.0, 0), heading_rad
    )
    fdm.run_ic()
    fdm[P.MIXTURE_CMD.name] = 1.0
    fdm[P.ADVANCE_CMD.name] = 1.0
    fdm[P.SET_RUNNING.name] = -1
    prop = fdm.get_propulsion()
    count = [0]

    def evaluate(x: np.ndarray) -> list[float]:
        a, de, b, da, dr = (float(v) for v in x)
        count[0] += 1
        set_trimmed_state(
            fdm, TrimResult(tas_m_s, altitude_m, a, b, de, throttle_guess, da, dr, 0.0, 0), heading_rad
        )
        fdm.run_ic()
        fdm.run()  # refreshes the engine's inputs
        prop.get_steady_state()
        fdm.run_ic()
        return _equilibrium_residual(fdm)[1:]

    best: tuple[float, np.ndarray] | None = None
    for guess in ([0.01, 0.0, 0.0, 0.0, 0.0], [0.05, -0.2, 0.0, 0.0, 0.0], [0.0, 0.1, 0.0, 0.0, 0.0]):
        sol = root(evaluate, np.array(guess), method="hybr")
        resid = float(np.max(np.abs(evaluate(sol.x))))
        if best is None or resid < best[0]:
            best = (resid, sol.x)
        if resid < TRIM_TOLERANCE:
            break
    assert best is not None
    resid, x = best
    evaluate(x)
    a, de, b, da, dr = (float(v) for v in x)
    if not (resid < STATIC_ACCEPT and abs(de) <= 1 and abs(da) <= 1 and abs(dr) <= 1 and abs(a) < 0.3):
        raise RunFailedError(
            f"trim failed at {tas_m_s * 3.6:.1f} km/h, {altitude_m:.0f} m: residual {resid:.3g} of the weight "
            f"(alpha {math.degrees(a):.2f} deg, elevator {de:.3f}); the aircraft cannot hold level flight there"
        )
    return TrimResult(
        tas_m_s,
        altitude_m,
        a,
        b,
        de,
        throttle_guess,
        da,
        dr,
        resid,
        count[0],
        "project root find (scipy hybr) over alpha, elevator, beta, aileron, rudder",
    )


# -- the run --------------------------------------------------------------------------------
@dataclass(frozen=True)
class CosimResult:
    """What a co-simulation run produced."""

    summary: RollInSummary
    scenario: Scenario
    aircraft: str
    trim: TrimResult | None
    status: str
    reason: str | None
    log: str | None
    wall_s: float
    collector: Collector | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        return {
            "log": self.log,
            **self.summary.to_dict(),
            "script": str(self.scenario.path),
            "scenario": self.scenario.name,
            "aircraft": self.aircraft,
            "status": self.status,
            "reason": self.reason,
            "wall_s": self.wall_s,
            "trim": self.trim.to_dict() if self.trim else None,
        }


class _Nodes:
    """Cached property nodes for the hot loop (reads through nodes, not names)."""

    def __init__(self, fdm: Any) -> None:
        pm = fdm.get_property_manager()

        def node(name: str, create: bool = False) -> Any:
            n = pm.get_node(name, create)
            if n is None:
                raise RunFailedError(f"JSBSim property {name} does not exist for this aircraft")
            return n

        g = node
        self.read = [
            g(p.name)
            for p in (
                P.ROLL,
                P.PITCH,
                P.HEADING,
                P.P,
                P.Q,
                P.R,
                P.PSI_DOT,
                P.TAS,
                P.ALTITUDE,
                P.ALPHA,
                P.BETA,
                P.LOAD_FACTOR,
            )
        ]
        self.forces = [g(p.name) for p in (P.FX_TOTAL, P.FY_TOTAL, P.FZ_TOTAL, P.MASS)]
        # normalized control positions where the aircraft defines them, else the commands
        self.controls = [
            g(pos.name) if pm.hasNode(pos.name) else g(cmd.name)
            for pos, cmd in (
                (P.AILERON_POS, P.AILERON_CMD),
                (P.ELEVATOR_POS, P.ELEVATOR_CMD),
                (P.RUDDER_POS, P.RUDDER_CMD),
            )
        ]
        self.throttle = g("fcs/throttle-pos-norm", True)
        self.agl = g("position/h-agl-ft")
        self.out = [g(name, True) for name in P.OUT_PROPERTIES]


class _NativeOutputs:
    """Reads the exported system's outputs as a :class:`HorizonOutput` (``horizon run --native``)."""

    REGIMES: ClassVar[dict[int, str]] = {1: "I", 2: "II", 3: "III", 4: "IV"}

    def __init__(self, fdm: Any) -> None:
        pm = fdm.get_property_manager()
        pre = P.OUT_PREFIX
        names = [
            "indicated-roll-rad",
            "indicated-pitch-rad",
            "roll-error-rad",
            "pitch-error-rad",
            "tilt-rad",
            "tilt-x-rad",
            "tilt-y-rad",
            "apparent-vertical-tilt-rad",
            "regime",
            "tumbled",
            "internal/int-sx",
            "internal/int-sy",
            "internal/int-sz",
        ]
        self.nodes = []
        for n in names:
            node = pm.get_node(f"{pre}/{n}", False)
            if node is None:
                raise RunFailedError(f"the native gyro-horizon system publishes no {pre}/{n}")
            self.nodes.append(node)

    def read(self) -> HorizonOutput:
        v = [n.get_double_value() for n in self.nodes]
        sx, sy, sz = v[10], v[11], 1.0 + v[12]
        norm = math.sqrt(sx * sx + sy * sy + sz * sz) or 1.0
        return HorizonOutput(
            v[0],
            v[1],
            v[2],
            v[3],
            v[4],
            v[5],
            v[6],
            v[7],
            self.REGIMES.get(int(round(v[8])), "I"),
            v[9] > 0.5,
            (sx / norm, sy / norm, sz / norm),
        )


def create_output_properties(fdm: Any) -> None:
    """Create the instrument's output properties (before a script is loaded, so its events can read them)."""
    pm = fdm.get_property_manager()
    for name in P.OUT_PROPERTIES:
        pm.get_node(name, True).set_double_value(0.0)


RAD2DEG = 180.0 / math.pi


def publish(nodes: _Nodes, o: HorizonOutput) -> None:
    """Write the indication into the property tree."""
    n = nodes.out
    n[0].set_double_value(o.indicated_roll_rad * RAD2DEG)
    n[1].set_double_value(o.indicated_pitch_rad * RAD2DEG)
    n[2].set_double_value(o.indicated_roll_rad)
    n[3].set_double_value(o.indicated_pitch_rad)
    n[4].set_double_value(o.roll_error_rad * RAD2DEG)
    n[5].set_double_value(o.pitch_error_rad * RAD2DEG)
    n[6].set_double_value(o.tilt_rad)
    n[7].set_double_value(o.tilt_rad * RAD2DEG)
    n[8].set_double_value(o.tilt_x_rad)
    n[9].set_double_value(o.tilt_y_rad)
    n[10].set_double_value(P.REGIME_NUMBER[o.regime])
    n[11].set_double_value(1.0 if o.tumbled else 0.0)
    n[12].set_double_value(0.0 if o.tumbled else 1.0)


def _initial_speed_altitude(init: Path) -> tuple[float, float, float]:
    """TAS (m/s), altitude (m) and heading (rad) of an initialization file, for the trim."""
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


def set_trimmed_state(fdm: Any, trim: TrimResult, heading_rad: float) -> None:
    """Initial conditions and controls of a trim (level flight, wings level)."""
    fdm[P.IC_VT.name] = trim.tas_m_s / P.FT_TO_M
    fdm[P.IC_H.name] = trim.altitude_m / P.FT_TO_M
    fdm[P.IC_GAMMA.name] = 0.0
    fdm[P.IC_ALPHA.name] = trim.alpha_rad
    fdm[P.IC_BETA.name] = trim.beta_rad
    fdm[P.IC_PHI.name] = 0.0
    fdm[P.IC_PSI.name] = heading_rad
    fdm[P.IC_P.name] = 0.0
    fdm[P.IC_Q.name] = 0.0
    fdm[P.IC_R.name] = 0.0
    fdm[P.ELEVATOR_CMD.name] = trim.elevator_norm
    fdm[P.THROTTLE_CMD.name] = trim.throttle_norm
    fdm[P.AILERON_CMD.name] = trim.aileron_norm
    fdm[P.RUDDER_CMD.name] = trim.rudder_norm


def jsbsim_trim(fdm: Any, tas_m_s: float, altitude_m: float, heading_rad: float) -> TrimResult | None:
    """JSBSim's own full trim (``do_trim(1)``) at level flight; ``None`` if it fails."""
    set_trimmed_state(
        fdm, TrimResult(tas_m_s, altitude_m, 0.02, 0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 0), heading_rad
    )
    fdm[P.MIXTURE_CMD.name] = 1.0
    fdm[P.SET_RUNNING.name] = -1
    fdm.run_ic()
    try:
        fdm.do_trim(1)
    except Exception:
        return None
    resid = float(np.max(np.abs(_equilibrium_residual(fdm))))
    return TrimResult(
        fdm[P.TAS.name] * P.FT_TO_M,
        fdm[P.ALTITUDE.name] * P.FT_TO_M,
        fdm[P.ALPHA.name],
        fdm[P.BETA.name],
        fdm[P.ELEVATOR_CMD.name],
        fdm[P.THROTTLE_CMD.name],
        fdm[P.AILERON_CMD.name],
        fdm[P.RUDDER_CMD.name],
        resid,
        0,
        "JSBSim trim (full)",
    )


#: Simulated time the autopilot flies the trimmed aircraft before the scenario starts, s.
SETTLE_S = 90.0


def settle(fdm: Any, trim: TrimResult, duration_s: float) -> TrimResult:
    """Fly the trimmed aircraft with the roll-in autopilot holding speed, altitude and wings level.

    The static trim cannot solve the piston engine's manifold-pressure lag (JSBSim's steady-state
    engine solution keeps its initial manifold pressure); flying settles it. Returns the trim as
    flown at the end, with its largest residual acceleration over the last second.
    """
    dt = float(fdm.get_delta_t())
    n = int(round(duration_s / dt))
    tail = int(round(1.0 / dt))
    worst = 0.0
    for k in range(n):
        # run() returns False once the sim time passes the script's end, but it still flies; the
        # clock is set back to the script's start afterwards
        fdm.run()
        if k >= n - tail:
            acc = max(abs(fdm[P.UDOT.name]), abs(fdm[P.VDOT.name]), abs(fdm[P.WDOT.name])) * P.FT_TO_M
            worst = max(worst, acc)
    v = fdm[P.TAS.name] * P.FT_TO_M
    h = fdm[P.ALTITUDE.name] * P.FT_TO_M
    if worst > 0.05 or abs(v - trim.tas_m_s) > 0.5 or abs(h - trim.altitude_m) > 5.0:
        raise RunFailedError(
            f"trim failed: after {duration_s:.0f} s of holding level flight the aircraft is at {v * 3.6:.1f} km/h, "
            f"{h:.1f} m with accelerations up to {worst:.3f} m/s^2 (wanted {trim.tas_m_s * 3.6:.1f} km/h, "
            f"{trim.altitude_m:.0f} m)"
        )
    return TrimResult(
        v,
        h,
        fdm[P.ALPHA.name],
        fdm[P.BETA.name],
        fdm[P.ELEVATOR_POS.name],
        fdm["fcs/throttle-pos-norm"],
        fdm[P.AILERON_POS.name],
        fdm[P.RUDDER_POS.name],
        worst,
        trim.evaluations,
        trim.method + f", then flown {duration_s:.0f} s with the autopilot holding it",
    )


def engage_autopilot(fdm: Any, trim: TrimResult, case: str = "b") -> bool:
    """Give the project's roll-in autopilot its setpoints and engage it (if the aircraft has it).

    It is engaged in the scenario's control mode (``case``), so the lead-in is flown, and settled,
    by the same control laws as the turn.
    """
    pm = fdm.get_property_manager()
    has_ap = pm.hasNode(P.AP_ALT_SETPOINT.name)
    if not has_ap:
        return False
    fdm[P.AP_ALT_SETPOINT.name] = trim.altitude_m / P.FT_TO_M
    fdm[P.AP_SPEED_SETPOINT.name] = trim.tas_m_s / P.FT_TO_M
    fdm[P.AP_THROTTLE_TRIM.name] = trim.throttle_norm
    fdm[P.AP_BANK_CMD.name] = 0.0
    fdm[P.AP_BANK_HOLD.name] = 1.0
    fdm[P.AP_COORDINATION.name] = 1.0
    fdm[P.AP_MODE_CASE_A.name] = 1.0 if case == "a" else 0.0
    fdm[P.AP_ENGAGED.name] = 1.0
    return True


class Cosim:
    """One co-simulation: a script, an aircraft, an instrument, optionally a log.

    Parameters
    ----------
    script
        The scenario script.
    aircraft
        Override the script's aircraft (any JSBSim aircraft, e.g. the package's ``t6texan2``).
    params
        Instrument parameters.
    verbose
        Show JSBSim's console output.
    duration_s
        Stop after this much simulated time (default: the script's end).
    """

    def __init__(
        self,
        script: str | Path,
        aircraft: str | None = None,
        params: HorizonParams | None = None,
        verbose: bool = False,
        duration_s: float | None = None,
        native: bool = False,
    ) -> None:
        self.scenario = parse_script(script)
        self.aircraft, self.aircraft_base = resolve_aircraft(aircraft or self.scenario.aircraft)
        self.params = params if params is not None else HorizonParams()
        self.verbose = verbose
        self.duration_s = duration_s
        self.native = native
        self._work = tempfile.TemporaryDirectory(prefix="horizon-jsbsim-")
        self.work = Path(self._work.name)
        self.fdm: Any = None
        self.trim: TrimResult | None = None
        self.autopilot = False

    def close(self) -> None:
        self.fdm = None
        self._work.cleanup()

    def __enter__(self) -> Cosim:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def attachments(self) -> list[tuple[str, str, bytes]]:
        """The script, its initialization file and the aircraft file, for the log."""
        out = [(f"script/{self.scenario.path.name}", "application/xml", self.scenario.path.read_bytes())]
        init = _initialization_file(self.scenario)
        out.append((f"script/{init.name}", "application/xml", init.read_bytes()))
        ac = self.aircraft_base / self.aircraft / f"{self.aircraft}.xml"
        out.append((f"aircraft/{ac.name}", "application/xml", ac.read_bytes()))
        for sub in ("Systems", "Engines"):
            d = self.aircraft_base / self.aircraft / sub
            if d.is_dir() and self.aircraft_base == PROJECT_AIRCRAFT_DIR:
                for f in sorted(d.glob("*.xml")):
                    out.append((f"aircraft/{sub}/{f.name}", "application/xml", f.read_bytes()))
        return out

    def _native_aircraft(self) -> None:
        """A copy of the aircraft folder with the exported gyro-horizon system included (--native)."""
        import shutil

        from .native import write_system

        src = self.aircraft_base / self.aircraft
        base = self.work / "aircraft"
        dst = base / self.aircraft
        if not dst.exists():
            shutil.copytree(src, dst)
            (dst / "Systems").mkdir(exist_ok=True)
            write_system(dst / "Systems" / "gyro_horizon.xml", self.params)
            xml = dst / f"{self.aircraft}.xml"
            text = xml.read_text()
            if "</fdm_config>" not in text:
                raise UserInputError(f"{src}: no </fdm_config> to add the gyro-horizon system to")
            xml.write_text(text.replace("</fdm_config>", '  <system file="gyro_horizon"/>\n</fdm_config>', 1))
        self.aircraft_base = base

    def load(self) -> None:
        """Create the FDM, load the script (and aircraft), trim, engage the autopilot."""
        if self.native:
            self._native_aircraft()
        script = _prepared_script(self.scenario, self.aircraft, self.aircraft_base, self.work)
        init = _initialization_file(self.scenario)
        tas, alt, psi = _initial_speed_altitude(init)
        with captured_output(not self.verbose) as console:
            fdm = self._new_fdm(console)
            if self.aircraft_base != PROJECT_AIRCRAFT_DIR:
                # another aircraft has no roll-in autopilot: create the ap/* properties the script
                # sets or tests, so that it loads (they act on nothing there)
                pm0 = fdm.get_property_manager()
                for name in script_ap_properties(self.scenario.path):
                    pm0.get_node(name, True)
            try:
                ok = fdm.load_script(str(script))
            except Exception as exc:  # JSBSim raises plain RuntimeError/BaseException types
                msg = _last_jsbsim_message(console()) or str(exc)
                raise UserInputError(
                    f"{self.scenario.path} with aircraft {self.aircraft}: JSBSim could not load it: {msg}"
                ) from None
            if not ok:
                msg = _last_jsbsim_message(console())
                raise UserInputError(
                    f"{self.scenario.path} with aircraft {self.aircraft}: JSBSim could not load it"
                    + (f": {msg}" if msg else "")
                )
            # The trim steps this FDM (each evaluation calls run(), which also runs the script): the
            # project's scenario events are gated on ap/armed, which stays 0 until the trim is done.
            pm = fdm.get_property_manager()
            pm.get_node(P.AP_ARMED.name, True).set_double_value(0.0)
            if self.native:
                fdm[P.NATIVE_CAGE] = 1.0  # the native gyro is caged (held erect) while trimming
            pm.get_node(P.AP_ENGAGED.name, True).set_double_value(0.0)
            try:
                fdm.run_ic()
                if pm.hasNode(P.AP_ALT_SETPOINT.name):
                    # the project's aircraft: static trim, then flown level by its autopilot
                    self.trim = trim_level(fdm, tas, alt, psi)
                    self.autopilot = engage_autopilot(fdm, self.trim, self.scenario.mode_case)
                    self.trim = settle(fdm, self.trim, SETTLE_S)
                else:
                    # any other aircraft: JSBSim's own trim where it works, else the static one
                    self.trim = jsbsim_trim(fdm, tas, alt, psi) or trim_level(fdm, tas, alt, psi)
                    fdm[P.AP_ENGAGED.name] = 1.0
            except (UserInputError, RunFailedError):
                raise
            except Exception as exc:
                raise self._jsbsim_error(exc, "trim failed") from None
            fdm.set_sim_time(self.scenario.start_s)
            fdm[P.AP_ARMED.name] = 1.0
            if self.native:
                fdm[P.NATIVE_CAGE] = 0.0  # release the native gyro, erect, at the scenario's start
        self.fdm = fdm

    def _jsbsim_error(self, exc: BaseException, what: str) -> Exception:
        """One line for a JSBSim exception: a missing property is the aircraft's (or script's) fault."""
        msg = " ".join(str(exc).split())
        if "does not exist" in msg or "No property" in msg:
            return UserInputError(
                f"{self.scenario.path} with aircraft {self.aircraft}: JSBSim could not load it: {msg} (a property "
                "that JSBSim alone does not provide, e.g. one FlightGear sets)"
            )
        return RunFailedError(f"{self.scenario.path}: {what}: {msg}")

    def _new_fdm(self, console: Callable[[], str]) -> Any:
        try:
            fdm = jsbsim.FGFDMExec(str(JSBSIM_ROOT))
            fdm.set_debug_level(1 if self.verbose else 0)
            fdm.set_output_path(str(self.work))
            fdm.set_aircraft_path(str(self.aircraft_base))
            fdm.set_engine_path(str(JSBSIM_ROOT / "engine"))
            fdm.set_systems_path(str(JSBSIM_ROOT / "systems"))
            create_output_properties(fdm)
        except Exception as exc:
            raise RunFailedError(
                f"JSBSim could not start: {_last_jsbsim_message(console()) or exc}"
            ) from None
        return fdm

    def run_description(self) -> dict[str, Any]:
        assert self.fdm is not None
        return {
            "source": "jsbsim",
            "instrument_implementation": "native JSBSim system (horizon export-system)"
            if self.native
            else "python",
            "aircraft": self.aircraft,
            "script": self.scenario.path.name,
            "scenario": self.scenario.name,
            "dt_s": float(self.fdm.get_delta_t()),
            "roll_in_start_s": self.scenario.roll_in_start_s,
            "instrument": self.params.to_dict(),
            "case": self.scenario.mode_case,
            "description": self.scenario.description,
            "trim": self.trim.to_dict() if self.trim else None,
            "autopilot": self.autopilot,
            "jsbsim_version": jsbsim.__version__,
            "specific_force": "CG, (aero + propulsion + ground forces) / mass, paired with the state they "
            "were computed from (one frame behind JSBSim's state after run())",
        }

    def run(
        self,
        log_path: str | Path | None = None,
        keep_all: bool = False,
        progress: Callable[[float], None] | None = None,
    ) -> CosimResult:
        """Fly the script with the instrument coupled every step."""
        import time

        from .mcaplog import LogWriter

        wall0 = time.perf_counter()
        if self.fdm is None:
            self.load()
        fdm = self.fdm
        nodes = _Nodes(fdm)
        gh = GyroHorizon(self.params)
        dt = float(fdm.get_delta_t())
        col = Collector(keep_all=keep_all)
        end_s = (
            self.scenario.end_s
            if self.duration_s is None
            else min(self.scenario.end_s, self.scenario.start_s + self.duration_s)
        )
        n_steps = int(round((end_s - self.scenario.start_s) / dt))
        log = (
            LogWriter(log_path, self.run_description(), self.attachments()) if log_path is not None else None
        )
        status, reason = "complete", None
        read, forces, controls, thr_node, agl = (
            nodes.read,
            nodes.forces,
            nodes.controls,
            nodes.throttle,
            nodes.agl,
        )
        getters = tuple(n.get_double_value for n in read)
        fxg, fyg, fzg, mg = (n.get_double_value for n in forces)
        c0, c1, c2, c3 = (n.get_double_value for n in (*controls, thr_node))
        agl_get = agl.get_double_value
        prev = [g() for g in getters]
        lbf, slug = P.LBF_TO_N, P.SLUG_TO_KG
        ft = P.FT_TO_M
        two_pi = 2 * math.pi
        isfinite = math.isfinite
        write_col = col.write_step
        fdm_run = fdm.run
        native = _NativeOutputs(fdm) if self.native else None
        try:
            with captured_output(not self.verbose):
                for k in range(n_steps):
                    check_interrupt()
                    try:
                        alive = fdm_run()
                    except Exception as exc:
                        raise self._jsbsim_error(exc, f"JSBSim failed at t = {k * dt:.3f} s") from None
                    m = mg()
                    inv_m = lbf / (m * slug) if m > 0 else math.nan
                    roll, pitch, hdg, p, q, r, psidot, vt, h, a, b, nz = prev
                    sample = FdmSample(
                        k * dt,
                        roll,
                        pitch,
                        hdg % two_pi,
                        p,
                        q,
                        r,
                        psidot,
                        (fxg() * inv_m, fyg() * inv_m, fzg() * inv_m),
                        vt * ft,
                        h * ft,
                        a,
                        b,
                        nz,
                        (c0(), c1(), c2(), c3()),
                    )
                    if native is None:
                        out = step_instrument(gh, k, dt, sample)
                        publish(nodes, out)
                        if log is not None:
                            log.write_step(k, sample, out)
                        write_col(k, sample, out)
                    else:
                        # the native system ran inside this run() on the same instant's state and forces
                        out = native.read()
                        if log is not None:
                            log.write_step(k, sample, out)
                        col.write_step(k, sample, out)
                    prev = [g() for g in getters]
                    if not isfinite(sum(prev)):  # any NaN or infinity makes the sum one
                        raise RunFailedError(
                            f"{self.scenario.path}: the flight diverged (NaN state) at "
                            f"t = {(k + 1) * dt:.3f} s"
                        )
                    if agl_get() < 0.0:
                        raise RunFailedError(
                            f"{self.scenario.path}: the aircraft hit the ground at t = {(k + 1) * dt:.3f} s"
                        )
                    if progress is not None and k % 600 == 0:
                        progress(k * dt)
                    if not alive:
                        break
        except BaseException as exc:
            status = "incomplete"
            reason = "interrupted" if isinstance(exc, KeyboardInterrupt) else str(exc)
            if log is not None:
                if log.steps_written > 0:
                    log.close("incomplete", reason=reason)
                else:
                    log.abort()
            raise
        if log is not None:
            log.close("complete")
        summary = col.summary(dt, self.scenario.roll_in_start_s)
        return CosimResult(
            summary,
            self.scenario,
            self.aircraft,
            self.trim,
            status,
            reason,
            str(log_path) if log_path is not None else None,
            time.perf_counter() - wall0,
            col if keep_all else None,
        )


def run_script(
    script: str | Path,
    log_path: str | Path | None = None,
    aircraft: str | None = None,
    params: HorizonParams | None = None,
    verbose: bool = False,
    keep_all: bool = False,
    duration_s: float | None = None,
    native: bool = False,
) -> CosimResult:
    """Load, trim and fly one script with the instrument coupled; log it if ``log_path`` is given.

    ``native``: fly the exported JSBSim system (``horizon export-system``) instead of the Python
    instrument, and log its outputs in the same format.
    """
    with Cosim(script, aircraft, params, verbose, duration_s, native) as c:
        return c.run(log_path, keep_all=keep_all)


def scenario_scripts(folder: str | Path = PROJECT_SCRIPTS_DIR) -> list[Path]:
    """The scenario scripts of a folder (every ``*.xml`` with a ``<runscript>`` root), sorted."""
    out = []
    for f in sorted(Path(folder).glob("*.xml")):
        with contextlib.suppress(ET.ParseError, OSError):
            if ET.parse(f).getroot().tag == "runscript":
                out.append(f)
    return out
