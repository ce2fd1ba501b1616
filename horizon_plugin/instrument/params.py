"""The gyro horizon's parameters: one frozen object, recorded in run.json and read back by replay.

The paper's instrument (erection constant, vane saturation, gimbal stops) and its options (the
instrument's location, inertial rotation, rotor and air supply, compensating tilt), every option
off by default.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from horizon_plugin.instrument.table import PARAM_OF, PARAMS, Param, param_docs

__all__ = ["HorizonParams"]


@dataclass(frozen=True)
class HorizonParams:
    """Parameters of the gyro horizon (units, ranges, defaults: :data:`.table.PARAMS`).

    {parameters}

    Notes
    -----
    The options (location, inertial rotation, rotor, compensating tilt) appear in
    :meth:`to_dict` only when they differ from their defaults, so a run with every option off
    records exactly what it recorded before they existed. ``docs/instrument_options.md`` writes
    out their physics.
    """

    eps_per_s: float = PARAM_OF["eps_per_s"].default
    alpha_rad: float = PARAM_OF["alpha_rad"].default
    pitch_limit_rad: float = PARAM_OF["pitch_limit_rad"].default
    roll_limit_rad: float = PARAM_OF["roll_limit_rad"].default
    min_specific_force_m_s2: float = PARAM_OF["min_specific_force_m_s2"].default
    position_m: tuple[float, float, float] = PARAM_OF["position_m"].default
    inertial_rotation: bool = PARAM_OF["inertial_rotation"].default
    latitude_rad: float = PARAM_OF["latitude_rad"].default
    rotor_model: bool = PARAM_OF["rotor_model"].default
    suction_inhg: float = PARAM_OF["suction_inhg"].default
    normal_suction_inhg: float = PARAM_OF["normal_suction_inhg"].default
    spin_up_time_s: float = PARAM_OF["spin_up_time_s"].default
    run_down_time_s: float = PARAM_OF["run_down_time_s"].default
    min_rotor_speed_frac: float = PARAM_OF["min_rotor_speed_frac"].default
    initial_rotor_speed_frac: float = PARAM_OF["initial_rotor_speed_frac"].default
    compensating_tilt_rad: float = PARAM_OF["compensating_tilt_rad"].default
    fore_aft_erection: bool = PARAM_OF["fore_aft_erection"].default

    def __post_init__(self) -> None:
        for p in _CHECK_ORDER:
            _check(p, getattr(self, p.name))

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


HorizonParams.__doc__ = (HorizonParams.__doc__ or "").replace(
    "{parameters}", param_docs().replace("\n", "\n    ")
)

#: The options' defaults (all off): left out of :meth:`HorizonParams.to_dict`.
_OPTION_DEFAULTS: dict[str, object] = {p.name: p.default for p in PARAMS if p.option is not None}


#: The numbers are checked first, then the position, then the switches.
_CHECK_ORDER = sorted(PARAMS, key=lambda p: ("real", "position", "bool").index(p.kind))


def _check(p: Param, value: object) -> None:
    """Refuse a field's value outside the table's range, naming the field, the value and the range."""
    if p.kind == "bool":
        ok = isinstance(value, bool)
    elif p.kind == "position":
        ok = isinstance(value, tuple) and len(value) == 3 and all(_within(v, p) for v in value)
    else:
        ok = _within(value, p)
    if not ok:
        raise ValueError(f"HorizonParams.{p.name}: got {value!r}, expected {p.expectation}")


def _within(value: object, p: Param) -> bool:
    """A finite number (not a bool) within ``p``'s bounds."""
    b = p.bounds
    return b is not None and (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and math.isfinite(value)
        and b.lo <= value <= b.hi
    )
