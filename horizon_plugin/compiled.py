"""The gyro horizon on the compiled step: a drop-in for the pure-Python reference.

:class:`CompiledGyroHorizon` has :class:`~horizon_plugin.instrument.GyroHorizon`'s constructor,
``step``, ``reset``, ``spin_axis``, ``tumbled`` and ``params``, and steps on
:func:`horizon_plugin.kernel.step_state`; :func:`make_instrument` returns it, or the reference
when numba is not installed or ``HORIZON_PURE_PYTHON=1`` is set, . The options of issue 16
run on the compiled step too: *location* is an input transform
(:func:`horizon_plugin.mounting.specific_force_at`), applied here before the compiled step exactly
as the reference applies it before its own; *inertial rotation* corrects the heading rate and
hands the frame's horizontal rotation (:func:`horizon_plugin.mounting.frame_rate`) to the
kernel's rate, as the reference does.
"""

from __future__ import annotations

import math

import numpy as np

from .instrument import REGIMES, GyroHorizon, HorizonOutput, HorizonParams, bad_input_message, rotor_state
from .kernel import (
    COMPILED,
    P_EPS,
    S_X,
    S_Y,
    S_Z,
    STATE_SIZE,
    T_X,
    T_Y,
    TUMBLED,
    params_array,
    step_state,
)
from .mounting import frame_rate, located_inputs, specific_force_at

__all__ = ["CompiledGyroHorizon", "make_instrument"]


class CompiledGyroHorizon:
    """The gyro horizon on the compiled step: a drop-in for :class:`~horizon_plugin.instrument.GyroHorizon`.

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

    __slots__ = ("_n", "_p", "_prev_rates", "_state", "params")

    def __init__(
        self,
        params: HorizonParams | None = None,
        spin_axis: tuple[float, float, float] = (0.0, 0.0, 1.0),
    ) -> None:
        self.params = params if params is not None else HorizonParams()
        self._p = params_array(self.params)
        self._prev_rates: tuple[float, float, float] | None = None
        self._n = self.params.initial_rotor_speed_frac
        # the reference's validation and normalization of the spin axis
        sx, sy, sz = GyroHorizon(self.params, spin_axis).spin_axis
        self._state = np.zeros(STATE_SIZE, dtype=np.float64)
        self._state[S_X : S_Z + 1] = (sx, sy, sz)
        self._state[T_X] = math.atan2(sx, sz)
        self._state[T_Y] = math.atan2(sy, sz)

    @property
    def spin_axis(self) -> tuple[float, float, float]:
        """The spin axis (right, forward, up) in the heading frame, unit."""
        s = self._state
        return (float(s[S_X]), float(s[S_Y]), float(s[S_Z]))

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
        rates = None
        hx = hy = 0.0
        n1 = self._n
        slow = False
        if self.params.rotor_model and math.isfinite(dt_s) and dt_s >= 0.0:
            eps, n1, slow = rotor_state(self.params, self._n, dt_s, suction_inhg)
            self._p[P_EPS] = eps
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
        r = step_state(
            self._state,
            self._p,
            dt_s,
            turn_rate_rad_s,
            specific_force_x_m_s2,
            specific_force_y_m_s2,
            specific_force_z_m_s2,
            roll_rad,
            pitch_rad,
            hx,
            hy,
        )
        if r[0] != 0.0:
            raise ValueError(
                bad_input_message(
                    dt_s,
                    turn_rate_rad_s,
                    specific_force_x_m_s2,
                    specific_force_y_m_s2,
                    specific_force_z_m_s2,
                    roll_rad,
                    pitch_rad,
                )
            )
        if rates is not None:
            self._prev_rates = rates
        self._n = n1
        if slow:
            self._state[TUMBLED] = 1.0
        return HorizonOutput(
            r[1],
            r[2],
            r[3],
            r[4],
            r[5],
            r[6],
            r[7],
            r[8],
            REGIMES[int(r[9])],
            r[10] != 0.0 or slow,
            (r[11], r[12], r[13]),
        )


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
