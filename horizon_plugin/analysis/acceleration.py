"""Acceleration errors: what the horizon shows through a speed change or a pull-up, and why.

The pendulous vanes feel the *apparent* vertical, the direction of the specific force ``f``. In
level flight with a longitudinal acceleration ``a`` the specific force has a forward horizontal
component ``a`` beside the vertical ``g``: the apparent vertical leans forward by ``atan(a / g)``
(aft for a deceleration). The gyro erects toward it at ``eps`` times the angle, saturating at
``eps alpha`` per axis (the paper's fore-aft law, ``dy/dt = eps sat(y_a - y)``, small angles, no
turn), so while ``|atan(a / g) - y| > alpha`` its top leans forward at ``eps alpha`` (0.25 deg/s
with the paper's calibration): after ``t`` seconds about ``eps alpha t``, until it approaches
``atan(a / g)``. The horizon bar is square to the spin axis: a gyro leaning forward puts the bar
below the aircraft symbol, so the horizon shows a climb (indicated minus true pitch ``~ y``) -
acceleration gives a false climb, deceleration a false descent.

A pull-up's load factor acts along the body's z axis: while the path is level it adds to the
vertical, lengthening ``f`` (``n g``) without tilting it fore-aft, and the vanes, which compare
angles, erect no faster for it. Once the path is inclined by ``gamma`` the centripetal acceleration
``(n - 1) g`` has a horizontal, rearward component ``-(n - 1) g sin(gamma)``; with the speed lost
in the climb it leans the apparent vertical aft: ``atan(a_h / (g + a_v))`` with the flight path's
horizontal and vertical accelerations. :func:`acceleration_analysis` computes both sides from a
flight: the apparent vertical from the specific force and from the path's kinematics, and the
indicated-minus-true pitch against the fore-aft law integrated on the flight's own apparent
vertical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from horizon_plugin.instrument.gyro import HorizonParams, apparent_vertical

from .series import Series

__all__ = [
    "MARK_TAU_S",
    "AccelerationAnalysis",
    "AccelerationMark",
    "acceleration_analysis",
    "acceleration_rows",
    "fore_aft_law",
]

#: The time after the manoeuvre's start at which the error is reported first, s (the issue's 10 s).
MARK_TAU_S = 10.0
#: Standard gravity, m/s^2: used only when a run has no lead-in to measure the local g from.
G0_M_S2 = 9.80665
#: A pull-up: the body-z load factor passes this, g.
PULL_UP_LOAD_FACTOR = 1.5


@dataclass(frozen=True)
class AccelerationMark:
    """The horizon at one time of an acceleration scenario (rad, m/s, m/s^2; time from the start).

    ``law_pitch_error_rad`` is the paper's fore-aft law on the flight's apparent vertical;
    ``rule_pitch_error_rad`` the rule of thumb eps alpha tau, at most atan(a / g), during the
    acceleration (NaN after it).
    """

    label: str
    tau_s: float
    tas_m_s: float
    accel_fwd_m_s2: float
    load_factor: float
    apparent_vertical_fore_aft_rad: float
    true_pitch_rad: float
    indicated_pitch_rad: float
    pitch_error_rad: float
    law_pitch_error_rad: float
    rule_pitch_error_rad: float

    def to_dict(self) -> dict[str, Any]:
        """The mark as a JSON-ready dict (field name to value)."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class AccelerationAnalysis:
    """One acceleration scenario: its acceleration, the apparent vertical, and the horizon's pitch error.

    Times are from the run's start (``*_s``) or from the manoeuvre's start (``tau``); the
    acceleration phase lasts from the start while the apparent vertical's fore-aft tilt stays above
    half its peak. ``accel_speed_m_s2`` is the speed change over the phase divided by its length,
    ``accel_specific_force_m_s2`` the mean forward horizontal specific force over it (equal in level
    flight), ``tilt_predicted_rad`` = atan(accel_specific_force / g). ``law_*`` is the paper's
    fore-aft erection law integrated on the flight's own apparent vertical; ``tau_saturated_s`` is
    when the apparent vertical first led it by alpha, from which it grows at eps alpha until
    ``tau_unsaturated_s``. ``level_*``: the largest fore-aft tilt (and the speed change along
    the path then) and load factor while the path was still within 1 deg of level and the load
    factor above 1.1 (a pull-up's start). ``*_pitch_range_rad``: (min, max) over the acceleration.
    ``max_load_*`` decompose the horizontal acceleration at the largest
    load factor into the speed change along the path (``a_t cos(gamma)``) and the path's turning
    (``-V gamma' sin(gamma)``), beside the vertical one.
    """

    name: str
    manoeuvre: str
    eps_per_s: float
    alpha_rad: float
    g_m_s2: float
    start_s: float
    phase_end_s: float
    end_s: float
    tas_start_m_s: float
    tas_phase_end_m_s: float
    tas_end_m_s: float
    accel_speed_m_s2: float
    accel_specific_force_m_s2: float
    tilt_predicted_rad: float
    apparent_vertical_peak_rad: float
    apparent_vertical_peak_tau_s: float
    kinematic_difference_rad: float
    tau_saturated_s: float
    tau_unsaturated_s: float
    peak_pitch_error_rad: float
    peak_pitch_error_tau_s: float
    law_difference_rad: float
    altitude_range_m: float
    max_abs_roll_rad: float
    max_load_factor: float
    max_load_factor_tau_s: float
    max_load_gamma_rad: float
    max_load_along_path_m_s2: float
    max_load_turning_m_s2: float
    max_load_vertical_m_s2: float
    level_fore_aft_rad: float
    level_load_factor: float
    level_along_path_m_s2: float
    indicated_pitch_range_rad: tuple[float, float]
    true_pitch_range_rad: tuple[float, float]
    pitch_change_rad: float
    marks: tuple[AccelerationMark, ...]
    tau_s: np.ndarray
    true_pitch_rad: np.ndarray
    indicated_pitch_rad: np.ndarray
    pitch_error_rad: np.ndarray
    law_pitch_error_rad: np.ndarray
    apparent_vertical_fore_aft_rad: np.ndarray
    kinematic_fore_aft_rad: np.ndarray

    @property
    def saturation_accel_m_s2(self) -> float:
        """The acceleration whose apparent vertical just saturates the fore-aft port: g tan(alpha)."""
        return self.g_m_s2 * math.tan(self.alpha_rad)

    @property
    def saturated_rate_rad_s(self) -> float:
        """The fore-aft erection rate with the port fully open, eps alpha."""
        return self.eps_per_s * self.alpha_rad

    def to_dict(self) -> dict[str, Any]:
        """The scalars and the marks as a JSON-ready dict (the columns left out)."""
        arrays = {
            "tau_s",
            "true_pitch_rad",
            "indicated_pitch_rad",
            "pitch_error_rad",
            "law_pitch_error_rad",
            "apparent_vertical_fore_aft_rad",
            "kinematic_fore_aft_rad",
        }
        out: dict[str, Any] = {
            k: getattr(self, k) for k in self.__dataclass_fields__ if k not in arrays and k != "marks"
        }
        out["marks"] = [m.to_dict() for m in self.marks]
        return out


