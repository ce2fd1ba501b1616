"""The flight layer: JSBSim flies a scenario and yields blocks of rows, a step each, to the loop.

The only code of the project that imports ``jsbsim``. By job:

- :mod:`.scenario`: scenario scripts, initialization files, aircraft and JSBSim roots;
- :mod:`.trim`: trim, settle and the roll-in autopilot's engagement;
- :mod:`.tree`: the property tree (the state read through cached nodes, the indication published);
- :mod:`.cosim`: the FDM run; :mod:`.lean`: its producers of the loop's blocks of rows;
- :mod:`.attach`: the instrument attached to a user's own FDM, one step a frame;
- :mod:`.console`: JSBSim's C++ console output, captured;
- :mod:`.jsbsim_env`: the ``jsbsim`` import and its stock root.
"""

from __future__ import annotations

from .console import captured_output
from .cosim import NATIVE_SYSTEM, Cosim, CosimResult
from .jsbsim_env import JSBSIM_ROOT, JSBSIM_VERSION
from .run import fly_script, resolve_instrument
from .scenario import (
    DEFAULT_AIRCRAFT,
    PROJECT_AIRCRAFT_DIR,
    PROJECT_SCRIPTS_DIR,
    Scenario,
    check_root,
    check_run_size,
    check_study_size,
    initialization_file_for,
    parse_script,
    read_script_tree,
    resolve_aircraft,
    resolve_script,
    scenario_scripts,
)
from .trim import TrimResult

__all__ = [
    "DEFAULT_AIRCRAFT",
    "JSBSIM_ROOT",
    "JSBSIM_VERSION",
    "NATIVE_SYSTEM",
    "PROJECT_AIRCRAFT_DIR",
    "PROJECT_SCRIPTS_DIR",
    "Cosim",
    "CosimResult",
    "Scenario",
    "TrimResult",
    "captured_output",
    "check_root",
    "check_run_size",
    "check_study_size",
    "fly_script",
    "initialization_file_for",
    "parse_script",
    "read_script_tree",
    "resolve_aircraft",
    "resolve_instrument",
    "resolve_script",
    "scenario_scripts",
]
