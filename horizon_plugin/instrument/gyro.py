"""The Sperry air-driven gyro horizon in plain Python: :class:`GyroHorizon`, the step run uncompiled.

The state is the gyro's spin axis as a unit vector ``(sx, sy, sz)`` in the paper's frame: a level
frame that turns with the aircraft's heading, ``x`` to the right, ``y`` forward, ``z`` up. Each step

* the frame turns by the true heading rate (the paper's ``-mu' y`` and ``+mu' x`` terms),
* the pendulous vanes, fixed to the rotor housing whose lateral and fore-aft axes follow the
  heading, compare the spin axis with the *apparent* vertical (the direction of the specific
  force) separately about each housing axis and precess it toward that vertical at ``eps`` times
  the angle, saturating at ``eps * alpha`` (the paper's ``Jx/M`` and ``Jy/M``),
* the indicated roll and pitch are the aircraft's Euler roll and pitch measured from the gyro's
  vertical instead of the true one.

For small tilts the model reduces to the paper's equations

    dx/dt =  eps sat(theta - x) - mu' y
    dy/dt = -eps sat(y - y_a)   + mu' x

and beyond them it stays exact (rotations of a unit vector). With no specific force (free fall,
``|f|`` below ``HorizonParams.min_specific_force_m_s2``) the vanes feel no vertical and there is
no erection. The equations are those of :mod:`.step` (:mod:`.erection`, :mod:`.integration`,
:mod:`.indication`), the same functions :mod:`.kernel` compiles; this module adds the options'
input transforms (:mod:`.mounting`) and the outputs, and imports neither numba nor numpy.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

from .indication import apparent_vertical, indicated_attitude
from .layout import P_EPS, S_X, S_Y, S_Z, STATE_SIZE, T_X, T_Y, TUMBLED, params_values
from .mounting import frame_rate, located_inputs, rotor_erection, rotor_speed, specific_force_at
from .params import HorizonParams
from .step import step_state

__all__ = [
    "REGIME_NAMES",
    "REGIME_OF_INDEX",
    "GyroHorizon",
    "HorizonOutput",
    "HorizonParams",
    "InstrumentBase",
    "apparent_vertical",
    "bad_input_message",
    "indicated_attitude",
    "regime_name",
    "rotor_state",
]

#: The paper's regimes (Table 1) by number, as the logs, the FMU and the published property give
#: them: regime ``n`` is ``REGIME_NAMES[n - 1]`` (I: no vane port saturated, II: y, III: both, IV: x).
REGIME_NAMES = ("I", "II", "III", "IV")
#: The regime number of each saturation index ``2 * x_saturated + y_saturated``.
REGIME_OF_INDEX = (1, 2, 4, 3)


def regime_name(regime: int) -> str:
    """The Roman name of a regime number, for text.

    Parameters
    ----------
    regime
        1-4 (:attr:`HorizonOutput.regime`); anything else raises ``ValueError``.

    Returns
    -------
    str
        ``"I"``, ``"II"``, ``"III"`` or ``"IV"``.
    """
    if regime not in (1, 2, 3, 4):
        raise ValueError(f"regime {regime!r}: expected a number 1-4")
    return REGIME_NAMES[int(regime) - 1]


class HorizonOutput(NamedTuple):
    """What the instrument indicates after a step (rad), and its internal quantities.

    ``regime``: the paper's regime as its number 1-4, as logged and in the FMU (:func:`regime_name`: I-IV).
    """

    indicated_roll_rad: float
    indicated_pitch_rad: float
    roll_error_rad: float
    pitch_error_rad: float
    tilt_rad: float
    tilt_x_rad: float
    tilt_y_rad: float
    apparent_vertical_tilt_rad: float
    regime: int
    tumbled: bool
    spin_axis: tuple[float, float, float]


_INPUT_FIELDS = (
    "dt_s",
    "turn_rate_rad_s",
    "specific_force_x_m_s2",
    "specific_force_y_m_s2",
    "specific_force_z_m_s2",
    "roll_rad",
    "pitch_rad",
)


def rotor_state(
    params: HorizonParams, speed_frac: float, dt_s: float, suction_inhg: float | None
) -> tuple[float, float, bool]:
    """The rotor option's step: the erection constant, the speed, whether too slow.

    Parameters
    ----------
    params
        The instrument's parameters.
    speed_frac
        The rotor's speed at the step's start, fraction of full.
    dt_s
        The step, s.
    suction_inhg
        The step's suction, inHg (``None``: ``params.suction_inhg``).

    Returns
    -------
    eps_per_s, speed_frac, slow
        The erection constant over the step, the speed at its end, and whether the rotor is
        below ``params.min_rotor_speed_frac``.
    """
    s = params.suction_inhg if suction_inhg is None else float(suction_inhg)
    if not (math.isfinite(s) and s >= 0.0):
        raise ValueError(f"instrument input suction_inhg = {suction_inhg!r}: expected a finite number >= 0")
    ratio = s / params.normal_suction_inhg
    if dt_s > 0.0:
        speed_frac = rotor_speed(speed_frac, ratio, dt_s, params.spin_up_time_s, params.run_down_time_s)
    eps = rotor_erection(params.eps_per_s, ratio, speed_frac, params.min_rotor_speed_frac)
    return eps, speed_frac, speed_frac < params.min_rotor_speed_frac


def bad_input_message(*values: float) -> str:
    """The one-line error for a step's inputs: the first non-finite one, named (or the step's dt)."""
    for name, value in zip(_INPUT_FIELDS, values):
        if not math.isfinite(value):
            return f"instrument input {name} = {value!r}: expected a finite number"
    return f"instrument input dt_s = {values[0]!r}: expected a step >= 0 s"


def _unit(spin_axis: tuple[float, float, float]) -> tuple[float, float, float]:
    """The spin axis normalised; ``ValueError`` unless finite and non-zero."""
    sx, sy, sz = (float(v) for v in spin_axis)
    n = math.sqrt(sx * sx + sy * sy + sz * sz)
    if not (math.isfinite(n) and n > 0):
        raise ValueError(f"spin_axis: got {spin_axis!r}, expected a finite non-zero vector")
    return sx / n, sy / n, sz / n


class InstrumentBase:
    """The instrument around one step function: the state, the options' inputs, the outputs.

    A subclass gives the step function (:attr:`_step_state`, :func:`~.step.step_state` plain or
    compiled) and the arrays it runs on (:meth:`_arrays`).
    """

    __slots__ = ("_n", "_p", "_plain", "_prev_rates", "_state", "params")
    _step_state: Callable[..., tuple[float, ...]]

    def __init__(
        self,
        params: HorizonParams | None = None,
        spin_axis: tuple[float, float, float] = (0.0, 0.0, 1.0),
    ) -> None:
        self.params = params if params is not None else HorizonParams()
        sx, sy, sz = _unit(spin_axis)
        self._state, self._p = self._arrays(params_values(self.params))
        #: no option transforms the inputs (the compensating tilt and lateral-only erection act in the step)
        self._plain = not self.params.transforms_inputs
        self._prev_rates: tuple[float, float, float] | None = None
        self._n = self.params.initial_rotor_speed_frac  # the rotor's speed, fraction of full (rotor option)
        self._state[S_X] = sx
        self._state[S_Y] = sy
        self._state[S_Z] = sz
        self._state[T_X] = math.atan2(sx, sz)
        self._state[T_Y] = math.atan2(sy, sz)

    def _arrays(self, params: list[float]) -> tuple[Any, Any]:
        """The state (zeros, :data:`~.layout.STATE_SIZE`) and the parameters, as the step reads them."""
        raise NotImplementedError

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
        """Advance the gyro by ``dt_s`` and return what it indicates.

        Parameters
        ----------
        dt_s
            Step, s (> 0; 0 only re-evaluates the indication).
        turn_rate_rad_s
            True heading rate, rad/s, positive to the right.
        specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2
            Specific force in body axes (forward, right, down), accelerometer
            sign (level flight: ``(0, 0, -g)``), at the end of the step.
        roll_rad, pitch_rad
            True Euler roll (right wing down positive) and pitch (nose up
            positive) at the end of the step.
        body_rates_rad_s
            Body rates ``(p, q, r)`` at the end of the step, rad/s; read only with the *location*
            option (``params.position_m`` away from the CG). ``None``: zero.
        body_accel_rad_s2
            Body angular accelerations, rad/s^2, location option only. ``None``: the rates'
            change over the step divided by ``dt_s`` (the derivative of the linearly
            interpolated rates; zero on the first step).
        heading_rad, ground_speed_m_s, altitude_m
            True heading, speed over the ground and height, read only with the *inertial
            rotation* option (the transport rate).
        suction_inhg
            The air supply's suction, inHg, read only with the *rotor* option (``None``:
            ``params.suction_inhg``).

        Raises
        ------
        ValueError
            If an input is NaN or infinite (naming the field), or ``dt_s < 0``; the state is
            left as it was.
        """
        n1, slow, rates = self._n, False, None
        if self._plain:  # no option transforms the inputs: the step takes them as given
            w, hx, hy = turn_rate_rad_s, 0.0, 0.0
            fx, fy, fz = specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2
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
        r = self._step_state(self._state, self._p, dt_s, w, fx, fy, fz, roll_rad, pitch_rad, hx, hy)
        if r[0] != 0.0:
            raise ValueError(bad_input_message(dt_s, w, fx, fy, fz, roll_rad, pitch_rad))
        if rates is not None:
            self._prev_rates = rates
        self._n = n1
        if slow:  # the rotor too slow to hold a vertical: the indication is not to be trusted
            self._state[TUMBLED] = 1.0
        regime = REGIME_OF_INDEX[int(r[9])]
        tumbled = r[10] != 0.0 or slow
        return HorizonOutput(
            r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], regime, tumbled, (r[11], r[12], r[13])
        )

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
        """The options' input transforms of a step, before the step's equations (the state is not changed).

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
            rates)``: the step's inputs, the erection constant over it, the rotor's speed at its
            end and whether it is too slow, and the body rates the location option keeps for the
            next step (``None`` without it).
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


