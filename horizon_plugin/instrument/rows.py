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
from operator import itemgetter

import numpy as np

from horizon_plugin.core.samples import CONTROL_FIELDS, FdmSample

from .gyro import REGIME_OF_INDEX, HorizonOutput
from .table import RECORD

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

#: The columns of a row, the step's record's (:data:`horizon_plugin.instrument.table.RECORD`).
ROW_COLUMNS = tuple(c.name for c in RECORD)
#: The sample's columns: FdmSample's fields, the vectors flattened, ``has_controls`` 1.0 where
#: the controls are known (their columns are 0.0 otherwise), the suction NaN where none is measured.
FDM_COLUMNS = tuple(c.name for c in RECORD if c.topic == "/fdm")
#: The output's columns: HorizonOutput's fields, the regime as its index into
#: :data:`~horizon_plugin.instrument.gyro.REGIME_OF_INDEX` (the kernel's), ``tumbled`` 0.0/1.0,
#: the spin axis flattened.
OUTPUT_COLUMNS = tuple(c.name for c in RECORD if c.topic == "/horizon")
#: Column name to its index in a row.
ROW = {name: i for i, name in enumerate(ROW_COLUMNS)}
ROW_SIZE = len(ROW_COLUMNS)
#: The regime number (1 = I ... 4 = IV, as published and logged) of each regime index, as floats.
REGIME_NUMBERS = tuple(float(n) for n in REGIME_OF_INDEX)
_REGIME_INDEX = {n: float(i) for i, n in enumerate(REGIME_OF_INDEX)}
_NO_CONTROLS = (0.0, 0.0, 0.0, 0.0, 0.0)


def _getter(*names: str, start: int = 0) -> itemgetter:
    """The columns ``names`` of a row (of its columns from ``start`` on), as a tuple."""
    return itemgetter(*(ROW[n] - start for n in names))


_F = FdmSample._fields
_O = HorizonOutput._fields
_NF, _NC, _NR = _F.index("specific_force_body_m_s2"), _F.index("controls"), _O.index("regime")
# step_row writes the sample's and the output's fields in their own order, so the record must
# list them so (the vectors flattened, the controls' presence after them, the regime as its index)
if (
    *_F[:_NF],
    *(f"specific_force_{a}_m_s2" for a in "xyz"),
    *_F[_NF + 1 : _NC],
    *(f"controls.{c}" for c in CONTROL_FIELDS),
    "has_controls",
    *_F[_NC + 1 :],
    *_O[:_NR],
    "regime_index",
    "tumbled",
    "spin_x",
    "spin_y",
    "spin_z",
) != ROW_COLUMNS:
    raise ImportError(f"{__name__}: the step's record does not follow FdmSample and HorizonOutput")
_FORCE = _getter(*(f"specific_force_{a}_m_s2" for a in "xyz"))
_BEFORE_FORCE = _getter(*_F[:_NF])
_AFTER_FORCE = _getter(*_F[_NF + 1 : _NC])
_CONTROLS = _getter(*(f"controls.{c}" for c in CONTROL_FIELDS))
_HAS_CONTROLS, _SUCTION = ROW["has_controls"], ROW["suction_inhg"]
#: the output's columns counted from the first (outputs_from_rows reads only those)
_OUT0 = len(FDM_COLUMNS)
_OUT_FLOATS = _getter(*_O[:_NR], start=_OUT0)
_REGIME, _TUMBLED = ROW["regime_index"] - _OUT0, ROW["tumbled"] - _OUT0
_SPIN = _getter("spin_x", "spin_y", "spin_z", start=_OUT0)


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
    c = s.controls
    return (
        *s[:_NF],
        *s.specific_force_body_m_s2,
        *s[_NF + 1 : _NC],
        *(_NO_CONTROLS if c is None else (*c, 1.0)),
        s.suction_inhg,
        *out[:_NR],
        _REGIME_INDEX[out.regime],
        1.0 if out.tumbled else 0.0,
        *out.spin_axis,
    )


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
    c = _CONTROLS(r) if r[_HAS_CONTROLS] != 0.0 else None
    return FdmSample(*_BEFORE_FORCE(r), _FORCE(r), *_AFTER_FORCE(r), c, r[_SUCTION])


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
    out = []
    for r in rows[:, _OUT0:].tolist():
        i = r[_REGIME]
        regime = REGIME_OF_INDEX[int(i)] if math.isfinite(i) else REGIME_OF_INDEX[0]
        out.append(HorizonOutput(*_OUT_FLOATS(r), regime, r[_TUMBLED] != 0.0, _SPIN(r)))
    return out
