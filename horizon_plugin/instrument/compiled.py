"""The gyro horizon on the compiled step: a drop-in for the pure-Python reference.

:class:`CompiledGyroHorizon` is :class:`~horizon_plugin.instrument.gyro.GyroHorizon` (the same
constructor, ``step``, ``reset``, ``spin_axis``, ``tumbled``, ``params`` and options' input
transforms, :class:`~horizon_plugin.instrument.gyro.InstrumentBase`) on
:func:`horizon_plugin.instrument.kernel.step_state`, the same step compiled, with its state in
one ``float64`` workspace; :func:`make_instrument` returns it, or the reference when numba is not
installed or ``HORIZON_PURE_PYTHON=1`` is set. :func:`flight_loop` runs a whole flight's steps in
one compiled loop.
"""

from __future__ import annotations

import numpy as np

from horizon_plugin.core.samples import FdmSample, option_inputs

from .gyro import REGIME_OF_INDEX, GyroHorizon, HorizonParams, InstrumentBase, bad_input_message
from .kernel import COMPILED, P_EPS, PARAMS_SIZE, STATE_SIZE, TUMBLED, jit, step_state

__all__ = [
    "SCALE_OFFSET",
    "SCALE_SIZE",
    "CompiledGyroHorizon",
    "flight_loop",
    "flight_outputs",
    "make_instrument",
]

#: Where the co-simulation's input scale starts in :attr:`CompiledGyroHorizon.workspace`, and its size.
SCALE_OFFSET = STATE_SIZE + PARAMS_SIZE
SCALE_SIZE = 20


class CompiledGyroHorizon(InstrumentBase):
    """The gyro horizon on the compiled step: a drop-in for :class:`~.gyro.GyroHorizon`.

    Parameters
    ----------
    params
        Instrument parameters; the paper's defaults if omitted.
    spin_axis
        Initial spin axis (right, forward, up) in the heading frame; erect by default. It is
        normalized.

    Notes
    -----
    The reference's step function compiled, so the same outputs to the rounding of the
    transcendental functions (LLVM's calls into the C math library instead of CPython's
    :mod:`math`). Without numba the same functions run interpreted (slowly); use
    :func:`make_instrument` to get the reference there instead.
    """

    __slots__ = ("_ws",)
    _step_state = staticmethod(step_state)

    def _arrays(self, params: list[float]) -> tuple[np.ndarray, np.ndarray]:
        #: state, parameters and the co-simulation's input scale in one array (:attr:`workspace`)
        self._ws = np.zeros(SCALE_OFFSET + SCALE_SIZE, dtype=np.float64)
        self._ws[STATE_SIZE:SCALE_OFFSET] = params
        return self._ws[:STATE_SIZE], self._ws[STATE_SIZE:SCALE_OFFSET]

    @property
    def workspace(self) -> np.ndarray:
        """The state, the parameters and the co-simulation's input scale, one array.

        The state (:data:`~horizon_plugin.instrument.kernel.STATE_SIZE`) first, updated in place by every
        step, then the parameters (:func:`~horizon_plugin.instrument.kernel.params_array`), then
        :data:`SCALE_SIZE` values from :data:`SCALE_OFFSET` that
        :func:`horizon_plugin.loop.row_step.cosim_row` reads (the co-simulation's lean loop sets
        them); one array, so that the compiled row step takes one argument for all three.
        """
        return self._ws

    def run_flight(self, samples: list[FdmSample], dt_s: float) -> dict[str, np.ndarray]:
        """Step through a recorded flight from this state, the loop compiled (:func:`flight_outputs`).

        Parameters
        ----------
        samples
            The flight, one sample per step (the first only evaluates).
        dt_s
            The step, s.

        Returns
        -------
        dict
            :class:`~horizon_plugin.instrument.gyro.HorizonOutput`'s fields as arrays.
        """
        n = len(samples)
        params = self.params
        rows = np.empty((n, _INPUT_COLUMNS))
        p = params
        options = p.transforms_inputs
        k = 0
        try:
            if not options and n:
                cols = list(zip(*samples))
                f = np.array(cols[8], dtype=np.float64).reshape(n, 3)
                rows[:, 0] = dt_s
                rows[0, 0] = 0.0
                rows[:, 1] = cols[7]
                rows[:, 2:5] = f
                rows[:, 5] = cols[1]
                rows[:, 6] = cols[2]
                rows[:, 7:9] = 0.0
                rows[:, 9] = p.eps_per_s
                rows[:, 10] = 0.0
            for k, s in enumerate(samples if options else ()):
                f3 = s.specific_force_body_m_s2
                h, w, fx, fy, fz, hx, hy, eps, self._n, slow, rates = self.inputs(
                    0.0 if k == 0 else dt_s, s.turn_rate_rad_s, f3[0], f3[1], f3[2], **option_inputs(s)
                )
                if rates is not None:
                    self._prev_rates = rates
                rows[k] = (h, w, fx, fy, fz, s.roll_rad, s.pitch_rad, hx, hy, eps, 1.0 if slow else 0.0)
        except ValueError as exc:
            raise ValueError(f"step {k} (t = {samples[k].t_s:.6f} s): {exc}") from None
        out = np.empty((n, 14))
        done = flight_loop(self._state, self._p, rows, out) if n else 0
        if done < n:
            r = rows[done]
            msg = bad_input_message(*(float(v) for v in r[:7]))
            raise ValueError(f"step {done} (t = {samples[done].t_s:.6f} s): {msg}")
        return {
            "indicated_roll_rad": out[:, 1],
            "indicated_pitch_rad": out[:, 2],
            "roll_error_rad": out[:, 3],
            "pitch_error_rad": out[:, 4],
            "tilt_rad": out[:, 5],
            "tilt_x_rad": out[:, 6],
            "tilt_y_rad": out[:, 7],
            "apparent_vertical_tilt_rad": out[:, 8],
            "regime": np.array(REGIME_OF_INDEX, dtype=np.int64)[out[:, 9].astype(np.int64)],
            "tumbled": out[:, 10] != 0.0,
            "spin_axis": out[:, 11:14],
        }


