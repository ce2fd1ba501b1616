"""The gyro horizon as an FMI 2.0 co-simulation slave (pythonfmu): the class an exported FMU runs.

``horizon export-fmu`` (:mod:`horizon_plugin.export.fmu`) packs a one-line entry module that imports
:class:`GyroHorizonSlave` from here, so the FMU runs this package's instrument, not a copy of it:
the reference :class:`~horizon_plugin.instrument.gyro.GyroHorizon` (pure Python; the compiled kernel
the runs use matches it to 1e-12 rad, bit for bit in practice). Stepped one at a time through
FMI it is the faster of the two here, and it imports nothing beyond the standard library, so
the FMU needs no numpy or numba. The parameters' start values come from
``resources/horizon_params.json`` inside the FMU (the export's instrument options).

Timing: every ``fmi2DoStep(t, h)`` is one instrument step of ``h`` whose inputs run linearly from
the values of the previous step (or of the initialization) to the values set now, the
instrument's own step (RK4 over linearly interpolated inputs). The values set before the step are
taken as the aircraft's state at its end, ``t + h``, as this project couples the instrument to
JSBSim (the state after ``run()``): a master that sets them so (after the aircraft's FMU, or a log
fed one sample ahead) gets the Python instrument's indication exactly; one that sets the values
of ``t`` (the plain FMI reading, e.g. ``fmpy.simulate_fmu`` with an input table) gets it one
communication step late. ``fmi2ExitInitializationMode`` evaluates the indication on the initial
inputs (the gyro erect), like the first step of a run.

Errors: every call is checked against FMI 2.0's co-simulation state machine (instantiated,
initialization mode, step mode, terminated) and the variables' causality and variability (outputs
are never set; the parameters are all fixed: set before ``fmi2ExitInitializationMode`` only). A
Python exception is never let out: pythonfmu 0.7.0 turns one into ``fmi2Fatal`` and then releases
the instance's Python objects a second time when it is freed, which corrupts the master's process.
Nor can its library return ``fmi2Error``: a step refused is ``fmi2Discard``, any other call
``fmi2OK``. So a refusal is an ``fmi2Error`` log message with its reason, and:

* a step that is refused for its own arguments or inputs (a time or input that is not finite, a
  step that does not start where the last one ended, one not > 0 or longer than
  :data:`MAX_EPS_STEP` over the erection constant, one past the stop time) returns ``fmi2Discard``
  and leaves the state at the last good step: the master can retry it;
* any other illegal call (a call out of its state, a variable set against its causality, an
  unknown value reference, a start time that is not finite, parameters the instrument rejects at
  ``fmi2ExitInitializationMode``) is not carried out and puts the instance in FMI's error state:
  every later step is refused (``fmi2Discard``) naming the first error, until ``fmi2Reset``.

Importing this module needs pythonfmu: installed (``pip install 'horizon_plugin[fmu]'``) to
build, or the copy each pythonfmu FMU carries in its ``resources/``, which the FMU puts first on
``sys.path`` when it runs.
"""

from __future__ import annotations

import math
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import (
    Boolean,
    DefaultExperiment,
    Fmi2Causality,
    Fmi2Initial,
    Fmi2Slave,
    Fmi2Variability,
    Integer,
    Real,
    String,
)
from pythonfmu.enums import Fmi2Status

from horizon_plugin import __version__
from horizon_plugin.instrument.gyro import GyroHorizon, HorizonOutput
from horizon_plugin.instrument.params import HorizonParams
from horizon_plugin.instrument.table import PARAM_OF, PARAMS

from .fmu_interface import G0_M_S2, INPUTS, MODEL_NAME, OUTPUTS, PARAMETERS, PARAMS_FILE, params_from_file
from .fmu_release import release_at_exit
from .fmu_variables import UnitReal, unit_definitions

__all__ = ["MAX_EPS_STEP", "GyroHorizonSlave"]

