"""A flight's manoeuvres found from its own numbers: the roll-in and roll-out, what kind of flight
it is, whether it was settled before its manoeuvre, and its whole-flight error figures.

A script of the project states its roll-in; any other JSBSim script is analysed from the flight
it flew. The thresholds below are the rules, stated once; each finding carries the numbers it
was decided on, so a sentence about a flight can quote them.

Rules
-----
- **Roll-in**: the bank passes :data:`TURN_BANK_RAD` (10 deg) from below :data:`LEVEL_BANK_RAD`
  (5 deg) and stays above :data:`LEVEL_BANK_RAD` for :data:`TURN_MIN_S`. Its start is the
  last instant before that crossing at which the rate of the Euler roll toward the turn was
  within :data:`ONSET_RATE_RAD_S` (0.05 deg/s) of the rate the flight had before the roll-in
  (its median over a second before it: zero when settled, a slow drift when not): where the
  roll began.
- **Roll-out**: after a roll-in, the bank falls back below :data:`LEVEL_BANK_RAD`; its start is
  the last instant before that at which the roll rate toward level was at most
  :data:`ONSET_RATE_RAD_S`.
- **Kind**, the first that holds: ``ballistic`` (specific force below :data:`BALLISTIC_G` g for
  at least half the flight), ``ground`` (within :data:`GROUND_AGL_M` of the terrain for at least
  half the flight), ``turn entry`` (a roll-in), ``steady turn`` (banked beyond
  :data:`TURN_BANK_RAD` for at least half the flight; both only while the median pitch is below
  :data:`UPRIGHT_PITCH_RAD`, where a bank means something), ``pull-up`` (load factor above
  :data:`PULL_UP_G` g for at least :data:`PULL_UP_MIN_S`), ``acceleration`` or ``deceleration``
  (the speed changing by more than :data:`ACCEL_M_S2` on average over :data:`ACCEL_MIN_S`, and
  by at least :data:`ACCEL_MIN_CHANGE_M_S` from start to end, the same way), ``climb`` or
  ``descent`` (the height changing by more than :data:`CLIMB_M_S` on average over the flight),
  else ``cruise``.
- **Settled** before the manoeuvre: over the :data:`SETTLE_WINDOW_S` before it, the speed and
  the height each change by at most :data:`SETTLE_SPEED_M_S` and :data:`SETTLE_HEIGHT_M`, the
  body rates stay within :data:`SETTLE_RATE_RAD_S`, and the gyro's tilt at the start is at most
  :data:`SETTLE_TILT_RAD`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "SPEED_CHANGES",
    "FlightColumns",
    "FlightFigures",
    "FlightKind",
    "SettleCheck",
    "find_roll_in",
    "find_roll_out",
    "flight_figures",
    "flight_kind",
    "settle_check",
]

G_M_S2 = 9.80665
#: The kinds of flight analysed for their fore-aft error (``acceleration.py``): speed changes, pull-ups.
SPEED_CHANGES = ("acceleration", "deceleration", "pull-up")
LEVEL_BANK_RAD = math.radians(5.0)
TURN_BANK_RAD = math.radians(10.0)
TURN_MIN_S = 2.0
ONSET_RATE_RAD_S = math.radians(0.05)
GROUND_AGL_M = 10.0
BALLISTIC_G = 0.3
PULL_UP_G = 1.3
PULL_UP_MIN_S = 1.0
ACCEL_M_S2 = 0.3
ACCEL_MIN_S = 5.0
ACCEL_MIN_CHANGE_M_S = 5.0
UPRIGHT_PITCH_RAD = math.radians(60.0)
CLIMB_M_S = 2.0
SETTLE_WINDOW_S = 2.0
SETTLE_SPEED_M_S = 0.5
SETTLE_HEIGHT_M = 3.0
SETTLE_RATE_RAD_S = math.radians(1.0)
SETTLE_TILT_RAD = math.radians(0.05)


@dataclass(frozen=True)
class FlightColumns:
    """The columns a flight is analysed on, one value per step, SI.

    ``terrain_m`` is the ground's elevation below the start (NaN where unknown: no ground finding).
    """

    t_s: np.ndarray
    roll_rad: np.ndarray
    pitch_rad: np.ndarray
    heading_rad: np.ndarray
    p_rad_s: np.ndarray
    q_rad_s: np.ndarray
    r_rad_s: np.ndarray
    tas_m_s: np.ndarray
    altitude_m: np.ndarray
    specific_force_z_m_s2: np.ndarray
    specific_force_norm_m_s2: np.ndarray
    roll_error_rad: np.ndarray
    pitch_error_rad: np.ndarray
    tilt_rad: np.ndarray
    tumbled: np.ndarray
    terrain_m: float = math.nan


def _roll_rate(t_s: np.ndarray, roll_rad: np.ndarray) -> np.ndarray:
    if t_s.size < 2:
        return np.zeros_like(roll_rad)
    return np.gradient(np.unwrap(roll_rad), t_s)


def _held(mask: np.ndarray, t_s: np.ndarray, min_s: float) -> int | None:
    """The first index of a run of ``mask`` lasting at least ``min_s`` (or reaching the end)."""
    k, n = 0, mask.size
    while k < n:
        if not mask[k]:
            k += 1
            continue
        j = k
        while j + 1 < n and mask[j + 1]:
            j += 1
        if t_s[j] - t_s[k] >= min_s or j == n - 1:
            return k
        k = j + 1
    return None


def _onset(t_s: np.ndarray, rate: np.ndarray, k0: int, kc: int) -> int:
    """The index where a roll toward the turn (``rate``, signed toward it) began, in [k0, kc].

    The roll-in is the steep part ending at ``kc``: back from ``kc`` to where its rate fell below
    a tenth of its peak; the rate the flight had before it (its median over the second before that,
    a slow drift of an unsettled flight) is the baseline, and the roll began at the last sample
    whose rate was within :data:`ONSET_RATE_RAD_S` of it.
    """
    seg = rate[k0 : kc + 1]
    low = np.nonzero(seg <= 0.1 * float(seg.max()))[0]
    ka = k0 + int(low[-1]) if low.size else k0
    w0 = int(np.searchsorted(t_s, t_s[ka] - 1.25))
    w1 = max(int(np.searchsorted(t_s, t_s[ka] - 0.25)), w0 + 1)
    base = float(np.median(rate[w0:w1])) if w0 >= k0 else 0.0
    quiet = np.nonzero(rate[k0 : ka + 1] - base <= ONSET_RATE_RAD_S)[0]
    return k0 + int(quiet[-1]) if quiet.size else k0


def find_roll_in(t_s: np.ndarray, roll_rad: np.ndarray, after_s: float = -math.inf) -> float | None:
    """When the flight's first roll-in from near level starts, s (``None``: no roll-in).

    Parameters
    ----------
    t_s, roll_rad
        Time (s) and Euler roll (rad) of each step.
    after_s
        Look only from this time on, s.

    Returns
    -------
    float or None
        The roll-in's start, s (the rules in the module docstring).
    """
    bank = np.abs(roll_rad)
    rate = _roll_rate(t_s, roll_rad)
    k = int(np.searchsorted(t_s, after_s))
    n = t_s.size
    while k < n:
        # the next crossing of TURN_BANK from a sample below LEVEL_BANK
        below = np.nonzero(bank[k:] < LEVEL_BANK_RAD)[0]
        if below.size == 0:
            return None
        k0 = k + int(below[0])
        above = np.nonzero(bank[k0:] >= TURN_BANK_RAD)[0]
        if above.size == 0:
            return None
        kc = k0 + int(above[0])
        banked = bank[kc:] >= LEVEL_BANK_RAD
        ends = np.nonzero(~banked)[0]
        kend = kc + int(ends[0]) if ends.size else n - 1
        if t_s[kend] - t_s[kc] >= TURN_MIN_S or kend == n - 1:
            return float(t_s[_onset(t_s, math.copysign(1.0, roll_rad[kc]) * rate, k0, kc)])
        k = kend
    return None


def find_roll_out(t_s: np.ndarray, roll_rad: np.ndarray, roll_in_s: float) -> float | None:
    """When the turn entered at ``roll_in_s`` starts rolling out, s (``None``: it never does).

    Parameters
    ----------
    t_s, roll_rad
        Time (s) and Euler roll (rad) of each step.
    roll_in_s
        The roll-in's start, s.

    Returns
    -------
    float or None
        The roll-out's start, s.
    """
    bank = np.abs(roll_rad)
    k = int(np.searchsorted(t_s, roll_in_s))
    above = np.nonzero(bank[k:] >= TURN_BANK_RAD)[0]
    if above.size == 0:
        return None
    kc = k + int(above[0])
    level = np.nonzero(bank[kc:] < LEVEL_BANK_RAD)[0]
    if level.size == 0:
        return None
    kl = kc + int(level[0])
    sign = math.copysign(1.0, roll_rad[kc])
    rate = _roll_rate(t_s, roll_rad)
    quiet = np.nonzero(-sign * rate[kc : kl + 1] <= ONSET_RATE_RAD_S)[0]
    return float(t_s[kc + int(quiet[-1])] if quiet.size else t_s[kc])


@dataclass(frozen=True)
class FlightKind:
    """What kind of flight a run was, and the numbers that decided it.

    ``kind`` is one of ``turn entry``, ``steady turn``, ``ground``, ``ballistic``, ``pull-up``,
    ``acceleration``, ``deceleration``, ``climb``, ``descent``, ``cruise``; ``source`` is
    ``declared`` (the script says so) or ``flight`` (found from the numbers).
    """

    kind: str
    source: str
    roll_in_start_s: float | None
    roll_out_start_s: float | None
    numbers: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The finding as a JSON-ready dict."""
        return asdict(self)

    def sentence(self) -> str:
        """One sentence of what the flight was, with the numbers that make it so."""
        n = self.numbers
        speed = f"{n['tas_start_kmh']:.0f} -> {n['tas_end_kmh']:.0f} km/h"
        height = f"{n['altitude_start_m']:.0f} -> {n['altitude_end_m']:.0f} m"
        how = {"declared": "as its script declares", "option": "its roll-in as given"}.get(
            self.source, "found from the flight"
        )
        k = self.kind
        if k == "turn entry":
            what = (
                f"a turn entry, the roll-in at {self.roll_in_start_s:.3f} s, "
                f"to {n['max_bank_deg']:.1f} deg of bank"
            )
        elif k == "steady turn":
            what = f"a steady turn, banked {n['median_bank_deg']:.1f} deg (median)"
        elif k == "ground":
            what = "on the ground for most of it"
        elif k == "ballistic":
            what = f"ballistic (specific force {n['median_specific_force_g']:.2f} g, median)"
        elif k == "pull-up":
            what = f"a pull-up to {n['max_load_factor_g']:.2f} g"
        elif k in ("acceleration", "deceleration"):
            what = (
                f"{'an' if k == 'acceleration' else 'a'} {k} of {n['accel_m_s2']:+.2f} m/s^2 "
                f"(the largest {ACCEL_MIN_S:g} s average)"
            )
        elif k in ("climb", "descent"):
            what = f"a {k} at {n['climb_m_s']:+.1f} m/s on average"
        else:
            what = (
                f"a cruise, the bank within {n['max_bank_deg']:.1f} deg and the load factor "
                f"{n['min_load_factor_g']:.2f}-{n['max_load_factor_g']:.2f} g"
            )
        return f"{what} ({how}; {speed}, {height}, {n['duration_s']:.1f} s flown)"


