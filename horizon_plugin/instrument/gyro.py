"""The Sperry air-driven gyro horizon: pure math, no I/O.

The state is the gyro's spin axis as a unit vector ``(sx, sy, sz)`` in the
paper's frame: a level frame that turns with the aircraft's heading, ``x`` to
the right, ``y`` forward, ``z`` up. Each step

* the frame turns by the true heading rate (the paper's ``-mu' y`` and
  ``+mu' x`` terms),
* the pendulous vanes, fixed to the rotor housing whose lateral and fore-aft
  axes follow the heading, compare the spin axis with the *apparent* vertical
  (the direction of the specific force) separately about each housing axis and
  precess it toward that vertical at ``eps`` times the angle, saturating at
  ``eps * alpha`` (the paper's ``Jx/M`` and ``Jy/M``),
* the indicated roll and pitch are the aircraft's Euler roll and pitch measured
  from the gyro's vertical instead of the true one.

For small tilts the model reduces to the paper's equations

    dx/dt =  eps sat(theta - x) - mu' y
    dy/dt = -eps sat(y - y_a)   + mu' x

and beyond them it stays exact (rotations of a unit vector). Gimbal stops:
when the indicated pitch or roll passes its limit the rotor housing hits its
stop; the spin axis is then dragged with the case (clamped to the limit) and
``tumbled`` latches. It clears only when the gyro has re-erected to within
``alpha`` of the apparent vertical with both gimbals inside their limits.

With no specific force (free fall, ``|f|`` below
``HorizonParams.min_specific_force_m_s2``) the vanes feel no vertical and
there is no erection; the spin axis is then only carried round by the frame.

This module imports nothing but :mod:`math` and the pure :mod:`.params` and :mod:`.mounting`: it is the
hot path of every run and of every replay.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from .mounting import frame_rate, located_inputs, rotor_erection, rotor_speed, specific_force_at
from .params import HorizonParams

__all__ = [
    "REGIME_NAMES",
    "REGIME_OF_INDEX",
    "GyroHorizon",
    "HorizonOutput",
    "HorizonParams",
    "apparent_vertical",
    "bad_input_message",
    "indicated_attitude",
    "regime_name",
    "rotor_state",
]

TWO_PI = 2.0 * math.pi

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


def _wrap(angle_rad: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    if -math.pi <= angle_rad < math.pi:
        return angle_rad
    return (angle_rad + math.pi) % TWO_PI - math.pi


def apparent_vertical(
    fx_m_s2: float, fy_m_s2: float, fz_m_s2: float, roll_rad: float, pitch_rad: float
) -> tuple[float, float, float, float]:
    """The apparent vertical in the paper's frame.

    The specific force ``f`` (accelerometer sign, body axes forward-right-down;
    level flight gives ``(0, 0, -g)``) points along the apparent "up". It is
    rotated to the level heading frame by the true pitch and roll.

    Parameters
    ----------
    fx_m_s2, fy_m_s2, fz_m_s2
        The specific force in body axes (forward, right, down), m/s^2.
    roll_rad, pitch_rad
        The true roll and pitch.

    Returns
    -------
    ax, ay, az, norm
        Components (right, forward, up) of ``f`` in the heading frame, m/s^2,
        and its magnitude.
    """
    cphi = math.cos(roll_rad)
    sphi = math.sin(roll_rad)
    cth = math.cos(pitch_rad)
    sth = math.sin(pitch_rad)
    # body -> level FRD: R2(theta)^T R1(phi)^T f
    v1 = cphi * fy_m_s2 - sphi * fz_m_s2
    v2 = sphi * fy_m_s2 + cphi * fz_m_s2
    h_fwd = cth * fx_m_s2 + sth * v2
    h_down = -sth * fx_m_s2 + cth * v2
    return v1, h_fwd, -h_down, math.sqrt(v1 * v1 + h_fwd * h_fwd + h_down * h_down)


def indicated_attitude(
    sx: float, sy: float, sz: float, roll_rad: float, pitch_rad: float
) -> tuple[float, float]:
    """Roll and pitch of the aircraft measured from the gyro's vertical ``s``.

    The gyro's "up" is expressed in body axes, ``u_b = R1(phi) R2(theta) up_h``,
    and read like the true up vector: pitch = asin(u_x), roll = atan2(-u_y, -u_z).
    For ``s = (0, 0, 1)`` this returns the true Euler roll and pitch exactly.
    These are also the gimbal angles of an outer-roll, inner-pitch horizon.

    Parameters
    ----------
    sx, sy, sz
        The spin axis (right, forward, up) in the heading frame, a unit vector.
    roll_rad, pitch_rad
        The true roll and pitch.

    Returns
    -------
    roll_rad, pitch_rad
        The indicated roll and pitch.
    """
    cphi = math.cos(roll_rad)
    sphi = math.sin(roll_rad)
    cth = math.cos(pitch_rad)
    sth = math.sin(pitch_rad)
    # up in level FRD: (forward, right, down) = (sy, sx, -sz)
    w_x = cth * sy + sth * sz  # R2(theta) applied to (sy, sx, -sz)
    w_z = sth * sy - cth * sz
    u_y = cphi * sx + sphi * w_z
    u_z = -sphi * sx + cphi * w_z
    u_x = max(-1.0, min(1.0, w_x))
    return math.atan2(-u_y, -u_z), math.asin(u_x)


def _spin_axis_from_gimbals(
    roll_g_rad: float, pitch_g_rad: float, roll_rad: float, pitch_rad: float
) -> tuple[float, float, float]:
    """Spin axis (paper frame) for given gimbal angles and true attitude.

    Inverse of :func:`indicated_attitude`: builds the body-axes up vector from
    the gimbal angles and rotates it back to the heading frame.
    """
    cg = math.cos(pitch_g_rad)
    u_x = math.sin(pitch_g_rad)
    u_y = -math.sin(roll_g_rad) * cg
    u_z = -math.cos(roll_g_rad) * cg
    cphi = math.cos(roll_rad)
    sphi = math.sin(roll_rad)
    cth = math.cos(pitch_rad)
    sth = math.sin(pitch_rad)
    # body -> level FRD
    v1 = cphi * u_y - sphi * u_z
    v2 = sphi * u_y + cphi * u_z
    h_fwd = cth * u_x + sth * v2
    h_down = -sth * u_x + cth * v2
    return v1, h_fwd, -h_down


class GyroHorizon:
    """The gyro horizon: state, and one :meth:`step` per simulation step.

    Parameters
    ----------
    params
        Instrument parameters; the paper's defaults if omitted.
    spin_axis
        Initial spin axis (right, forward, up) in the heading frame; erect
        (``(0, 0, 1)``) by default. It is normalized.

    Notes
    -----
    The step is a fourth-order Runge-Kutta step over ``dt_s`` with the inputs
    (heading rate and apparent-vertical angles) interpolated linearly between
    the previous step's and this step's values, so the instrument is second
    order in its sampled inputs. When a vane port opens or closes fully within
    the step (a regime switch) the step is split at the switch, located by
    linear interpolation of the switching functions, so the kink of the
    saturation is not stepped over.
    """

    __slots__ = (
        "_alpha",
        "_comp_cos",
        "_comp_sin",
        "_eps",
        "_fmin",
        "_fore_aft",
        "_g",
        "_inertial",
        "_n",
        "_oh",
        "_plim",
        "_prev",
        "_prev_rates",
        "_rlim",
        "_rotor",
        "_s",
        "_slow",
        "params",
        "tumbled",
    )

    def __init__(
        self,
        params: HorizonParams | None = None,
        spin_axis: tuple[float, float, float] = (0.0, 0.0, 1.0),
    ) -> None:
        self.params = params if params is not None else HorizonParams()
        self._eps = self.params.eps_per_s
        self._alpha = self.params.alpha_rad
        self._fmin = self.params.min_specific_force_m_s2
        self._plim = self.params.pitch_limit_rad
        self._rlim = self.params.roll_limit_rad
        self._inertial = self.params.inertial_rotation
        self._rotor = self.params.rotor_model
        self._fore_aft = self.params.fore_aft_erection
        self._comp_cos = math.cos(self.params.compensating_tilt_rad)
        self._comp_sin = math.sin(self.params.compensating_tilt_rad)
        self._n = self.params.initial_rotor_speed_frac  # the rotor's speed, fraction of full (rotor option)
        self._slow = False
        self._oh = (0.0, 0.0)  # the frame's horizontal rotation (Omega_x, Omega_y), inertial option
        self._prev_rates: tuple[float, float, float] | None = None
        sx, sy, sz = (float(v) for v in spin_axis)
        n = math.sqrt(sx * sx + sy * sy + sz * sz)
        if not (math.isfinite(n) and n > 0):
            raise ValueError(f"spin_axis: got {spin_axis!r}, expected a finite non-zero vector")
        self._s = (sx / n, sy / n, sz / n)
        self._prev: tuple[float, float, float, bool] | None = None
        # the switching functions at the end of the last step (= at the start of the next one)
        self._g: tuple[float, float] | None = None
        self.tumbled = False

    @property
    def spin_axis(self) -> tuple[float, float, float]:
        """The spin axis (right, forward, up) in the heading frame, unit."""
        return self._s

    @property
    def rotor_speed_frac(self) -> float:
        """The rotor's speed, fraction of full (always 1 without the rotor option)."""
        return self._n if self._rotor else 1.0

    def reset(self, spin_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)) -> None:
        """Cage and release the gyro: set the spin axis and clear ``tumbled`` (at any rotor speed)."""
        n = self._n
        self.__init__(self.params, spin_axis)  # type: ignore[misc]
        self._n = n

    # -- the equations -------------------------------------------------
    def _rate(
        self, sx: float, sy: float, sz: float, w: float, ax: float, ay: float, erect: bool
    ) -> tuple[float, float, float]:
        """ds/dt = Omega x s with Omega = (-r_y, r_x, w)."""
        if erect:
            eps = self._eps
            alpha = self._alpha
            ex = ax - math.atan2(sx, sz)
            ey = ay - math.atan2(sy, sz)
            if not -math.pi <= ex < math.pi:
                ex = _wrap(ex)
            if not -math.pi <= ey < math.pi:
                ey = _wrap(ey)
            rx = eps * (alpha if ex > alpha else (-alpha if ex < -alpha else ex))
            ry = eps * (alpha if ey > alpha else (-alpha if ey < -alpha else ey))
            if not self._fore_aft:  # lateral erection only
                ry *= 0.0
        else:
            rx = ry = 0.0
        ox = -ry
        oy = rx
        hx, hy = self._oh
        st = self._comp_sin
        if st != 0.0:
            # the compensating tilt: the case (vanes, bar) follows the heading and the rotor is
            # tilted forward in it by delta, so the case's axis c = R_x(delta) s sees the frame's
            # rotation about an axis turned by R_x(delta): (h_x, h_y, w) -> R_x(delta) (h_x, h_y, w)
            ct = self._comp_cos
            ox += hx
            oy += hy * ct - w * st
            w = hy * st + w * ct
        elif hx != 0.0 or hy != 0.0:  # the inertial-rotation option's horizontal frame rate
            ox += hx
            oy += hy
        return (oy * sz - w * sy, w * sx - ox * sz, ox * sy - oy * sx)

    def _rk4(
        self,
        s: tuple[float, float, float],
        h: float,
        w0: float,
        ax0: float,
        ay0: float,
        w1: float,
        ax1: float,
        ay1: float,
        erect: bool,
    ) -> tuple[float, float, float]:
        sx, sy, sz = s
        wm = 0.5 * (w0 + w1)
        axm = ax0 + 0.5 * _wrap(ax1 - ax0)
        aym = ay0 + 0.5 * _wrap(ay1 - ay0)
        axe = ax0 + _wrap(ax1 - ax0)
        aye = ay0 + _wrap(ay1 - ay0)
        rate = self._rate
        k1 = rate(sx, sy, sz, w0, ax0, ay0, erect)
        hh = 0.5 * h
        k2 = rate(sx + hh * k1[0], sy + hh * k1[1], sz + hh * k1[2], wm, axm, aym, erect)
        k3 = rate(sx + hh * k2[0], sy + hh * k2[1], sz + hh * k2[2], wm, axm, aym, erect)
        k4 = rate(sx + h * k3[0], sy + h * k3[1], sz + h * k3[2], w1, axe, aye, erect)
        h6 = h / 6.0
        nx = sx + h6 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0])
        ny = sy + h6 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1])
        nz = sz + h6 * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2])
        n = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
        return nx * n, ny * n, nz * n

    def _switch(self, s: tuple[float, float, float], ax: float, ay: float) -> tuple[float, float]:
        """Switching functions |e| - alpha of the two vane ports (>= 0: saturated)."""
        ex = _wrap(ax - math.atan2(s[0], s[2]))
        ey = _wrap(ay - math.atan2(s[1], s[2]))
        return abs(ex) - self._alpha, abs(ey) - self._alpha

    def _options(
        self,
        dt_s: float,
        turn_rate_rad_s: float,
        f: tuple[float, float, float],
        rates: tuple[float, float, float] | None,
        accel: tuple[float, float, float] | None,
        motion: tuple[float, float, float],
        suction_inhg: float | None = None,
    ) -> tuple[tuple[float, float, float], float]:
        """The options' input transforms: the specific force at the instrument, the frame's rate, the rotor."""
        if self._rotor:
            self._eps, self._n, self._slow = rotor_state(self.params, self._n, dt_s, suction_inhg)
        if self.params.located:
            rates, accel = located_inputs(self._prev_rates, dt_s, rates, accel)
            self._prev_rates = rates
            f = specific_force_at(f, rates, accel, self.params.position_m)
        if self._inertial:
            if not all(math.isfinite(v) for v in motion):
                raise ValueError(f"instrument input (heading_rad, ground_speed_m_s, altitude_m) = {motion!r}")
            fr, ff, fu = frame_rate(self.params.latitude_rad, *motion)
            self._oh = (-fr, -ff)
            turn_rate_rad_s = turn_rate_rad_s - fu
        return f, turn_rate_rad_s

    # -- the step ------------------------------------------------------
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
            If an input is NaN or infinite (naming the field), or ``dt_s < 0``.
        """
        if (
            not (
                math.isfinite(dt_s)
                and math.isfinite(turn_rate_rad_s)
                and math.isfinite(specific_force_x_m_s2)
                and math.isfinite(specific_force_y_m_s2)
                and math.isfinite(specific_force_z_m_s2)
                and math.isfinite(roll_rad)
                and math.isfinite(pitch_rad)
            )
            or dt_s < 0
        ):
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
        if self.params.transforms_inputs:
            (specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2), turn_rate_rad_s = (
                self._options(
                    dt_s,
                    turn_rate_rad_s,
                    (specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2),
                    body_rates_rad_s,
                    body_accel_rad_s2,
                    (heading_rad, ground_speed_m_s, altitude_m),
                    suction_inhg,
                )
            )
        ax_c, ay_c, az_c, fn = apparent_vertical(
            specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2, roll_rad, pitch_rad
        )
        erect = fn >= self._fmin and fn > 0.0
        if erect:
            av_x = math.atan2(ax_c, az_c)
            av_y = math.atan2(ay_c, az_c)
            av_tilt = math.atan2(math.sqrt(ax_c * ax_c + ay_c * ay_c), az_c)
        else:
            av_x = av_y = av_tilt = 0.0
        prev = self._prev
        if prev is None or prev[3] != erect:
            prev = (turn_rate_rad_s, av_x, av_y, erect)
        w0, ax0, ay0, _ = prev
        s = self._s
        if dt_s > 0.0:
            s1 = self._rk4(s, dt_s, w0, ax0, ay0, turn_rate_rad_s, av_x, av_y, erect)
            if erect:
                g0 = self._g if prev is self._prev else None
                gx0, gy0 = g0 if g0 is not None else self._switch(s, ax0, ay0)
                gx1, gy1 = self._switch(s1, av_x, av_y)
                frac = 2.0
                if (gx0 >= 0.0) != (gx1 >= 0.0):
                    frac = gx0 / (gx0 - gx1)
                if (gy0 >= 0.0) != (gy1 >= 0.0):
                    frac = min(frac, gy0 / (gy0 - gy1))
                if 0.0 < frac < 1.0:
                    wf = w0 + frac * (turn_rate_rad_s - w0)
                    axf = ax0 + frac * _wrap(av_x - ax0)
                    ayf = ay0 + frac * _wrap(av_y - ay0)
                    sm = self._rk4(s, frac * dt_s, w0, ax0, ay0, wf, axf, ayf, erect)
                    s1 = self._rk4(sm, (1.0 - frac) * dt_s, wf, axf, ayf, turn_rate_rad_s, av_x, av_y, erect)
            s = s1
        self._prev = (turn_rate_rad_s, av_x, av_y, erect)

        sx, sy, sz = s
        ind_roll, ind_pitch = indicated_attitude(sx, sy, sz, roll_rad, pitch_rad)
        # gimbal stops
        hit_stop = abs(ind_pitch) > self._plim or abs(ind_roll) > self._rlim
        if hit_stop:
            self.tumbled = True
            ind_pitch = max(-self._plim, min(self._plim, ind_pitch))
            ind_roll = max(-self._rlim, min(self._rlim, ind_roll))
            sx, sy, sz = _spin_axis_from_gimbals(ind_roll, ind_pitch, roll_rad, pitch_rad)
        self._s = (sx, sy, sz)

        tilt_x = math.atan2(sx, sz)
        tilt_y = math.atan2(sy, sz)
        if erect:
            ex = _wrap(av_x - tilt_x)
            ey = _wrap(av_y - tilt_y)
            self._g = (abs(ex) - self._alpha, abs(ey) - self._alpha)
            x_sat = abs(ex) >= self._alpha
            y_sat = abs(ey) >= self._alpha
            if self.tumbled and not (hit_stop or x_sat or y_sat):
                self.tumbled = False
        else:
            self._g = None
            x_sat = y_sat = False
        if self._slow:  # the rotor too slow to hold a vertical: the indication is not to be trusted
            self.tumbled = True
        roll_err = ind_roll - roll_rad
        if not -math.pi <= roll_err < math.pi:
            roll_err = _wrap(roll_err)
        return HorizonOutput(
            ind_roll,
            ind_pitch,
            roll_err,
            ind_pitch - pitch_rad,
            math.atan2(math.sqrt(sx * sx + sy * sy), sz),
            tilt_x,
            tilt_y,
            av_tilt,
            REGIME_OF_INDEX[2 * x_sat + y_sat],
            self.tumbled,
            self._s,
        )


_INPUT_FIELDS = ("dt_s", "turn_rate_rad_s", "specific_force_x_m_s2", "specific_force_y_m_s2",
                 "specific_force_z_m_s2", "roll_rad", "pitch_rad")  # fmt: skip


def rotor_state(
    params: HorizonParams, speed_frac: float, dt_s: float, suction_inhg: float | None
) -> tuple[float, float, bool]:
    """The rotor option's step (shared with the compiled step's wrapper): erection, speed, too slow.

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
    """The one-line error for a step's inputs: the first non-finite one, named (or the step's dt).

    Shared by the compiled step so that both implementations refuse bad input in the same words.
    """
    for name, value in zip(_INPUT_FIELDS, values):
        if not math.isfinite(value):
            return f"instrument input {name} = {value!r}: expected a finite number"
    return f"instrument input dt_s = {values[0]!r}: expected a step >= 0 s"