#: The longest communication step, as a multiple of the erection's time constant ``1 / eps``: RK4's
#: one-step error on the erection's decay ``exp(-eps h)`` is then 9e-8 relative (stable to
#: ``eps h < 2.785``); 1.2 s for the paper's eps of 1/12 s^-1, 144 times the project's 1/120 s step.
MAX_EPS_STEP = 0.1
#: The largest erection constant that sets the bound, 1/s at least the paper's (eps = 0 erects nothing,
#: but the turn's rotation and the inputs' interpolation are no better over a longer step).
_PAPER_EPS_PER_S = 1.0 / 12.0
_BOOLEAN_PARAMETERS = frozenset(p.name for p in PARAMS if p.kind == "bool")
#: The FMU's three parameters of ``position_m``, forward, right, down.
_POSITION = tuple(v.name for v in PARAM_OF["position_m"].fmu)
#: Relative tolerance on communication points (a step must start where the last one ended).
_TIME_TOLERANCE = 1e-9
#: The FMI 2.0 co-simulation states (FMI's error state is ``_failed`` set).
_INSTANTIATED, _INITIALIZATION, _STEP, _TERMINATED = (
    "instantiated",
    "initialization mode",
    "step mode",
    "terminated",
)


def _max_step_s(params: HorizonParams) -> float:
    """The longest communication step, s: :data:`MAX_EPS_STEP` over the largest erection constant.

    With the rotor option, the erection at normal suction is largest just above the rotor's
    minimum speed (``eps / min_rotor_speed_frac``).
    """
    eps_per_s = params.eps_per_s / (params.min_rotor_speed_frac if params.rotor_model else 1.0)
    return MAX_EPS_STEP / max(eps_per_s, _PAPER_EPS_PER_S)


def _no_such(vr: int, var: Any, kind: type) -> str:
    """Why value reference ``vr`` (variable ``var``, or ``None``) is no ``kind``."""
    if var is None:
        return f"no variable has value reference {vr!r}"
    return f"{var.name} (value reference {vr}) is not a {kind.__name__}"


def _setter(call: str, kind: type, base: Any) -> Any:
    """pythonfmu's set method ``base`` for ``call``, carried out only if FMI 2.0 allows it now."""

    def set_values(self: GyroHorizonSlave, vrs: list[int], values: list[Any]) -> None:
        self._set(call, kind, vrs, values, base.__get__(self))

    set_values.__doc__ = f"""``{call}``: inputs before termination, parameters before step mode, no output.

    Parameters
    ----------
    vrs
        The value references.
    values
        Their values.
    """
    return set_values


def _getter(call: str, kind: type, missing: Any, base: Any) -> Any:
    """pythonfmu's get method ``base`` for ``call``, ``missing`` for a refused value reference."""

    def get_values(self: GyroHorizonSlave, vrs: list[int]) -> list[Any]:
        return self._get(call, kind, vrs, missing, base.__get__(self))

    get_values.__doc__ = f"``{call}`` ({missing!r} for each value of a refused call)."
    return get_values


