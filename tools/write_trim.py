"""Write the plugin's trim into the shipped initialization file and scenario scripts (developer tool).

Plain JSBSim (``jsbsim --root <repo> --script scripts/<scenario>.xml``) cannot run the plugin's
trim (a root find in Python, then 90 s flown by the autopilot), so the trimmed state is written
where JSBSim reads it: the angle of attack and sideslip into ``aircraft/a5m4/init_300kmh_2000m.xml``,
the control trims and the autopilot's setpoints into each scenario's ``engage`` event (which fires
at the script's start in a plain run, and never in the plugin's, which engages the autopilot itself and sets
ap/plugin-trim).

Run it after changing the aircraft: ``python tools/write_trim.py``; ``tests/test_plain_jsbsim.py``
fails when the shipped values drift from a fresh trim.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path

from horizon_plugin import properties as P
from horizon_plugin.flight import Cosim

REPO = Path(__file__).resolve().parent.parent
INIT = REPO / "aircraft" / "a5m4" / "init_300kmh_2000m.xml"
SCRIPTS = REPO / "scripts"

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
        roll-in, as the plugin frees it after its own trim.
      </description>
      <condition logic="AND">
        simulation/sim-time-sec ge {release_s:g}
        ap/plugin-trim eq 0
      </condition>
      <set name="instrumentation/gyro-horizon/cage" value="0"/>
    </event>
"""
#: The plain run frees the gyro this long before the roll-in start, s.
RELEASE_LEAD_S = 1.0
#: Plain JSBSim settles for this long before t = 0 (the script's run starts at minus this): the
#: speed loop's ~24 s oscillation after the manifold-pressure transient has decayed to ~1 mrad of
#: apparent-vertical offset. The plugin's own trim replaces this part (it flies from t = 0).
PLAIN_SETTLE_S = 40.0


def trimmed_values() -> tuple[dict[str, float], dict[str, float]]:
    """The trim as the plugin flies it: (initialization values in deg, script settings)."""
    with Cosim(SCRIPTS / "turn_entry_25deg_1s_case_b.xml") as c:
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


def main() -> int:
    init, sets = trimmed_values()
    text = INIT.read_text()
    for tag, value in init.items():
        text, n = re.subn(
            rf"<{tag} unit=\"DEG\">[^<]*</{tag}>", f'<{tag} unit="DEG"> {value:.4f} </{tag}>', text
        )
        if n != 1:
            sys.exit(f'{INIT}: expected one <{tag} unit="DEG">')
    INIT.write_text(text)
    set_lines = "".join(f'      <set name="{k}" value="{v:.6g}"/>\n' for k, v in sets.items())
    for script in sorted(SCRIPTS.glob("*.xml")):
        s = script.read_text()
        m = re.search(r'<use aircraft="a5m4" initialize="([^"]+)"/>', s)
        if m is None:
            continue
        start = re.search(r'<property value="([^"]+)"> ap/roll-in-start-s </property>', s)
        if start is None:
            sys.exit(f"{script}: no ap/roll-in-start-s property")
        release_s = float(start.group(1)) - RELEASE_LEAD_S
        block = ENGAGE.format(
            init=m.group(1),
            sets=set_lines,
            release_s=release_s,
            release_lead_s=RELEASE_LEAD_S,
            settle_s=PLAIN_SETTLE_S,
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
        script.write_text(s)
        print(f"wrote {script.name}")
    print(f"wrote {INIT.name}: " + ", ".join(f"{k} {v:.4f} deg" for k, v in init.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
