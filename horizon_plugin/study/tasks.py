"""One scenario of the study, in a worker process: fly it and analyse it by its kind.

A turn is compared with its matched linear ramps, replayed for the sensitivity and the options
tables, and (a full turn) against the texts' pattern. An acceleration has its fore-aft error
analysed. The kind is the flight's own (declared by the script, else found from the flight:
:mod:`horizon_plugin.loop.manoeuvres`); a flight of another kind (a cruise, a flight on the ground)
keeps its whole-flight figures. A flight on the instrument is flown again on the true attitude
(:mod:`horizon_plugin.analysis.closed_loop`); one whose pump fails, with the rotor option and again with
the pump working (:mod:`horizon_plugin.analysis.vacuum_failure`). Every branch returns plain, picklable
results, or the failure.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.analysis.acceleration import acceleration_analysis
from horizon_plugin.analysis.closed_loop import closed_loop_rows, flies_on_instrument, twin_script
from horizon_plugin.analysis.compare import compare_series
from horizon_plugin.analysis.effects import option_effects_of
from horizon_plugin.analysis.sensitivity import sensitivity_of
from horizon_plugin.analysis.series import Series, series_from_steps
from horizon_plugin.analysis.textbook import textbook_pattern
from horizon_plugin.analysis.vacuum_failure import failure_rows, failure_time_s, twin_without_failure
from horizon_plugin.core.errors import HorizonError, UserInputError
from horizon_plugin.figures import plots
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.loop.manoeuvres import SPEED_CHANGES
from horizon_plugin.report.study_files import (
    ANIMATED,
    FACE_INSTANTS,
    LONG_TURN_SCENARIO,
    animate_flight,
    faces_of,
    long_turn_or_none,
)

__all__ = [
    "FOLLOW_UPS",
    "OPTIONS_BANK_DEG",
    "SCENARIO_SETS",
    "flight_record",
    "fly_series",
    "follow_up_task",
    "follow_ups_of",
    "scenario_set",
    "scenario_task",
    "select_scenarios",
]

#: The study's scenario sets. ``paper``: the founding paper's question, the open-loop turns. The
#: matched ramps and the sensitivity, options and textbook tables are made from these; this is the
#: main job's default. ``beyond``: the accelerations, the flights on the instrument and the pump
#: failure. ``all``: both.
SCENARIO_SETS = ("paper", "beyond", "all")

#: The steady bank of the flights the options' table replays, deg (the issue's 25 deg scenarios).
OPTIONS_BANK_DEG = 25.0
#: The report's pieces drawn from one flight after its scenario task, each a task of its own (the
#: study's pool runs them beside the flights still flying): the animation of
#: :data:`~horizon_plugin.report.study_files.ANIMATED`, the faces of
#: :data:`~horizon_plugin.report.study_files.FACE_INSTANTS`' flights, and the limit-cycle page's long ramp
#: of :data:`~horizon_plugin.report.study_files.LONG_TURN_SCENARIO`.
FOLLOW_UPS = ("animation", "faces", "long_turn")


def scenario_set(script: Path) -> str:
    """``"paper"`` for an open-loop turn (a roll-in, flown on the true attitude), else ``"beyond"``.

    Parameters
    ----------
    script
        A scenario script.
    """
    from horizon_plugin.flight import parse_script

    turn = parse_script(script).has_roll_in and not flies_on_instrument(script.read_text())
    return "paper" if turn else "beyond"


def select_scenarios(scripts: list[Path], which: str) -> list[Path]:
    """The scripts of one of :data:`SCENARIO_SETS`.

    Parameters
    ----------
    scripts
        The candidates.
    which
        ``"paper"``, ``"beyond"`` or ``"all"``.

    Returns
    -------
    list of Path
        Those of the set, in order.
    """
    if which not in SCENARIO_SETS:
        raise UserInputError(f"--set {which!r}: expected one of {', '.join(SCENARIO_SETS)}")
    return list(scripts) if which == "all" else [s for s in scripts if scenario_set(s) == which]


def fly_series(
    script: Path,
    log: Path | None = None,
    aircraft: str | None = None,
    root: Path | None = None,
    params: HorizonParams | None = None,
    native: bool = False,
    initial: tuple[float | None, float | None] = (None, None),
) -> tuple[Any, Series, np.ndarray]:
    """Fly a script keeping every step: the run's result, its series and its heights.

    Parameters
    ----------
    script
        The scenario.
    log
        Write the flight's log here (none if ``None``).
    aircraft, root
        An aircraft to fly instead, and a user's JSBSim root.
    params
        Instrument parameters (the paper's if ``None``).
    native
        Fly the exported JSBSim system instead of the Python instrument.
    initial
        The initial true airspeed (km/h) and altitude (m) in place of the initialization file's.

    Returns
    -------
    (CosimResult, Series, numpy.ndarray)
        The result, the flight as a series, and its height at every step, m.
    """
    from horizon_plugin.analysis.runs import run_script

    res = run_script(
        script,
        log,
        aircraft=aircraft,
        params=params,
        root=root,
        keep_all=True,
        native=native,
        speed_kmh=initial[0],
        altitude_m=initial[1],
    )
    col = res.collector
    assert col is not None
    flown = series_from_steps(
        script.stem, "jsbsim", col.fdm, col.out, res.summary.roll_in_start_s, res.summary.dt_s, res.run
    )
    return res, flown, np.fromiter((f.altitude_m for f in col.fdm), float, len(col.fdm))


def _on_instrument(
    script: Path,
    text: str,
    log: Path,
    aircraft: str | None,
    root: Path | None,
    initial: tuple[float | None, float | None] = (None, None),
) -> dict[str, Any]:
    """A flight on the indicated attitude and its twin: the closed loop, or a pump failure in it."""
    with tempfile.TemporaryDirectory(prefix="horizon-twin-") as tmp:
        if "systems/vacuum/serviceable" in text:
            rotor = HorizonParams(rotor_model=True)
            fail_s = failure_time_s(text)
            r, failed, alt_f = fly_series(script, log, aircraft, root, rotor, initial=initial)
            _r, works, alt_w = fly_series(
                twin_without_failure(script, Path(tmp)), None, aircraft, root, rotor, initial=initial
            )
            rows = failure_rows(failed, alt_f, works, alt_w, fail_s)
            return {"name": script.stem, "vacuum_failure": rows, "flight": flight_record(script.stem, r)}
        r, on, alt_on = fly_series(script, log, aircraft, root, initial=initial)
        _r, tw, alt_tw = fly_series(twin_script(script, Path(tmp)), None, aircraft, root, initial=initial)
        rows_cl = closed_loop_rows(on, alt_on, tw, alt_tw)
        return {"name": script.stem, "closed_loop": rows_cl, "flight": flight_record(script.stem, r)}


def scenario_task(
    script: Path,
    out_dir: Path,
    aircraft: str | None,
    root: Path | None = None,
    initial: tuple[float | None, float | None] = (None, None),
) -> dict[str, Any]:
    """One scenario, analysed by its kind (the module's docstring); runs in a worker process.

    Parameters
    ----------
    script
        The scenario.
    out_dir
        The study's folder (its flight's log goes to ``logs/``, figures beside).
    aircraft, root
        An aircraft to fly instead, and a user's JSBSim root.
    initial
        The initial true airspeed (km/h) and altitude (m) in place of the initialization file's.

    Returns
    -------
    dict
        ``name`` and the results of its kind (``pair``, ``figures``, ``sensitivity``, ``options``,
        ``textbook``; ``acceleration``; ``closed_loop``; ``vacuum_failure``), or ``failure``. A
        turn's animation, faces and long ramp are drawn after it (:func:`follow_up_task`).
    """
    log = out_dir / "logs" / f"{script.stem}.mcap"
    try:
        text = script.read_text()
        if flies_on_instrument(text):
            return _on_instrument(script, text, log, aircraft, root, initial)
        res, flown, alt = fly_series(script, log, aircraft, root, initial=initial)
    except HorizonError as exc:
        return {"name": script.stem, "failure": str(exc)}
    except Exception as exc:  # a bug must not lose the other scenarios; it is reported
        return {"name": script.stem, "failure": f"{type(exc).__name__}: {exc}"}
    about = flight_record(script.stem, res)
    try:
        # the flight is in memory: analysed there, its log is for the reader (and Foxglove)
        col = res.collector
        kind = res.flight.kind if res.flight is not None else "turn entry"
        if kind in SPEED_CHANGES:
            acc = acceleration_analysis(flown, alt)
            fig = plots.acceleration_figure(acc, out_dir / f"{script.stem}_pitch.png")
            return {"name": script.stem, "acceleration": acc, "figures": [str(fig)], "flight": about}
        if kind != "turn entry":  # a flight of no manoeuvre the study compares: its whole-flight figures
            return {"name": script.stem, "flight": about, "figures": []}
        cmp = compare_series([flown], sources=[str(log)])
        pair = cmp.pairs[0]
        figs = plots.scenario_figures(pair, out_dir)
        sens = sensitivity_of(flown, col.fdm)
        st = pair.steady
        opts = (
            option_effects_of(flown, col.fdm)
            if st is not None and abs(abs(st.bank_deg) - OPTIONS_BANK_DEG) < 1.0
            else []
        )
        # a full turn rolled out: the texts' pattern beside the model's
        full = (
            st is not None
            and st.rollout_t_s is not None
            and abs(np.degrees(flown.heading_change_rad[-1])) >= 270.0
        )
        book = textbook_pattern(flown, col.fdm) if full else []
    except HorizonError as exc:
        return {"name": script.stem, "failure": f"analysis failed: {exc}"}
    except Exception as exc:  # a bug in one scenario's analysis must not lose the others
        return {"name": script.stem, "failure": f"analysis failed: {type(exc).__name__}: {exc}"}
    return {
        "name": script.stem,
        "pair": pair,
        "figures": figs,
        "sensitivity": sens,
        "options": opts,
        "textbook": book,
        "flight": about,
    }


def flight_record(name: str, res: Any) -> dict[str, Any]:
    """What a scenario's flight was, as the study's pages and ``study.json`` state it: the aircraft,
    its speed and altitude at the start, the kind (with its sentence), the settle check and the
    whole-flight figures (plain, picklable values).

    Parameters
    ----------
    name
        The scenario's name.
    res
        Its :class:`~horizon_plugin.flight.CosimResult` (the flight analysed).
    """
    t = res.trim
    kind = res.flight
    return {
        "name": name,
        "aircraft": res.aircraft,
        "tas_kmh": t.tas_m_s * 3.6 if t is not None else (kind.numbers["tas_start_kmh"] if kind else None),
        "altitude_m": t.altitude_m if t is not None else (kind.numbers["altitude_start_m"] if kind else None),
        "kind": kind.kind if kind else None,
        "source": kind.source if kind else None,
        "sentence": kind.sentence() if kind else None,
        "settle": res.settle.to_dict() if res.settle else None,
        "figures": res.figures.to_dict() if res.figures else None,
        "warnings": list(res.settle.warnings) if res.settle else [],
        "notes": list(res.notes),
    }


def follow_ups_of(result: dict[str, Any]) -> list[str]:
    """The :data:`FOLLOW_UPS` a scenario task's result calls for.

    Parameters
    ----------
    result
        What :func:`scenario_task` returned.

    Returns
    -------
    list of str
        The kinds, biggest first (none for a failure or a scenario that is not a compared turn).
    """
    pair = result.get("pair")
    if pair is None:
        return []
    name = pair.real.name
    kinds = ["animation"] if name == ANIMATED else []
    st = pair.steady
    if name == LONG_TURN_SCENARIO and st is not None and st.rollout_t_s is None:
        kinds.append("long_turn")  # long_turn_of's first candidate
    if name in FACE_INSTANTS:
        kinds.append("faces")
    return kinds


def follow_up_task(kind: str, flown: Series, out_dir: Path) -> Any:
    """One of :data:`FOLLOW_UPS` for a flight its scenario task compared; runs in a worker process.

    Parameters
    ----------
    kind
        ``"animation"``, ``"faces"`` or ``"long_turn"``.
    flown
        The flight (its pair's ``real``).
    out_dir
        The study's folder (the faces and the animation go to ``faces/``).

    Returns
    -------
    tuple, list of FaceShot, LongTurn or None
        :func:`~horizon_plugin.report.study_files.animate_flight`'s file and caption, the faces of
        :func:`~horizon_plugin.report.study_files.faces_of`, or the long ramp (``None``: it has none).
    """
    log = out_dir / "logs" / f"{flown.name}.mcap"
    if kind == "animation":
        return animate_flight(flown, log, out_dir)
    if kind == "faces":
        return faces_of(flown, log, out_dir, FACE_INSTANTS[flown.name])
    if kind == "long_turn":
        return long_turn_or_none(flown)
    raise ValueError(f"follow-up {kind!r}: expected one of {', '.join(FOLLOW_UPS)}")