def _fraction(mask: np.ndarray) -> float:
    return float(np.mean(mask)) if mask.size else 0.0


def _rate_over(t_s: np.ndarray, x: np.ndarray, min_s: float) -> float:
    """The largest average rate of change of ``x`` over windows of at least ``min_s``, signed."""
    if t_s.size < 2 or t_s[-1] - t_s[0] < min_s:
        return 0.0
    step = max(1, int(round(min_s / max(float(np.median(np.diff(t_s))), 1e-9))))
    rates = (x[step:] - x[:-step]) / (t_s[step:] - t_s[:-step])
    rates = rates[np.isfinite(rates)]
    return float(rates[np.argmax(np.abs(rates))]) if rates.size else 0.0


def flight_kind(
    c: FlightColumns,
    declared: str | None = None,
    roll_in_start_s: float | None = None,
    stated_by: str = "declared",
) -> FlightKind:
    """Decide what kind of flight ``c`` is (the rules in the module docstring).

    Parameters
    ----------
    c
        The flight's columns.
    declared
        The kind the script declares (``turn`` or ``acceleration``), or ``None`` to find it.
    roll_in_start_s
        The roll-in start the script (or the user) states, s; else it is found (a turn's only).
    stated_by
        Who stated ``roll_in_start_s`` when no kind is declared (``option``: the command line).

    Returns
    -------
    FlightKind
        The kind, where it came from, the roll-in and roll-out found and the deciding numbers.
    """
    t = c.t_s
    bank = np.abs(c.roll_rad)
    n_g = -c.specific_force_z_m_s2 / G_M_S2
    ok = np.isfinite(c.tas_m_s) & np.isfinite(c.altitude_m)
    tas, alt = c.tas_m_s[ok], c.altitude_m[ok]
    duration = float(t[-1] - t[0]) if t.size else 0.0
    numbers: dict[str, float] = {
        "duration_s": duration,
        "max_bank_deg": math.degrees(float(bank.max())) if bank.size else 0.0,
        "median_bank_deg": math.degrees(float(np.median(bank))) if bank.size else 0.0,
        "tas_start_kmh": float(tas[0]) * 3.6 if tas.size else math.nan,
        "tas_end_kmh": float(tas[-1]) * 3.6 if tas.size else math.nan,
        "altitude_start_m": float(alt[0]) if alt.size else math.nan,
        "altitude_end_m": float(alt[-1]) if alt.size else math.nan,
        "min_load_factor_g": float(n_g.min()) if n_g.size else math.nan,
        "max_load_factor_g": float(n_g.max()) if n_g.size else math.nan,
        "median_specific_force_g": float(np.median(c.specific_force_norm_m_s2)) / G_M_S2 if t.size else 0.0,
        "accel_m_s2": _rate_over(t[ok], tas, ACCEL_MIN_S),
        "speed_change_m_s": float(tas[-1] - tas[0]) if tas.size else 0.0,
        "climb_m_s": (float(alt[-1] - alt[0]) / duration) if alt.size and duration > 0 else 0.0,
    }
    if declared is not None and declared != "turn":
        return FlightKind(_speed_or_pull_up(c, numbers), "declared", None, None, numbers)
    if roll_in_start_s is not None and (t.size == 0 or roll_in_start_s > t[-1]):
        declared = roll_in_start_s = None  # the run ended before the stated roll-in: what it flew instead
    roll_in = roll_in_start_s if roll_in_start_s is not None else find_roll_in(t, c.roll_rad)
    roll_out = find_roll_out(t, c.roll_rad, roll_in) if roll_in is not None else None
    if declared is not None:
        return FlightKind("turn entry", "declared", roll_in, roll_out, numbers)
    agl = c.altitude_m - c.terrain_m
    upright = float(np.median(np.abs(c.pitch_rad))) < UPRIGHT_PITCH_RAD if t.size else True
    if numbers["median_specific_force_g"] < BALLISTIC_G:
        kind = "ballistic"
    elif math.isfinite(c.terrain_m) and _fraction(agl < GROUND_AGL_M) >= 0.5:
        kind = "ground"
    elif roll_in is not None and upright:
        return FlightKind(
            "turn entry", stated_by if roll_in_start_s is not None else "flight", roll_in, roll_out, numbers
        )
    elif upright and _fraction(bank >= TURN_BANK_RAD) >= 0.5:
        kind = "steady turn"
    else:
        kind = _speed_or_pull_up(c, numbers)
        if kind == "cruise" and abs(numbers["climb_m_s"]) > CLIMB_M_S:
            kind = "climb" if numbers["climb_m_s"] > 0 else "descent"
    return FlightKind(kind, "flight", roll_in if kind == "turn entry" else None, None, numbers)