def fore_aft_law(
    t_s: np.ndarray, apparent_vertical_rad: np.ndarray, eps_per_s: float, alpha_rad: float
) -> np.ndarray:
    """The paper's fore-aft erection law, dy/dt = eps sat(y_a - y), integrated from an erect gyro.

    Small angles and no turn (the -mu' x coupling is zero): the gyro's fore-aft tilt ``y`` follows
    the apparent vertical ``y_a`` at ``eps`` times the difference, at most ``eps alpha``. Heun's
    method on the samples' own steps, ``y_a`` linear between them.

    Parameters
    ----------
    t_s
        The samples' times, s.
    apparent_vertical_rad
        The apparent vertical's fore-aft tilt at each, rad (forward positive).
    eps_per_s, alpha_rad
        The erection constant and the saturation angle.

    Returns
    -------
    numpy.ndarray
        ``y`` at each sample, rad (0 at the first).
    """

    def rate(ya: float, y: float) -> float:
        return eps_per_s * min(alpha_rad, max(-alpha_rad, ya - y))

    y = np.zeros_like(apparent_vertical_rad, dtype=float)
    for k in range(1, len(t_s)):
        h = float(t_s[k] - t_s[k - 1])
        y0 = float(y[k - 1])
        k1 = rate(float(apparent_vertical_rad[k - 1]), y0)
        k2 = rate(float(apparent_vertical_rad[k]), y0 + h * k1)
        y[k] = y0 + 0.5 * h * (k1 + k2)
    return y


def _interp(s: Series, values: np.ndarray, t_s: float) -> float:
    return float(np.interp(t_s, s.t_s, values))


