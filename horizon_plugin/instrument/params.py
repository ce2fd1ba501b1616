"""The gyro horizon's parameters: one frozen object, recorded in run.json and read back by replay.

The paper's instrument (erection constant, vane saturation, gimbal stops) and its options (the
instrument's location, inertial rotation, rotor and air supply, compensating tilt), every option
off by default.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from horizon_plugin.core.limits import RANGES

__all__ = ["HorizonParams"]

#: The largest erection constant, 1/s: the command line's bound (``--eps-per-s``).
_EPS_MAX_PER_S = RANGES["eps_per_s"][1]


@dataclass(frozen=True)
class HorizonParams:
    """Parameters of the gyro horizon.

    Parameters
    ----------
    eps_per_s
        Erection constant epsilon, 1/s. The paper's 1/12 s^-1 (erection from
        30 deg of tilt in about 2 minutes).
    alpha_rad
        Tilt at which a vane port is fully open, rad; the erection rate
        saturates at ``eps_per_s * alpha_rad``. The paper's 3 deg.
    pitch_limit_rad, roll_limit_rad
        Gimbal stops (inner pitch gimbal, outer roll gimbal), rad.
    min_specific_force_m_s2
        Below this specific force the vanes feel no vertical (no erection).
    position_m
        Option *location*: the instrument's position from the CG, body axes (forward, right,
        down), m; the vanes feel ``f_cg + w_dot x r + w x (w x r)``. ``(0, 0, 0)``, the CG (the
        paper's point instrument), by default. :data:`horizon_plugin.instrument.mounting.A5M4_PANEL_M` is
        the A5M4's panel.
    inertial_rotation
        Option *inertial rotation*: the frame turns relative to inertial space with the Earth's
        rate and the transport rate besides the heading rate (the rotor holds its axis in
        inertial space). False, the paper's heading-rate-only frame, by default.
    latitude_rad
        Geodetic latitude of the flight, rad (used with ``inertial_rotation``).
    rotor_model
        Option *rotor and air supply*: the suction sets the rotor's speed (first order, time
        constants ``spin_up_time_s`` and ``run_down_time_s``) and the erection constant, ``eps``
        times the suction's ratio to normal over the rotor's speed ratio; below
        ``min_rotor_speed_frac`` the gyro holds no vertical (no erection, ``tumbled``). False
        (the rotor always at speed) by default.
    suction_inhg, normal_suction_inhg
        The suction when the step is given none, and the normal suction at which the rotor runs
        at full speed with erection ``eps_per_s``, inHg.
    spin_up_time_s, run_down_time_s
        The rotor speed's time constants when it rises and when it falls, s.
    min_rotor_speed_frac
        The rotor speed (fraction of full) below which the gyro holds no vertical.
    initial_rotor_speed_frac
        The rotor's speed at the start (fraction of full; 0: a cold start).
    compensating_tilt_rad
        Option *compensating tilt*: the rotor's spin axis tilted forward in its case (whose
        vanes and horizon bar follow the heading) by this angle, rad; the case then erects to
        the apparent vertical while the rotor, tilted in it, sees the frame's rotation about an
        axis tilted by it, which offsets the steady-turn error.
        :func:`horizon_plugin.analysis.compensation.optimal_tilt` computes the angle that minimises the
        error for a given turn. 0 (no pre-tilt, the paper's instrument) by default.
    fore_aft_erection
        The fore-aft vane ports erect (the paper's instrument). False: lateral erection only, the
        arrangement the textbooks' turn-error pattern assumes (:mod:`horizon_plugin.analysis.textbook`).

    Notes
    -----
    The options (location, inertial rotation, rotor, compensating tilt) appear in
    :meth:`to_dict` only when they differ from their defaults, so a run with every option off
    records exactly what it recorded before they existed. ``docs/instrument_options.md`` writes
    out their physics.
    """

    eps_per_s: float = 1.0 / 12.0
    alpha_rad: float = math.radians(3.0)
    pitch_limit_rad: float = math.radians(60.0)
    roll_limit_rad: float = math.radians(100.0)
    min_specific_force_m_s2: float = 0.5
    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertial_rotation: bool = False
    latitude_rad: float = 0.0
    rotor_model: bool = False
    suction_inhg: float = 4.0
    normal_suction_inhg: float = 4.0
    spin_up_time_s: float = 60.0
    run_down_time_s: float = 300.0
    min_rotor_speed_frac: float = 0.5
    initial_rotor_speed_frac: float = 1.0
    compensating_tilt_rad: float = 0.0
    fore_aft_erection: bool = True

    def __post_init__(self) -> None:
        checks = (
            (
                "eps_per_s",
                self.eps_per_s,
                0.0,
                _EPS_MAX_PER_S,
                f"an erection constant in [0, {_EPS_MAX_PER_S:g}] 1/s",
            ),
            ("alpha_rad", self.alpha_rad, 1e-12, math.pi, "a finite angle in (0, pi] rad"),
            (
                "pitch_limit_rad",
                self.pitch_limit_rad,
                1e-12,
                math.pi / 2,
                "a finite angle in (0, pi/2] rad",
            ),
            ("roll_limit_rad", self.roll_limit_rad, 1e-12, math.pi, "a finite angle in (0, pi] rad"),
            (
                "min_specific_force_m_s2",
                self.min_specific_force_m_s2,
                0.0,
                math.inf,
                "a finite number >= 0 (m/s^2)",
            ),
            ("latitude_rad", self.latitude_rad, -math.pi / 2, math.pi / 2, "a latitude in [-pi/2, pi/2] rad"),
            ("suction_inhg", self.suction_inhg, 0.0, 30.0, "a suction in [0, 30] inHg"),
            ("normal_suction_inhg", self.normal_suction_inhg, 1e-3, 30.0, "a suction in (0, 30] inHg"),
            ("spin_up_time_s", self.spin_up_time_s, 1e-3, 1e5, "a time constant in (0, 1e5] s"),
            ("run_down_time_s", self.run_down_time_s, 1e-3, 1e5, "a time constant in (0, 1e5] s"),
            ("min_rotor_speed_frac", self.min_rotor_speed_frac, 1e-3, 1.0, "a fraction in (0, 1]"),
            ("initial_rotor_speed_frac", self.initial_rotor_speed_frac, 0.0, 2.0, "a fraction in [0, 2]"),
            (
                "compensating_tilt_rad",
                self.compensating_tilt_rad,
                -math.pi / 6,
                math.pi / 6,
                "an angle in [-pi/6, pi/6] rad (30 deg)",
            ),
        )
        for name, value, lo, hi, expected in checks:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"HorizonParams.{name}: got {value!r}, expected {expected}")
            if not (math.isfinite(value) and lo <= value <= hi):
                raise ValueError(f"HorizonParams.{name}: got {value!r}, expected {expected}")
        pos = self.position_m
        if not (
            isinstance(pos, tuple)
            and len(pos) == 3
            and all(
                isinstance(v, (int, float))
                and not isinstance(v, bool)
                and math.isfinite(v)
                and abs(v) <= 100.0
                for v in pos
            )
        ):
            raise ValueError(
                f"HorizonParams.position_m: got {pos!r}, expected 3 finite numbers within 100 m "
                "(forward, right, down from the CG)"
            )
        if not isinstance(self.rotor_model, bool):
            raise ValueError(f"HorizonParams.rotor_model: got {self.rotor_model!r}, expected true or false")
        if not isinstance(self.fore_aft_erection, bool):
            raise ValueError(
                f"HorizonParams.fore_aft_erection: got {self.fore_aft_erection!r}, expected true or false"
            )
        if not isinstance(self.inertial_rotation, bool):
            raise ValueError(
                f"HorizonParams.inertial_rotation: got {self.inertial_rotation!r}, expected true or false"
            )

    @property
    def located(self) -> bool:
        """True when the instrument sits away from the CG (option *location* on)."""
        return self.position_m != (0.0, 0.0, 0.0)

    @property
    def transforms_inputs(self) -> bool:
        """True when an option transforms the step's inputs before the erection law: location,
        inertial rotation or the rotor (the step then reads the sample's extra inputs; the
        compensating tilt and lateral-only erection act inside the law)."""
        return self.located or self.inertial_rotation or self.rotor_model

    @classmethod
    def from_erection(cls, minutes_from_30deg: float, alpha_deg: float = 3.0) -> HorizonParams:
        """Parameters calibrated like the paper: erection from 30 deg in ``minutes``.

        The paper turns "30 deg in 2 minutes" into eps = 1/12 s^-1, i.e.
        eps = 1 / (6 s * minutes).
        """
        if not (math.isfinite(minutes_from_30deg) and minutes_from_30deg > 0):
            raise ValueError(f"minutes_from_30deg: got {minutes_from_30deg!r}, expected a positive number")
        return cls(eps_per_s=1.0 / (6.0 * minutes_from_30deg), alpha_rad=math.radians(alpha_deg))

    def to_dict(self) -> dict[str, object]:
        """The parameters as a JSON-ready dict (SI units, names carry them); options only when on."""
        d: dict[str, object] = asdict(self)
        for name, default in _OPTION_DEFAULTS.items():
            if d[name] == default:
                del d[name]
        if "position_m" in d:
            d["position_m"] = list(self.position_m)
        return d

    @classmethod
    def from_dict(cls, data: dict[str, object]) -> HorizonParams:
        """Inverse of :meth:`to_dict`; unknown keys are a ``ValueError``."""
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"HorizonParams: unknown field(s) {unknown}, expected some of {sorted(known)}")
        data = dict(data)
        pos = data.get("position_m")
        if isinstance(pos, list):
            data["position_m"] = tuple(pos)
        return cls(**data)  # type: ignore[arg-type]


#: The options' defaults (all off): left out of :meth:`HorizonParams.to_dict`.
_OPTION_DEFAULTS: dict[str, object] = {
    "position_m": (0.0, 0.0, 0.0),
    "inertial_rotation": False,
    "latitude_rad": 0.0,
    "rotor_model": False,
    "suction_inhg": 4.0,
    "normal_suction_inhg": 4.0,
    "spin_up_time_s": 60.0,
    "run_down_time_s": 300.0,
    "min_rotor_speed_frac": 0.5,
    "initial_rotor_speed_frac": 1.0,
    "compensating_tilt_rad": 0.0,
    "fore_aft_erection": True,
}
