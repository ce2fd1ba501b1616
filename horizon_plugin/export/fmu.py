"""The gyro horizon as an FMI 2.0 co-simulation FMU, built with pythonfmu: ``horizon export-fmu``.

The FMU holds pythonfmu's prebuilt FMI library (``binaries/linux64/gyro_horizon.so``, no compiler
needed), pythonfmu's Python files, a one-line entry module that imports
:class:`horizon_plugin.export.fmu_slave.GyroHorizonSlave`, and the instrument's parameters
(``resources/horizon_params.json``: the parameters' start values). It runs this package's
instrument, so it needs, where it runs, a CPython >= 3.11 in which ``horizon_plugin`` is
installed (pythonfmu itself need not be: the FMU carries it). The library calls the Python C API
of the process that loads it: a Python master (fmpy) provides it; a master that is not a Python
program must load that Python's ``libpython3.x.so`` first (README, "The horizon as an FMU").

The FMU's interface is described here too (its variables, their units, the parameters' file), in
the standard library only: the slave (:mod:`horizon_plugin.export.fmu_slave`) registers these variables.
"""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import zipfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, NamedTuple

from horizon_plugin import __version__
from horizon_plugin.core.errors import HorizonError, UserInputError
from horizon_plugin.core.outputs import file_out
from horizon_plugin.instrument.params import HorizonParams

