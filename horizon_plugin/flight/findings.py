"""What a co-simulation run states and finds: its run description, the roll-in start it counts
from, and its flight's analysis (kind, settle, whole-flight figures; :mod:`~horizon_plugin.loop.manoeuvres`).
"""

from __future__ import annotations

from typing import Any

from horizon_plugin.loop.manoeuvres import (
    FlightFigures,
    FlightKind,
    SettleCheck,
    flight_figures,
    flight_kind,
    settle_check,
)
from horizon_plugin.loop.runner import Collector

from .jsbsim_env import jsbsim

__all__ = ["analyse", "manoeuvre_start_s", "run_description", "stated_roll_in_s"]


def stated_roll_in_s(cosim: Any) -> float | None:
    """The roll-in start the user or the script states, s (``None``: none is stated)."""
    if cosim.roll_in_override_s is not None:
        return cosim.roll_in_override_s
    return cosim.scenario.roll_in_start_s if cosim.scenario.has_roll_in else None


def manoeuvre_start_s(cosim: Any, kind: FlightKind | None) -> float | None:
    """When the run's manoeuvre starts, s: as stated, else the roll-in found from the flight.

    Parameters
    ----------
    cosim
        The run (:class:`~horizon_plugin.flight.cosim.Cosim`).
    kind
        The flight's analysis (``None``: not analysed).

    Returns
    -------
    float or None
        The start, ``None`` for a flight with no manoeuvre to count from.
    """
    stated = stated_roll_in_s(cosim)
    if stated is not None:
        return stated
    if cosim.scenario.declared:
        return cosim.scenario.roll_in_start_s  # an acceleration scenario's start
    return kind.roll_in_start_s if kind is not None else None


def analyse(
    cosim: Any, col: Collector, terrain_m: float
) -> tuple[FlightKind, SettleCheck | None, FlightFigures]:
    """What the flight was, whether it was settled before its manoeuvre, and its largest errors.

    Parameters
    ----------
    cosim
        The run (:class:`~horizon_plugin.flight.cosim.Cosim`).
    col
        The flown steps.
    terrain_m
        The ground's elevation below the start, m.

    Returns
    -------
    tuple
        The :class:`~horizon_plugin.loop.manoeuvres.FlightKind`, the
        :class:`~horizon_plugin.loop.manoeuvres.SettleCheck` (``None`` without a manoeuvre) and the
        :class:`~horizon_plugin.loop.manoeuvres.FlightFigures`.
    """
    c = col.flight_columns(terrain_m)
    sc = cosim.scenario
    kind = flight_kind(
        c,
        sc.kind if sc.declared else None,
        stated_roll_in_s(cosim),
        "option" if cosim.roll_in_override_s is not None else "declared",
    )
    start = manoeuvre_start_s(cosim, kind)
    settle = settle_check(c, start) if start is not None else None
    return kind, settle, flight_figures(c)


def run_description(cosim: Any) -> dict[str, Any]:
    """The run description a JSBSim log carries (``run.json`` and the metadata); after ``cosim.load()``.

    Returns
    -------
    dict
        Source ``"jsbsim"``, the instrument and its implementation, aircraft, script, step (s),
        roll-in start (s), case, trim, the JSBSim version and the frame pairing of the log.
    """
    assert cosim.fdm is not None
    return {
        "source": "jsbsim",
        "instrument_implementation": "native JSBSim system (horizon export-system)"
        if cosim.native
        else "python",
        "aircraft": cosim.aircraft,
        "script": cosim.scenario.path.name,
        "scenario": cosim.scenario.name,
        "dt_s": float(cosim.fdm.get_delta_t()),
        # stated, else an acceleration scenario's start, else None (found from the flight, in the metadata)
        "roll_in_start_s": stated_roll_in_s(cosim)
        if not cosim.scenario.declared
        else manoeuvre_start_s(cosim, None),
        "scenario_kind": cosim.scenario.kind,
        **(
            {"manoeuvre": "found from the flight (the metadata's flight, roll_in_start_s)"}
            if not cosim.scenario.declared and cosim.roll_in_override_s is None
            else {}
        ),
        **({"speed_kmh": cosim.speed_kmh} if cosim.speed_kmh is not None else {}),
        **({"altitude_m": cosim.altitude_m} if cosim.altitude_m is not None else {}),
        **({"jsbsim_outputs": cosim.outputs} if cosim.outputs else {}),
        "instrument": cosim.params.to_dict(),
        **({"instrument_origin": cosim.instrument_origin} if cosim.instrument_origin else {}),
        "case": cosim.scenario.mode_case,
        "description": cosim.scenario.description,
        "trim": cosim.trim.to_dict() if cosim.trim else None,
        "autopilot": cosim.autopilot,
        "jsbsim_version": jsbsim.__version__,
        "specific_force": "CG, (aero + propulsion + ground forces) / mass (forces/f*-total-lbs), paired "
        "with the state they were computed from: both read after the same run() (frame k = JSBSim's "
        "state after k run() calls and that frame's forces; frame 0 = the trimmed state)",
        "published_outputs": "instrumentation/gyro-horizon/*: python, the indication of the state "
        "JSBSim holds after run() (frame k); native, of the frame before it (the system runs inside "
        "run() before the forces are summed); every log message pairs a frame's truth with its own "
        "indication",
    }
