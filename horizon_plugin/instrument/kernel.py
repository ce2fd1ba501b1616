"""The step compiled: the plain-Python equations of :mod:`.step` and below as numba functions.

:func:`step_state`, :func:`integrate`, :func:`stops`, :func:`latch` and :func:`wrap` are the
functions of :mod:`.step`, :mod:`.integration`, :mod:`.indication` and :mod:`.erection` compiled
from the same source (:func:`~.compiling.compile_functions`), so the compiled step and the
reference (:class:`~horizon_plugin.instrument.gyro.GyroHorizon`, the same functions run as plain
Python) are one formulation. Without numba, or with ``HORIZON_PURE_PYTHON=1``, they are the plain
functions themselves. The layout of the state and parameter arrays (:mod:`.layout`) is re-exported
here. This module imports nothing of JSBSim, MCAP or plotting.
"""

from __future__ import annotations

import numpy as np

from . import erection, indication, integration, step
from .compiling import COMPILED, PURE_PYTHON_ENV, jit
from .compiling import compile_functions as _compile_functions
from .layout import (
    HAS_PREV,
    P_ALPHA,
    P_COMP_COS,
    P_COMP_SIN,
    P_EPS,
    P_FMIN,
    P_FORE_AFT,
    P_PLIM,
    P_RLIM,
    PARAMS_SIZE,
    PI,
    PREV_AX,
    PREV_AY,
    PREV_ERECT,
    PREV_W,
    S_X,
    S_Y,
    S_Z,
    STATE_SIZE,
    STOP_MARGIN,
    T_X,
    T_Y,
    TILT_MARGIN,
    TUMBLED,
    TWO_PI,
    params_values,
)
from .params import HorizonParams

__all__ = [
    "COMPILED",
    "HAS_PREV",
    "PARAMS_SIZE",
    "PI",
    "PREV_AX",
    "PREV_AY",
    "PREV_ERECT",
    "PREV_W",
    "PURE_PYTHON_ENV",
    "P_ALPHA",
    "P_COMP_COS",
    "P_COMP_SIN",
    "P_EPS",
    "P_FMIN",
    "P_FORE_AFT",
    "P_PLIM",
    "P_RLIM",
    "STATE_SIZE",
    "STEP_SIGNATURE",
    "STOP_MARGIN",
    "S_X",
    "S_Y",
    "S_Z",
    "TILT_MARGIN",
    "TUMBLED",
    "TWO_PI",
    "T_X",
    "T_Y",
    "integrate",
    "jit",
    "latch",
    "params_array",
    "step_state",
    "stops",
    "wrap",
]

#: :func:`step_state`'s numba signature, compiled (or loaded from the cache) at import.
STEP_SIGNATURE = (
    "UniTuple(float64, 14)(float64[::1], float64[::1], float64, float64, float64, float64, float64,"
    " float64, float64, float64, float64)"
)

_COMPILED = _compile_functions(
    [
        erection.wrap,
        erection.rate,
        integration.rk4,
        integration.integrate,
        indication.body_to_heading,
        indication.indicated,
        indication.spin_axis_from_gimbals,
        indication.stops,
        indication.latch,
        step.advance,
        step.step_state,
    ],
    {"step_state": STEP_SIGNATURE},
)

#: :func:`.erection.wrap` compiled: an angle wrapped to [-pi, pi).
wrap = _COMPILED["wrap"]
#: :func:`.integration.integrate` compiled: RK4 over a step, split at a saturation switch.
integrate = _COMPILED["integrate"]
#: :func:`.indication.stops` compiled: the indicated attitude and the gimbal stops.
stops = _COMPILED["stops"]
#: :func:`.indication.latch` compiled: the saturation flags and the tumble latch.
latch = _COMPILED["latch"]
#: :func:`.step.step_state` compiled: one step on a ``float64`` state array, updated in place.
step_state = _COMPILED["step_state"]


def params_array(params: HorizonParams) -> np.ndarray:
    """The parameters as the compiled step reads them (:func:`~.layout.params_values`), ``float64``.

    Parameters
    ----------
    params
        The instrument's parameters.
    """
    return np.array(params_values(params), dtype=np.float64)
