"""The JSBSim co-simulation run: one FDM, the instrument coupled every step, sinks fed.

JSBSim flies a script; every step the gyro horizon consumes the true heading rate, the specific
force and the attitude, and publishes its indication into the property tree under
``instrumentation/gyro-horizon/`` (so scripts and systems can use it) and into the log.

Which specific force the instrument sees
-----------------------------------------
JSBSim's ``FGFDMExec::Run`` executes Propagate first: one ``run()`` integrates the state from
t_(k-1) to t_k with the accelerations of frame k-1, then runs the systems (FCS, scripts, the
native gyro horizon), the propulsion and the aerodynamics on the new state and sums the total
forces ``forces/f*-total-lbs`` *from the state at t_k*. After ``run()`` the state and the total
forces therefore belong to the same instant, t_k (``accelerations/[uvw]dot`` too; the
``accelerations/N*`` load factors, computed by FGAuxiliary before the forces, still hold
frame k-1's). The instrument consumes that pair: frame k is JSBSim's attitude, rates and heading
rate after k ``run()`` calls together with the specific force at the CG ``f = F_total / m``
(aerodynamic, propulsive and ground forces, no gravity) read at the same moment; frame 0 is the
trimmed state before the first ``run()`` (the trim's last ``run()`` left its forces). The test
``test_specific_force_is_paired_with_the_state_of_its_own_frame`` holds this against JSBSim's own
body-velocity derivative of the frame. Pairing the previous frame's state with these forces
instead misplaces the apparent vertical by ``p * dt`` during the
roll-in.

Which frame the published outputs belong to: the Python instrument steps on frame k right after
the k-th ``run()`` and publishes into ``instrumentation/gyro-horizon/*`` at once, so after
``run()`` the published indication refers to the state JSBSim holds (t_k); JSBSim's scripts and
systems read it during the next ``run()``, i.e. one frame behind the state they see there (as
they see the forces). The native system (``--native``, :mod:`horizon_plugin.export.native`) runs inside
``run()`` before the forces are summed, so it can only use frame k-1's forces: it pairs them with
frame k-1's attitude and, after ``run()``, its outputs refer to t_(k-1). The co-simulation reads
them after the ``run()`` that follows frame k, so the log pairs every frame's truth with the
indication of that same frame in both implementations (``t_s`` is that frame's time).
"""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import HorizonError, RunFailedError, UserInputError
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import HorizonOutput, HorizonParams
from horizon_plugin.loop.runner import BlockSink, Collector, drive, instrument_step, roll_in_missing

from .aircraft_files import NATIVE_SYSTEM, attachments, prepare_aircraft
from .as_jsbsim import (
    LINEARIZATION,
    check_flight_options,
    confine_outputs,
    linearization_file,
    load_as_jsbsim,
    load_script,
)
from .console import captured_output, last_jsbsim_message
from .findings import analyse, manoeuvre_start_s, run_description, stated_roll_in_s
from .jsbsim_env import JSBSIM_ROOT, jsbsim
from .lean import compiled_blocks, step_blocks
from .result import CosimResult
from .scenario import (
    aircraft_search_path,
    check_root,
    initial_speed_altitude,
    initialization_file,
    parse_script,
    prepared_script,
    resolve_aircraft,
    resolve_script,
    script_ap_properties,
)
from .tree import NativeOutputs, StateNodes, create_output_properties
from .trim import SETTLE_S, TrimResult, engage_autopilot, jsbsim_trim, settle, trim_level

__all__ = ["NATIVE_SYSTEM", "Cosim", "CosimResult", "RunLog", "check_flight_options", "confine_outputs"]


class RunLog(BlockSink, Protocol):
    """A sink that also records how the run ended (the application's log writer)."""

    #: where the record is written (``None``: a stream)
    path: Path | None

    @property
    def steps_written(self) -> int:
        """The steps taken so far."""
        ...

    def close(self, status: str = "complete", reason: str | None = None, **extra: Any) -> None:
        """Finish the record.

        Parameters
        ----------
        status
            ``complete``, or ``incomplete`` for a run that failed or was interrupted.
        reason
            Why an incomplete run stopped.
        **extra
            The run's findings (the flight's kind, its settle check, its figures).
        """

    def abort(self) -> None:
        """Drop the record (a run that failed before its first step)."""


