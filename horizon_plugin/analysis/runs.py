"""The runs as the application composes them: a producer, the instrument and the sinks, the log among them.

The producers (the JSBSim co-simulation, a user's attached FDM, the ramp) know no log format:
they hand their steps to sinks. Here each is given its MCAP log where the caller names a path:
:func:`run_script` and :func:`attach` (the public API), :func:`fly` (a :class:`~horizon_plugin.flight.Cosim`
of the caller's) and :func:`log_ramp`.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from horizon_plugin.instrument.params import HorizonParams
from horizon_plugin.log import LogWriter
from horizon_plugin.loop.runner import RollInSummary

__all__ = ["attach", "fly", "log_ramp", "run_script"]


def _log_of(log_path: str | Path) -> Callable[[Any], LogWriter]:
    """Opens a loaded co-simulation's log at ``log_path`` (its run description and attachments)."""
    return lambda c: LogWriter(log_path, c.run_description(), c.attachments())


def run_script(
    script: str | Path,
    log_path: str | Path | None = None,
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
) -> Any:
    """Load, trim and fly one script with the instrument coupled; log it if ``log_path`` is given.

    Parameters
    ----------
    script, aircraft, params, verbose, duration_s, native, root
        As :class:`~horizon_plugin.flight.Cosim`'s: the script, an aircraft to fly it instead,
        instrument parameters, JSBSim's console shown, the simulated time to stop after (s), the
        exported JSBSim system (``horizon export-system``) flown instead of the Python instrument
        (its outputs logged in the same format), and a user's JSBSim root.
    log_path
        Write the run's MCAP log here (none if ``None``).
    keep_all
        Keep every step in the result's collector.
    location_name, latitude_from_flight
        As :func:`~horizon_plugin.flight.resolve_instrument`'s: place the instrument at a named
        location of the aircraft's file, and take the inertial option's latitude from the initial
        condition; the log's run description records how (``instrument_origin``).
    roll_in_start_s, speed_kmh, altitude_m
        As :class:`~horizon_plugin.flight.Cosim`'s: the roll-in's start in place of the script's
        (or the flight's), and the initial condition's true airspeed (km/h) and altitude (m).
    max_steps
        As :class:`~horizon_plugin.flight.Cosim`'s: fail a run still flying after this many steps.

    Returns
    -------
    CosimResult
        The summary, the scenario, the trim and the status.
    """
    from horizon_plugin.flight import fly_script

    return fly_script(
        script,
        _log_of(log_path) if log_path is not None else None,
        aircraft,
        params,
        verbose,
        keep_all,
        duration_s,
        native,
        root,
        location_name,
        latitude_from_flight,
        roll_in_start_s,
        speed_kmh,
        altitude_m,
        max_steps,
    )


def fly(cosim: Any, log_path: str | Path | None = None, **run: Any) -> Any:
    """Fly a :class:`~horizon_plugin.flight.Cosim` of the caller's, logging it if ``log_path`` is given.

    Parameters
    ----------
    cosim
        The run (loaded here if it is not yet).
    log_path
        Write the run's MCAP log here (none if ``None``).
    **run
        :meth:`Cosim.run <horizon_plugin.flight.Cosim.run>`'s other arguments.

    Returns
    -------
    CosimResult
        The run's result.
    """
    log = None
    if log_path is not None:
        if cosim.fdm is None:
            cosim.load()
        log = _log_of(log_path)(cosim)
    return cosim.run(log, **run)


def attach(fdm: Any, params: HorizonParams | None = None, log: str | Path | None = None) -> Any:
    """Attach the gyro horizon to a loaded JSBSim FDM.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        The user's FDM, its aircraft loaded (``load_script`` or ``load_model``) and, usually,
        ``run_ic()`` called.
    params
        The instrument's parameters; the paper's defaults if omitted.
    log
        Write an MCAP log of every step here (``None``: no log). The file appears when the
        attachment is closed; an exception inside a ``with`` block closes it ``incomplete``.

    Returns
    -------
    AttachedHorizon
        Call its :meth:`~horizon_plugin.flight.attach.AttachedHorizon.step` once after every
        ``fdm.run()``.

    Raises
    ------
    UserInputError
        If ``fdm`` is not an ``FGFDMExec``, has no aircraft loaded, or already carries the
        exported gyro-horizon system (which publishes the same properties), or the log cannot
        be written there.

    Examples
    --------
    >>> with attach(fdm, log="flight.mcap") as h:  # doctest: +SKIP
    ...     while fdm.run():
    ...         out = h.step()
    """
    from horizon_plugin.flight.attach import AttachedHorizon

    opener = (lambda run: LogWriter(log, run)) if log is not None else None
    return AttachedHorizon(fdm, params, opener)


def log_ramp(
    spec: Any,
    params: HorizonParams | None = None,
    log_path: str | Path | None = None,
    progress: Callable[[float], None] | None = None,
    extra: dict[str, object] | None = None,
) -> RollInSummary:
    """Fly the paper's ramp through the instrument, logging every step to ``log_path`` (if given).

    Parameters
    ----------
    spec
        The ramp (:class:`~horizon_plugin.paper.ramp.RampSpec`).
    params
        Instrument parameters (default: the paper's).
    log_path
        Write the MCAP log here (none if ``None``).
    progress
        Called with the simulated time after every block.
    extra
        Fields added to the log's run description (e.g. how a matched ramp's c was chosen).

    Returns
    -------
    RollInSummary
        Bank and tilt one second after the roll-in start, and the largest tilt.
    """
    from horizon_plugin.paper.ramp import run_description, run_ramp

    params = params if params is not None else HorizonParams()
    if log_path is None:
        return run_ramp(spec, params, (), progress)
    with LogWriter(log_path, {**run_description(spec, params), **(extra or {})}) as log:
        return run_ramp(spec, params, [log], progress)