def make_instrument(
    params: HorizonParams | None = None, spin_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
) -> GyroHorizon | CompiledGyroHorizon:
    """The fastest available gyro horizon: compiled, or the pure-Python reference.

    The reference is returned when numba is not installed or ``HORIZON_PURE_PYTHON=1`` is set.

    Parameters
    ----------
    params
        Instrument parameters; the paper's defaults if omitted.
    spin_axis
        Initial spin axis (right, forward, up) in the heading frame.
    """
    if COMPILED:
        return CompiledGyroHorizon(params, spin_axis)
    return GyroHorizon(params, spin_axis)


#: The kernel's per-step inputs in :func:`flight_loop`'s ``inputs`` rows.
_INPUT_COLUMNS = 11  # dt, w, fx, fy, fz, roll, pitch, hx, hy, eps, slow


@jit()  # compiled (or loaded from the cache) on its first call
def flight_loop(state: np.ndarray, params: np.ndarray, inputs: np.ndarray, out: np.ndarray) -> int:
    """Every step of one flight on the compiled step, each step's row written into ``out``.

    ``inputs[k]`` holds the kernel's inputs of step ``k`` (dt, heading rate, specific force,
    roll, pitch, the frame's horizontal rotation, the erection constant, and 1.0 where the rotor
    is too slow), ``out[k]`` receives :func:`~horizon_plugin.instrument.kernel.step_state`'s 14 outputs.

    Returns
    -------
    int
        The number of steps done: ``len(inputs)``, or the index of the first step whose inputs
        the kernel refused (its row's status is 1.0, the state left as it was before it).
    """
    n = inputs.shape[0]
    for k in range(n):
        params[P_EPS] = inputs[k, 9]
        row = inputs[k]
        r = step_state(state, params, row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7], row[8])
        for j in range(14):
            out[k, j] = r[j]
        if r[0] != 0.0:
            return k
        if inputs[k, 10] != 0.0:
            state[TUMBLED] = 1.0
            out[k, 10] = 1.0
    return n


def flight_outputs(samples: list[FdmSample], dt_s: float, params: HorizonParams) -> dict[str, np.ndarray]:
    """The instrument's outputs over a recorded flight as columns, the loop compiled.

    Equal, value for value, to stepping :class:`CompiledGyroHorizon` through the samples as the
    co-simulation does (:func:`horizon_plugin.loop.runner.step_instrument`; the first step only
    evaluates): the options' input transforms are the same method (:meth:`CompiledGyroHorizon.inputs`),
    run first for every step, and the kernel's steps then run in one compiled loop.

    Parameters
    ----------
    samples
        The flight, one sample per step.
    dt_s
        The step, s.
    params
        Instrument parameters.

    Returns
    -------
    dict
        :class:`~horizon_plugin.instrument.gyro.HorizonOutput`'s fields as arrays (``spin_axis`` ``(n, 3)``).

    Raises
    ------
    ValueError
        An input the instrument refuses, with the step and its time (as the step loop raises it).
    """
    return CompiledGyroHorizon(params).run_flight(samples, dt_s)
