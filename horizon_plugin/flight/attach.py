"""The gyro horizon attached to a user's own JSBSim FDM: one :meth:`AttachedHorizon.step` a frame.

:class:`AttachedHorizon` couples the instrument to an ``FGFDMExec`` the user loads and flies
(``horizon_plugin.attach`` makes one, with its log). Each :meth:`~AttachedHorizon.step`, called
after ``fdm.run()``, reads the frame as the co-simulation does
(:meth:`~horizon_plugin.flight.tree.StateNodes.sample`: after ``run()`` the state and the total
forces belong to the same instant, see :mod:`horizon_plugin.flight.cosim`), steps the instrument
on it, publishes the indication under ``instrumentation/gyro-horizon/`` and, if a log is open,
hands it the step's row.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import RunFailedError, UserInputError
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import HorizonOutput
from horizon_plugin.instrument.params import HorizonParams
from horizon_plugin.instrument.rows import ROW_SIZE, step_row
from horizon_plugin.loop.row_step import published_row
from horizon_plugin.loop.runner import instrument_step

from .cosim import RunLog
from .jsbsim_env import jsbsim
from .tree import StateNodes

__all__ = ["AttachedHorizon"]


class AttachedHorizon:
    """The instrument attached to an FDM (made by ``horizon_plugin.attach``); a context manager.

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        The user's FDM, its aircraft loaded and, usually, ``run_ic()`` called.
    params
        The instrument's parameters; the paper's defaults if omitted.
    open_log
        Opens the attachment's log from its run description (:meth:`run_description`); ``None``:
        no log.

    Notes
    -----
    The first :meth:`step` starts the gyro erect on that frame; each later one integrates over
    the simulated time since the last (one frame's ``dt`` if called after every ``run()``).
    Times in the log run from that first step.
    """

    def __init__(
        self,
        fdm: Any,
        params: HorizonParams | None = None,
        open_log: Callable[[dict[str, Any]], RunLog] | None = None,
    ) -> None:
        if not isinstance(fdm, jsbsim.FGFDMExec):
            raise UserInputError(f"attach: expected a jsbsim.FGFDMExec, got {type(fdm).__name__}")
        if not fdm.get_model_name():
            raise UserInputError(
                "attach: the FDM has no aircraft loaded "
                "(call fdm.load_script(...) or fdm.load_model(...) first)"
            )
        pm = fdm.get_property_manager()
        if pm.hasNode(f"{P.OUT_PREFIX}/internal/int-sx"):
            raise UserInputError(
                f"attach: aircraft {fdm.get_model_name()} carries the exported gyro-horizon system, which "
                f"publishes {P.OUT_PREFIX}/ itself (fly it with run_script, or load it without that system)"
            )
        from horizon_plugin.instrument.compiled import make_instrument

        self.params = params if params is not None else HorizonParams()
        self.fdm = fdm
        self.dt_s = float(fdm.get_delta_t())
        if not self.dt_s > 0.0:
            raise UserInputError(f"attach: the FDM's step dt = {self.dt_s!r} s, expected a positive step")
        self._nodes = StateNodes(fdm)
        self._nodes.bind(self.dt_s, -math.inf)
        self._publish = self._nodes.publisher()
        self._row = np.zeros((1, ROW_SIZE))
        self._step = instrument_step(make_instrument(self.params))
        self._t0_s: float | None = None
        self._k = -1
        self._out: HorizonOutput | None = None
        self._sample: FdmSample | None = None
        self._closed = False
        self._log = open_log(self.run_description()) if open_log is not None else None

    def run_description(self) -> dict[str, Any]:
        """The log's run description (``run.json``): the source, aircraft, step and instrument.

        Returns
        -------
        dict
            JSON-ready: ``source`` ``"jsbsim"``, ``attached`` true, the aircraft, ``dt_s``, the
            roll-in start (0: the user's flight has none known), the instrument and JSBSim's version.
        """
        return {
            "source": "jsbsim",
            "attached": True,
            "instrument_implementation": "python",
            "aircraft": self.fdm.get_model_name(),
            "dt_s": self.dt_s,
            "roll_in_start_s": 0.0,
            "instrument": self.params.to_dict(),
            "jsbsim_version": jsbsim.__version__,
            "specific_force": "CG, (aero + propulsion + ground forces) / mass (forces/f*-total-lbs), read "
            "after the same run() as the state they were computed from",
        }

    @property
    def output(self) -> HorizonOutput | None:
        """The last step's indication (``None`` before the first step)."""
        return self._out

    @property
    def sample(self) -> FdmSample | None:
        """The last step's truth and inputs, SI (``t_s`` from the first step; ``None`` before it)."""
        return self._sample

    def step(self) -> HorizonOutput:
        """Step the instrument to the frame the FDM holds now, publish and log it.

        A second call in the same frame returns the same output without stepping again.

        Returns
        -------
        HorizonOutput
            The indication of this frame (rad; ``regime`` 1-4).

        Raises
        ------
        UserInputError
            After :meth:`close`, if the FDM's time went back (``run_ic()`` again: attach anew), or
            if a frame was skipped while logging (a log holds one message a frame).
        RunFailedError
            If the frame's state is not finite (the flight diverged) or the log cannot be written.
        """
        if self._closed:
            raise UserInputError(
                "attach: step() after close(): this attachment is closed (attach the FDM again)"
            )
        t_s = float(self.fdm.get_sim_time())
        if self._t0_s is None:
            self._t0_s = t_s
        k = round((t_s - self._t0_s) / self.dt_s)
        if k < self._k:
            raise UserInputError(
                f"attach: the FDM's time went back to {t_s:.3f} s (run_ic() again?): attach the FDM again"
            )
        if k == self._k and self._out is not None:
            return self._out
        if self._log is not None and self._out is not None and k != self._k + 1:
            # a log holds one message a frame (its readers, replay and the Foxglove layout step by dt_s)
            raise UserInputError(
                f"attach: frame {k} follows frame {self._k} in a logged attachment: call step() after every "
                "fdm.run() when logging, or attach without a log to step over frames"
            )
        s, _status = self._nodes.sample(k)
        try:
            out = self._step(k, (k - self._k) * self.dt_s, s)
        except ValueError as exc:
            raise RunFailedError(f"attach: {exc}") from None
        row = self._row
        row[0] = step_row(s, out)
        self._publish(published_row(row[0]))
        if self._log is not None:
            self._log.write_block(k, row)
        self._k, self._out, self._sample = k, out, s
        return out

    def close(self, status: str = "complete", reason: str | None = None) -> None:
        """Finish the log (if any) and detach; later :meth:`step` calls are refused.

        Parameters
        ----------
        status
            The log's status, ``complete`` or ``incomplete``.
        reason
            Why an incomplete flight stopped.
        """
        if self._closed:
            return
        self._closed = True
        if self._log is not None:
            if status == "complete" or self._log.steps_written > 0:
                self._log.close(status, reason=reason)
            else:
                self._log.abort()  # nothing flown: no empty log at the path

    def __enter__(self) -> AttachedHorizon:
        return self

    def __exit__(self, exc_type: Any, exc: BaseException | None, tb: Any) -> None:
        if exc is None:
            self.close()
        else:
            self.close("incomplete", "interrupted" if isinstance(exc, KeyboardInterrupt) else str(exc))
