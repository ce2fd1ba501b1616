"""Write the plugin's trim into the shipped initialization files and scenario scripts (developer tool).

Plain JSBSim (``jsbsim --root <repo> --script scripts/<scenario>.xml``) cannot run the plugin's
trim (a root find in Python, then 90 s flown by the autopilot), so the trimmed state is written
where JSBSim reads it: the angle of attack and sideslip into each initialization file the scripts
use (``aircraft/a5m4/init_300kmh_2000m.xml``, ``init_200kmh_2000m.xml``), the control trims and
the autopilot's setpoints into each scenario's ``engage`` event (which fires at the script's start
in a plain run, and never in the plugin's, which engages the autopilot itself and sets
ap/plugin-trim). An acceleration scenario's hand-over to the speed loop (an event that sets
``ap/speed-setpoint-fps`` to another initialization file's speed) gets that trim's throttle.

Run it after changing the aircraft: ``python tools/write_trim.py``; ``tests/test_plain_jsbsim.py``
fails when the shipped values drift from a fresh trim.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path

from horizon_plugin.core import properties as P
from horizon_plugin.flight import Cosim

REPO = Path(__file__).resolve().parent.parent
AIRCRAFT = REPO / "aircraft" / "a5m4"
INIT = AIRCRAFT / "init_300kmh_2000m.xml"
SCRIPTS = REPO / "scripts"
#: the properties that state when a scenario's manoeuvre starts (a turn's roll-in, an acceleration's start)
START_PROPERTIES = (P.AP_ROLL_IN_START.name, P.AP_MANOEUVRE_START.name)

ENGAGE = """    <event name="engage">
      <description>
        Plain JSBSim only: the control trims and setpoints of {init} (the plugin's trim, written by
        tools/write_trim.py), and the autopilot engaged at the script's start (t = -{settle_s:g} s: the
        time before 0 is the plain run's settle). The plugin trims and engages the
        autopilot itself and sets ap/plugin-trim, so this never fires in its runs.
      </description>
      <condition logic="AND">
        ap/armed eq 1
        ap/plugin-trim eq 0
      </condition>
{sets}      <set name="ap/engaged" value="1"/>
      <set name="instrumentation/gyro-horizon/cage" value="1"/>
    </event>
    <event name="release the gyro">
      <description>
        Plain JSBSim only: the gyro horizon, caged (held erect) while the engine's manifold
        pressure settles from its initial value (about 3 s), is freed {release_lead_s:g} s before the
        {what}, as the plugin frees it after its own trim.
      </description>
      <condition logic="AND">
        simulation/sim-time-sec ge {release_condition_s}
        ap/plugin-trim eq 0
      </condition>
      <set name="instrumentation/gyro-horizon/cage" value="0"/>
    </event>
"""
#: The margin of a timed event's condition below the time it is meant for, in steps: JSBSim adds dt
#: to its clock every frame, and the sum falls either side of the frame's time (5,400 steps of
#: 1/120 s from -40 s sum to 4.999999999998 s, so ``ge 5.0`` fires a frame late); half a step fires
#: on the intended frame whatever that rounding.
CONDITION_MARGIN_STEPS = 0.5
#: The plain run frees the gyro this long before the roll-in start, s.
RELEASE_LEAD_S = 1.0
#: Plain JSBSim settles for this long before t = 0 (the script's run starts at minus this): the
#: speed loop's ~24 s oscillation after the manifold-pressure transient has decayed to ~1 mrad of
#: apparent-vertical offset. The plugin's own trim replaces this part (it flies from t = 0).
PLAIN_SETTLE_S = 40.0


def condition_time(t_s: float, dt_s: float) -> str:
    """The threshold of a ``simulation/sim-time-sec ge`` condition meant to fire on the frame at ``t_s``."""
    return f"{t_s - CONDITION_MARGIN_STEPS * dt_s:.7f}".rstrip("0").rstrip(".")


def script_dt_s(text: str) -> float:
    """A script's step, s (its ``<run dt="...">``)."""
    m = re.search(r'<run [^>]*dt="([^"]+)"', text)
    if m is None:
        raise ValueError("no <run dt=...>")
    return float(m.group(1))


