"""The one table of JSBSim property names this project uses, with their units and conversions to SI.

JSBSim's properties carry their unit in the name, and many are imperial (ft, ft/s, slugs, lbs):
every read goes through a :class:`Prop` here so the conversion is in one place.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = [
    "ADVANCE_CMD",
    "AILERON_CMD",
    "AILERON_POS",
    "ALPHA",
    "ALTITUDE",
    "ALTITUDE_AGL",
    "AP_AILERON_OUT",
    "AP_ALT_SETPOINT",
    "AP_ARMED",
    "AP_BANK_CMD",
    "AP_BANK_HOLD",
    "AP_COORDINATION",
    "AP_ELEVATOR_OUT",
    "AP_ENGAGED",
    "AP_MANOEUVRE_START",
    "AP_MODE_CASE_A",
    "AP_ON_INSTRUMENT",
    "AP_PLUGIN_TRIM",
    "AP_PREFIX",
    "AP_ROLL_IN_START",
    "AP_RUDDER_OUT",
    "AP_SCENARIO_KIND",
    "AP_SPEED_SETPOINT",
    "AP_THROTTLE_TRIM",
    "BETA",
    "CG",
    "DEG_TO_RAD",
    "DT",
    "DYNAMIC_PRESSURE",
    "ELEVATOR_CMD",
    "ELEVATOR_POS",
    "FG_ATTITUDE_INDICATOR",
    "FG_CAGED_FLAG",
    "FG_SERVICEABLE",
    "FG_SPIN",
    "FG_TUMBLE_NORM",
    "FORCE_AERO",
    "FORCE_PROP",
    "FT_TO_M",
    "FX_TOTAL",
    "FY_TOTAL",
    "FZ_TOTAL",
    "HEADING",
    "H_DOT",
    "IC_ALPHA",
    "IC_BETA",
    "IC_GAMMA",
    "IC_H",
    "IC_P",
    "IC_PHI",
    "IC_PSI",
    "IC_Q",
    "IC_R",
    "IC_VT",
    "IN_TO_M",
    "LATITUDE",
    "LBF_TO_N",
    "LOAD_FACTOR",
    "MASS",
    "MIXTURE_CMD",
    "MOMENT_AERO",
    "MOMENT_PROP",
    "NATIVE_CAGE",
    "NATIVE_OUTPUTS",
    "NATIVE_SPIN",
    "OUT_APPARENT_VERTICAL_TILT_RAD",
    "OUT_INDICATED_PITCH_DEG",
    "OUT_INDICATED_PITCH_RAD",
    "OUT_INDICATED_ROLL_DEG",
    "OUT_INDICATED_ROLL_RAD",
    "OUT_PITCH_ERROR_DEG",
    "OUT_PITCH_ERROR_RAD",
    "OUT_PREFIX",
    "OUT_PROPERTIES",
    "OUT_REGIME",
    "OUT_ROLL_ERROR_DEG",
    "OUT_ROLL_ERROR_RAD",
    "OUT_SERVICEABLE",
    "OUT_TILT_DEG",
    "OUT_TILT_RAD",
    "OUT_TILT_X_RAD",
    "OUT_TILT_Y_RAD",
    "OUT_TUMBLED",
    "PDOT",
    "PITCH",
    "PSI_DOT",
    "QDOT",
    "RDOT",
    "ROLL",
    "RUDDER_CMD",
    "RUDDER_POS",
    "SET_RUNNING",
    "SIM_TIME",
    "SLUG_TO_KG",
    "TAS",
    "THROTTLE_CMD",
    "THROTTLE_POS",
    "UDOT",
    "VACUUM_SERVICEABLE",
    "VACUUM_SUCTION",
    "VDOT",
    "WDOT",
    "WEIGHT",
    "WING_AREA",
    "P",
    "Prop",
    "Q",
    "R",
    "set_si",
    "si",
]

FT_TO_M = 0.3048
IN_TO_M = 0.0254
LBF_TO_N = 4.4482216152605
SLUG_TO_KG = 14.593902937206364
DEG_TO_RAD = 0.017453292519943295


@dataclass(frozen=True)
class Prop:
    """A JSBSim property: its name, its unit, and the factor that turns it into SI."""

    name: str
    unit: str
    to_si: float = 1.0


def si(fdm: Any, prop: Prop) -> float:
    """``prop``'s value in SI, read from an FDM (anything indexable by property name).

    Parameters
    ----------
    fdm
        A JSBSim FDM, or anything indexable by property name.
    prop
        The property.

    Returns
    -------
    float
        The value times ``prop.to_si``, in SI.
    """
    return float(fdm[prop.name]) * prop.to_si


def set_si(fdm: Any, prop: Prop, value_si: float) -> None:
    """Set ``prop`` from an SI value (converted to the property's own unit).

    Parameters
    ----------
    fdm
        A JSBSim FDM, or anything whose items can be set by property name.
    prop
        The property.
    value_si
        The value in SI (rad, m, m/s, N, kg, ...), divided by ``prop.to_si`` before it is set.
    """
    fdm[prop.name] = value_si / prop.to_si


# -- truth: attitude and rates ------------------------------------------------------------
ROLL = Prop("attitude/phi-rad", "rad")
PITCH = Prop("attitude/theta-rad", "rad")
HEADING = Prop("attitude/psi-rad", "rad")
P = Prop("velocities/p-rad_sec", "rad/s")
Q = Prop("velocities/q-rad_sec", "rad/s")
R = Prop("velocities/r-rad_sec", "rad/s")
#: The heading rate (Euler psi-dot), the paper's mu'.
PSI_DOT = Prop("velocities/psidot-rad_sec", "rad/s")
TAS = Prop("velocities/vt-fps", "ft/s", FT_TO_M)
ALTITUDE = Prop("position/h-sl-ft", "ft", FT_TO_M)
ALTITUDE_AGL = Prop("position/h-agl-ft", "ft", FT_TO_M)
TERRAIN_ELEVATION = Prop("position/terrain-elevation-asl-ft", "ft", FT_TO_M)
H_DOT = Prop("velocities/h-dot-fps", "ft/s", FT_TO_M)
LATITUDE = Prop("position/lat-geod-rad", "rad")
ALPHA = Prop("aero/alpha-rad", "rad")
BETA = Prop("aero/beta-rad", "rad")
LOAD_FACTOR = Prop("accelerations/Nz", "g")
SIM_TIME = Prop("simulation/sim-time-sec", "s")
DT = Prop("simulation/dt", "s")

# -- forces for the specific force at the CG: after run() they belong to the state JSBSim then --
# -- holds (Propagate runs first; see cosim.py); accelerations/N* lag them by one frame ---------
FX_TOTAL = Prop("forces/fbx-total-lbs", "lbf", LBF_TO_N)
FY_TOTAL = Prop("forces/fby-total-lbs", "lbf", LBF_TO_N)
FZ_TOTAL = Prop("forces/fbz-total-lbs", "lbf", LBF_TO_N)
MASS = Prop("inertia/mass-slugs", "slug", SLUG_TO_KG)
WEIGHT = Prop("inertia/weight-lbs", "lbf", LBF_TO_N)
#: The loaded CG in the structural frame (x aft, y right, z up), as JSBSim's mass balance computes it.
CG = {ax: Prop(f"inertia/cg-{ax}-in", "in", IN_TO_M) for ax in "xyz"}
#: aerodynamic and propulsive body forces (lbf) and moments (lbf ft), per axis, for the trim
FORCE_AERO = {ax: Prop(f"forces/fb{ax}-aero-lbs", "lbf", LBF_TO_N) for ax in "xyz"}
FORCE_PROP = {ax: Prop(f"forces/fb{ax}-prop-lbs", "lbf", LBF_TO_N) for ax in "xyz"}
MOMENT_AERO = {ax: Prop(f"moments/{ax}-aero-lbsft", "lbf ft", LBF_TO_N * FT_TO_M) for ax in "lmn"}
MOMENT_PROP = {ax: Prop(f"moments/{ax}-prop-lbsft", "lbf ft", LBF_TO_N * FT_TO_M) for ax in "lmn"}
DYNAMIC_PRESSURE = Prop("aero/qbar-psf", "lbf/ft^2", LBF_TO_N / FT_TO_M**2)
WING_AREA = Prop("metrics/Sw-sqft", "ft^2", FT_TO_M**2)
UDOT = Prop("accelerations/udot-ft_sec2", "ft/s^2", FT_TO_M)
VDOT = Prop("accelerations/vdot-ft_sec2", "ft/s^2", FT_TO_M)
WDOT = Prop("accelerations/wdot-ft_sec2", "ft/s^2", FT_TO_M)
PDOT = Prop("accelerations/pdot-rad_sec2", "rad/s^2")
QDOT = Prop("accelerations/qdot-rad_sec2", "rad/s^2")
RDOT = Prop("accelerations/rdot-rad_sec2", "rad/s^2")

# -- controls (normalized commands) -------------------------------------------------------------
AILERON_CMD = Prop("fcs/aileron-cmd-norm", "1")
ELEVATOR_CMD = Prop("fcs/elevator-cmd-norm", "1")
RUDDER_CMD = Prop("fcs/rudder-cmd-norm", "1")
THROTTLE_CMD = Prop("fcs/throttle-cmd-norm", "1")
MIXTURE_CMD = Prop("fcs/mixture-cmd-norm", "1")
ADVANCE_CMD = Prop("fcs/advance-cmd-norm", "1")
AILERON_POS = Prop("fcs/aileron-pos-norm", "1")
ELEVATOR_POS = Prop("fcs/elevator-pos-norm", "1")
RUDDER_POS = Prop("fcs/rudder-pos-norm", "1")
THROTTLE_POS = Prop("fcs/throttle-pos-norm", "1")
SET_RUNNING = Prop("propulsion/set-running", "1")
#: The suction of the instrument's air supply where the aircraft has a vacuum system (FlightGear's
#: name; the project's A5M4 computes it in Systems/vacuum.xml), inHg: the rotor option's input.
VACUUM_SUCTION = Prop("systems/vacuum/suction-inhg", "inHg")
#: 1 while the vacuum pump works; 0 is a pump failure (the A5M4's Systems/vacuum.xml).
VACUUM_SERVICEABLE = Prop("systems/vacuum/serviceable", "1")

# -- initial conditions ------------------------------------------------------------------------
IC_VT = Prop("ic/vt-fps", "ft/s", FT_TO_M)
IC_H = Prop("ic/h-sl-ft", "ft", FT_TO_M)
IC_ALPHA = Prop("ic/alpha-rad", "rad")
IC_BETA = Prop("ic/beta-rad", "rad")
IC_GAMMA = Prop("ic/gamma-rad", "rad")
IC_PHI = Prop("ic/phi-rad", "rad")
IC_PSI = Prop("ic/psi-true-rad", "rad")
IC_P = Prop("ic/p-rad_sec", "rad/s")
IC_Q = Prop("ic/q-rad_sec", "rad/s")
IC_R = Prop("ic/r-rad_sec", "rad/s")

# -- the project's roll-in autopilot (aircraft/a5m4/Systems/horizon_autopilot.xml) ----------
#: the namespace of the roll-in autopilot's properties
AP_PREFIX = "ap/"
AP_ENGAGED = Prop("ap/engaged", "1")
#: Scenario events are gated on this: 0 while the plugin trims, 1 from the scenario's start.
AP_ARMED = Prop("ap/armed", "1")
#: 1 once the plugin has trimmed and engaged the autopilot itself: the scripts' plain-JSBSim
#: ``engage`` event (which applies the shipped trim at t = 0) then stays silent
AP_PLUGIN_TRIM = Prop("ap/plugin-trim", "1")
AP_ROLL_IN_START = Prop("ap/roll-in-start-s", "s")
#: What a scenario flies (a number the script's <run> states; flight/scenario.py names them): 0 (or
#: absent) a turn with a roll-in at ap/roll-in-start-s, 1 an acceleration in the vertical plane
#: (speed change, pull-up) starting at ap/manoeuvre-start-s, with no roll-in
AP_SCENARIO_KIND = Prop("ap/scenario-kind", "1")
AP_MANOEUVRE_START = Prop("ap/manoeuvre-start-s", "s")
AP_MODE_CASE_A = Prop("ap/mode-case-a", "1")
AP_ALT_SETPOINT = Prop("ap/altitude-setpoint-ft", "ft", FT_TO_M)
AP_SPEED_SETPOINT = Prop("ap/speed-setpoint-fps", "ft/s", FT_TO_M)
AP_THROTTLE_TRIM = Prop("ap/throttle-trim-norm", "1")
AP_BANK_CMD = Prop("ap/bank-cmd-deg", "deg", DEG_TO_RAD)
AP_BANK_HOLD = Prop("ap/bank-hold", "1")
AP_COORDINATION = Prop("ap/coordination", "1")
#: 1: the bank and pitch holds fly the gyro horizon's indicated attitude (a pilot in cloud).
AP_ON_INSTRUMENT = Prop("ap/on-instrument", "1")
#: the autopilot's outputs, added to the pilot's commands in the FCS
AP_AILERON_OUT = Prop("ap/aileron-cmd-norm", "1")
AP_ELEVATOR_OUT = Prop("ap/elevator-cmd-norm", "1")
AP_RUDDER_OUT = Prop("ap/rudder-cmd-norm", "1")

# -- what the plugin publishes: instrumentation/gyro-horizon/ --------------------------------
OUT_PREFIX = "instrumentation/gyro-horizon"
OUT_INDICATED_ROLL_DEG = f"{OUT_PREFIX}/indicated-roll-deg"
OUT_INDICATED_PITCH_DEG = f"{OUT_PREFIX}/indicated-pitch-deg"
OUT_INDICATED_ROLL_RAD = f"{OUT_PREFIX}/indicated-roll-rad"
OUT_INDICATED_PITCH_RAD = f"{OUT_PREFIX}/indicated-pitch-rad"
OUT_ROLL_ERROR_DEG = f"{OUT_PREFIX}/roll-error-deg"
OUT_PITCH_ERROR_DEG = f"{OUT_PREFIX}/pitch-error-deg"
OUT_ROLL_ERROR_RAD = f"{OUT_PREFIX}/roll-error-rad"
OUT_PITCH_ERROR_RAD = f"{OUT_PREFIX}/pitch-error-rad"
OUT_TILT_RAD = f"{OUT_PREFIX}/tilt-rad"
OUT_TILT_DEG = f"{OUT_PREFIX}/tilt-deg"
OUT_TILT_X_RAD = f"{OUT_PREFIX}/tilt-x-rad"
OUT_TILT_Y_RAD = f"{OUT_PREFIX}/tilt-y-rad"
OUT_APPARENT_VERTICAL_TILT_RAD = f"{OUT_PREFIX}/apparent-vertical-tilt-rad"
#: regime as a number: 1 = I, 2 = II, 3 = III, 4 = IV
OUT_REGIME = f"{OUT_PREFIX}/regime"
OUT_TUMBLED = f"{OUT_PREFIX}/tumbled"
OUT_SERVICEABLE = f"{OUT_PREFIX}/serviceable"

#: every output, in the order publish() writes them
OUT_PROPERTIES = (
    OUT_INDICATED_ROLL_DEG,
    OUT_INDICATED_PITCH_DEG,
    OUT_INDICATED_ROLL_RAD,
    OUT_INDICATED_PITCH_RAD,
    OUT_ROLL_ERROR_DEG,
    OUT_PITCH_ERROR_DEG,
    OUT_TILT_RAD,
    OUT_TILT_DEG,
    OUT_TILT_X_RAD,
    OUT_TILT_Y_RAD,
    OUT_REGIME,
    OUT_TUMBLED,
    OUT_SERVICEABLE,
)

#: the exported native system's caging input (1 holds it erect)
NATIVE_CAGE = f"{OUT_PREFIX}/cage"
#: the exported native system's spin-axis state (its integrators: x, y and z - 1, unnormalized)
NATIVE_SPIN = tuple(f"{OUT_PREFIX}/internal/int-s{a}" for a in "xyz")
#: what the exported native system publishes that reads back as the instrument's output, in the
#: output's field order (radians, the regime as 1-4, tumbled, the spin axis's state)
NATIVE_OUTPUTS = (
    OUT_INDICATED_ROLL_RAD,
    OUT_INDICATED_PITCH_RAD,
    OUT_ROLL_ERROR_RAD,
    OUT_PITCH_ERROR_RAD,
    OUT_TILT_RAD,
    OUT_TILT_X_RAD,
    OUT_TILT_Y_RAD,
    OUT_APPARENT_VERTICAL_TILT_RAD,
    OUT_REGIME,
    OUT_TUMBLED,
    *NATIVE_SPIN,
)

# -- FlightGear's attitude indicator (src/Instrumentation/attitude_indicator.cxx) ------------
#: The node of FlightGear's attitude indicator (its default name, number 0). The exported native
#: system under this prefix (or ``/`` + it, the global tree's root inside FlightGear) takes the
#: instrument's inputs and gives its outputs, so a panel bound to them shows this model.
FG_ATTITUDE_INDICATOR = "instrumentation/attitude-indicator"
#: input, 1: caged (the native system holds the gyro erect)
FG_CAGED_FLAG = "caged-flag"
#: input, 0: the gyro broken (FlightGear stops its rotor at once)
FG_SERVICEABLE = "serviceable"
#: output: the rotor's speed, fraction of full, in [0, 1]
FG_SPIN = "spin"
#: output: the tumble in FlightGear's measure, in [-1, 1] (FlightGear adds 45 deg times it to the roll)
FG_TUMBLE_NORM = "tumble-norm"
