"""The parameters' table and the step's record, and what is built from them: the checks, the
command line, the FMU's variables, the row layout, the docs' table and the native outputs' names.

The expected refusals, FMU names and flags below are written out here, independently of the table,
as the package gave them before they came from it.
"""

from __future__ import annotations

import argparse
import math
import re
from dataclasses import fields

import pytest
from helpers import REPO

from horizon_plugin.cli.instrument_args import EDGE_RANGES, add_instrument_args, instrument_choice
from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import HorizonOutput
from horizon_plugin.instrument.params import HorizonParams
from horizon_plugin.instrument.rows import FDM_COLUMNS, OUTPUT_COLUMNS, ROW, ROW_COLUMNS, ROW_SIZE
from horizon_plugin.instrument.table import PARAM_OF, PARAMS, RECORD, markdown_table
from horizon_plugin.log.cdr import FDM_DTYPE, HORIZON_DTYPE
from horizon_plugin.log.schema import FDM_SCHEMA, HORIZON_SCHEMA

DOC = REPO / "docs" / "instrument_options.md"

#: Each field's refusal, as HorizonParams worded it before its checks came from the table.
REFUSALS = {
    "eps_per_s": "an erection constant in [0, 10] 1/s",
    "alpha_rad": "a finite angle in (0, pi] rad",
    "pitch_limit_rad": "a finite angle in (0, pi/2] rad",
    "roll_limit_rad": "a finite angle in (0, pi] rad",
    "min_specific_force_m_s2": "a finite number >= 0 (m/s^2)",
    "position_m": "3 finite numbers within 100 m (forward, right, down from the CG)",
    "inertial_rotation": "true or false",
    "latitude_rad": "a latitude in [-pi/2, pi/2] rad",
    "rotor_model": "true or false",
    "suction_inhg": "a suction in [0, 30] inHg",
    "normal_suction_inhg": "a suction in (0, 30] inHg",
    "spin_up_time_s": "a time constant in (0, 1e5] s",
    "run_down_time_s": "a time constant in (0, 1e5] s",
    "min_rotor_speed_frac": "a fraction in (0, 1]",
    "initial_rotor_speed_frac": "a fraction in [0, 2]",
    "compensating_tilt_rad": "an angle in [-pi/6, pi/6] rad (30 deg)",
    "fore_aft_erection": "true or false",
}
#: The FMU's parameters, in their value-reference order, as exported before.
FMU_PARAMETERS = [
    "eps_per_s",
    "alpha_rad",
    "pitch_limit_rad",
    "roll_limit_rad",
    "min_specific_force_m_s2",
    "position_x_m",
    "position_y_m",
    "position_z_m",
    "inertial_rotation",
    "latitude_rad",
    "rotor_model",
    "normal_suction_inhg",
    "spin_up_time_s",
    "run_down_time_s",
    "min_rotor_speed_frac",
    "initial_rotor_speed_frac",
    "compensating_tilt_rad",
    "fore_aft_erection",
]


def _generated_part(text: str) -> str:
    start = text.index("<!-- generated: horizon_plugin.instrument.table.markdown_table() -->\n")
    end = text.index("<!-- end of the generated table -->")
    return text[text.index("\n", start) + 1 : end]


def test_the_docs_table_is_the_generated_one():
    assert _generated_part(DOC.read_text()) == markdown_table()


def test_the_docs_options_table_names_every_options_fields():
    # the options' table (prose per implementation) is written by hand: each option's fields must
    # be the table's, and none may be "not done"
    rows = [line for line in DOC.read_text().splitlines() if re.match(r"\| (\d\. )?[a-z]", line)]
    options = {p.option for p in PARAMS if p.option is not None}
    listed = {}
    for line in rows:
        cells = [c.strip() for c in line.strip("|").split("|")]
        if cells[0] in ("field", "option") or len(cells) != 6:
            continue
        listed[re.sub(r"^\d\. ", "", cells[0]).replace(" only", "")] = set(re.findall(r"`(\w+)`", cells[1]))
        assert "not done" not in line, line
    assert set(listed) == options
    for option in options:
        assert listed[option] == {p.name for p in PARAMS if p.option == option}, option


