"""The gyro horizon on the compiled step: a drop-in for the pure-Python reference.

:class:`CompiledGyroHorizon` has :class:`~horizon_plugin.instrument.gyro.GyroHorizon`'s constructor,
``step``, ``reset``, ``spin_axis``, ``tumbled`` and ``params``, and steps on
:func:`horizon_plugin.instrument.kernel.step_state`; :func:`make_instrument` returns it, or the reference
when numba is not installed or ``HORIZON_PURE_PYTHON=1`` is set, . The instrument's options
run on the compiled step too: *location* is an input transform
(:func:`horizon_plugin.instrument.mounting.specific_force_at`), applied here before the compiled step exactly
as the reference applies it before its own; *inertial rotation* corrects the heading rate and
hands the frame's horizontal rotation (:func:`horizon_plugin.instrument.mounting.frame_rate`) to the
kernel's rate, as the reference does.
"""

from __future__ import annotations

import math

import numpy as np

from horizon_plugin.core.samples import FdmSample, option_inputs

from .gyro import REGIME_OF_INDEX, GyroHorizon, HorizonOutput, HorizonParams, bad_input_message, rotor_state
from .kernel import (
    COMPILED,
    P_EPS,
    PARAMS_SIZE,
    S_X,
    S_Y,
    S_Z,
    STATE_SIZE,
    T_X,
    T_Y,
    TUMBLED,
    check_layout,
    jit,
    params_array,
    step_state,
)
from .mounting import frame_rate, located_inputs, specific_force_at

__all__ = [
    "SCALE_OFFSET",
    "SCALE_SIZE",
    "CompiledGyroHorizon",
    "flight_loop",
    "flight_outputs",
    "make_instrument",
]


# numba caches this module's compiled code by this file alone: the kernel's layout it compiles in
# is restated here (kernel.check_layout), so that a change there means a change here
check_layout(__name__, (math.pi, 2 * math.pi, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 1e-06, 1e-12, 0, 1, 2, 3, 4, 5, 6, 7, 8))  # fmt: skip