__all__ = [
    "ENTRY_MODULE",
    "INPUTS",
    "MODEL_NAME",
    "OUTPUTS",
    "PARAMETERS",
    "PARAMS_FILE",
    "PLATFORMS",
    "UNITS",
    "FmuExport",
    "FmuVariable",
    "check_fmu_out",
    "export_fmu",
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
    FmuVariable("suction_inhg", "inHg", "the air supply's suction (read with the rotor option)"),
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

#: Parameters (fixed: set before initialization): the :class:`~horizon_plugin.instrument.params.HorizonParams`
#: fields, ``position_m`` as three, ``suction_inhg`` being the suction input's start value instead.
PARAMETERS: tuple[FmuVariable, ...] = (
    FmuVariable("eps_per_s", "1/s", "erection constant epsilon (the paper's 1/12)"),
    FmuVariable("alpha_rad", "rad", "tilt at which a vane port is fully open (the paper's 3 deg)"),
    FmuVariable("pitch_limit_rad", "rad", "gimbal stop of the inner (pitch) gimbal"),
    FmuVariable("roll_limit_rad", "rad", "gimbal stop of the outer (roll) gimbal"),
    FmuVariable("min_specific_force_m_s2", "m/s2", "below this specific force the vanes feel no vertical"),
    FmuVariable("position_x_m", "m", "option location: the instrument's position forward of the CG"),
    FmuVariable("position_y_m", "m", "option location: the instrument's position right of the CG"),
    FmuVariable("position_z_m", "m", "option location: the instrument's position below the CG"),
    FmuVariable(
        "inertial_rotation",
        "",
        "option inertial rotation: Earth rate and transport rate besides the heading rate",
    ),
    FmuVariable("latitude_rad", "rad", "geodetic latitude of the flight (inertial-rotation option)"),
    FmuVariable(
        "rotor_model", "", "option rotor and air supply: the suction sets the rotor's speed and erection"
    ),
    FmuVariable(
        "normal_suction_inhg", "inHg", "the suction at which the rotor runs at full speed (rotor option)"
    ),
    FmuVariable("spin_up_time_s", "s", "the rotor speed's time constant when it rises (rotor option)"),
    FmuVariable("run_down_time_s", "s", "the rotor speed's time constant when it falls (rotor option)"),
    FmuVariable(
        "min_rotor_speed_frac",
        "1",
        "rotor speed, fraction of full, below which no vertical is held (rotor option)",
    ),
    FmuVariable(
        "initial_rotor_speed_frac",
        "1",
        "the rotor's speed at the start, fraction of full (rotor option; 0: cold)",
    ),
    FmuVariable(
        "compensating_tilt_rad", "rad", "option compensating tilt: the rotor pre-tilted forward in its case"
    ),
    FmuVariable(
        "fore_aft_erection",
        "",
        "the fore-aft vane ports erect (false: lateral erection only, the textbooks' pattern)",
    ),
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


#: The module the FMU imports first (``resources/slavemodule.txt`` names it).
ENTRY_MODULE = "gyro_horizon_fmu"
_ENTRY_SOURCE = '''"""Entry module of a gyro-horizon FMU exported by horizon_plugin (horizon export-fmu).

The slave is horizon_plugin's own class: this FMU runs the installed package's instrument.
"""

# pythonfmu 0.7.0's loader runs this file again in this module's namespace at every instantiation
# and then releases a reference to that namespace it never took (findClass: Py_DECREF of the
# borrowed PyModule_GetDict), which frees it by the second instance in one process (pythonfmu
# issue 228). Each run of this line takes the reference that release gives back.
globals().setdefault("_NAMESPACE_REFS", []).append(globals())

try:
    from .fmu_slave import GyroHorizonSlave
except ImportError as exc:
    raise ImportError(
        "this FMU runs horizon_plugin's gyro horizon: install horizon_plugin in the Python that "
        f"runs the FMU ({exc})"
    ) from exc

__all__ = ["GyroHorizonSlave"]
'''
#: Binaries of pythonfmu's that the FMU keeps: the platforms this project runs on.
PLATFORMS = ("linux64",)


@dataclass(frozen=True)
class FmuExport:
    """An exported FMU.

    Parameters
    ----------
    path
        The file written.
    size_bytes
        Its size.
    params
        The instrument's parameters (the parameters' start values).
    files
        The archive's members.
    """

    path: Path
    size_bytes: int
    params: HorizonParams
    files: tuple[str, ...]


def check_fmu_out(path: str, force: bool) -> Path:
    """``--out`` of ``export-fmu``: a new ``.fmu`` file (replaced only with ``force``) in a writable folder.

    Parameters
    ----------
    path
        The path the user gave.
    force
        Replace an existing file.

    Returns
    -------
    Path
        The path.
    """
    out = file_out(path, force, "e.g. gyro_horizon.fmu")
    if out.suffix != ".fmu":
        raise UserInputError(f"--out {path}: expected a file name ending in .fmu (e.g. gyro_horizon.fmu)")
    return out


def export_fmu(path: str | Path, params: HorizonParams | None = None) -> FmuExport:
    """Build the FMU with pythonfmu and write it to ``path`` whole (a temporary file renamed).

    Parameters
    ----------
    path
        The ``.fmu`` file to write (replaced if it exists: check it first with
        :func:`check_fmu_out`).
    params
        The instrument's parameters, the FMU parameters' start values (the paper's instrument if
        omitted).

    Returns
    -------
    FmuExport
        What was written.

    Raises
    ------
    HorizonError
        pythonfmu is not installed.
    """
    try:
        from pythonfmu import FmuBuilder
    except ImportError:
        raise HorizonError(
            "pythonfmu is not installed: pip install 'horizon_plugin[fmu]' (pythonfmu builds the FMU)"
        ) from None
    params = params if params is not None else HorizonParams()
    out = Path(path)
    with tempfile.TemporaryDirectory(prefix=".horizon-export-fmu-", dir=out.parent) as tmp:
        work = Path(tmp)
        src = work / "src"
        src.mkdir()
        script = src / f"{ENTRY_MODULE}.py"
        script.write_text(_ENTRY_SOURCE)
        (src / PARAMS_FILE).write_text(params_to_json(params))
        saved_path = list(sys.path)
        try:  # pythonfmu imports the entry module from its folder, and leaves that on sys.path
            built = FmuBuilder.build_FMU(script, dest=work / "built.fmu", project_files=[src / PARAMS_FILE])
        finally:
            sys.path[:] = saved_path
            sys.modules.pop(ENTRY_MODULE, None)
        part = work / out.name
        files = _repack(Path(built), part)
        os.replace(part, out)
    return FmuExport(out, out.stat().st_size, params, files)


def _repack(src: Path, dst: Path) -> tuple[str, ...]:
    """pythonfmu's archive, deflated, with the binaries of :data:`PLATFORMS` only."""
    kept = []
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            parts = info.filename.split("/")
            if parts[0] == "binaries" and len(parts) > 1 and parts[1] not in PLATFORMS:
                continue
            zout.writestr(info.filename, zin.read(info), zipfile.ZIP_DEFLATED)
            kept.append(info.filename)
    return tuple(kept)