def test_the_table_is_horizon_params_fields_and_defaults():
    assert [p.name for p in PARAMS] == [f.name for f in fields(HorizonParams)]
    default = HorizonParams()
    for p in PARAMS:
        assert getattr(default, p.name) == p.default, p.name
    assert default.alpha_rad == math.radians(3.0) and default.eps_per_s == 1.0 / 12.0
    doc = HorizonParams.__doc__ or ""
    for p in PARAMS:
        assert f"\n    {p.name}\n        {p.doc}" in doc, p.name


def _shown_bounds(shown: str) -> tuple[str, float, float, str]:
    m = re.fullmatch(r"([\[(])(.+), (.+)([\])])( each)?", shown)
    assert m, shown

    def value(text: str) -> float:
        return float(eval(text, {"__builtins__": {}}, {"pi": math.pi, "inf": math.inf}))

    return m.group(1), value(m.group(2)), value(m.group(3)), m.group(4)


@pytest.mark.parametrize("p", [p for p in PARAMS if p.bounds is not None], ids=lambda p: p.name)
def test_each_range_as_shown_is_the_range_checked(p):
    b = p.bounds
    lo_bracket, lo, hi, hi_bracket = _shown_bounds(b.shown)
    assert b.lo == lo if lo_bracket == "[" else lo < b.lo <= lo + 1e-3
    assert b.hi == hi if hi_bracket == "]" else b.hi == math.inf == hi

    def make(v: float) -> HorizonParams:
        return HorizonParams(**{p.name: (v, 0.0, 0.0) if p.kind == "position" else v})

    make(b.lo)
    if math.isfinite(b.hi):
        make(b.hi)
    for bad in (b.lo - max(abs(b.lo), 1.0) * 1e-3, b.hi + 1e-3, math.nan, math.inf):
        if bad == b.hi == math.inf:
            continue
        with pytest.raises(ValueError) as err:
            make(bad)
        assert str(err.value).startswith(f"HorizonParams.{p.name}: got ")
        assert str(err.value).endswith(f"expected {REFUSALS[p.name]}")


@pytest.mark.parametrize("name", list(REFUSALS))
def test_a_value_of_the_wrong_kind_is_refused_as_before(name):
    with pytest.raises(ValueError) as err:
        HorizonParams(**{name: "x"})
    assert str(err.value) == f"HorizonParams.{name}: got 'x', expected {REFUSALS[name]}"


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    add_instrument_args(p)
    return p


def test_the_command_line_has_the_tables_flags_in_their_order_with_their_help():
    p = _parser()
    flags = [a.option_strings[0] for a in p._actions if a.option_strings and a.dest != "help"]
    assert flags == [
        "--eps-per-s",
        "--alpha-deg",
        "--position",
        "--inertial-rotation",
        "--latitude-deg",
        "--rotor",
        "--suction-inhg",
        "--rotor-start-frac",
        "--spin-up-s",
        "--run-down-s",
        "--compensating-tilt-deg",
    ]
    helps = {a.option_strings[0]: a.help for a in p._actions if a.option_strings}
    assert helps["--eps-per-s"] == "erection constant, 1/s (default 1/12)"
    assert helps["--alpha-deg"] == "full-open tilt alpha, deg (default 3)"
    assert helps["--spin-up-s"] == "spin-up time constant with --rotor, s (default 60)"
    assert helps["--run-down-s"] == "run-down time constant with --rotor, s (default 300)"
    assert EDGE_RANGES == {
        "eps_per_s": (0.0, 10.0, True, "an erection constant in 1/s"),
        "alpha_deg": (0.01, 45.0, True, "a full-open tilt in degrees"),
    }


