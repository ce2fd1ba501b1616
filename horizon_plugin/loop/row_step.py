"""The co-simulation's compiled row step: JSBSim's raw values in SI, the instrument stepped, one row out.

The co-simulation (:mod:`horizon_plugin.flight.lean`) reads the property tree through pre-bound
getters and hands the values, in JSBSim's units, to :func:`cosim_row` (everything a log or a kept
flight records) or :func:`cosim_row_lite` (only the instrument's inputs and the height: a run that
keeps nothing but its summary). Both turn them into SI and check them with :func:`sample_row` (the
one statement of that conversion and check; the per-step path of the options and ``--native``
calls it alone), step :func:`~horizon_plugin.instrument.kernel.step_state` on the instrument's
state, write the step's row (:data:`~horizon_plugin.instrument.rows.ROW_COLUMNS`) into the block
and return what the property tree publishes (:func:`published_row`), so that no per-step Python
object is built. The instrument's state, parameters and the SI factors travel in one array
(:attr:`CompiledGyroHorizon.workspace <horizon_plugin.instrument.compiled.CompiledGyroHorizon.workspace>`),
because each array argument costs a compiled call about as much as five numbers.

This module imports nothing of JSBSim: the factors come from the one property table
(:mod:`horizon_plugin.core.properties`) through ``StateNodes.scale``.
"""

from __future__ import annotations

import math

import numpy as np

from horizon_plugin.core.properties import DEG_TO_RAD
from horizon_plugin.instrument.compiled import SCALE_OFFSET, SCALE_SIZE
from horizon_plugin.instrument.kernel import STATE_SIZE, jit, step_state
from horizon_plugin.instrument.rows import REGIME_NUMBERS, ROW_COLUMNS

__all__ = [
    "LITE_INPUTS",
    "RAW_INPUTS",
    "cosim_row",
    "cosim_row_lite",
    "published_row",
    "sample_row",
    "set_scale",
]

#: The raw property values :func:`cosim_row` takes after ``k``, in its argument order (JSBSim's
#: units); ``flight.tree.StateNodes.raw`` holds their getters in this order.
RAW_INPUTS = (
    "roll", "pitch", "heading", "p", "q", "r", "psi_dot", "tas", "altitude", "alpha", "beta",
    "load_factor", "fx", "fy", "fz", "mass", "aileron", "elevator", "rudder", "throttle",
)  # fmt: skip
#: The subset :func:`cosim_row_lite` takes, in its argument order.
LITE_INPUTS = ("roll", "pitch", "psi_dot", "altitude", "fx", "fy", "fz", "mass")

_STATE_SIZE, _SCALE_OFFSET, _SCALE_SIZE = 11, 19, 20
_DEG = 57.29577951308232  # the published degrees: 1 / DEG_TO_RAD
_R1, _R2, _R3, _R4 = 1.0, 2.0, 4.0, 3.0  # the published regime number of each regime index
_OUT0 = 22  # the rows' first output column; the sample's columns (written by number below):
_ROW_COLUMNS = (
    "t_s", "roll_rad", "pitch_rad", "heading_rad", "p_rad_s", "q_rad_s", "r_rad_s", "turn_rate_rad_s",
    "specific_force_x_m_s2", "specific_force_y_m_s2", "specific_force_z_m_s2", "tas_m_s", "altitude_m",
    "alpha_rad", "beta_rad", "load_factor", "controls.aileron", "controls.elevator", "controls.rudder",
    "controls.throttle", "has_controls", "suction_inhg", "indicated_roll_rad", "indicated_pitch_rad",
    "roll_error_rad", "pitch_error_rad", "tilt_rad", "tilt_x_rad", "tilt_y_rad",
    "apparent_vertical_tilt_rad", "regime_index", "tumbled", "spin_x", "spin_y", "spin_z",
)  # fmt: skip
if (
    (_STATE_SIZE, _SCALE_OFFSET, _SCALE_SIZE) != (STATE_SIZE, SCALE_OFFSET, SCALE_SIZE)
    or _DEG != 1.0 / DEG_TO_RAD
    or (_R1, _R2, _R3, _R4) != REGIME_NUMBERS
    or _ROW_COLUMNS != ROW_COLUMNS
    or ROW_COLUMNS.index("indicated_roll_rad") != _OUT0
):
    raise ImportError(f"{__name__}: a constant it compiles in changed elsewhere; restate it here")
# the scale's layout, from the workspace's _SCALE_OFFSET: the first 16 raw values' SI factors (the
# controls are normalized), the ground-check altitude (m), the step (s), the block's rows
_FACTORS, _GROUND, _DT, _ROWS = 16, 16, 17, 18
_TWO_PI = 2.0 * math.pi
_NAN = math.nan


