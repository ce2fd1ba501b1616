"""The step's state and parameters as flat arrays: the index of each value, and the parameters' values."""

from __future__ import annotations

import math

from .params import HorizonParams

__all__ = [
    "HAS_PREV",
    "PARAMS_SIZE",
    "PI",
    "PREV_AX",
    "PREV_AY",
    "PREV_ERECT",
    "PREV_W",
    "P_ALPHA",
    "P_COMP_COS",
    "P_COMP_SIN",
    "P_EPS",
    "P_FMIN",
    "P_FORE_AFT",
    "P_PLIM",
    "P_RLIM",
    "STATE_SIZE",
    "STOP_MARGIN",
    "S_X",
    "S_Y",
    "S_Z",
    "TILT_MARGIN",
    "TUMBLED",
    "TWO_PI",
    "T_X",
    "T_Y",
    "params_values",
]

PI = math.pi
TWO_PI = 2.0 * math.pi

# the state (one float64 array compiled, a list in plain Python)
S_X, S_Y, S_Z = 0, 1, 2  #: spin axis (right, forward, up), unit
T_X, T_Y = 3, 4  #: atan2(sx, sz), atan2(sy, sz) of the spin axis, rad
TUMBLED = 5  #: 1.0 while tumbled
HAS_PREV = 6  #: 1.0 once a step was taken (the previous inputs are valid)
PREV_W, PREV_AX, PREV_AY, PREV_ERECT = 7, 8, 9, 10  #: previous heading rate, apparent vertical, erect
STATE_SIZE = 11

#: Margin of the batch's "certainly inside the gimbal stops" test (sine of pitch, relative tangent of roll).
STOP_MARGIN = 1e-6
#: Margin of the batch's "certainly below the largest tilt" test (sine of the angle between them).
TILT_MARGIN = 1e-12

# the parameters (one float64 array compiled, a list in plain Python)
P_EPS, P_ALPHA, P_FMIN, P_PLIM, P_RLIM = 0, 1, 2, 3, 4
P_COMP_COS, P_COMP_SIN = 5, 6  #: cosine and sine of the compensating tilt
P_FORE_AFT = 7  #: 1.0 with the fore-aft erection, 0.0 without (lateral erection only)
PARAMS_SIZE = 8


def params_values(params: HorizonParams) -> list[float]:
    """The parameters as the step reads them, in the order of the ``P_*`` indices.

    Parameters
    ----------
    params
        The instrument's parameters.

    Returns
    -------
    list of float
        ``[eps_per_s, alpha_rad, min_specific_force_m_s2, pitch_limit_rad, roll_limit_rad,
        cos(compensating_tilt_rad), sin(compensating_tilt_rad), fore_aft]``.
    """
    return [
        params.eps_per_s,
        params.alpha_rad,
        params.min_specific_force_m_s2,
        params.pitch_limit_rad,
        params.roll_limit_rad,
        math.cos(params.compensating_tilt_rad),
        math.sin(params.compensating_tilt_rad),
        1.0 if params.fore_aft_erection else 0.0,
    ]