class GyroHorizonSlave(Fmi2Slave):
    """The Sperry air-driven gyro horizon as an FMI 2.0 co-simulation slave.

    Parameters
    ----------
    **kwargs
        What pythonfmu passes: ``instance_name``, ``resources`` (the FMU's unpacked resources
        folder, holding :data:`PARAMS_FILE`), ``visible``, ``logger``.
    """

    author = "horizon_plugin developers"
    license = "MIT"
    version = __version__
    description = (
        "Sperry air-driven gyro horizon (horizon_plugin's instrument). Runs in a Python >= 3.11 "
        "where horizon_plugin is installed; each step's inputs are the state at the step's end."
    )
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=60.0, step_size=1.0 / 120.0)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.modelName = MODEL_NAME
        resources = kwargs.get("resources")
        if resources:
            release_at_exit(resources)
        file = Path(resources) / PARAMS_FILE if resources else None
        params, self._built_by = (
            params_from_file(file) if file is not None and file.is_file() else (HorizonParams(), None)
        )
        self._start_suction_inhg = params.suction_inhg
        values = asdict(params)
        for var in PARAMETERS:
            if var.name in _POSITION:
                value: Any = params.position_m[_POSITION.index(var.name)]
            else:
                value = values[var.name]
            setattr(self, var.name, value)
            if var.name in _BOOLEAN_PARAMETERS:
                self.register_variable(
                    Boolean(
                        var.name,
                        causality=Fmi2Causality.parameter,
                        variability=Fmi2Variability.fixed,
                        initial=Fmi2Initial.exact,
                        description=var.description,
                    )
                )
            else:
                self.register_variable(
                    UnitReal(
                        var.name,
                        var.unit,
                        causality=Fmi2Causality.parameter,
                        variability=Fmi2Variability.fixed,
                        initial=Fmi2Initial.exact,
                        description=var.description,
                    )
                )
        starts = {v.name: 0.0 for v in INPUTS}
        starts["specific_force_z_m_s2"] = -G0_M_S2
        starts["suction_inhg"] = params.suction_inhg
        for var in INPUTS:
            setattr(self, var.name, starts[var.name])
            self.register_variable(
                UnitReal(
                    var.name,
                    var.unit,
                    causality=Fmi2Causality.input,
                    variability=Fmi2Variability.continuous,
                    description=var.description,
                )
            )
        for var in OUTPUTS:
            setattr(self, var.name, 0.0)
            kw = {"causality": Fmi2Causality.output, "description": var.description}
            if var.name == "regime":
                self.regime = 1  # regime I
                self.register_variable(Integer(var.name, variability=Fmi2Variability.discrete, **kw))
            elif var.name == "tumbled":
                self.tumbled = False
                self.register_variable(Boolean(var.name, variability=Fmi2Variability.discrete, **kw))
            else:
                self.register_variable(
                    UnitReal(var.name, var.unit, variability=Fmi2Variability.continuous, **kw)
                )
        self._t_s = 0.0
        self._stop_s: float | None = None
        self._state = _INSTANTIATED
        self._set_up = False
        self._failed: str | None = None  # FMI's error state, and its first error
        self._instrument = GyroHorizon(params)
        self._max_step_s = _max_step_s(params)
        self._publish(self._step(0.0))

    # -- FMI ------------------------------------------------------------
    def to_xml(self, model_options: dict[str, str] | None = None) -> Element:
        """modelDescription.xml: pythonfmu's, with the unit definitions and the initial unknowns.

        Parameters
        ----------
        model_options
            pythonfmu's CoSimulation options.

        Returns
        -------
        Element
            The ``fmiModelDescription`` element.
        """
        root = super().to_xml(model_options or {})
        root.insert(1, unit_definitions())  # after CoSimulation, before LogCategories (the schema's order)
        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs") if structure is not None else None
        if structure is not None and outputs is not None:
            initial = SubElement(structure, "InitialUnknowns")
            for unknown in outputs:
                SubElement(initial, "Unknown", {"index": unknown.get("index", "")})
        return root

    def setup_experiment(
        self, start_time: float, stop_time: float | None = None, tolerance: float | None = None
    ) -> None:
        """Take the start time (the time the first step must start from) and the stop time.

        Parameters
        ----------
        start_time
            The simulation's start, s: finite.
        stop_time
            Its end, s (``None``: none): no step may end after it.
        tolerance
            The master's tolerance (unused).
        """
        if not self._allowed("fmi2SetupExperiment", _INSTANTIATED):
            return
        if not math.isfinite(start_time):
            self._fail(f"fmi2SetupExperiment refused: start time {start_time!r} s, expected a finite time")
        elif stop_time is not None and not (math.isfinite(stop_time) and stop_time >= start_time):
            self._fail(
                f"fmi2SetupExperiment refused: stop time {stop_time!r} s, expected a finite time "
                f">= the start time {start_time!r} s"
            )
        else:
            self._t_s, self._stop_s, self._set_up = float(start_time), stop_time, True

    def enter_initialization_mode(self) -> None:
        """Enter initialization mode (after ``fmi2SetupExperiment``)."""
        if not self._allowed("fmi2EnterInitializationMode", _INSTANTIATED):
            return
        if not self._set_up:
            self._fail("fmi2EnterInitializationMode refused: fmi2SetupExperiment was not called first")
            return
        self._state = _INITIALIZATION

    def exit_initialization_mode(self) -> None:
        """Build the instrument from the parameters as set and evaluate it on the initial inputs.

        A parameter the instrument rejects, or a non-finite initial input, is logged as an error
        and puts the instance in the error state (no exception: see the module's notes).
        """
        if not self._allowed("fmi2ExitInitializationMode", _INITIALIZATION):
            return
        self._state = _STEP
        try:
            bad = self._bad_input()
            if bad is not None:
                raise ValueError(bad)
            params = self._params_as_set()
            self._instrument = GyroHorizon(params)
            self._max_step_s = _max_step_s(params)
            self._publish(self._step(0.0))
        except Exception as exc:  # any: an exception out of here would crash the master (pythonfmu)
            self._fail(f"the initialization failed: {exc}")
            return
        if self._built_by is not None and self._built_by != __version__:
            self.log(
                f"this FMU was exported by horizon_plugin {self._built_by}; it runs horizon_plugin "
                f"{__version__}",
                Fmi2Status.warning,
            )

    def do_step(self, current_time: float, step_size: float) -> bool:
        """One instrument step of ``step_size`` to the inputs set now (the state at the step's end).

        Parameters
        ----------
        current_time
            The step's start, s: where the last step ended.
        step_size
            The communication step, s: > 0 and at most ``MAX_EPS_STEP / eps``.

        Returns
        -------
        bool
            True; False (``fmi2Discard``, with an error message logged) when the step was refused
            (see the module's notes). The state is then left as it was.
        """
        if not self._allowed("fmi2DoStep", _STEP):
            return False
        why = self._bad_step(current_time, step_size) or self._bad_input()
        if why is None:
            try:
                out = self._step(float(step_size))
            except Exception as exc:  # any: an exception out of here would crash the master (pythonfmu)
                why = str(exc)
            else:
                self._publish(out)
                self._t_s = current_time + step_size
                return True
        self.log(f"step at t = {current_time!r} s refused: {why}", Fmi2Status.error)
        return False

    def terminate(self) -> None:
        """End the simulation (from step mode): no call but a get is then carried out."""
        if self._allowed("fmi2Terminate", _STEP):
            self._state = _TERMINATED

    set_real = _setter("fmi2SetReal", Real, Fmi2Slave.set_real)
    set_integer = _setter("fmi2SetInteger", Integer, Fmi2Slave.set_integer)
    set_boolean = _setter("fmi2SetBoolean", Boolean, Fmi2Slave.set_boolean)
    set_string = _setter("fmi2SetString", String, Fmi2Slave.set_string)
    get_real = _getter("fmi2GetReal", Real, math.nan, Fmi2Slave.get_real)
    get_integer = _getter("fmi2GetInteger", Integer, 0, Fmi2Slave.get_integer)
    get_boolean = _getter("fmi2GetBoolean", Boolean, False, Fmi2Slave.get_boolean)
    get_string = _getter("fmi2GetString", String, "", Fmi2Slave.get_string)

    def _get_fmu_state(self) -> dict[str, Any]:
        """``fmi2GetFMUstate``, which pythonfmu's library offers though the FMU declares none: refused."""
        self._fail("fmi2GetFMUstate refused: the FMU cannot save its state (canGetAndSetFMUstate false)")
        return {}

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        """``fmi2SetFMUstate``: refused (pythonfmu would restore the variables but not the gyro)."""
        self._fail("fmi2SetFMUstate refused: the FMU cannot restore a state (canGetAndSetFMUstate false)")

    # -- the rules ------------------------------------------------------
    def _fail(self, message: str) -> None:
        """Log an error and enter FMI's error state (the first error is the one steps name)."""
        self.log(message, Fmi2Status.error)
        if self._failed is None:
            self._failed = message

    def _allowed(self, call: str, state: str) -> bool:
        """Whether ``call`` may run now (in ``state``, no error); if not, say why and fail."""
        if self._failed is not None:
            self.log(
                f"{call} refused: the FMU is in the error state since: {self._failed} "
                "(fmi2Reset or fmi2FreeInstance it)",
                Fmi2Status.error,
            )
            return False
        if self._state != state:
            self._fail(f"{call} refused: called in the {self._state} state, allowed in {state} only")
            return False
        return True

    def _bad_step(self, current_time: float, step_size: float) -> str | None:
        """Why a step from ``current_time`` of ``step_size`` cannot be taken (``None``: it can)."""
        tol_s = _TIME_TOLERANCE * max(1.0, abs(self._t_s))
        if not (math.isfinite(current_time) and math.isfinite(step_size)):
            return f"communication point {current_time!r} s, step {step_size!r} s: expected finite times"
        if not 0.0 < step_size <= self._max_step_s:
            return (
                f"a step of {step_size!r} s: expected > 0 s and at most {self._max_step_s!r} s "
                f"({MAX_EPS_STEP} over the erection constant: the instrument's RK4 step is accurate to it)"
            )
        if abs(current_time - self._t_s) > tol_s:
            return (
                f"a step from t = {current_time!r} s, but the instrument is at t = {self._t_s!r} s "
                "(each step starts where the last one ended; this FMU keeps no saved states)"
            )
        if self._stop_s is not None and current_time + step_size > self._stop_s + tol_s:
            return f"a step to t = {current_time + step_size!r} s, past the stop time {self._stop_s!r} s"
        return None

    def _set(self, call: str, kind: type, vrs: list[int], values: list[Any], apply: Any) -> None:
        """Set the values if every one may be set now, else set none and fail."""
        why = self._bad_set(kind, vrs)
        if why is None:
            try:
                apply(vrs, values)
                return
            except Exception as exc:  # any: an exception out of here would crash the master (pythonfmu)
                why = str(exc)
        self._fail(f"{call} refused: {why}")

    def _bad_set(self, kind: type, vrs: list[int]) -> str | None:
        """Why the variables ``vrs`` of type ``kind`` cannot be set now (``None``: they can)."""
        if self._failed is not None:
            return f"the FMU is in the error state since: {self._failed} (fmi2Reset or fmi2FreeInstance it)"
        if self._state == _TERMINATED:
            return "called in the terminated state"
        for vr in vrs:
            var = self.vars.get(vr)
            if var is None or not isinstance(var, kind):
                return _no_such(vr, var, kind)
            value = f"{var.name} (value reference {vr}) keeps {var.getter()!r}"
            if var.causality == Fmi2Causality.output:
                return f"{value}: an output, set by the FMU only"
            if var.causality == Fmi2Causality.parameter and self._state == _STEP:
                return f"{value}: a fixed parameter, set before fmi2ExitInitializationMode only"
        return None

    def _get(self, call: str, kind: type, vrs: list[int], missing: Any, read: Any) -> list[Any]:
        """The values (``missing`` for each of a refused call, which fails)."""
        bad = [_no_such(vr, self.vars.get(vr), kind) for vr in vrs if not isinstance(self.vars.get(vr), kind)]
        if not bad:
            try:
                return read(vrs)
            except Exception as exc:  # any: an exception out of here would crash the master (pythonfmu)
                bad = [str(exc)]
        self._fail(f"{call} refused: {bad[0]}")
        return [missing] * len(vrs)

    # -- the instrument -------------------------------------------------
    def _params_as_set(self) -> HorizonParams:
        """The instrument's parameters from the FMU's parameters (``ValueError`` if it rejects them)."""
        values: dict[str, Any] = {}
        for f in fields(HorizonParams):
            if f.name == "position_m":
                values[f.name] = tuple(float(getattr(self, n)) for n in _POSITION)
            elif f.name == "suction_inhg":  # the input's start value (the input is always given)
                values[f.name] = self._start_suction_inhg
            elif f.name in _BOOLEAN_PARAMETERS:
                values[f.name] = bool(getattr(self, f.name))
            else:
                values[f.name] = float(getattr(self, f.name))
        return HorizonParams(**values)

    def _bad_input(self) -> str | None:
        """The first input that is not a finite number, as a one-line message (``None``: all good)."""
        for var in INPUTS:
            value = getattr(self, var.name)
            if not math.isfinite(value):
                return f"input {var.name} = {value!r}: expected a finite number"
        return None

    def _step(self, dt_s: float) -> HorizonOutput:
        """The instrument's step on the inputs as set."""
        return self._instrument.step(
            dt_s,
            self.turn_rate_rad_s,
            self.specific_force_x_m_s2,
            self.specific_force_y_m_s2,
            self.specific_force_z_m_s2,
            self.roll_rad,
            self.pitch_rad,
            body_rates_rad_s=(self.p_rad_s, self.q_rad_s, self.r_rad_s),
            heading_rad=self.heading_rad,
            ground_speed_m_s=self.ground_speed_m_s,
            altitude_m=self.altitude_m,
            suction_inhg=self.suction_inhg,
        )

    def _publish(self, out: HorizonOutput) -> None:
        """The outputs from the instrument's."""
        self.indicated_roll_rad = out.indicated_roll_rad
        self.indicated_pitch_rad = out.indicated_pitch_rad
        self.roll_error_rad = out.roll_error_rad
        self.pitch_error_rad = out.pitch_error_rad
        self.tilt_x_rad = out.tilt_x_rad
        self.tilt_y_rad = out.tilt_y_rad
        self.tilt_rad = out.tilt_rad
        self.apparent_vertical_tilt_rad = out.apparent_vertical_tilt_rad
        self.regime = int(out.regime)
        self.tumbled = bool(out.tumbled)
