"""The FMU's interface: its variables, their units and the parameters' resource file (standard library only).

The slave (:mod:`horizon_plugin.export.fmu_slave`) registers these variables; the export
(:mod:`horizon_plugin.export.fmu`) writes the parameters' file. The parameters' variables come from
the parameters' table (:data:`horizon_plugin.instrument.table.PARAMS`).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any, NamedTuple

from horizon_plugin import __version__
from horizon_plugin.instrument.params import HorizonParams
from horizon_plugin.instrument.table import PARAM_OF, PARAMS

__all__ = [
    "G0_M_S2",
    "INPUTS",
    "MODEL_NAME",
    "OUTPUTS",
    "PARAMETERS",
    "PARAMS_FILE",
    "UNITS",
    "FmuVariable",
    "params_from_file",
    "params_to_json",
]

#: The FMU's model name and model identifier (its binaries are ``binaries/linux64/<it>.so``).
MODEL_NAME = "gyro_horizon"
#: The file in the FMU's ``resources/`` that holds the export's instrument parameters.
PARAMS_FILE = "horizon_params.json"
#: Standard gravity, m/s^2: the level-flight specific force of the inputs' start values.
G0_M_S2 = 9.80665

#: The units the variables use: name -> (SI base-unit exponents, factor to them, display unit and
#: its factor). inHg, the suction's unit as the project gives it, is declared with its factor to Pa.
UNITS: dict[str, tuple[dict[str, int], float, tuple[str, float] | None]] = {
    "rad": ({"rad": 1}, 1.0, ("deg", 180.0 / math.pi)),
    "rad/s": ({"rad": 1, "s": -1}, 1.0, ("deg/s", 180.0 / math.pi)),
    "m/s2": ({"m": 1, "s": -2}, 1.0, None),
    "m/s": ({"m": 1, "s": -1}, 1.0, None),
    "m": ({"m": 1}, 1.0, None),
    "s": ({"s": 1}, 1.0, None),
    "1/s": ({"s": -1}, 1.0, None),
    "inHg": ({"kg": 1, "m": -1, "s": -2}, 3386.389, None),
    "1": ({}, 1.0, None),
}


class FmuVariable(NamedTuple):
    """One variable of the FMU's interface.

    Parameters
    ----------
    name
        The FMI name (the attribute of the slave that holds its value).
    unit
        One of :data:`UNITS`, or ``""`` for an Integer or Boolean.
    description
        What it is, for modelDescription.xml.
    """

    name: str
    unit: str
    description: str


#: Inputs, all Real and continuous (body axes forward, right, down; the paper's right-forward-up frame).
INPUTS: tuple[FmuVariable, ...] = (
    FmuVariable("turn_rate_rad_s", "rad/s", "true heading rate, positive to the right"),
    FmuVariable("p_rad_s", "rad/s", "body roll rate p (read with the location option)"),
    FmuVariable("q_rad_s", "rad/s", "body pitch rate q (read with the location option)"),
    FmuVariable("r_rad_s", "rad/s", "body yaw rate r (read with the location option)"),
    FmuVariable(
        "specific_force_x_m_s2", "m/s2", "specific force at the CG, body x (forward), accelerometer sign"
    ),
    FmuVariable(
        "specific_force_y_m_s2", "m/s2", "specific force at the CG, body y (right), accelerometer sign"
    ),
    FmuVariable(
        "specific_force_z_m_s2",
        "m/s2",
        "specific force at the CG, body z (down), accelerometer sign: level flight about -9.8",
    ),
    FmuVariable("roll_rad", "rad", "true Euler roll, right wing down positive"),
    FmuVariable("pitch_rad", "rad", "true Euler pitch, nose up positive"),
    FmuVariable("heading_rad", "rad", "true heading (read with the inertial-rotation option)"),
    FmuVariable("ground_speed_m_s", "m/s", "speed over the ground (read with the inertial-rotation option)"),
    FmuVariable("altitude_m", "m", "height above the ellipsoid (read with the inertial-rotation option)"),
    *(FmuVariable(v.name, v.unit, v.description) for v in PARAM_OF["suction_inhg"].fmu),
)

#: Outputs: the :class:`~horizon_plugin.instrument.gyro.HorizonOutput` fields, regime as 1-4.
OUTPUTS: tuple[FmuVariable, ...] = (
    FmuVariable("indicated_roll_rad", "rad", "the roll the horizon shows"),
    FmuVariable("indicated_pitch_rad", "rad", "the pitch the horizon shows"),
    FmuVariable("roll_error_rad", "rad", "indicated minus true roll"),
    FmuVariable("pitch_error_rad", "rad", "indicated minus true pitch"),
    FmuVariable("tilt_x_rad", "rad", "the gyro's lateral tilt from the true vertical (the paper's x)"),
    FmuVariable("tilt_y_rad", "rad", "the gyro's forward tilt from the true vertical (the paper's y)"),
    FmuVariable("tilt_rad", "rad", "the gyro's total tilt from the true vertical (the paper's E)"),
    FmuVariable("apparent_vertical_tilt_rad", "rad", "the apparent vertical's tilt from the true vertical"),
    FmuVariable("regime", "", "the paper's regime: 1 = I, 2 = II, 3 = III, 4 = IV (vane ports saturated)"),
    FmuVariable("tumbled", "", "a gimbal stop was hit (latched until re-erected), or the rotor is too slow"),
)

#: Parameters (fixed: set before initialization): the FMU variables of the parameters' table
#: (:data:`~horizon_plugin.instrument.table.PARAMS`), ``position_m`` as three; ``suction_inhg`` is
#: the suction input's start value instead.
PARAMETERS: tuple[FmuVariable, ...] = tuple(
    FmuVariable(v.name, v.unit, v.description) for p in PARAMS for v in p.fmu if v.causality == "parameter"
)


def params_to_json(params: HorizonParams) -> str:
    """The parameters as the FMU's resource file holds them (every field, with the package's version).

    Parameters
    ----------
    params
        The instrument's parameters.

    Returns
    -------
    str
        JSON text.
    """
    d: dict[str, Any] = asdict(params)
    d["position_m"] = list(params.position_m)
    return json.dumps({"horizon_plugin": __version__, "instrument": d}, indent=2) + "\n"


def params_from_file(path: Path) -> tuple[HorizonParams, str | None]:
    """The parameters of an FMU's resource file, and the package version that wrote it.

    Parameters
    ----------
    path
        The ``horizon_params.json`` file.

    Returns
    -------
    params, version
        The parameters, and the version (``None`` if not recorded).
    """
    obj = json.loads(path.read_text())
    return HorizonParams.from_dict(obj["instrument"]), obj.get("horizon_plugin")
