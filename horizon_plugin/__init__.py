"""horizon_plugin: how wrong an air-driven gyro horizon reads in a turn.

The public API, imported lazily (``import horizon_plugin`` loads none of jsbsim, numba, scipy
or matplotlib):

- :class:`GyroHorizon`, :class:`HorizonParams`, :class:`HorizonOutput`: the instrument, its
  parameters and one step's indication (:mod:`horizon_plugin.instrument.gyro`);
- :func:`attach`: the instrument on a user's own ``jsbsim.FGFDMExec``, one ``step()`` a frame
  (:mod:`horizon_plugin.analysis.runs`);
- :func:`run_script`: any JSBSim script flown with the instrument, its manoeuvre stated or found
  from the flight (:mod:`horizon_plugin.analysis.runs`);
- :func:`read_log`: a log's run description and topics as numpy columns (:mod:`horizon_plugin.log`);
- :func:`regime_name`: the Roman name of a regime number (1-4) for text.

Beneath them: the founding paper (:mod:`horizon_plugin.paper.model`), the paper's linear-ramp turn
entry (:mod:`horizon_plugin.paper.ramp`), the JSBSim co-simulation (:mod:`horizon_plugin.flight`),
the MCAP logs (:mod:`horizon_plugin.log`) and the study that compares them
(:mod:`horizon_plugin.study.run`).
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

#: Each public name and the module it is defined in (imported on first use).
_API = {
    "GyroHorizon": "horizon_plugin.instrument.gyro",
    "HorizonOutput": "horizon_plugin.instrument.gyro",
    "HorizonParams": "horizon_plugin.instrument.params",
    "attach": "horizon_plugin.analysis.runs",
    "read_log": "horizon_plugin.log",
    "regime_name": "horizon_plugin.instrument.gyro",
    "run_script": "horizon_plugin.analysis.runs",
}

__all__ = ["GyroHorizon", "HorizonOutput", "HorizonParams", "attach", "read_log", "regime_name", "run_script"]


def __getattr__(name: str) -> Any:
    """The public names, each imported from its module on first use."""
    if name not in _API:
        raise AttributeError(f"module 'horizon_plugin' has no attribute {name!r}")
    value = getattr(importlib.import_module(_API[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
