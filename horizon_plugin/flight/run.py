"""One scenario flown as the command line asks: the instrument resolved from the aircraft, then the run.

:func:`resolve_instrument` fills in what only the flown aircraft knows (a named location of its
file, from the loaded CG; the initial latitude); :func:`fly_script` resolves and flies, handing
its steps to the log the caller opens (``horizon_plugin.run_script`` opens one at a path).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from horizon_plugin.core import properties as P
from horizon_plugin.instrument.params import HorizonParams

from .cosim import Cosim, CosimResult, RunLog
from .locations import body_position, named_location

__all__ = ["fly_script", "resolve_instrument"]


def resolve_instrument(
    params: HorizonParams,
    script: str | Path,
    aircraft: str | None = None,
    root: str | Path | None = None,
    location_name: str | None = None,
    latitude_from_flight: bool = False,
) -> tuple[HorizonParams, dict[str, object]]:
    """The instrument's parameters with what only the flown aircraft knows filled in.

    The scenario is loaded as plain JSBSim runs it (no trim, nothing flown) to read the loaded CG
    and the initial latitude.

    Parameters
    ----------
    params
        The parameters asked for.
    script, aircraft, root
        The scenario, an aircraft to fly it instead, a user's JSBSim root (as :class:`Cosim`'s).
    location_name
        Place the instrument at this named location of the aircraft's file.
    latitude_from_flight
        Set ``latitude_rad`` to the initial condition's geodetic latitude.

    Returns
    -------
    params, provenance
        The parameters, and how they were resolved (for the run description).
    """
    if location_name is None and not latitude_from_flight:
        return params, {}
    how: dict[str, object] = {}
    with Cosim(script, aircraft, params, root=root) as c:
        c.load_plain()
        fdm = c.fdm
        if location_name is not None:
            xml = c.aircraft_source / f"{c.aircraft}.xml"
            loc = named_location(xml, location_name)
            cg = (P.si(fdm, P.CG["x"]), P.si(fdm, P.CG["y"]), P.si(fdm, P.CG["z"]))
            pos = body_position(loc, cg)
            params = replace(params, position_m=pos)
            how["position"] = {
                "location": location_name,
                "aircraft_file": xml.name,
                "location_structural_m": list(loc),
                "cg_structural_m": list(cg),
                "position_m": list(pos),
            }
        if latitude_from_flight:
            lat = P.si(fdm, P.LATITUDE)
            params = replace(params, latitude_rad=lat)
            how["latitude"] = {"from": "initial condition", "latitude_rad": lat}
    return params, how


def fly_script(
    script: str | Path,
    open_log: Callable[[Cosim], RunLog] | None = None,
    aircraft: str | None = None,
    params: HorizonParams | None = None,
    verbose: bool = False,
    keep_all: bool = False,
    duration_s: float | None = None,
    native: bool = False,
    root: str | Path | None = None,
    location_name: str | None = None,
    latitude_from_flight: bool = False,
    roll_in_start_s: float | None = None,
    speed_kmh: float | None = None,
    altitude_m: float | None = None,
    max_steps: int | None = None,
) -> CosimResult:
    """Load, trim and fly one script with the instrument coupled; log it if ``open_log`` is given.

    Parameters
    ----------
    script, aircraft, params, verbose, duration_s, native, root
        As :class:`Cosim`'s: the script, an aircraft to fly it instead, instrument parameters,
        JSBSim's console shown, the simulated time to stop after (s), the exported JSBSim system
        (``horizon export-system``) flown instead of the Python instrument (its outputs logged in
        the same format), and a user's JSBSim root.
    open_log
        Opens the run's log on the loaded run (its description and attachments); ``None``: no log.
    keep_all
        As :meth:`Cosim.run`'s: whether to keep every step.
    location_name, latitude_from_flight
        As :func:`resolve_instrument`'s: place the instrument at a named location of the
        aircraft's file, and take the inertial option's latitude from the initial condition; the
        log's run description records how (``instrument_origin``).
    roll_in_start_s, speed_kmh, altitude_m
        As :class:`Cosim`'s: the roll-in's start in place of the script's (or the flight's), and
        the initial condition's true airspeed (km/h) and altitude (m).
    max_steps
        As :class:`Cosim`'s: fail a run still flying after this many steps.

    Returns
    -------
    CosimResult
        The summary, the scenario, the trim and the status.
    """
    params, origin = resolve_instrument(
        params if params is not None else HorizonParams(),
        script,
        aircraft,
        root,
        location_name,
        latitude_from_flight,
    )
    with Cosim(
        script,
        aircraft,
        params,
        verbose,
        duration_s,
        native,
        root,
        roll_in_start_s,
        speed_kmh,
        altitude_m,
        max_steps,
    ) as c:
        c.instrument_origin = origin
        log = None
        if open_log is not None:
            c.load()
            log = open_log(c)
        return c.run(log, keep_all=keep_all)