def _speed_or_pull_up(c: FlightColumns, numbers: dict[str, float]) -> str:
    n_g = -c.specific_force_z_m_s2 / G_M_S2
    if _held(n_g > PULL_UP_G, c.t_s, PULL_UP_MIN_S) is not None:
        return "pull-up"
    a, change = numbers["accel_m_s2"], numbers["speed_change_m_s"]
    if abs(a) > ACCEL_M_S2 and abs(change) >= ACCEL_MIN_CHANGE_M_S and a * change > 0:
        return "acceleration" if a > 0 else "deceleration"
    return "cruise"


@dataclass(frozen=True)
class SettleCheck:
    """Whether the aircraft was settled over the window before its manoeuvre, with the numbers.

    ``checked`` is False when the flight leaves no time before the manoeuvre to check.
    """

    checked: bool
    settled: bool
    window_s: tuple[float, float]
    speed_change_m_s: float
    height_change_m: float
    max_body_rate_rad_s: float
    tilt_at_start_rad: float
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """The check as a JSON-ready dict."""
        return asdict(self)


def settle_check(c: FlightColumns, start_s: float) -> SettleCheck:
    """Check the :data:`SETTLE_WINDOW_S` before ``start_s`` (the rules in the module docstring).

    Parameters
    ----------
    c
        The flight's columns.
    start_s
        The manoeuvre's start, s.

    Returns
    -------
    SettleCheck
        The numbers, and a warning (one line, with the numbers and the bound) for each that fails.
    """
    t = c.t_s
    k1 = int(np.searchsorted(t, start_s, side="right"))
    k0 = int(np.searchsorted(t, start_s - SETTLE_WINDOW_S))
    nan = math.nan
    if k1 - k0 < 2 or t[k1 - 1] - t[k0] < 0.5 * SETTLE_WINDOW_S:
        return SettleCheck(False, True, (float(t[0]) if t.size else nan, start_s), nan, nan, nan, nan)
    w = slice(k0, k1)
    dv = float(c.tas_m_s[k1 - 1] - c.tas_m_s[k0])
    dh = float(c.altitude_m[k1 - 1] - c.altitude_m[k0])
    rate = float(np.max(np.abs(np.stack([c.p_rad_s[w], c.q_rad_s[w], c.r_rad_s[w]]))))
    tilt = float(c.tilt_rad[k1 - 1])
    warnings = []
    window = f"in the {t[k1 - 1] - t[k0]:.1f} s before the manoeuvre at {start_s:.3f} s"
    if not abs(dv) <= SETTLE_SPEED_M_S:
        warnings.append(
            f"not settled: the speed changed {c.tas_m_s[k0] * 3.6:.1f} -> {c.tas_m_s[k1 - 1] * 3.6:.1f} km/h "
            f"{window} (bound {SETTLE_SPEED_M_S * 3.6:.1f} km/h)"
        )
    if not abs(dh) <= SETTLE_HEIGHT_M:
        warnings.append(f"not settled: the height changed {dh:+.1f} m {window} (bound {SETTLE_HEIGHT_M:g} m)")
    if not rate <= SETTLE_RATE_RAD_S:
        warnings.append(
            f"not settled: a body rate reached {math.degrees(rate):.2f} deg/s {window} "
            f"(bound {math.degrees(SETTLE_RATE_RAD_S):g} deg/s)"
        )
    if not tilt <= SETTLE_TILT_RAD:
        warnings.append(
            f"not settled: the gyro was already tilted {math.degrees(tilt):.3f} deg at the manoeuvre's start "
            f"(bound {math.degrees(SETTLE_TILT_RAD):g} deg): its error then is not the manoeuvre's alone"
        )
    return SettleCheck(True, not warnings, (float(t[k0]), float(t[k1 - 1])), dv, dh, rate, tilt, warnings)


