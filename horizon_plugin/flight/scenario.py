"""Scenarios and where their files are: the names of script, search and run_size in one place.

See :mod:`.script`, :mod:`.search` and :mod:`.run_size`.
"""

from __future__ import annotations

from .run_size import check_run_size, check_study_size
from .script import (
    SCENARIO_KINDS,
    UNDECLARED,
    Scenario,
    parse_script,
    read_script_tree,
    scenario_scripts,
    script_ap_properties,
    terminates,
)
from .search import (
    DEFAULT_AIRCRAFT,
    PROJECT_AIRCRAFT_DIR,
    PROJECT_SCRIPTS_DIR,
    aircraft_search_path,
    check_root,
    find_aircraft_dir,
    initial_speed_altitude,
    initialization_file,
    initialization_file_for,
    prepared_script,
    resolve_aircraft,
    resolve_script,
)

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
