"""A script flown as JSBSim's own runner flies it, and the checks of the flight options.

Loaded with its initial condition and the trim it asks for, its ``<output>`` files kept inside the
run's folder; the options checked are those that set a flight's speed, altitude and roll-in start.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import UserInputError

from .console import captured_output, last_jsbsim_message
from .jsbsim_env import jsbsim
from .script import read_script_tree
from .search import prepared_script

__all__ = [
    "LINEARIZATION",
    "check_flight_options",
    "confine_outputs",
    "linearization_file",
    "load_as_jsbsim",
    "load_script",
]

#: The property a script sets to have JSBSim linearize the aircraft: JSBSim then writes
#: ``<model>_lin.sce`` into the process's current folder, not into its output path.
LINEARIZATION = "simulation/do_linearization"


def load_script(cosim: Any, fdm: Any, script: Path, console: Any) -> None:
    """Load ``script`` into ``fdm`` for ``cosim``, its ``<output>`` files confined to the run's folder.

    Parameters
    ----------
    cosim
        The run (its scenario and aircraft name the error).
    fdm
        A new FDM (:meth:`~horizon_plugin.flight.cosim.Cosim.new_fdm`).
    script
        The script file JSBSim loads.
    console
        The captured console (JSBSim's last message names what failed).
    """
    try:
        ok = fdm.load_script(str(script))
    except Exception as exc:  # JSBSim raises plain RuntimeError/BaseException types
        msg = last_jsbsim_message(console()) or str(exc)
        raise UserInputError(
            f"{cosim.scenario.path} with aircraft {cosim.aircraft}: JSBSim could not load it: {msg}"
        ) from None
    if not ok:
        msg = last_jsbsim_message(console())
        raise UserInputError(
            f"{cosim.scenario.path} with aircraft {cosim.aircraft}: JSBSim could not load it"
            + (f": {msg}" if msg else "")
        )
    cosim.outputs = confine_outputs(fdm, cosim.output_dirs)


def trims_in_flight(script: Path) -> bool:
    """Whether a script trims in one of its events (``simulation/do_simple_trim``)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(script).getroot()
    return any(el.get("name", "") == "simulation/do_simple_trim" for el in root.iter("set"))


def load_as_jsbsim(cosim: Any) -> None:
    """Load ``cosim``'s script as JSBSim's own runner does: the script, its initial condition, the trim
    its initialization file asks for, and nothing of the project's (no trim of its own, no
    autopilot); the script's and the aircraft's ``<output>`` files go into the run's work folder.
    The script is loaded from where it is (the files it names are found beside it) unless
    another aircraft, a copy of the aircraft, or an initialization file beside the script
    makes a copy naming them necessary.
    """
    cosim.prepare_aircraft()
    as_is = (
        cosim.aircraft == cosim.scenario.aircraft
        and cosim.aircraft_base == cosim.aircraft_source.parent
        and cosim.init_file.parent == cosim.aircraft_source
    )
    script = (
        cosim.scenario.path
        if as_is
        else prepared_script(cosim.scenario, cosim.aircraft, cosim.aircraft_base, cosim.work, cosim.init_file)
    )
    with captured_output(not cosim.verbose) as console:
        fdm = cosim.new_fdm(console)
        load_script(cosim, fdm, script, console)
        if cosim.native and trims_in_flight(cosim.scenario.path):
            cosim.notes.append(
                "--native: the script trims in one of its events, and JSBSim runs the exported system "
                "inside the trim's iterations too: its indication after the trim carries them (the "
                "Python instrument steps on flown frames only)"
            )
        if cosim.speed_kmh is not None:
            P.set_si(fdm, P.IC_VT, cosim.speed_kmh / 3.6)
        if cosim.altitude_m is not None:
            P.set_si(fdm, P.IC_H, cosim.altitude_m)
        try:
            fdm.run_ic()
            requested = fdm.get_ic().trim_requested()
            if requested != jsbsim.TrimMode.NONE:
                jsbsim.FGTrim(fdm, requested).do_trim()
        except Exception as exc:
            raise cosim.jsbsim_error(exc, "initialization failed") from None
    cosim.fdm = fdm


#: The fastest true airspeed ``--speed-kmh`` accepts, km/h (the flyable envelope of JSBSim's aircraft).
MAX_SPEED_KMH = 4000.0
#: The altitude band ``--altitude-m`` accepts, m (the Dead Sea to the stratosphere).
ALTITUDE_RANGE_M = (-500.0, 30000.0)


def check_flight_options(
    roll_in_start_s: float | None, speed_kmh: float | None, altitude_m: float | None
) -> None:
    """Refuse a roll-in start, speed or altitude that no flight can have (one line naming the option).

    Parameters
    ----------
    roll_in_start_s, speed_kmh, altitude_m
        ``--roll-in-start-s``, ``--speed-kmh``, ``--altitude-m``, or ``None``.
    """
    if roll_in_start_s is not None and not math.isfinite(roll_in_start_s):
        raise UserInputError(f"--roll-in-start-s {roll_in_start_s}: expected a finite time in seconds")
    if speed_kmh is not None and not (math.isfinite(speed_kmh) and 0.0 < speed_kmh <= MAX_SPEED_KMH):
        raise UserInputError(
            f"--speed-kmh {speed_kmh}: expected a true airspeed in (0, {MAX_SPEED_KMH:g}] km/h"
        )
    lo, hi = ALTITUDE_RANGE_M
    if altitude_m is not None and not (math.isfinite(altitude_m) and lo <= altitude_m <= hi):
        raise UserInputError(f"--altitude-m {altitude_m}: expected an altitude in [{lo:g}, {hi:g}] m")


def confine_outputs(fdm: Any, also: Sequence[Path] = ()) -> list[str]:
    """Keep every ``<output>`` file of the loaded script and aircraft inside JSBSim's output path.

    JSBSim writes an output's file relative to its output path (the run's work folder), but a name
    with a folder in it (``../x.csv``) or an absolute one leaves it: each such name is replaced by
    its last component, so a user's script cannot overwrite a file outside the run.

    Parameters
    ----------
    fdm
        The FDM, its script loaded.
    also
        Folders of the caller's own where an output may stay (the speed bench's CSV).

    Returns
    -------
    list of str
        The outputs' file names, as JSBSim writes them now.
    """
    allowed = {Path(fdm.get_output_path()).resolve(), *(Path(d).resolve() for d in also)}
    names = []
    for n in range(256):  # JSBSim has no count of its outputs: an index past the last gives ""
        try:
            name = fdm.get_output_filename(n)  # the output path joined with the file's name
        except Exception:
            break
        if not name:
            break
        path = Path(name)
        if path.resolve().parent not in allowed and not fdm.set_output_filename(n, path.name or f"output{n}"):
            raise UserInputError(f"output {name!r}: could not be kept inside the run's folder")
        names.append(Path(fdm.get_output_filename(n)).name)
    return names


def linearization_file(script: Path, aircraft: str) -> Path | None:
    """Where JSBSim writes the linearization a script asks for, refused if a file is already there.

    Parameters
    ----------
    script
        The scenario script.
    aircraft
        The model JSBSim loads (the file is named after it).

    Returns
    -------
    Path or None
        ``<current folder>/<aircraft>_lin.sce``, or ``None`` for a script that does not linearize.
    """
    sets = (e.get("name", "").strip() for e in read_script_tree(script).iter("set"))
    if LINEARIZATION not in sets:
        return None
    path = Path.cwd() / f"{aircraft}_lin.sce"
    if path.exists() or path.is_symlink():
        raise UserInputError(
            f"{script}: sets {LINEARIZATION}, so JSBSim would write its linearization over {path}; "
            "move that file away or run from another folder"
        )
    return path