def acceleration_analysis(s: Series, altitude_m: np.ndarray) -> AccelerationAnalysis:
    """An acceleration scenario's numbers, from the flight (``s.roll_in_start_s`` is its start).

    Parameters
    ----------
    s
        The flight (its run description names the instrument's parameters).
    altitude_m
        Its altitude at each step, m (for the flight path's kinematics).

    Returns
    -------
    AccelerationAnalysis
        The acceleration, the apparent vertical, the pitch error against the law, the marks at
        :data:`MARK_TAU_S`, the end of the acceleration and the end of the run.
    """
    params = HorizonParams.from_dict(s.run["instrument"]) if "instrument" in s.run else HorizonParams()
    eps, alpha = params.eps_per_s, params.alpha_rad
    t, f = s.t_s, s.specific_force_m_s2
    start = s.roll_in_start_s
    comps = np.array(
        [
            apparent_vertical(float(fx), float(fy), float(fz), float(roll), float(pitch))[:3]
            for (fx, fy, fz), roll, pitch in zip(f, s.roll_rad, s.pitch_rad)
        ],
        dtype=np.float64,
    )
    fwd, up = comps[:, 1], comps[:, 2]
    av = np.arctan2(fwd, up)
    lead = t < start - 0.1
    g = float(np.mean(np.linalg.norm(f[lead], axis=1))) if np.count_nonzero(lead) > 10 else G0_M_S2
    # the flight path's kinematics (no wind: the airspeed is the speed over the ground)
    hdot = np.gradient(altitude_m, t)
    vh = np.sqrt(np.maximum(s.tas_m_s**2 - hdot**2, 0.0))
    a_v = np.gradient(hdot, t)
    kin = np.arctan2(np.gradient(vh, t), g + a_v)
    gamma = np.arcsin(np.clip(hdot / np.maximum(s.tas_m_s, 1.0), -1.0, 1.0))
    a_t, gamma_dot = np.gradient(s.tas_m_s, t), np.gradient(gamma, t)
    # the derivatives' one-sided ends are left out of the comparison with the specific force
    inner = np.zeros(len(t), bool)
    inner[2:-2] = True
    law = fore_aft_law(t, av, eps, alpha)
    n_z = -f[:, 2] / g
    after = t >= start
    ka = int(np.flatnonzero(after)[np.argmax(np.abs(av[after]))])
    below = np.flatnonzero((t > t[ka]) & (np.abs(av) < 0.5 * abs(av[ka])))
    phase_end = float(t[below[0]]) if below.size else float(t[-1])
    phase = after & (t <= phase_end)
    sat = after & (np.abs(av - law) >= alpha)
    k_sat = np.flatnonzero(sat)
    tau_sat = float(t[k_sat[0]] - start) if k_sat.size else math.nan
    k_unsat = np.flatnonzero(~sat & (t > t[k_sat[0]])) if k_sat.size else np.array([], int)
    tau_unsat = (
        float(t[k_unsat[0]] - start) if k_unsat.size else (float(t[-1] - start) if k_sat.size else math.nan)
    )
    err = s.pitch_error_rad
    kp = int(np.argmax(np.abs(np.where(after, err, 0.0))))
    kn = int(np.argmax(np.where(after, n_z, -np.inf)))
    a_speed = (_interp(s, s.tas_m_s, phase_end) - _interp(s, s.tas_m_s, start)) / (phase_end - start)
    a_f = float(np.mean(fwd[phase]))
    if n_z[kn] >= PULL_UP_LOAD_FACTOR:
        manoeuvre = "pull-up"
    else:
        manoeuvre = "acceleration" if a_f > 0 else "deceleration"
    # the start of a pull-up: the path still level (within 1 deg of the lead-in's), the load factor up
    level_pull = after & (np.abs(gamma - gamma[0]) < math.radians(1.0)) & (n_z > 1.1)
    k_lp = int(np.argmax(np.where(level_pull, np.abs(av), -1.0)))
    level_fore_aft = float(abs(av[k_lp])) if level_pull.any() else math.nan
    level_n = float(np.max(n_z[level_pull])) if level_pull.any() else math.nan
    level_a_t = float(a_t[k_lp]) if level_pull.any() else math.nan
    shown = s.pitch_rad + err

    tilt = math.atan2(a_f, g)

    def mark(label: str, t_mark: float) -> AccelerationMark:
        tau = t_mark - start
        rule = math.copysign(min(eps * alpha * tau, abs(tilt)), tilt) if t_mark <= phase_end else math.nan
        return AccelerationMark(
            label=label,
            tau_s=tau,
            tas_m_s=_interp(s, s.tas_m_s, t_mark),
            accel_fwd_m_s2=_interp(s, fwd, t_mark),
            load_factor=_interp(s, n_z, t_mark),
            apparent_vertical_fore_aft_rad=_interp(s, av, t_mark),
            true_pitch_rad=_interp(s, s.pitch_rad, t_mark),
            indicated_pitch_rad=_interp(s, s.pitch_rad + err, t_mark),
            pitch_error_rad=_interp(s, err, t_mark),
            law_pitch_error_rad=_interp(s, law, t_mark),
            rule_pitch_error_rad=rule,
        )

    marks = [mark(f"{MARK_TAU_S:g} s", start + MARK_TAU_S)] if start + MARK_TAU_S <= t[-1] else []
    marks += [mark("end of the acceleration", phase_end), mark("end of the run", float(t[-1]))]
    return AccelerationAnalysis(
        name=s.name,
        manoeuvre=manoeuvre,
        eps_per_s=eps,
        alpha_rad=alpha,
        g_m_s2=g,
        start_s=start,
        phase_end_s=phase_end,
        end_s=float(t[-1]),
        tas_start_m_s=_interp(s, s.tas_m_s, start),
        tas_phase_end_m_s=_interp(s, s.tas_m_s, phase_end),
        tas_end_m_s=float(s.tas_m_s[-1]),
        accel_speed_m_s2=a_speed,
        accel_specific_force_m_s2=a_f,
        tilt_predicted_rad=tilt,
        apparent_vertical_peak_rad=float(av[ka]),
        apparent_vertical_peak_tau_s=float(t[ka] - start),
        kinematic_difference_rad=float(np.max(np.abs(kin - av)[after & inner])),
        tau_saturated_s=tau_sat,
        tau_unsaturated_s=tau_unsat,
        peak_pitch_error_rad=float(err[kp]),
        peak_pitch_error_tau_s=float(t[kp] - start),
        law_difference_rad=float(np.max(np.abs(err - law))),
        altitude_range_m=float(np.ptp(altitude_m)),
        max_abs_roll_rad=float(np.max(np.abs(s.roll_rad))),
        max_load_factor=float(n_z[kn]),
        max_load_factor_tau_s=float(t[kn] - start),
        max_load_gamma_rad=float(gamma[kn]),
        max_load_along_path_m_s2=float(a_t[kn] * math.cos(gamma[kn])),
        max_load_turning_m_s2=float(-s.tas_m_s[kn] * gamma_dot[kn] * math.sin(gamma[kn])),
        max_load_vertical_m_s2=float(a_v[kn]),
        level_fore_aft_rad=level_fore_aft,
        level_load_factor=level_n,
        level_along_path_m_s2=level_a_t,
        indicated_pitch_range_rad=(float(np.min(shown[phase])), float(np.max(shown[phase]))),
        true_pitch_range_rad=(float(np.min(s.pitch_rad[phase])), float(np.max(s.pitch_rad[phase]))),
        pitch_change_rad=float(s.pitch_rad[-1] - _interp(s, s.pitch_rad, start)),
        marks=tuple(marks),
        tau_s=t - start,
        true_pitch_rad=s.pitch_rad,
        indicated_pitch_rad=shown,
        pitch_error_rad=err,
        law_pitch_error_rad=law,
        apparent_vertical_fore_aft_rad=av,
        kinematic_fore_aft_rad=kin,
    )


def acceleration_rows(analyses: list[AccelerationAnalysis]) -> list[dict[str, Any]]:
    """One row per scenario and mark: the study's ``acceleration.csv``.

    Parameters
    ----------
    analyses
        The scenarios' analyses.

    Returns
    -------
    list of dict
        The scenario's scalars (acceleration, apparent vertical, saturation, peak) and the mark's.
    """
    keys = (
        "manoeuvre",
        "g_m_s2",
        "accel_speed_m_s2",
        "accel_specific_force_m_s2",
        "tilt_predicted_rad",
        "apparent_vertical_peak_rad",
        "tau_saturated_s",
        "peak_pitch_error_rad",
        "law_difference_rad",
        "kinematic_difference_rad",
    )
    return [
        {
            "scenario": a.name,
            **{k: getattr(a, k) for k in keys},
            **{f"mark_{k}": v for k, v in m.to_dict().items()},
        }
        for a in analyses
        for m in a.marks
    ]