class CompiledGyroHorizon:
    """The gyro horizon on the compiled step: a drop-in for :class:`~horizon_plugin.instrument.gyro.GyroHorizon`.

    Parameters
    ----------
    params
        Instrument parameters; the paper's defaults if omitted.
    spin_axis
        Initial spin axis (right, forward, up) in the heading frame; erect by default. It is
        normalized.

    Notes
    -----
    Same constructor, :meth:`step`, :meth:`reset`, :attr:`spin_axis` and :attr:`tumbled` as the
    reference, and the same outputs to rounding of the transcendental functions (tested to
    1e-12 rad). Without numba the same functions run interpreted (slowly); use
    :func:`make_instrument` to get the reference there instead.
    """

    __slots__ = ("_n", "_p", "_plain", "_prev_rates", "_state", "_ws", "params")

    def __init__(
        self,
        params: HorizonParams | None = None,
        spin_axis: tuple[float, float, float] = (0.0, 0.0, 1.0),
    ) -> None:
        self.params = params if params is not None else HorizonParams()
        #: state, parameters and the co-simulation's input scale in one array (:attr:`workspace`)
        self._ws = np.zeros(SCALE_OFFSET + SCALE_SIZE, dtype=np.float64)
        self._p = self._ws[STATE_SIZE:SCALE_OFFSET]
        self._p[:] = params_array(self.params)
        p = self.params
        #: no option that transforms the inputs (the compensating tilt and lateral-only erection act in the kernel)
        self._plain = not p.transforms_inputs
        self._prev_rates: tuple[float, float, float] | None = None
        self._n = self.params.initial_rotor_speed_frac
        # the reference's validation and normalization of the spin axis
        sx, sy, sz = GyroHorizon(self.params, spin_axis).spin_axis
        self._state = self._ws[:STATE_SIZE]
        self._state[S_X : S_Z + 1] = (sx, sy, sz)
        self._state[T_X] = math.atan2(sx, sz)
        self._state[T_Y] = math.atan2(sy, sz)

    @property
    def spin_axis(self) -> tuple[float, float, float]:
        """The spin axis (right, forward, up) in the heading frame, unit."""
        s = self._state
        return (float(s[S_X]), float(s[S_Y]), float(s[S_Z]))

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

    @property
    def tumbled(self) -> bool:
        """True while the gyro is tumbled (latched at a gimbal stop, cleared on re-erection)."""
        return bool(self._state[TUMBLED] != 0.0)

    @tumbled.setter
    def tumbled(self, value: bool) -> None:
        self._state[TUMBLED] = 1.0 if value else 0.0

    @property
    def rotor_speed_frac(self) -> float:
        """The rotor's speed, fraction of full (always 1 without the rotor option)."""
        return self._n if self.params.rotor_model else 1.0

    def reset(self, spin_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)) -> None:
        """Cage and release the gyro: set the spin axis and clear ``tumbled`` (at any rotor speed)."""
        n = self._n
        self.__init__(self.params, spin_axis)  # type: ignore[misc]
        self._n = n

    def step(
        self,
        dt_s: float,
        turn_rate_rad_s: float,
        specific_force_x_m_s2: float,
        specific_force_y_m_s2: float,
        specific_force_z_m_s2: float,
        roll_rad: float,
        pitch_rad: float,
        body_rates_rad_s: tuple[float, float, float] | None = None,
        body_accel_rad_s2: tuple[float, float, float] | None = None,
        heading_rad: float = 0.0,
        ground_speed_m_s: float = 0.0,
        altitude_m: float = 0.0,
        suction_inhg: float | None = None,
    ) -> HorizonOutput:
        """Advance the gyro by ``dt_s`` and return what it indicates (:meth:`GyroHorizon.step`).

        Parameters
        ----------
        dt_s
            Step, s (> 0; 0 only re-evaluates the indication).
        turn_rate_rad_s
            True heading rate, rad/s, positive to the right.
        specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2
            Specific force in body axes (forward, right, down), accelerometer sign, at the end
            of the step.
        roll_rad, pitch_rad
            True Euler roll and pitch at the end of the step.
        body_rates_rad_s, body_accel_rad_s2
            Body rates and angular accelerations, read only with the location option
            (:meth:`GyroHorizon.step`).
        heading_rad, ground_speed_m_s, altitude_m
            Heading, speed over the ground and height, inertial-rotation option only.
        suction_inhg
            The suction, inHg, rotor option only.

        Raises
        ------
        ValueError
            If an input is NaN or infinite (naming the field), or ``dt_s < 0``: the reference's
            message, and the state is left as it was.
        """
        n1, slow, rates = self._n, False, None
        if self._plain:  # no option transforms the inputs: the kernel takes them as given
            w, fx, fy, fz, hx, hy = turn_rate_rad_s, specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2, 0.0, 0.0  # fmt: skip
        else:
            dt_s, w, fx, fy, fz, hx, hy, eps, n1, slow, rates = self.inputs(
                dt_s,
                turn_rate_rad_s,
                specific_force_x_m_s2,
                specific_force_y_m_s2,
                specific_force_z_m_s2,
                body_rates_rad_s,
                body_accel_rad_s2,
                heading_rad,
                ground_speed_m_s,
                altitude_m,
                suction_inhg,
            )
            self._p[P_EPS] = eps
        r = step_state(self._state, self._p, dt_s, w, fx, fy, fz, roll_rad, pitch_rad, hx, hy)
        if r[0] != 0.0:
            raise ValueError(bad_input_message(dt_s, w, fx, fy, fz, roll_rad, pitch_rad))
        if rates is not None:
            self._prev_rates = rates
        self._n = n1
        if slow:
            self._state[TUMBLED] = 1.0
        return HorizonOutput(
            r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], REGIME_OF_INDEX[int(r[9])], r[10] != 0.0 or slow, (r[11], r[12], r[13])
        )  # fmt: skip

    def inputs(
        self,
        dt_s: float,
        turn_rate_rad_s: float,
        specific_force_x_m_s2: float,
        specific_force_y_m_s2: float,
        specific_force_z_m_s2: float,
        body_rates_rad_s: tuple[float, float, float] | None = None,
        body_accel_rad_s2: tuple[float, float, float] | None = None,
        heading_rad: float = 0.0,
        ground_speed_m_s: float = 0.0,
        altitude_m: float = 0.0,
        suction_inhg: float | None = None,
    ) -> tuple[
        float, float, float, float, float, float, float, float, float, bool, tuple[float, float, float] | None
    ]:
        """The options' input transforms of a step, before the kernel (the state is not changed).

        Parameters
        ----------
        dt_s, turn_rate_rad_s, specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2
            As :meth:`step`'s.
        body_rates_rad_s, body_accel_rad_s2, heading_rad, ground_speed_m_s, altitude_m, suction_inhg
            As :meth:`step`'s: read only by the options that want them.

        Returns
        -------
        tuple
            ``(dt_s, turn_rate_rad_s, fx, fy, fz, hx, hy, eps_per_s, rotor_speed_frac, slow,
            rates)``: the kernel's inputs of the step, the erection constant over it, the rotor's
            speed at its end and whether it is too slow, and the body rates the location option
            keeps for the next step (``None`` without it).
        """
        rates = None
        hx = hy = 0.0
        n1 = self._n
        slow = False
        eps = self.params.eps_per_s
        if self.params.rotor_model and math.isfinite(dt_s) and dt_s >= 0.0:
            eps, n1, slow = rotor_state(self.params, self._n, dt_s, suction_inhg)
        if self.params.inertial_rotation:
            motion = (heading_rad, ground_speed_m_s, altitude_m)
            if not all(math.isfinite(v) for v in motion):
                raise ValueError(f"instrument input (heading_rad, ground_speed_m_s, altitude_m) = {motion!r}")
            fr, ff, fu = frame_rate(self.params.latitude_rad, *motion)
            hx, hy = -fr, -ff
            turn_rate_rad_s = turn_rate_rad_s - fu
        if self.params.located and all(
            math.isfinite(v)
            for v in (dt_s, specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2)
        ):
            rates, accel = located_inputs(self._prev_rates, dt_s, body_rates_rad_s, body_accel_rad_s2)
            specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2 = specific_force_at(
                (specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2),
                rates,
                accel,
                self.params.position_m,
            )
        return (
            dt_s,
            turn_rate_rad_s,
            specific_force_x_m_s2,
            specific_force_y_m_s2,
            specific_force_z_m_s2,
            hx,
            hy,
            eps,
            n1,
            slow,
            rates,
        )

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


#: Where the co-simulation's input scale starts in :attr:`CompiledGyroHorizon.workspace`, and its size.
SCALE_OFFSET = STATE_SIZE + PARAMS_SIZE
SCALE_SIZE = 20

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
        r = step_state(
            state, params, inputs[k, 0], inputs[k, 1], inputs[k, 2], inputs[k, 3], inputs[k, 4],
            inputs[k, 5], inputs[k, 6], inputs[k, 7], inputs[k, 8],
        )  # fmt: skip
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