def trimmed_values(
    script: Path = SCRIPTS / "turn_entry_25deg_1s_case_b.xml",
) -> tuple[dict[str, float], dict[str, float]]:
    """The trim as the plugin flies it at a script's initialization: (initialization values in deg,
    script settings)."""
    with Cosim(script) as c:
        c.load()
        f = c.fdm
        init = {"alpha": math.degrees(f[P.ALPHA.name]), "beta": math.degrees(f[P.BETA.name])}
        sets = {
            # the pilot's commands: the autopilot's integrators start at zero in a plain run, so the
            # whole trimmed deflection goes to the pilot's command
            P.ELEVATOR_CMD.name: f[P.ELEVATOR_CMD.name] + f[P.AP_ELEVATOR_OUT.name],
            P.AILERON_CMD.name: f[P.AILERON_CMD.name] + f[P.AP_AILERON_OUT.name],
            P.RUDDER_CMD.name: f[P.RUDDER_CMD.name] + f[P.AP_RUDDER_OUT.name],
            P.AP_THROTTLE_TRIM.name: f[P.THROTTLE_CMD.name],
            P.AP_ALT_SETPOINT.name: f[P.AP_ALT_SETPOINT.name],
            P.AP_SPEED_SETPOINT.name: f[P.AP_SPEED_SETPOINT.name],
        }
    return init, sets


def initialization_of(script: Path) -> str | None:
    """The name of the project aircraft's initialization file a script uses (``None``: another aircraft)."""
    m = re.search(r'<use aircraft="a5m4" initialize="([^"]+)"/>', script.read_text())
    return m.group(1) if m is not None else None


def trims() -> dict[str, tuple[dict[str, float], dict[str, float]]]:
    """The plugin's trim at each initialization file the scripts use, by the file's name."""
    out: dict[str, tuple[dict[str, float], dict[str, float]]] = {}
    for script in sorted(SCRIPTS.glob("*.xml")):
        init = initialization_of(script)
        if init is not None and init not in out:
            out[init] = trimmed_values(script)
    return out


def _hand_over(text: str, all_trims: dict[str, tuple[dict[str, float], dict[str, float]]]) -> str:
    """Every event but ``engage`` that sets the speed setpoint to a trimmed speed sets that trim's
    throttle."""
    by_speed = {
        round(sets[P.AP_SPEED_SETPOINT.name], 2): sets[P.AP_THROTTLE_TRIM.name]
        for _i, sets in all_trims.values()
    }

    def fix(m: re.Match[str]) -> str:
        block = m.group(0)
        if 'name="engage"' in block:
            return block
        v = re.search(rf'<set name="{P.AP_SPEED_SETPOINT.name}" value="([^"]+)"/>', block)
        if v is None or round(float(v.group(1)), 2) not in by_speed:
            return block
        throttle = by_speed[round(float(v.group(1)), 2)]
        return re.sub(
            rf'<set name="{P.AP_THROTTLE_TRIM.name}" value="[^"]+"/>',
            f'<set name="{P.AP_THROTTLE_TRIM.name}" value="{throttle:.6g}"/>',
            block,
        )

    return re.sub(r"    <event name=.*?</event>\n", fix, text, flags=re.S)


def main() -> int:
    all_trims = trims()
    for name, (init, _sets) in all_trims.items():
        path = AIRCRAFT / f"{name}.xml"
        text = path.read_text()
        for tag, value in init.items():
            text, n = re.subn(
                rf"<{tag} unit=\"DEG\">[^<]*</{tag}>", f'<{tag} unit="DEG"> {value:.4f} </{tag}>', text
            )
            if n != 1:
                sys.exit(f'{path}: expected one <{tag} unit="DEG">')
        path.write_text(text)
        print(f"wrote {path.name}: " + ", ".join(f"{k} {v:.4f} deg" for k, v in init.items()))
    for script in sorted(SCRIPTS.glob("*.xml")):
        s = script.read_text()
        init_name = initialization_of(script)
        if init_name is None:
            continue
        sets = all_trims[init_name][1]
        set_lines = "".join(f'      <set name="{k}" value="{v:.6g}"/>\n' for k, v in sets.items())
        found = [
            (m, prop)
            for prop in START_PROPERTIES
            if (m := re.search(rf'<property value="([^"]+)"> {prop} </property>', s)) is not None
        ]
        if not found:
            sys.exit(f"{script}: no " + " or ".join(START_PROPERTIES) + " property")
        start, prop = found[0]
        release_s = float(start.group(1)) - RELEASE_LEAD_S
        block = ENGAGE.format(
            init=init_name,
            sets=set_lines,
            release_condition_s=condition_time(release_s, script_dt_s(s)),
            release_lead_s=RELEASE_LEAD_S,
            settle_s=PLAIN_SETTLE_S,
            what="roll-in" if prop == P.AP_ROLL_IN_START.name else "manoeuvre",
        )
        s, n = re.subn(
            r'    <event name="engage">.*?</event>\n(    <event name="release the gyro">.*?</event>\n)?',
            lambda _m, block=block: block,
            s,
            flags=re.S,
        )
        if n == 0:
            s = s.replace("    <event ", block + "    <event ", 1)
        s, n = re.subn(r'<run start="[^"]*"', f'<run start="{-PLAIN_SETTLE_S:.1f}"', s)
        if n != 1:
            sys.exit(f"{script}: expected one <run start=...>")
        script.write_text(_hand_over(s, all_trims))
        print(f"wrote {script.name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