class Cosim:
    """One co-simulation: a script, an aircraft, an instrument, the sinks its steps go to.

    Parameters
    ----------
    script
        The scenario script.
    aircraft
        Override the script's aircraft (any JSBSim aircraft, e.g. the package's ``t6texan2``).
    params
        Instrument parameters.
    verbose
        Show JSBSim's console output.
    duration_s
        Stop after this much simulated time (default: the script's end).
    native
        Fly the exported JSBSim ``<system>`` (:mod:`horizon_plugin.export.native`) instead of the Python
        instrument; the log records which.
    root
        A JSBSim root (``aircraft/``, ``engine/``, ``systems/``, ``scripts/``) searched before the
        project's data and JSBSim's stock aircraft.
    roll_in_start_s
        The roll-in's start, s, in place of the script's (or of the one found from the flight).
    speed_kmh, altitude_m
        Fly at this true airspeed (km/h) and altitude (m) in place of the initialization file's.
    max_steps
        Fail the run (its log marked incomplete) if it is still flying after this many steps.
    """

    def __init__(
        self,
        script: str | Path,
        aircraft: str | None = None,
        params: HorizonParams | None = None,
        verbose: bool = False,
        duration_s: float | None = None,
        native: bool = False,
        root: str | Path | None = None,
        roll_in_start_s: float | None = None,
        speed_kmh: float | None = None,
        altitude_m: float | None = None,
        max_steps: int | None = None,
    ) -> None:
        self.root = check_root(root)
        #: the step bound enforced while flying (a script that may end at its terminate event)
        self.max_steps = max_steps
        self.scenario = parse_script(resolve_script(script, self.root))
        check_flight_options(roll_in_start_s, speed_kmh, altitude_m)
        #: the roll-in start the user gave (``--roll-in-start-s``), else ``None``
        self.roll_in_override_s = roll_in_start_s
        self.speed_kmh = speed_kmh
        self.altitude_m = altitude_m
        self.aircraft, self.aircraft_base = resolve_aircraft(aircraft or self.scenario.aircraft, self.root)
        #: the aircraft's own folder, as found (the attachments come from here, not from a copy)
        self.aircraft_source = self.aircraft_base / self.aircraft
        self.init_file = initialization_file(self.scenario, aircraft_search_path(self.root))
        #: the aircraft carries the project's roll-in autopilot (the scenarios' ap/* properties act)
        self.has_autopilot = 'file="horizon_autopilot"' in (
            self.aircraft_source / f"{self.aircraft}.xml"
        ).read_text(errors="replace")
        self.params = params if params is not None else HorizonParams()
        self.verbose = verbose
        self.duration_s = duration_s
        self.native = native
        self._work = tempfile.TemporaryDirectory(prefix="horizon-jsbsim-")
        self.work = Path(self._work.name)
        self.fdm: Any = None
        #: the ``<output>`` files JSBSim writes into the work folder (a script flown as JSBSim flies it)
        self.outputs: list[str] = []
        #: what the run must tell its user (``CosimResult.notes``)
        self.notes: list[str] = []
        linearization = linearization_file(self.scenario.path, self.aircraft)
        if linearization is not None:
            self.notes.append(
                f"the script sets {LINEARIZATION}: JSBSim writes its linearization to {linearization}"
            )
        #: folders of the caller's own where a script's ``<output>`` may write (else the work folder)
        self.output_dirs: list[Path] = []
        self.trim: TrimResult | None = None
        self.autopilot = False
        #: how the instrument's parameters were resolved from the aircraft (``flight.run``), if they were
        self.instrument_origin: dict[str, Any] = {}
        #: when the run's work began (its first load), ``time.perf_counter()`` s
        self.started_s: float | None = None

    def close(self) -> None:
        """Drop the FDM and remove the work folder (also on leaving a ``with`` block)."""
        self.fdm = None
        self._work.cleanup()

    def __enter__(self) -> Cosim:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def attachments(self) -> list[tuple[str, str, bytes]]:
        """The script, its initialization file and the aircraft's files, for the log (``aircraft_files``)."""
        return attachments(self)

    def prepare_aircraft(self) -> None:
        """The aircraft as this run flies it (:func:`.aircraft_files.prepare_aircraft`)."""
        prepare_aircraft(self)

    def speed_altitude_heading(self) -> tuple[float, float, float]:
        """The TAS (m/s), altitude (m) and heading (rad) the run starts at: the initialization
        file's, with ``speed_kmh`` and ``altitude_m`` in their place where given.

        Returns
        -------
        tuple of float
            TAS, m/s, altitude, m, and heading, rad.
        """
        tas, alt, psi = initial_speed_altitude(self.init_file)
        if self.speed_kmh is not None:
            tas = self.speed_kmh / 3.6
        if self.altitude_m is not None:
            alt = self.altitude_m
        return tas, alt, psi

    def load(self) -> None:
        """Create the FDM, load the script (and aircraft), trim, engage the autopilot.

        A script that declares no manoeuvre is loaded as JSBSim's own runner loads it
        (:meth:`load_as_jsbsim`)."""
        if self.started_s is None:
            self.started_s = time.perf_counter()
        if not self.scenario.declared:
            self.load_as_jsbsim()
            return
        self.prepare_aircraft()
        script = prepared_script(self.scenario, self.aircraft, self.aircraft_base, self.work, self.init_file)
        tas, alt, psi = self.speed_altitude_heading()
        with captured_output(not self.verbose) as console:
            fdm = self.new_fdm(console)
            if not self.has_autopilot:
                # another aircraft has no roll-in autopilot: create the ap/* properties the script
                # sets or tests, so that it loads (they act on nothing there)
                pm0 = fdm.get_property_manager()
                for name in script_ap_properties(self.scenario.path):
                    pm0.get_node(name, True)
            load_script(self, fdm, script, console)
            # The trim steps this FDM (each evaluation calls run(), which also runs the script): the
            # project's scenario events are gated on ap/armed, which stays 0 until the trim is done.
            pm = fdm.get_property_manager()
            pm.get_node(P.AP_ARMED.name, True).set_double_value(0.0)
            pm.get_node(P.AP_PLUGIN_TRIM.name, True).set_double_value(1.0)
            pm.get_node(P.NATIVE_CAGE, True)  # the scripts' plain-JSBSim events name it
            if self.native:
                fdm[P.NATIVE_CAGE] = 1.0  # the native gyro is caged (held erect) while trimming
            pm.get_node(P.AP_ENGAGED.name, True).set_double_value(0.0)
            try:
                fdm.run_ic()
                if self.has_autopilot:
                    # the project's aircraft: static trim, then flown level by its autopilot
                    self.trim = trim_level(fdm, tas, alt, psi)
                    self.autopilot = engage_autopilot(fdm, self.trim, self.scenario.mode_case)
                    self.trim = settle(fdm, self.trim, SETTLE_S)
                else:
                    # any other aircraft: JSBSim's own trim where it works, else the static one
                    self.trim = jsbsim_trim(fdm, tas, alt, psi) or trim_level(fdm, tas, alt, psi)
                    fdm[P.AP_ENGAGED.name] = 1.0
            except (UserInputError, RunFailedError):
                raise
            except Exception as exc:
                raise self.jsbsim_error(exc, "trim failed") from None
            fdm.set_sim_time(self.scenario.flown_from_s)
            fdm[P.AP_ARMED.name] = 1.0
            if self.native:
                fdm[P.NATIVE_CAGE] = 0.0  # release the native gyro, erect, at the scenario's start
        self.fdm = fdm

    def load_as_jsbsim(self) -> None:
        """Load the script as JSBSim's own runner does (:func:`.as_jsbsim.load_as_jsbsim`)."""
        load_as_jsbsim(self)

    def load_plain(self) -> None:
        """Load the script as a plain JSBSim user runs it: no trim, the autopilot engaged at the
        initial condition's speed and altitude (the bench's bare-JSBSim variants)."""
        self.prepare_aircraft()
        script = prepared_script(self.scenario, self.aircraft, self.aircraft_base, self.work, self.init_file)
        tas, alt, _psi = initial_speed_altitude(self.init_file)
        with captured_output(not self.verbose) as console:
            fdm = self.new_fdm(console)
            pm = fdm.get_property_manager()
            pm.get_node(P.AP_ARMED.name, True).set_double_value(1.0)
            # the autopilot is engaged below: the scripts' plain-JSBSim settle stays out
            pm.get_node(P.AP_PLUGIN_TRIM.name, True).set_double_value(1.0)
            pm.get_node(P.NATIVE_CAGE, True)
            fdm.load_script(str(script))
            self.outputs = confine_outputs(fdm, self.output_dirs)
            fdm.run_ic()
            fdm[P.MIXTURE_CMD.name] = 1.0
            fdm[P.SET_RUNNING.name] = -1
            engage_autopilot(fdm, TrimResult(tas, alt, 0.0, 0.0, 0.0, 0.85, 0.0, 0.0, 0.0, 0))
        self.fdm = fdm

    def _check_roll_in(self, col: Collector) -> None:
        """Fail a turn whose roll-in never happened (e.g. its autopilot acts on nothing here)."""
        stated = self.stated_roll_in_s()
        if stated is None:
            return
        why = roll_in_missing(np.asarray(col.t_s), np.asarray(col.roll_rad), stated)
        if why is not None:
            hint = (
                " (this aircraft has no horizon_autopilot system, so the script's ap/* commands act on "
                "nothing: fly a scenario that moves the controls itself, e.g. "
                "scripts/turn_entry_25deg_1s_pilot.xml)"
                if not self.has_autopilot
                else ""
            )
            raise RunFailedError(f"{self.scenario.path.name} on aircraft {self.aircraft}: {why}{hint}")

    def _check_bound(self, col: Collector) -> None:
        """Fail a run still flying at the step bound (it flew ``max_steps + 1`` steps of its script)."""
        if self.max_steps is not None and len(col.t_s) > self.max_steps:
            raise RunFailedError(
                f"{self.scenario.path}: still flying after {self.max_steps} steps (t = {col.t_s[-1]:.3f} s), "
                "the limit; pass --max-steps N to allow more"
            )

    def jsbsim_error(self, exc: BaseException, what: str) -> Exception:
        """One line for a JSBSim exception: a missing property is the aircraft's (or script's) fault.

        Parameters
        ----------
        exc
            JSBSim's exception.
        what
            What failed (e.g. ``JSBSim failed at t = 1.000 s``).

        Returns
        -------
        Exception
            A :class:`UserInputError` for a missing property, else a :class:`RunFailedError`.
        """
        msg = " ".join(str(exc).split())
        if "does not exist" in msg or "No property" in msg:
            return UserInputError(
                f"{self.scenario.path} with aircraft {self.aircraft}: JSBSim could not "
                f"{'run' if what.startswith('JSBSim failed at') else 'load'} it: {msg} (the script "
                f"or the aircraft names a property this JSBSim {jsbsim.__version__} does not define)"
            )
        return RunFailedError(f"{self.scenario.path}: {what}: {msg}")

    def new_fdm(self, console: Callable[[], str]) -> Any:
        """A JSBSim FDM on this run's aircraft, engine and systems paths, the output properties created.

        Returns
        -------
        jsbsim.FGFDMExec
            The FDM, nothing loaded yet; a failure becomes a one-line :class:`RunFailedError`,
            with JSBSim's last message from ``console``.
        """
        try:
            fdm = jsbsim.FGFDMExec(str(JSBSIM_ROOT))
            fdm.set_debug_level(1 if self.verbose else 0)
            fdm.set_output_path(str(self.work))
            fdm.set_aircraft_path(str(self.aircraft_base))
            r = self.root
            fdm.set_engine_path(
                str(r / "engine" if r is not None and (r / "engine").is_dir() else JSBSIM_ROOT / "engine")
            )
            fdm.set_systems_path(
                str(r / "systems" if r is not None and (r / "systems").is_dir() else JSBSIM_ROOT / "systems")
            )
            create_output_properties(fdm)
        except Exception as exc:
            raise RunFailedError(f"JSBSim could not start: {last_jsbsim_message(console()) or exc}") from None
        return fdm

    def run_description(self) -> dict[str, Any]:
        """The run description a JSBSim log carries (:func:`.findings.run_description`)."""
        return run_description(self)

    def run(
        self,
        log: RunLog | None = None,
        keep_all: bool = False,
        progress: Callable[[float], None] | None = None,
        lean: bool = True,
        summary_only: bool = False,
    ) -> CosimResult:
        """Fly the script with the instrument coupled every step, its blocks of rows to the sinks.

        Step k pairs JSBSim's state after k ``run()`` calls with the total forces of that same
        ``run()`` (frame 0: the trimmed state before the first ``run()``); see the module docstring
        for the frame order and for which frame the published properties belong to. The log is
        the application's (``horizon_plugin.analysis.runs.fly`` opens one at a path): this layer
        knows no log format, only a sink that is closed with the run's status and findings.

        Parameters
        ----------
        log
            A sink that also finishes the run's record (:class:`RunLog`; none if ``None``).
        keep_all
            Keep every step's row in the result's collector.
        progress
            Called with the simulated time after every block (a simulated second).
        lean
            Fly the compiled row step (:func:`~horizon_plugin.flight.lean.compiled_blocks`) where it
            applies (the compiled instrument without input options); ``False`` steps the
            instrument object (:func:`~horizon_plugin.flight.lean.step_blocks`).
        summary_only
            Keep only the roll-in summary (the compiled step then reads only the instrument's
            inputs): no flight analysis (kind, settle check, whole-flight figures; the speed
            bench's run).

        Returns
        -------
        CosimResult
            The summary, the scenario, the trim, the status and (``keep_all``) the collector.
        """
        wall0 = self.started_s if self.started_s is not None else time.perf_counter()
        status, reason = "complete", None
        try:
            if self.fdm is None:
                self.load()
            fdm = self.fdm
            nodes = StateNodes(fdm)
            dt = float(fdm.get_delta_t())
            col = Collector(keep_all=keep_all)
            run = self.run_description()
            from horizon_plugin.instrument.compiled import CompiledGyroHorizon, make_instrument

            instrument = None if self.native else make_instrument(self.params)
            lean = lean and isinstance(instrument, CompiledGyroHorizon) and not self.params.transforms_inputs
            sinks: list[Any] = [log, col] if log is not None else [col]
            terrain_m = nodes.terrain_elevation_m()
            full = log is not None or keep_all or not summary_only
            with captured_output(not self.verbose):
                try:
                    if lean:
                        # the common case: the compiled step without input options, no per-step objects
                        assert isinstance(instrument, CompiledGyroHorizon)
                        blocks = compiled_blocks(self, nodes, instrument, full=full)
                    elif self.native:
                        native = _NativeStep(self, NativeOutputs(fdm))
                        blocks = step_blocks(self, nodes, native, native)
                    else:
                        step = instrument_step(instrument)  # type: ignore[arg-type]
                        blocks = step_blocks(self, nodes, step)
                    drive(blocks, sinks, progress)
                except HorizonError:
                    raise
                except ValueError as exc:  # the instrument refused a step's inputs: the run failed
                    raise RunFailedError(f"{self.scenario.path}: {exc}") from None
            self._check_roll_in(col)
            self._check_bound(col)
            kind, settle, figures = (None, None, None) if summary_only else analyse(self, col, terrain_m)
        except BaseException as exc:
            status = "incomplete"
            reason = "interrupted" if isinstance(exc, KeyboardInterrupt) else str(exc)
            if log is not None:
                if log.steps_written > 0:
                    log.close("incomplete", reason=reason)
                else:
                    log.abort()
            raise
        start_s = manoeuvre_start_s(self, kind)
        if log is not None:
            found: dict[str, Any] = {}
            if kind is not None:
                found = {"flight": kind.to_dict(), "settle": settle.to_dict() if settle else None}
                found["figures"] = figures.to_dict() if figures else None
                if run["roll_in_start_s"] is None and start_s is not None:
                    found["roll_in_start_s"] = start_s
            log.close("complete", **found)
        summary = col.summary(dt, start_s if start_s is not None else math.nan)
        return CosimResult(
            summary,
            self.scenario,
            self.aircraft,
            self.trim,
            status,
            reason,
            str(log.path) if log is not None else None,
            time.perf_counter() - wall0,
            col if keep_all else None,
            run,
            kind,
            settle,
            figures,
            tuple(self.notes),
        )

    def stated_roll_in_s(self) -> float | None:
        """The roll-in start the user or the script states, s (``None``: none is stated)."""
        return stated_roll_in_s(self)

    def n_steps(self) -> int:
        """The steps this run flies: from the scenario's start to its end or ``duration_s``.

        Returns
        -------
        int
            The number of steps.
        """
        assert self.fdm is not None
        dt = float(self.fdm.get_delta_t())
        start = self.scenario.flown_from_s
        end_s = (
            self.scenario.end_s
            if self.duration_s is None
            else min(self.scenario.end_s, start + self.duration_s)
        )
        n = int(round((end_s - start) / dt))
        return n if self.max_steps is None else min(n, self.max_steps + 1)

    def ground_floor_m(self, nodes: StateNodes) -> float:
        """The terrain elevation the run's ground check uses, m: the terrain below the start, or
        minus infinity (no check) for a script flown as JSBSim flies it, whose flight may well be
        on the ground (a take-off, a landing, a runway test).

        Returns
        -------
        float
            The elevation, m.
        """
        return nodes.terrain_elevation_m() if self.scenario.declared else -math.inf

    def run_frame(self, k: int) -> bool:
        """One JSBSim ``run()``; False once the script has ended (an error becomes one line).

        Returns
        -------
        bool
            Whether the script goes on.
        """
        assert self.fdm is not None
        try:
            return bool(self.fdm.run())
        except Exception as exc:
            dt = float(self.fdm.get_delta_t())
            raise self.jsbsim_error(exc, f"JSBSim failed at t = {k * dt:.3f} s") from None


class _NativeStep:
    """The instrument step of a ``--native`` run: JSBSim's next frame runs the exported system on
    this frame's state and forces, and its outputs are read after it."""

    def __init__(self, cosim: Cosim, outputs: NativeOutputs) -> None:
        self.cosim = cosim
        self.outputs = outputs
        self.alive = True

    def __call__(self, k: int, dt_s: float, s: FdmSample) -> HorizonOutput:
        self.alive = self.cosim.run_frame(k + 1)
        return self.outputs.read()
