"""A step as one row of floats: the layout the producers write and the sinks read.

The JSBSim co-simulation writes each step's sample and the instrument's output straight into a
preallocated block of rows (one simulated second of steps, ``float64``), without building a
:class:`~horizon_plugin.core.samples.FdmSample` or a :class:`~horizon_plugin.instrument.gyro.HorizonOutput`
per step; the sinks (the log writer, the collector) take the whole block. The producers that do
build those objects (the ramp, imports, the options' co-simulation) turn them into the same rows
with :func:`step_row`, so every sink reads one layout.
"""

from __future__ import annotations

import math

import numpy as np

from horizon_plugin.core.samples import CONTROL_FIELDS, FdmSample

from .gyro import REGIME_OF_INDEX, HorizonOutput

__all__ = [
    "FDM_COLUMNS",
    "OUTPUT_COLUMNS",
    "REGIME_NUMBERS",
    "ROW",
    "ROW_COLUMNS",
    "ROW_SIZE",
    "outputs_from_rows",
    "samples_from_rows",
    "step_row",
]

#: The sample's columns: FdmSample's fields, the vectors flattened, ``has_controls`` 1.0 where
#: the controls are known (their columns are 0.0 otherwise), the suction NaN where none is measured.
_F = FdmSample._fields
FDM_COLUMNS = (
    *_F[: _F.index("specific_force_body_m_s2")],
    *(f"specific_force_{a}_m_s2" for a in "xyz"),
    *_F[_F.index("specific_force_body_m_s2") + 1 : _F.index("controls")],
    *(f"controls.{c}" for c in CONTROL_FIELDS),
    "has_controls",
    "suction_inhg",
)
#: The output's columns: HorizonOutput's fields, the regime as its index into
#: :data:`~horizon_plugin.instrument.gyro.REGIME_OF_INDEX` (the kernel's), ``tumbled`` 0.0/1.0, the spin axis flattened.
OUTPUT_COLUMNS = (
    *HorizonOutput._fields[: HorizonOutput._fields.index("regime")],
    "regime_index",
    "tumbled",
    "spin_x",
    "spin_y",
    "spin_z",
)
ROW_COLUMNS = FDM_COLUMNS + OUTPUT_COLUMNS
#: Column name to its index in a row.
ROW = {name: i for i, name in enumerate(ROW_COLUMNS)}
ROW_SIZE = len(ROW_COLUMNS)
assert FDM_COLUMNS[-1] == _F[-1] and len(FDM_COLUMNS) == 22 and len(OUTPUT_COLUMNS) == 13
#: The regime number (1 = I ... 4 = IV, as published and logged) of each regime index, as floats.
REGIME_NUMBERS = tuple(float(n) for n in REGIME_OF_INDEX)
_REGIME_INDEX = {n: float(i) for i, n in enumerate(REGIME_OF_INDEX)}
_NO_CONTROLS = (0.0, 0.0, 0.0, 0.0, 0.0)


def step_row(s: FdmSample, out: HorizonOutput) -> tuple[float, ...]:
    """One step's sample and output as a row of :data:`ROW_COLUMNS`.

    Parameters
    ----------
    s
        The step's sample.
    out
        The instrument's output for it.

    Returns
    -------
    tuple of float
        The row, :data:`ROW_SIZE` values.
    """
    f = s.specific_force_body_m_s2
    c = s.controls
    a = out.spin_axis
    return (
        s.t_s, s.roll_rad, s.pitch_rad, s.heading_rad, s.p_rad_s, s.q_rad_s, s.r_rad_s,
        s.turn_rate_rad_s, f[0], f[1], f[2], s.tas_m_s, s.altitude_m, s.alpha_rad, s.beta_rad,
        s.load_factor,
        *(_NO_CONTROLS if c is None else (c[0], c[1], c[2], c[3], 1.0)),
        s.suction_inhg,
        out.indicated_roll_rad, out.indicated_pitch_rad, out.roll_error_rad, out.pitch_error_rad,
        out.tilt_rad, out.tilt_x_rad, out.tilt_y_rad, out.apparent_vertical_tilt_rad,
        _REGIME_INDEX[out.regime], 1.0 if out.tumbled else 0.0, a[0], a[1], a[2],
    )  # fmt: skip


def samples_from_rows(rows: np.ndarray) -> list[FdmSample]:
    """The rows' samples as :class:`FdmSample` objects (controls ``None`` where not known).

    Parameters
    ----------
    rows
        ``(n, ROW_SIZE)`` rows.

    Returns
    -------
    list of FdmSample
        One per row.
    """
    return [_sample(r) for r in rows.tolist()]


def _sample(r: list[float]) -> FdmSample:
    c = (r[16], r[17], r[18], r[19]) if r[20] != 0.0 else None
    return FdmSample(
        r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], (r[8], r[9], r[10]), r[11], r[12], r[13], r[14], r[15], c, r[21]
    )  # fmt: skip


def outputs_from_rows(rows: np.ndarray) -> list[HorizonOutput]:
    """The rows' outputs as :class:`HorizonOutput` objects.

    Parameters
    ----------
    rows
        ``(n, ROW_SIZE)`` rows.

    Returns
    -------
    list of HorizonOutput
        One per row.
    """
    o = ROW["indicated_roll_rad"]
    out = []
    for r in rows[:, o:].tolist():
        regime = REGIME_OF_INDEX[int(r[8])] if math.isfinite(r[8]) else REGIME_OF_INDEX[0]
        out.append(
            HorizonOutput(
                r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], regime, r[9] != 0.0, (r[10], r[11], r[12])
            )
        )
    return out