def set_scale(workspace: np.ndarray, factors: np.ndarray, ground_m: float, dt_s: float, rows: int) -> None:
    """Put the co-simulation's input scale into an instrument's workspace.

    Parameters
    ----------
    workspace
        The instrument's workspace (``CompiledGyroHorizon.workspace``), or one of the scale alone.
    factors
        The SI factor of each of :data:`RAW_INPUTS`' first 16 values.
    ground_m
        The altitude, m, at or below which the caller asks JSBSim for the height above the ground.
    dt_s
        The step, s.
    rows
        The rows of the block the steps are written into (step ``k`` goes to row ``k % rows``).
    """
    s = workspace[_SCALE_OFFSET:]
    if len(s) != _SCALE_SIZE or len(factors) != _FACTORS:
        raise ValueError(
            f"a workspace of {len(s)} scale values and {len(factors)} factors, "
            f"expected {_SCALE_SIZE} and {_FACTORS}"
        )
    s[:] = 0.0
    s[:_FACTORS] = factors
    s[_GROUND] = ground_m
    s[_DT] = dt_s
    s[_ROWS] = float(rows)


@jit()
def _sample(
    ws: np.ndarray, block: np.ndarray, k: int, roll: float, pitch: float, heading: float, p: float,
    q: float, r: float, psi_dot: float, tas: float, altitude: float, alpha: float, beta: float,
    load_factor: float, fx: float, fy: float, fz: float, mass: float, aileron: float,
    elevator: float, rudder: float, throttle: float, suction_inhg: float,
) -> float:  # fmt: skip
    """The raw state into SI, checked, into the sample's columns of row ``k % rows`` (:func:`sample_row`)."""
    s = ws[_SCALE_OFFSET:]
    roll = roll * s[0]
    pitch = pitch * s[1]
    heading = (heading * s[2]) % _TWO_PI
    p = p * s[3]
    q = q * s[4]
    r = r * s[5]
    psi_dot = psi_dot * s[6]
    tas = tas * s[7]
    altitude = altitude * s[8]
    alpha = alpha * s[9]
    beta = beta * s[10]
    load_factor = load_factor * s[11]
    m_kg = mass * s[15]
    inv_m = s[12] / m_kg if m_kg > 0 else math.nan
    row = block[k % int(s[_ROWS])]
    row[0] = k * s[_DT]
    row[1] = roll
    row[2] = pitch
    row[3] = heading
    row[4] = p
    row[5] = q
    row[6] = r
    row[7] = psi_dot
    row[8] = fx * inv_m
    row[9] = fy * inv_m
    row[10] = fz * inv_m
    row[11] = tas
    row[12] = altitude
    row[13] = alpha
    row[14] = beta
    row[15] = load_factor
    row[16] = aileron
    row[17] = elevator
    row[18] = rudder
    row[19] = throttle
    row[20] = 1.0
    row[21] = suction_inhg
    state_sum = (roll + pitch + heading + p + q + r + psi_dot) + (tas + altitude + alpha + beta + load_factor)
    if not math.isfinite(state_sum):  # any NaN or infinity makes the sum one
        return 1.0
    return 3.0 if altitude <= s[_GROUND] else 0.0


@jit()
def _published(status: float, row: np.ndarray) -> tuple[float, ...]:
    """``status`` and a row's output as the property tree publishes it (see :func:`published_row`)."""
    g = int(row[_OUT0 + 8])
    regime = _R1 if g == 0 else (_R2 if g == 1 else (_R3 if g == 2 else _R4))
    tumbled = row[_OUT0 + 9]
    return (
        status, row[_OUT0] * _DEG, row[_OUT0 + 1] * _DEG, row[_OUT0], row[_OUT0 + 1], row[_OUT0 + 2] * _DEG,
        row[_OUT0 + 3] * _DEG, row[_OUT0 + 4], row[_OUT0 + 4] * _DEG, row[_OUT0 + 5], row[_OUT0 + 6],
        regime, tumbled, 1.0 - tumbled,
    )  # fmt: skip


@jit()
def _row(
    ws: np.ndarray, block: np.ndarray, k: int, roll: float, pitch: float, heading: float, p: float,
    q: float, r: float, psi_dot: float, tas: float, altitude: float, alpha: float, beta: float,
    load_factor: float, fx: float, fy: float, fz: float, mass: float, aileron: float,
    elevator: float, rudder: float, throttle: float, suction_inhg: float,
) -> tuple[float, ...]:  # fmt: skip
    """The body of both row steps (see :func:`cosim_row`)."""
    z = (0.0,) * 13
    raw = (roll, pitch, heading, p, q, r, psi_dot, tas, altitude, alpha, beta, load_factor, fx, fy, fz)
    status = _sample(ws, block, k, *raw, mass, aileron, elevator, rudder, throttle, suction_inhg)
    if status == 1.0:
        return (1.0, *z)
    row = block[k % int(ws[_SCALE_OFFSET + _ROWS])]
    state = ws[:_STATE_SIZE]
    params = ws[_STATE_SIZE:_SCALE_OFFSET]
    dt_s = ws[_SCALE_OFFSET + _DT]
    o = step_state(
        state, params, dt_s if k else 0.0, row[7], row[8], row[9], row[10], row[1], row[2], 0.0, 0.0
    )
    if o[0] != 0.0:
        return (2.0, *z)
    for j in range(13):
        row[_OUT0 + j] = o[1 + j]
    return _published(status, row)


