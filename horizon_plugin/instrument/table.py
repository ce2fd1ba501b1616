"""The one table of the instrument's parameters and of the step's record, from which the rest is built.

Each parameter is a row (:class:`Param`): the :class:`~horizon_plugin.instrument.params.HorizonParams`
field, its unit, the values it accepts, its default, what it is, its command-line flag (with the
flag's own unit at the edge, e.g. degrees for ``--alpha-deg``) and its FMU variables. From it come
``HorizonParams``' docstring and range checks, the command line's instrument options
(:mod:`horizon_plugin.cli.instrument_args`), the FMU's parameter variables
(:mod:`horizon_plugin.export.fmu_interface`) and the parameters' table of ``docs/instrument_options.md``
(:func:`markdown_table`).

The step's record (:data:`RECORD`) names each column of a row (:mod:`horizon_plugin.instrument.rows`):
its unit and the log topic and field it feeds. Plain Python: no I/O, no numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from horizon_plugin.core.samples import CONTROL_FIELDS

__all__ = [
    "CLI_TO_SI",
    "PARAMS",
    "PARAM_OF",
    "RECORD",
    "Bounds",
    "Column",
    "Flag",
    "FmuVar",
    "Param",
    "markdown_table",
    "param_docs",
]

#: The flags' units at the edge that differ from the field's, with the conversion to the field's.
CLI_TO_SI = {"deg": math.radians}


@dataclass(frozen=True)
class Bounds:
    """The values a number may take: ``lo <= value <= hi``, finite.

    Parameters
    ----------
    lo, hi
        The smallest and largest values accepted (an open end is a small margin past it).
    shown
        The range as a person reads it, e.g. ``(0, pi]``.
    """

    lo: float
    hi: float
    shown: str


@dataclass(frozen=True)
class Flag:
    """A parameter's command-line option.

    Parameters
    ----------
    flag
        The option, e.g. ``--alpha-deg``.
    help
        Its help text; ``{default}`` stands for the default in the flag's unit.
    unit
        The flag's unit (the field's, or one of :data:`CLI_TO_SI`).
    order
        Its place in ``--help`` among the instrument's options.
    metavar
        The value's name in ``--help``; ``None`` for a switch (``store_true``).
    needs
        The switch that reads it (given without it, the flag is refused).
    edge
        Checked before the command starts, in the flag's unit: ``(low, high, low inclusive, what)``.
    parsed
        The value is text the command line parses (not a number in a unit).
    """

    flag: str
    help: str
    unit: str
    order: int
    metavar: str | None = None
    needs: str | None = None
    edge: tuple[float, float, bool, str] | None = None
    parsed: bool = False

    @property
    def dest(self) -> str:
        """The attribute argparse stores it under."""
        return self.flag.lstrip("-").replace("-", "_")


@dataclass(frozen=True)
class FmuVar:
    """A variable of the FMU.

    Parameters
    ----------
    name
        The FMI name.
    unit
        Its unit (one of the FMU's unit definitions; ``""`` for a Boolean).
    description
        What it is, for modelDescription.xml.
    causality
        ``parameter`` (fixed, set before initialization) or ``input`` (the parameter is its start value).
    """

    name: str
    unit: str
    description: str
    causality: str = "parameter"


@dataclass(frozen=True)
class Param:
    """One instrument parameter: a field of ``HorizonParams``.

    Parameters
    ----------
    name
        The field.
    kind
        ``real``, ``bool`` or ``position`` (three lengths).
    unit
        Its unit (SI, radians; ``1`` for a fraction, ``""`` for a switch).
    default
        Its default (the paper's instrument, every option off).
    doc
        What it is, for ``HorizonParams``' docstring.
    expected
        What a bad value is told it should be; ``{range}`` stands for ``bounds.shown``.
    bounds
        The values it accepts (``None``: not a number).
    option
        The option it belongs to (``None``: the paper's instrument).
    default_shown
        The default as a person reads it, where the figure alone would hide it (``1/12``).
    cli
        Its command-line option (``None``: none).
    fmu
        Its FMU variables.
    """

    name: str
    kind: str
    unit: str
    default: Any
    doc: str
    expected: str
    bounds: Bounds | None = None
    option: str | None = None
    default_shown: str | None = None
    cli: Flag | None = None
    fmu: tuple[FmuVar, ...] = ()

    @property
    def expectation(self) -> str:
        """The phrase of the refusal, ``expected ...``."""
        return self.expected.format(range=self.bounds.shown if self.bounds else "")

    def shown_default(self, unit: str | None = None) -> str:
        """The default as the docs and ``--help`` show it, in ``unit`` (the field's if omitted).

        Parameters
        ----------
        unit
            The unit to show it in: the field's, or ``deg`` for an angle.

        Returns
        -------
        str
            E.g. ``1/12``, ``3``, ``(0, 0, 0)``, ``false``.
        """
        d = self.default
        if self.default_shown is not None:
            return self.default_shown
        if isinstance(d, bool):
            return "true" if d else "false"
        if isinstance(d, tuple):
            return "(" + ", ".join(f"{v:g}" for v in d) + ")"
        value = float(d)
        return f"{math.degrees(value) if unit == 'deg' else value:g}"

    @property
    def cli_label(self) -> str | None:
        """The flag as an error names it: ``--alpha-deg (as alpha_rad)`` where it is converted."""
        if self.cli is None:
            return None
        converted = self.cli.parsed or self.cli.unit != self.unit
        return f"{self.cli.flag} (as {self.name})" if converted else self.cli.flag


_ANGLE = "a finite angle in {range} rad"
_TIME = "a time constant in {range} s"
_SUCTION = "a suction in {range} inHg"
_SWITCH = "true or false"
_EPS = Bounds(0.0, 10.0, "[0, 10]")
_SUCTION_RANGE = Bounds(0.0, 30.0, "[0, 30]")
_TIME_RANGE = Bounds(1e-3, 1e5, "(0, 1e5]")

#: The instrument's parameters, in ``HorizonParams``' field order (the FMU's and run.json's order).
PARAMS: tuple[Param, ...] = (
    Param(
        "eps_per_s", "real", "1/s", 1.0 / 12.0,
        "Erection constant epsilon, 1/s. The paper's 1/12 s^-1 (erection from 30 deg of tilt in about "
        "2 minutes).",
        "an erection constant in {range} 1/s", _EPS, default_shown="1/12",
        cli=Flag("--eps-per-s", "erection constant, 1/s (default {default})", "1/s", 0, "E",
                 edge=(_EPS.lo, _EPS.hi, True, "an erection constant in 1/s")),
        fmu=(FmuVar("eps_per_s", "1/s", "erection constant epsilon (the paper's 1/12)"),),
    ),
    Param(
        "alpha_rad", "real", "rad", math.radians(3.0),
        "Tilt at which a vane port is fully open, rad; the erection rate saturates at "
        "``eps_per_s * alpha_rad``. The paper's 3 deg.",
        _ANGLE, Bounds(1e-12, math.pi, "(0, pi]"),
        cli=Flag("--alpha-deg", "full-open tilt alpha, deg (default {default})", "deg", 1, "A",
                 edge=(0.01, 45.0, True, "a full-open tilt in degrees")),
        fmu=(FmuVar("alpha_rad", "rad", "tilt at which a vane port is fully open (the paper's 3 deg)"),),
    ),
    Param(
        "pitch_limit_rad", "real", "rad", math.radians(60.0),
        "Gimbal stop of the inner (pitch) gimbal, rad.",
        _ANGLE, Bounds(1e-12, math.pi / 2, "(0, pi/2]"),
        fmu=(FmuVar("pitch_limit_rad", "rad", "gimbal stop of the inner (pitch) gimbal"),),
    ),
    Param(
        "roll_limit_rad", "real", "rad", math.radians(100.0),
        "Gimbal stop of the outer (roll) gimbal, rad.",
        _ANGLE, Bounds(1e-12, math.pi, "(0, pi]"),
        fmu=(FmuVar("roll_limit_rad", "rad", "gimbal stop of the outer (roll) gimbal"),),
    ),
    Param(
        "min_specific_force_m_s2", "real", "m/s2", 0.5,
        "Below this specific force the vanes feel no vertical (no erection), m/s^2.",
        "a finite number >= 0 (m/s^2)", Bounds(0.0, math.inf, "[0, inf)"),
        fmu=(FmuVar("min_specific_force_m_s2", "m/s2",
                    "below this specific force the vanes feel no vertical"),),
    ),
    Param(
        "position_m", "position", "m", (0.0, 0.0, 0.0),
        "Option *location*: the instrument's position from the CG, body axes (forward, right, down), m; "
        "the vanes feel ``f_cg + w_dot x r + w x (w x r)``. ``(0, 0, 0)``, the CG (the paper's point "
        "instrument), by default. :data:`horizon_plugin.instrument.mounting.A5M4_PANEL_M` is the A5M4's "
        "panel.",
        "3 finite numbers within 100 m (forward, right, down from the CG)",
        Bounds(-100.0, 100.0, "[-100, 100] each"), option="location",
        cli=Flag(
            "--position",
            "where the instrument sits: cg (the paper's point instrument), X,Y,Z (m forward, right, "
            "down from the CG; write --position=-X,Y,Z when it starts with a minus) or, for run, a "
            "<location name=...> of the aircraft's file (the A5M4's HORIZON: its panel)",
            "m", 2, "WHERE", parsed=True,
        ),
        fmu=(
            FmuVar("position_x_m", "m", "option location: the instrument's position forward of the CG"),
            FmuVar("position_y_m", "m", "option location: the instrument's position right of the CG"),
            FmuVar("position_z_m", "m", "option location: the instrument's position below the CG"),
        ),
    ),
    Param(
        "inertial_rotation", "bool", "", False,
        "Option *inertial rotation*: the frame turns relative to inertial space with the Earth's rate "
        "and the transport rate besides the heading rate (the rotor holds its axis in inertial space). "
        "False, the paper's heading-rate-only frame, by default.",
        _SWITCH, option="inertial rotation",
        cli=Flag("--inertial-rotation",
                 "the frame turns relative to inertial space (Earth rate and transport rate)", "", 3),
        fmu=(FmuVar("inertial_rotation", "",
                    "option inertial rotation: Earth rate and transport rate besides the heading rate"),),
    ),
    Param(
        "latitude_rad", "real", "rad", 0.0,
        "Geodetic latitude of the flight, rad (used with ``inertial_rotation``).",
        "a latitude in {range} rad", Bounds(-math.pi / 2, math.pi / 2, "[-pi/2, pi/2]"),
        option="inertial rotation",
        cli=Flag("--latitude-deg", "latitude for --inertial-rotation, deg (run: the flight's)", "deg", 4,
                 "L", needs="--inertial-rotation"),
        fmu=(FmuVar("latitude_rad", "rad", "geodetic latitude of the flight (inertial-rotation option)"),),
    ),
    Param(
        "rotor_model", "bool", "", False,
        "Option *rotor and air supply*: the suction sets the rotor's speed (first order, time constants "
        "``spin_up_time_s`` and ``run_down_time_s``) and the erection constant, ``eps`` times the "
        "suction's ratio to normal over the rotor's speed ratio; below ``min_rotor_speed_frac`` the gyro "
        "holds no vertical (no erection, ``tumbled``). False (the rotor always at speed) by default.",
        _SWITCH, option="rotor and air supply",
        cli=Flag("--rotor", "model the rotor's speed and the suction", "", 5),
        fmu=(FmuVar("rotor_model", "",
                    "option rotor and air supply: the suction sets the rotor's speed and erection"),),
    ),
    Param(
        "suction_inhg", "real", "inHg", 4.0,
        "The suction when the step is given none, inHg.",
        _SUCTION, _SUCTION_RANGE, option="rotor and air supply",
        cli=Flag("--suction-inhg", "the suction with --rotor, inHg (default {default})", "inHg", 6, "S",
                 needs="--rotor"),
        fmu=(FmuVar("suction_inhg", "inHg", "the air supply's suction (read with the rotor option)",
                    "input"),),
    ),
    Param(
        "normal_suction_inhg", "real", "inHg", 4.0,
        "The normal suction, at which the rotor runs at full speed with erection ``eps_per_s``, inHg.",
        _SUCTION, Bounds(1e-3, 30.0, "(0, 30]"), option="rotor and air supply",
        fmu=(FmuVar("normal_suction_inhg", "inHg",
                    "the suction at which the rotor runs at full speed (rotor option)"),),
    ),
    Param(
        "spin_up_time_s", "real", "s", 60.0,
        "The rotor speed's time constant when it rises, s.",
        _TIME, _TIME_RANGE, option="rotor and air supply",
        cli=Flag("--spin-up-s", "spin-up time constant with --rotor, s (default {default})", "s", 8, "T",
                 needs="--rotor"),
        fmu=(FmuVar("spin_up_time_s", "s", "the rotor speed's time constant when it rises (rotor option)"),),
    ),
    Param(
        "run_down_time_s", "real", "s", 300.0,
        "The rotor speed's time constant when it falls, s.",
        _TIME, _TIME_RANGE, option="rotor and air supply",
        cli=Flag("--run-down-s", "run-down time constant with --rotor, s (default {default})", "s", 9, "T",
                 needs="--rotor"),
        fmu=(FmuVar("run_down_time_s", "s", "the rotor speed's time constant when it falls (rotor option)"),),
    ),
    Param(
        "min_rotor_speed_frac", "real", "1", 0.5,
        "The rotor speed (fraction of full) below which the gyro holds no vertical.",
        "a fraction in {range}", Bounds(1e-3, 1.0, "(0, 1]"), option="rotor and air supply",
        fmu=(FmuVar("min_rotor_speed_frac", "1",
                    "rotor speed, fraction of full, below which no vertical is held (rotor option)"),),
    ),
    Param(
        "initial_rotor_speed_frac", "real", "1", 1.0,
        "The rotor's speed at the start (fraction of full; 0: a cold start).",
        "a fraction in {range}", Bounds(0.0, 2.0, "[0, 2]"), option="rotor and air supply",
        cli=Flag("--rotor-start-frac",
                 "the rotor's speed at the start with --rotor, fraction of full (default {default}; 0: a "
                 "cold start)", "1", 7, "F", needs="--rotor"),
        fmu=(FmuVar("initial_rotor_speed_frac", "1",
                    "the rotor's speed at the start, fraction of full (rotor option; 0: cold)"),),
    ),
    Param(
        "compensating_tilt_rad", "real", "rad", 0.0,
        "Option *compensating tilt*: the rotor's spin axis tilted forward in its case (whose vanes and "
        "horizon bar follow the heading) by this angle, rad; the case then erects to the apparent "
        "vertical while the rotor, tilted in it, sees the frame's rotation about an axis tilted by it, "
        "which offsets the steady-turn error. :func:`horizon_plugin.analysis.compensation.optimal_tilt` "
        "computes the angle that minimises the error for a given turn. 0 (no pre-tilt, the paper's "
        "instrument) by default.",
        "an angle in {range} rad (30 deg)", Bounds(-math.pi / 6, math.pi / 6, "[-pi/6, pi/6]"),
        option="compensating tilt",
        cli=Flag("--compensating-tilt-deg",
                 "the rotor pre-tilted forward in its case, deg (horizon compensate finds the best for a "
                 "turn)",
                 "deg", 10, "D"),
        fmu=(FmuVar("compensating_tilt_rad", "rad",
                    "option compensating tilt: the rotor pre-tilted forward in its case"),),
    ),
    Param(
        "fore_aft_erection", "bool", "", True,
        "The fore-aft vane ports erect (the paper's instrument). False: lateral erection only, the "
        "arrangement the textbooks' turn-error pattern assumes (:mod:`horizon_plugin.analysis.textbook`).",
        _SWITCH, option="lateral erection",
        fmu=(FmuVar("fore_aft_erection", "",
                    "the fore-aft vane ports erect (false: lateral erection only, the textbooks' pattern)"),),
    ),
)  # fmt: skip
#: Each parameter by its field name.
PARAM_OF = {p.name: p for p in PARAMS}


@dataclass(frozen=True)
class Column:
    """One column of the step's record (a row of floats).

    Parameters
    ----------
    name
        The column's name (:data:`horizon_plugin.instrument.rows.ROW`'s key).
    unit
        Its unit (``1``: a number without one, a flag 0.0/1.0 or an index).
    topic
        The log topic it feeds (``/fdm`` or ``/horizon``).
    field
        The topic's field it feeds, as the binary encoding's payload names it (a vector's
        components ``.x``, ``.y``, ``.z``; ``has_controls``, whether the controls are known;
        ``regime`` from the regime's index, ``tumbled`` from 0.0/1.0).
    """

    name: str
    unit: str
    topic: str
    field: str


def _columns(topic: str, *spec: tuple[str, str, str]) -> tuple[Column, ...]:
    return tuple(Column(name, unit, topic, field or name) for name, unit, field in spec)


#: The step's record: the sample (FdmSample's fields, the vectors flattened, the controls' presence)
#: then the instrument's output (HorizonOutput's fields, the regime as its index, the spin axis flattened).
RECORD: tuple[Column, ...] = _columns(
    "/fdm",
    ("t_s", "s", ""),
    ("roll_rad", "rad", ""),
    ("pitch_rad", "rad", ""),
    ("heading_rad", "rad", ""),
    ("p_rad_s", "rad/s", ""),
    ("q_rad_s", "rad/s", ""),
    ("r_rad_s", "rad/s", ""),
    ("turn_rate_rad_s", "rad/s", ""),
    *((f"specific_force_{a}_m_s2", "m/s2", f"specific_force_body_m_s2.{a}") for a in "xyz"),
    ("tas_m_s", "m/s", ""),
    ("altitude_m", "m", ""),
    ("alpha_rad", "rad", ""),
    ("beta_rad", "rad", ""),
    ("load_factor", "g", ""),
    *((f"controls.{c}", "1", "") for c in CONTROL_FIELDS),
    ("has_controls", "1", ""),
    ("suction_inhg", "inHg", ""),
) + _columns(
    "/horizon",
    ("indicated_roll_rad", "rad", ""),
    ("indicated_pitch_rad", "rad", ""),
    ("roll_error_rad", "rad", ""),
    ("pitch_error_rad", "rad", ""),
    ("tilt_rad", "rad", ""),
    ("tilt_x_rad", "rad", ""),
    ("tilt_y_rad", "rad", ""),
    ("apparent_vertical_tilt_rad", "rad", ""),
    ("regime_index", "1", "regime"),
    ("tumbled", "1", ""),
    *((f"spin_{a}", "1", f"spin_axis.{a}") for a in "xyz"),
)


def param_docs() -> str:
    """The ``Parameters`` section of ``HorizonParams``' docstring, from the table.

    Returns
    -------
    str
        Numpydoc text, one entry per field.
    """
    lines = ["Parameters", "----------"]
    for p in PARAMS:
        lines.append(p.name)
        lines.append(f"    {p.doc}")
    return "\n".join(lines)


def _code(text: str) -> str:
    return f"`{text}`"


def markdown_table() -> str:
    """The parameters as the markdown table ``docs/instrument_options.md`` holds.

    Returns
    -------
    str
        The table's lines, ending with a newline.
    """
    rows = [
        "| field | unit | range | default | option | command line | FMU variable | what it is |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for p in PARAMS:
        unit = {"": "-", "1": "fraction", "m/s2": "m/s^2"}.get(p.unit, p.unit)
        rng = "true, false" if p.kind == "bool" else p.bounds.shown if p.bounds else "-"
        default = p.shown_default("deg") + " deg" if p.unit == "rad" else p.shown_default()
        cli = "-"
        if p.cli is not None:
            cli = _code(p.cli.flag) + (f" ({p.cli.unit})" if p.cli.unit in CLI_TO_SI else "")
        fmu = ", ".join(_code(v.name) + (" (input's start)" if v.causality == "input" else "") for v in p.fmu)
        what = p.fmu[0].description if len(p.fmu) == 1 else p.doc.split(";")[0]
        rows.append(
            f"| {_code(p.name)} | {unit} | {rng} | {_code(default)} | {p.option or 'the paper'} | {cli} "
            f"| {fmu or '-'} | {what} |"
        )
    return "\n".join(rows) + "\n"