def test_the_flags_set_the_fields_in_si():
    args = _parser().parse_args(
        [
            "--eps-per-s",
            "0.2",
            "--alpha-deg",
            "5",
            "--position",
            "1,0,-0.5",
            "--inertial-rotation",
            "--latitude-deg",
            "30",
            "--rotor",
            "--suction-inhg",
            "3.5",
            "--rotor-start-frac",
            "0",
            "--spin-up-s",
            "30",
            "--run-down-s",
            "200",
            "--compensating-tilt-deg",
            "4",
        ]
    )
    ch = instrument_choice(args).changes
    assert ch == {
        "eps_per_s": 0.2,
        "alpha_rad": math.radians(5.0),
        "position_m": (1.0, 0.0, -0.5),
        "inertial_rotation": True,
        "latitude_rad": math.radians(30.0),
        "rotor_model": True,
        "suction_inhg": 3.5,
        "initial_rotor_speed_frac": 0.0,
        "spin_up_time_s": 30.0,
        "run_down_time_s": 200.0,
        "compensating_tilt_rad": math.radians(4.0),
    }


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--alpha-deg", "200"],
            "--alpha-deg (as alpha_rad): got 3.490658503988659, expected a finite angle",
        ),
        (["--rotor", "--spin-up-s", "0"], "--spin-up-s: got 0.0, expected a time constant in (0, 1e5] s"),
        (["--run-down-s", "5"], "--run-down-s: given without --rotor, which is what reads it"),
        (
            ["--latitude-deg", "5"],
            "--latitude-deg: given without --inertial-rotation, which is what reads it",
        ),
    ],
)
def test_a_flag_refused_is_named_with_its_field(argv, message):
    with pytest.raises(UserInputError) as err:
        instrument_choice(_parser().parse_args(argv))
    assert str(err.value).startswith(message)


def test_the_fmus_parameters_are_the_tables():
    from horizon_plugin.export.fmu_interface import INPUTS, PARAMETERS

    assert [v.name for v in PARAMETERS] == FMU_PARAMETERS
    by_name = {v.name: v for p in PARAMS for v in p.fmu}
    for v in PARAMETERS:
        assert (v.unit, v.description) == (by_name[v.name].unit, by_name[v.name].description)
    assert INPUTS[-1].name == "suction_inhg" == PARAM_OF["suction_inhg"].fmu[0].name


_UNIT_OF_SUFFIX = {
    "_rad_s": "rad/s",
    "_m_s2": "m/s2",
    "_m_s": "m/s",
    "_rad": "rad",
    "_m": "m",
    "_s": "s",
    "_inhg": "inHg",
}


def test_the_record_is_the_rows_layout_and_feeds_the_logs_fields():
    assert tuple(c.name for c in RECORD) == ROW_COLUMNS and ROW_SIZE == len(RECORD) == 35
    assert ROW_COLUMNS == FDM_COLUMNS + OUTPUT_COLUMNS and ROW["indicated_roll_rad"] == len(FDM_COLUMNS) == 22
    assert FDM_COLUMNS[0] == FdmSample._fields[0] and OUTPUT_COLUMNS[0] == HorizonOutput._fields[0]
    payload = {"/fdm": FDM_DTYPE.names, "/horizon": HORIZON_DTYPE.names}
    json_fields = {"/fdm": FDM_SCHEMA["properties"], "/horizon": HORIZON_SCHEMA["properties"]}
    assert [c.field for c in RECORD if c.topic == "/fdm"] == list(FDM_DTYPE.names[1:])
    for c in RECORD:
        assert c.field in payload[c.topic], (c.name, c.field)
        assert c.field.split(".")[0] in json_fields[c.topic] or c.field in ("has_controls", "suction_inhg")
        suffix = next((s for s in _UNIT_OF_SUFFIX if c.name.endswith(s)), None)
        assert c.unit == (_UNIT_OF_SUFFIX[suffix] if suffix else c.unit), c.name
        if suffix is None:
            assert c.unit in ("1", "g"), c.name


def test_the_native_outputs_read_back_in_the_outputs_field_order():
    names = [n.removeprefix(P.OUT_PREFIX + "/").replace("-", "_") for n in P.NATIVE_OUTPUTS]
    assert names[:10] == list(HorizonOutput._fields[:10])
    published = set(P.OUT_PROPERTIES)
    for n in (
        P.OUT_INDICATED_ROLL_RAD,
        P.OUT_INDICATED_PITCH_RAD,
        P.OUT_TILT_RAD,
        P.OUT_REGIME,
        P.OUT_TUMBLED,
    ):
        assert n in published and n in P.NATIVE_OUTPUTS