@jit("float64(float64[::1], float64[:, ::1], int64," + " float64," * 20 + " float64)")
def sample_row(
    ws: np.ndarray, block: np.ndarray, k: int, roll: float, pitch: float, heading: float, p: float,
    q: float, r: float, psi_dot: float, tas: float, altitude: float, alpha: float, beta: float,
    load_factor: float, fx: float, fy: float, fz: float, mass: float, aileron: float,
    elevator: float, rudder: float, throttle: float, suction_inhg: float,
) -> float:  # fmt: skip
    """Step ``k``'s sample: JSBSim's raw state into SI, checked, into the sample's columns of its row.

    The one statement of the co-simulation's SI conversion and its state check: the sample (SI,
    the heading wrapped to [0, 2 pi), the specific force ``F_total / m``, the controls known) goes
    into the first 22 columns of row ``k % rows`` of ``block``. The arguments after ``k`` are
    :data:`RAW_INPUTS` in JSBSim's units and the suction, inHg (NaN where none is measured).

    Returns
    -------
    float
        1.0 for a state that is not finite (the flight diverged); 3.0 for a sample at or below
        the scale's ground-check altitude (the caller asks JSBSim); else 0.0.
    """
    raw = (roll, pitch, heading, p, q, r, psi_dot, tas, altitude, alpha, beta, load_factor, fx, fy, fz)
    return _sample(ws, block, k, *raw, mass, aileron, elevator, rudder, throttle, suction_inhg)


@jit("UniTuple(float64, 14)(float64[::1])")
def published_row(row: np.ndarray) -> tuple[float, ...]:
    """A row's output as the property tree publishes it, after a status 0.0 (:func:`cosim_row`'s shape).

    The one statement of the publishing: ``properties.OUT_PROPERTIES``' values in order, degrees
    where the property is named so, the regime 1-4, tumbled and serviceable 0/1.

    Returns
    -------
    tuple of 14 floats
        ``(0.0, *published)``.
    """
    return _published(0.0, row)


@jit("UniTuple(float64, 14)(float64[::1], float64[:, ::1], int64," + " float64," * 20 + " float64)")
def cosim_row(
    ws: np.ndarray, block: np.ndarray, k: int, roll: float, pitch: float, heading: float, p: float,
    q: float, r: float, psi_dot: float, tas: float, altitude: float, alpha: float, beta: float,
    load_factor: float, fx: float, fy: float, fz: float, mass: float, aileron: float,
    elevator: float, rudder: float, throttle: float, suction_inhg: float,
) -> tuple[float, ...]:  # fmt: skip
    """Step ``k`` of a co-simulation: the raw state into SI, the instrument stepped, the row written.

    The sample (SI, the heading wrapped to [0, 2 pi), the specific force ``F_total / m``, the
    controls known) and :func:`~horizon_plugin.instrument.kernel.step_state`'s output go into row
    ``k % rows`` of ``block``; step 0 only evaluates (dt = 0). The arguments after ``k`` are
    :data:`RAW_INPUTS` in JSBSim's units (the workspace's scale holds their SI factors:
    :func:`set_scale`) and the suction, inHg (NaN where none is measured).

    Returns
    -------
    tuple of 14 floats
        ``(status, *published)``: status 0.0 for a step done; 1.0 for a state that is not finite
        (nothing done: the flight diverged); 2.0 for inputs the instrument refuses (nothing done;
        the row holds the sample); 3.0 for a step done at or below the scale's ground-check
        altitude (the caller asks JSBSim). ``published`` is ``properties.OUT_PROPERTIES``' values
        in order (degrees where they are named so, the regime 1-4, tumbled and serviceable 0/1).
    """
    return _row(ws, block, k, roll, pitch, heading, p, q, r, psi_dot, tas, altitude, alpha, beta,
                load_factor, fx, fy, fz, mass, aileron, elevator, rudder, throttle, suction_inhg)  # fmt: skip


@jit("UniTuple(float64, 14)(float64[::1], float64[:, ::1], int64," + " float64," * 7 + " float64)")
def cosim_row_lite(
    ws: np.ndarray, block: np.ndarray, k: int, roll: float, pitch: float, psi_dot: float,
    altitude: float, fx: float, fy: float, fz: float, mass: float,
) -> tuple[float, ...]:  # fmt: skip
    """:func:`cosim_row` on the instrument's inputs and the height alone (:data:`LITE_INPUTS`).

    For a run that keeps only its summary: the values not read are NaN in the row (they are not
    checked either), the rest is :func:`cosim_row`'s, bit for bit.

    Returns
    -------
    tuple of 14 floats
        As :func:`cosim_row`'s.
    """
    out = _row(ws, block, k, roll, pitch, 0.0, 0.0, 0.0, 0.0, psi_dot, 0.0, altitude, 0.0, 0.0, 0.0,
               fx, fy, fz, mass, 0.0, 0.0, 0.0, 0.0, _NAN)  # fmt: skip
    if out[0] != 1.0:
        row = block[k % int(ws[_SCALE_OFFSET + _ROWS])]
        row[3] = row[4] = row[5] = row[6] = row[11] = row[13] = row[14] = row[15] = _NAN
        row[16] = row[17] = row[18] = row[19] = row[20] = _NAN
    return out
