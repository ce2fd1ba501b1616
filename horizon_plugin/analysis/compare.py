"""Realistic roll-ins against the paper's linear ramp: the comparison as a plain result object.

``horizon compare LOG [LOG ...] --out DIR``: every JSBSim log given alone gets its matched ramp
(flown and logged in ``DIR``); ramps given explicitly are compared as they are. The result holds
the runs' series and metrics, the differences realistic - ramp, and the steady-turn analysis; the
report (:mod:`horizon_plugin.report.comparison`) and the figures
(:mod:`horizon_plugin.figures.plots`) take it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.log import read_log
from horizon_plugin.paper.ramp import RampSpec

from .matching import METHOD_BANK_1S, METHOD_LSQ, MatchedRamp, fly_matched, match
from .metrics import (
    ANALYSIS_TOPICS,
    LimitCycle,
    RunMetrics,
    Series,
    differences,
    limit_cycle,
    rollout_index,
    run_metrics,
    series,
    series_from_steps,
    steady_bank_rad,
    turn_end_s,
)

__all__ = [
    "LATERAL_FIELDS",
    "METHOD_BANK_1S",
    "METHOD_LSQ",
    "Comparison",
    "LongTurn",
    "Pair",
    "SensitivityRow",
    "SteadyTurn",
    "SummaryRow",
    "compare",
    "compare_series",
    "long_turn",
    "mirrored",
    "output_files",
    "pattern_verdict",
    "steady_turn",
    "turn_sign",
    "unique_names",
]


#: The columns whose sign a turn's mirror image changes (the lateral ones); pitch, the fore-aft tilt
#: y, the pitch error, E and the apparent vertical's tilt (a magnitude) keep theirs.
LATERAL_FIELDS = (
    "roll_rad",
    "heading_change_rad",
    "turn_rate_rad_s",
    "beta_rad",
    "tilt_x_rad",
    "roll_error_rad",
)


def turn_sign(s: Series) -> float:
    """+1 for a right turn, -1 for a left one: the sign of the run's steady bank (from the data).

    Returns
    -------
    float
        The sign of :func:`steady_bank_rad` over the turn (+1 for a run with no bank).
    """
    return -1.0 if steady_bank_rad(s, until_s=turn_end_s(s)) < 0 else 1.0


def mirrored(s: Series) -> Series:
    """The run's mirror image: a left turn as the right turn it mirrors (:data:`LATERAL_FIELDS` and the
    lateral specific force change sign).

    Returns
    -------
    Series
        A new series; ``s`` is unchanged.
    """
    f = s.specific_force_m_s2.copy()
    f[:, 1] = -f[:, 1]
    return replace(s, specific_force_m_s2=f, **{k: -getattr(s, k) for k in LATERAL_FIELDS})


@dataclass(frozen=True)
class SteadyTurn:
    """The steady-turn analysis of one flight (the regime Negishi and Takeda treated)."""

    bank_deg: float
    turn_rate_rad_s: float
    period_s: float
    fixed_point_saturated_rad: float
    linear_steady_x_rad: float
    linear_steady_y_rad: float
    orbit_centre_x_rad: float | None
    orbit_centre_y_rad: float | None
    orbit_periods: int
    max_tilt_rad: float
    regime_iii_exists: bool = True
    limit_cycle_radius_rad: float = math.nan
    orbit_centre_offset_rad: float | None = None
    steady_start_s: float = math.nan
    steady_end_s: float = math.nan
    limit_cycle: LimitCycle | None = None
    rollout_t_s: float | None = None
    rollout_roll_error_deg: float | None = None
    rollout_pitch_error_deg: float | None = None
    rollout_tilt_rad: float | None = None
    recovery_to_half_deg_s: float | None = None
    pattern: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Pair:
    """A realistic run and the ramps matched to it."""

    real: Series
    real_metrics: RunMetrics
    ramps: dict[str, tuple[Series, RunMetrics, MatchedRamp | None]]
    diffs: dict[str, dict[str, dict[str, float]]]
    steady: SteadyTurn | None

    @property
    def left(self) -> bool:
        """The flight turns left: its own steady bank is negative (the data decide, not a run's flags)."""
        return turn_sign(self.real) < 0

    def as_right_turn(self) -> Pair:
        """The pair as the figures draw it: a left turn's flight and ramps all mirrored into a right turn.

        Returns
        -------
        Pair
            ``self`` for a right turn; else a copy whose series are :func:`mirrored`
            (metrics, differences and the steady-turn analysis are the flight's as flown). Applying it
            twice changes nothing more.
        """
        if not self.left:
            return self
        ramps = {k: (mirrored(rs), rm, mr) for k, (rs, rm, mr) in self.ramps.items()}
        return Pair(mirrored(self.real), self.real_metrics, ramps, self.diffs, self.steady)


@dataclass(frozen=True)
class Comparison:
    """Everything ``compare`` found."""

    pairs: list[Pair]
    singles: list[tuple[Series, RunMetrics]]
    logs: list[str]


def steady_turn(s: Series) -> SteadyTurn | None:
    """Fixed points of the paper's equations for the flight's steady turn, beside the simulation."""
    tau = s.tau_s
    banked = np.abs(s.roll_rad) > math.radians(5)
    if not np.any(banked & (tau > 0)):
        return None
    k_out = rollout_index(s)
    t_end = float(s.t_s[k_out]) if k_out is not None else float(s.t_s[-1])
    bank = steady_bank_rad(s, until_s=t_end - 2.0 if k_out is not None else None)
    sel = (s.t_s > t_end - 12.0) & (s.t_s < t_end - 2.0) if k_out is not None else (s.t_s > t_end - 10.0)
    omega = float(np.mean(np.abs(s.turn_rate_rad_s[sel])))
    inst = s.run.get("instrument", {})
    eps = float(inst.get("eps_per_s", 1 / 12))
    alpha = float(inst.get("alpha_rad", math.radians(3)))
    theta = abs(bank)
    fp = eps * alpha / omega if omega > 0 else math.nan
    lin_x = theta * eps**2 / (eps**2 + omega**2)
    lin_y = theta * eps * omega / (eps**2 + omega**2)
    period = 2 * math.pi / omega if omega > 0 else math.nan
    # the orbit's centre: a least-squares circle through the tilt (x, y) while in regime III (an arc
    # is enough; the saturated equations turn the tilt about their fixed point)
    cx = cy = None
    n_per = 0
    in3 = (s.regime == 3) & (s.t_s < t_end)  # regime III
    if np.count_nonzero(in3) > 50 and math.isfinite(period):
        x = np.abs(s.tilt_x_rad[in3])
        y = s.tilt_y_rad[in3]
        a_mat = np.column_stack([x, y, np.ones_like(x)])
        sol, *_ = np.linalg.lstsq(a_mat, x * x + y * y, rcond=None)
        cx, cy = float(sol[0] / 2), float(sol[1] / 2)
        n_per = int((s.t_s[in3][-1] - s.t_s[in3][0]) // period)
    # the steady turn: from the bank first within 0.5 deg of its steady value to the turn's end
    reach = np.flatnonzero((tau >= 0) & (np.abs(s.roll_rad) >= theta - math.radians(0.5)))
    t_steady = float(s.t_s[reach[0]]) if reach.size else math.nan
    t_steady_end = t_end - 2.0 if k_out is not None else t_end
    lc = (
        limit_cycle(s, t_steady, t_steady_end, omega, eps, alpha)
        if omega > 0 and math.isfinite(t_steady) and t_steady_end > t_steady
        else None
    )
    offset = math.hypot(cx - fp, (cy or 0.0) - fp) if cx is not None else None
    out: dict[str, Any] = {}
    pattern: dict[str, Any] = {}
    if k_out is not None:
        k = k_out
        out["rollout_t_s"] = float(tau[k])
        out["rollout_roll_error_deg"] = math.degrees(float(s.roll_error_rad[k]))
        out["rollout_pitch_error_deg"] = math.degrees(float(s.pitch_error_rad[k]))
        out["rollout_tilt_rad"] = float(s.tilt_rad[k])
        rec = np.flatnonzero((np.arange(len(s.t_s)) > k) & (s.tilt_rad < math.radians(0.5)))
        out["recovery_to_half_deg_s"] = float(s.t_s[rec[0]] - s.t_s[k]) if rec.size else None
    # the flight-instrument texts' pattern: after 90 deg climb and under-read bank; largest climb near
    # 180 deg; over-read bank near 270 deg; small after 360 deg
    sign = 1.0 if bank > 0 else -1.0
    for mark in (90.0, 180.0, 270.0, 360.0):
        hit = np.flatnonzero(np.abs(np.degrees(s.heading_change_rad)) >= mark)
        km: int | None = int(hit[0]) if hit.size and s.t_s[hit[0]] <= t_end else None
        if mark == 360.0 and k_out is not None and abs(math.degrees(s.heading_change_rad[k_out])) >= 350.0:
            km = k_out  # a full turn rolled out with a lead: judged at the roll-out
        if km is not None:
            k = km
            pattern[f"{mark:.0f}"] = {
                "roll_error_deg": sign * math.degrees(float(s.roll_error_rad[k])),
                "pitch_error_deg": math.degrees(float(s.pitch_error_rad[k])),
                "tilt_deg": math.degrees(float(s.tilt_rad[k])),
            }
    turn = (s.t_s <= t_end) & (tau >= 0)
    if turn.any():
        kp = int(np.argmax(np.where(turn, s.pitch_error_rad, -np.inf)))
        pattern["max_climb_at_heading_change_deg"] = abs(math.degrees(float(s.heading_change_rad[kp])))
        pattern["max_climb_error_deg"] = math.degrees(float(s.pitch_error_rad[kp]))
    return SteadyTurn(
        math.degrees(bank),
        omega,
        period,
        fp,
        lin_x,
        lin_y,
        cx,
        cy,
        n_per,
        float(np.max(s.tilt_rad)),
        regime_iii_exists=omega < eps,
        limit_cycle_radius_rad=fp - alpha,
        orbit_centre_offset_rad=offset,
        steady_start_s=t_steady,
        steady_end_s=t_steady_end,
        limit_cycle=lc,
        pattern=pattern,
        **out,
    )


#: The long steady turn of the study's limit-cycle section: length, s, and step, s. At 20 Hz the
#: instrument's RK4 step (split at regime switches) gives the 120 Hz run's limit cycle to 1e-6 deg
#: (radius per revolution, centre, last revolution's tilt range; measured) at a sixth of the cost.
LONG_TURN_S = 1500.0
LONG_TURN_DT_S = 0.05


@dataclass(frozen=True)
class LongTurn:
    """A flight's matched ramp held at its steady bank for many turn periods, and its limit cycle."""

    matched_to: str
    spec: RampSpec
    series: Series
    limit_cycle: LimitCycle


def long_turn(
    s: Series,
    duration_s: float = LONG_TURN_S,
    dt_s: float = LONG_TURN_DT_S,
    params: HorizonParams | None = None,
) -> LongTurn:
    """The flight's matched ramp (least-squares c, its steady bank, speed and case) flown for
    ``duration_s`` at step ``dt_s`` in memory, and the limit cycle of its steady turn.

    Parameters
    ----------
    s
        The flight (a JSBSim run).
    duration_s, dt_s
        Length and step of the ramp, s.
    params
        Instrument parameters (default: the flight's logged ones).

    Returns
    -------
    LongTurn
        The ramp's spec and series and :func:`metrics.limit_cycle` over its steady turn (from the
        end of the roll-in).
    """
    from horizon_plugin.loop.runner import Collector, drive
    from horizon_plugin.paper.ramp import ramp_blocks, run_description

    inst = s.run.get("instrument")
    p = params if params is not None else (HorizonParams.from_dict(inst) if inst else HorizonParams())
    m = match(s, METHOD_LSQ, duration_s=duration_s)
    spec = replace(m.spec, dt_s=dt_s)
    col = Collector(keep_all=True)
    drive(ramp_blocks(spec, p), [col])
    run = {**run_description(spec, p), **m.description(), "matched_to": s.name}
    rs = series_from_steps(f"{s.name} long ramp", "ramp", col.fdm, col.out, spec.lead_in_s, dt_s, run)
    start = spec.lead_in_s + spec.roll_in_time_s
    omega = float(np.mean(np.abs(rs.turn_rate_rad_s[rs.t_s >= start])))
    lc = limit_cycle(rs, start, float(rs.t_s[-1]), omega, p.eps_per_s, p.alpha_rad)
    return LongTurn(s.name, spec, rs, lc)


def pattern_verdict(st: SteadyTurn) -> list[tuple[str, str]]:
    """The textbook pattern, item by item: (statement, what the model shows)."""
    p = st.pattern
    out = []

    def at(mark: str) -> dict[str, float] | None:
        return p.get(mark)

    a = at("90")
    if a:
        ok = a["pitch_error_deg"] > 0 and a["roll_error_deg"] < 0
        out.append(
            (
                "after 90 deg: climb indication and under-read bank",
                f"{'agrees' if ok else 'differs'}: pitch error {a['pitch_error_deg']:+.2f} deg, "
                f"bank error {a['roll_error_deg']:+.2f} deg",
            )
        )
    if "max_climb_at_heading_change_deg" in p:
        h = p["max_climb_at_heading_change_deg"]
        ok = 135 <= h <= 225
        out.append(
            (
                "largest climb error near 180 deg",
                f"{'agrees' if ok else 'differs'}: largest climb error {p['max_climb_error_deg']:+.2f} deg "
                f"at {h:.0f} deg of turn",
            )
        )
    a = at("270")
    if a:
        ok = a["roll_error_deg"] > 0
        out.append(
            (
                "near 270 deg: over-read bank",
                f"{'agrees' if ok else 'differs'}: bank error {a['roll_error_deg']:+.2f} deg",
            )
        )
    a = at("360")
    if a:
        ok = a["tilt_deg"] < 1.0
        out.append(
            (
                "small after 360 deg",
                f"{'agrees' if ok else 'differs'}: tilt {a['tilt_deg']:.2f} deg, bank error "
                f"{a['roll_error_deg']:+.2f} deg, pitch error {a['pitch_error_deg']:+.2f} deg",
            )
        )
    return out


@dataclass(frozen=True)
class SummaryRow:
    """One flight of a study against its least-squares matched ramp: the numbers of the summary table."""

    scenario: str
    bank_reached_deg: float
    bank_at_1s_deg: float
    time_to_bank_s: float
    peak_sideslip_deg: float
    E_1s_real_rad: float
    E_1s_ramp_rad: float
    #: (real - ramp) / ramp, NaN without a ramp
    E_1s_diff_rel: float
    c_lsq_rad_s2: float
    tilt_180_rad: float
    max_tilt_rad: float
    #: the paper's conclusion checked on this flight (text)
    verdict: str

    def to_dict(self) -> dict[str, Any]:
        """The row as the study's CSV and JSON hold it."""
        return asdict(self)


@dataclass(frozen=True)
class SensitivityRow:
    """One flight replayed with one instrument parameter set (the study's sensitivity table)."""

    scenario: str
    param_set: str
    eps_per_s: float
    alpha_deg: float
    E_1s_rad: float
    tilt_180_rad: float
    max_tilt_rad: float
    peak_roll_error_deg: float
    peak_pitch_error_deg: float

    def to_dict(self) -> dict[str, Any]:
        """The row as the study's CSV and JSON hold it."""
        return asdict(self)


def unique_names(logs: list[str] | list[str | Path]) -> list[str]:
    """A name per log, unique among them: the file's stem, with its folder's name (and then a count)
    put in front where two logs share a stem (``x/run.mcap``, ``y/run.mcap`` -> ``x_run``, ``y_run``)."""
    stems = [Path(p).stem for p in logs]
    names: list[str] = []
    for p, stem in zip(logs, stems):
        name = stem if stems.count(stem) == 1 else f"{Path(p).resolve().parent.name}_{stem}"
        base, k = name, 2
        while name in names:
            name, k = f"{base}_{k}", k + 1
        names.append(name)
    return names


def compare(
    logs: Sequence[str | Path], methods: tuple[str, ...] = (METHOD_LSQ, METHOD_BANK_1S)
) -> Comparison:
    """Compare logs, in memory: each JSBSim log gets its matched ramps (one per method), flown
    through the instrument without a log; two or more ramps are compared with the first.

    Each log is named by :func:`unique_names` (its figures too).

    Parameters
    ----------
    logs
        The logs to compare.
    methods
        How each matched ramp's c is chosen (:mod:`horizon_plugin.analysis.matching`).

    Returns
    -------
    Comparison
        The pairs (flight and its ramps, or ramp and the first ramp) and the single runs.
    """
    if not logs:
        raise UserInputError("compare needs at least one log")
    runs = [series(read_log(p, topics=ANALYSIS_TOPICS), name) for p, name in zip(logs, unique_names(logs))]
    return compare_series(runs, methods, [str(p) for p in logs])


def compare_series(
    runs: Sequence[Series],
    methods: tuple[str, ...] = (METHOD_LSQ, METHOD_BANK_1S),
    sources: Sequence[str] = (),
) -> Comparison:
    """Compare runs held in memory (as :func:`compare` does with logs).

    Parameters
    ----------
    runs
        The runs (e.g. :func:`~horizon_plugin.analysis.metrics.series_from_steps` of a flight just flown).
    methods
        How each matched ramp's c is chosen (:mod:`horizon_plugin.analysis.matching`).
    sources
        Where the runs came from (their logs), for the record.

    Returns
    -------
    Comparison
        The pairs and the single runs.
    """
    pairs: list[Pair] = []
    singles: list[tuple[Series, RunMetrics]] = []
    real_runs = []
    for s in runs:
        if s.source == "jsbsim" or (s.source == "replay" and s.run.get("aircraft")):
            real_runs.append(s)
        else:
            singles.append((s, run_metrics(s)))
    for s in real_runs:
        kind = s.run.get("scenario_kind", "turn")  # the log's run description (flight/scenario.py)
        if kind == "acceleration":
            raise UserInputError(
                f"{s.name}: an acceleration scenario has no roll-in to match with the paper's ramp "
                "(horizon study analyses it in its acceleration section)"
            )
        if kind != "turn" and not math.isfinite(s.roll_in_start_s):  # a flight's own, found or not
            raise UserInputError(
                f"{s.name}: no roll-in was found in this flight (the bank never passed 10 deg from below 5 "
                "deg and held), so there is nothing to match with the paper's ramp; if it has one, give "
                "its start with horizon run --roll-in-start-s"
            )
        ramps: dict[str, tuple[Series, RunMetrics, MatchedRamp | None]] = {}
        diffs = {}
        rm = run_metrics(s)
        for method in methods:
            m, rs = fly_matched(s, method)
            rmet = run_metrics(rs)
            ramps[method] = (rs, rmet, m)
            diffs[method] = differences(rm, rmet)
        pairs.append(Pair(s, rm, ramps, diffs, steady_turn(s)))
    if not pairs and len(singles) >= 2:
        # two or more ramps (or ramp and replay): compare each with the first
        base = singles[0]
        for s_i, m_i in singles[1:]:
            pairs.append(
                Pair(
                    s_i,
                    m_i,
                    {"given": (base[0], base[1], None)},
                    {"given": differences(m_i, base[1])},
                    steady_turn(s_i),
                )
            )
    return Comparison(pairs, singles, list(sources))


def output_files(out: Path, logs: Sequence[str | Path]) -> list[Path]:
    """The files ``compare`` writes for these logs: the report, each log's figures and ramps.

    Parameters
    ----------
    out
        The output folder.
    logs
        The logs compared.

    Returns
    -------
    list of Path
        Every file a comparison into ``out`` writes.
    """

    files = [out / "report.md"]
    for name in unique_names(logs):
        files += [out / f"{name}_{kind}.png" for kind in ("first2s", "whole", "attitude", "xy")]
    return files