class GyroHorizon(InstrumentBase):
    """The gyro horizon: state, and one :meth:`step` per simulation step, in plain Python.

    Parameters
    ----------
    params
        Instrument parameters; the paper's defaults if omitted.
    spin_axis
        Initial spin axis (right, forward, up) in the heading frame; erect
        (``(0, 0, 1)``) by default. It is normalized.

    Notes
    -----
    The step (:func:`~horizon_plugin.instrument.step.step_state`, run uncompiled) is a
    fourth-order Runge-Kutta step over ``dt_s`` with the inputs (heading rate and
    apparent-vertical angles) interpolated linearly between the previous step's and this step's
    values, so the instrument is second order in its sampled inputs. When a vane port opens or
    closes fully within the step (a regime switch) the step is split at the switch, located by
    linear interpolation of the switching functions, so the kink of the saturation is not stepped
    over. Gimbal stops: when the indicated pitch or roll passes its limit the spin axis is
    dragged with the case (clamped to the limit) and ``tumbled`` latches; it clears once the gyro
    has re-erected to within ``alpha`` of the apparent vertical inside both limits.
    """

    __slots__ = ()
    _step_state = staticmethod(step_state)

    def _arrays(self, params: list[float]) -> tuple[list[float], list[float]]:
        return [0.0] * STATE_SIZE, params