@dataclass(frozen=True)
class FlightFigures:
    """The whole flight's error figures: each largest value and when (s) it happened."""

    max_abs_roll_error_rad: float
    max_abs_roll_error_at_s: float
    max_abs_pitch_error_rad: float
    max_abs_pitch_error_at_s: float
    max_tilt_rad: float
    max_tilt_at_s: float
    tumbled_at_s: float | None

    def to_dict(self) -> dict[str, Any]:
        """The figures as a JSON-ready dict."""
        return asdict(self)


def flight_figures(c: FlightColumns) -> FlightFigures:
    """The largest roll and pitch errors and tilt over the flight, and when.

    Parameters
    ----------
    c
        The flight's columns.

    Returns
    -------
    FlightFigures
        Each largest value (rad) with its time (s), and when the gyro tumbled (``None``: never).
    """

    def peak(x: np.ndarray) -> tuple[float, float]:
        if x.size == 0 or not np.isfinite(x).any():
            return math.nan, math.nan
        k = int(np.nanargmax(np.abs(x)))
        return float(x[k]), float(c.t_s[k])

    re, re_t = peak(c.roll_error_rad)
    pe, pe_t = peak(c.pitch_error_rad)
    ti, ti_t = peak(c.tilt_rad)
    tumbled = np.nonzero(c.tumbled > 0.5)[0]
    return FlightFigures(re, re_t, pe, pe_t, ti, ti_t, float(c.t_s[tumbled[0]]) if tumbled.size else None)
