"""The gyro horizon as an FMI 2.0 co-simulation slave (pythonfmu): the class an exported FMU runs.

``horizon export-fmu`` (:mod:`horizon_plugin.fmu`) packs a one-line entry module that imports
:class:`GyroHorizonSlave` from here, so the FMU runs this package's instrument, not a copy of it:
the reference :class:`~horizon_plugin.instrument.GyroHorizon` (pure Python; the compiled kernel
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

Errors: a non-finite input, or a step that does not start where the last one ended, refuses the
step (``fmi2Discard``, with an ``fmi2Error`` log message naming the input); the state stays at
the last good step and later steps are refused until a step starts there again with good inputs.
Parameters the instrument rejects, or non-finite initial inputs, are logged as an ``fmi2Error``
message by ``fmi2ExitInitializationMode`` and every step is then refused with it. No method lets
a Python exception out: pythonfmu 0.7.0 turns one into ``fmi2Fatal`` and then releases the
instance's Python objects a second time when it is freed, which corrupts the master's process.

Importing this module needs pythonfmu: installed (``pip install 'horizon_plugin[fmu]'``) to
build, or the copy each pythonfmu FMU carries in its ``resources/``, which the FMU puts first on
``sys.path`` when it runs.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import json
import math
import sys
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any, NamedTuple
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
)
from pythonfmu.enums import Fmi2Status

from horizon_plugin import __version__
from horizon_plugin.instrument import GyroHorizon, HorizonOutput
from horizon_plugin.params import HorizonParams

__all__ = [
    "INPUTS",
    "MODEL_NAME",
    "OUTPUTS",
    "PARAMETERS",
    "PARAMS_FILE",
    "UNITS",
    "FmuVariable",
    "GyroHorizonSlave",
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

#: Outputs: the :class:`~horizon_plugin.instrument.HorizonOutput` fields, regime as 1-4.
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

#: Parameters (fixed: set before initialization): the :class:`~horizon_plugin.params.HorizonParams`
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
_BOOLEAN_PARAMETERS = frozenset({"inertial_rotation", "rotor_model", "fore_aft_erection"})
_POSITION = ("position_x_m", "position_y_m", "position_z_m")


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


#: The FMU libraries whose pythonfmu state is released when the Python process exits.
_RELEASED_AT_EXIT: set[str] = set()


def _release_at_exit(resources: str) -> None:
    """Have the FMU's library drop its interpreter state when this Python process exits.

    pythonfmu 0.7.0's library (which stays loaded once used) frees its static interpreter state at
    process exit and then, in its unload hook, frees it again through the destroyed pointer: a
    double free that corrupts the heap of the master's process (an intermittent abort at exit,
    "corrupted double-linked list"). Calling its exported ``finalizePythonInterpreter`` from an
    ``atexit`` handler empties that state first, so both of those find nothing to free. Done only
    where the host program is a Python interpreter: where pythonfmu started Python itself (a
    master that is not a Python program), that function finalizes Python, which must not happen
    from inside Python's own exit.
    """
    lib = Path(resources).parent / "binaries" / "linux64" / f"{MODEL_NAME}.so"
    if not sys.platform.startswith("linux") or not getattr(sys, "orig_argv", None) or not lib.is_file():
        return
    if str(lib) not in _RELEASED_AT_EXIT:
        _RELEASED_AT_EXIT.add(str(lib))
        atexit.register(_release, str(lib))


def _release(lib: str) -> None:
    """Call the library's ``finalizePythonInterpreter`` (it then holds no state to free twice)."""
    with contextlib.suppress(OSError, AttributeError):  # not loadable, or not pythonfmu's: nothing to do
        ctypes.CDLL(lib).finalizePythonInterpreter()


class _UnitReal(Real):
    """pythonfmu's Real with a unit and display unit, its start written to round-trip exactly."""

    def __init__(self, name: str, unit: str, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.unit = unit

    def to_xml(self) -> Element:
        node = super().to_xml()
        real = node.find("Real")
        if real is None:  # pragma: no cover - pythonfmu's Real always writes one
            return node
        real.set("unit", self.unit)
        display = UNITS[self.unit][2]
        if display is not None:
            real.set("displayUnit", display[0])
        if self.start is not None:
            real.set("start", repr(float(self.start)))
        return node


def _unit_definitions() -> Element:
    """The ``UnitDefinitions`` element for :data:`UNITS`."""
    defs = Element("UnitDefinitions")
    for name, (base, factor, display) in UNITS.items():
        unit = SubElement(defs, "Unit", {"name": name})
        attrs = {k: str(v) for k, v in base.items()}
        if factor != 1.0:
            attrs["factor"] = repr(factor)
        SubElement(unit, "BaseUnit", attrs)
        if display is not None:
            SubElement(unit, "DisplayUnit", {"name": display[0], "factor": repr(display[1])})
    return defs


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
            _release_at_exit(resources)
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
                    _UnitReal(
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
                _UnitReal(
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
                    _UnitReal(var.name, var.unit, variability=Fmi2Variability.continuous, **kw)
                )
        self._t_s = 0.0
        self._failed: str | None = None
        self._instrument = GyroHorizon(params)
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
        root.insert(1, _unit_definitions())  # after CoSimulation, before LogCategories (the schema's order)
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
        """Take the start time (the time the first step must start from).

        Parameters
        ----------
        start_time
            The simulation's start, s.
        stop_time
            Its end, s (unused).
        tolerance
            The master's tolerance (unused).
        """
        self._t_s = float(start_time)

    def exit_initialization_mode(self) -> None:
        """Build the instrument from the parameters as set and evaluate it on the initial inputs.

        A parameter the instrument rejects, or a non-finite initial input, is logged as an error
        and every step is then refused with it (no exception: see the module's notes).
        """
        try:
            bad = self._bad_input()
            if bad is not None:
                raise ValueError(bad)
            self._instrument = GyroHorizon(self._params_as_set())
            self._publish(self._step(0.0))
        except Exception as exc:  # any: an exception out of here would crash the master (pythonfmu)
            self._failed = f"the initialization failed: {exc}"
            self.log(self._failed, Fmi2Status.error)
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
            The communication step, s.

        Returns
        -------
        bool
            True; False (``fmi2Discard``, with an error message logged) when the step was refused:
            a non-finite input, a step not starting where the last one ended, or one the instrument
            rejects. The state is then left as it was.
        """
        why = self._failed or self._bad_input()
        if why is None and abs(current_time - self._t_s) > 1e-9 * max(1.0, abs(self._t_s)):
            why = (
                f"a step from t = {current_time!r} s, but the instrument is at t = {self._t_s!r} s "
                "(each step starts where the last one ended; this FMU keeps no saved states)"
            )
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
