"""What every importer hands on: checked streams, gaps, segments, the inputs on a fixed step.

What is done with it alike: the streams checked, the gaps and segments found, and the
instrument's inputs resampled onto a fixed step.

A format's reader (:mod:`.ulog`, :mod:`.rosbag`) returns a :class:`RecordedFlight`: the body rates
and the specific force (FRD, accelerometer sign), the attitude (FRD -> NED quaternions) and,
where the file has them, the speed and the altitude, each as a :class:`Stream` of its own
timestamps (integer ns on the file's clock) and values, already in the project's axes. Here:

* every stream is checked (finite numbers within their physical bounds, times that only grow and
  fit :data:`MAX_TIME_NS`, at least two samples);
* a **gap** is a step between two samples longer than :data:`GAP_PERIODS` times the stream's
  median period; the time the three instrument streams all cover is **split at every gap** of
  any of them into segments, and one segment (the longest unless asked) is imported: nothing is
  interpolated across a gap. Gaps of the speed and altitude streams (used only by
  ``--inertial-rotation``) are reported, not split at;
* the segment is resampled onto ``t_k = t_0 + k dt``: the rates and the specific force linearly,
  the attitude on the great circle (slerp); the speed and altitude linearly, held at their ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.limits import MAX_STEPS, check_steps
from horizon_plugin.core.samples import FdmSample

from .attitude import euler_zyx, heading_rate_from_body_rates, heading_rate_from_heading, slerp

__all__ = [
    "GAP_PERIODS",
    "HEADING_RATE_MODES",
    "MAX_BODY_RATE_RAD_S",
    "MAX_DEFAULT_RATE_HZ",
    "MAX_RATE_HZ",
    "MAX_SPECIFIC_FORCE_M_S2",
    "MAX_TIME_NS",
    "MIN_RATE_HZ",
    "SAMPLES_PER_STEP",
    "STANDARD_GRAVITY_M_S2",
    "Dropout",
    "Gap",
    "RecordedFlight",
    "Resampled",
    "Segment",
    "Stream",
    "check_stream",
    "find_gaps",
    "max_samples",
    "ns_from_us",
    "resample",
    "segments",
]

#: A step between samples longer than this many median periods is a gap.
GAP_PERIODS = 3.0
#: The default step is the IMU's median rate, capped here, Hz.
MAX_DEFAULT_RATE_HZ = 250.0
#: The range ``--rate-hz`` accepts, Hz.
MIN_RATE_HZ = 10.0
MAX_RATE_HZ = 1000.0
#: Standard gravity, for the load factor ``-f_z / g0``, m/s^2.
STANDARD_GRAVITY_M_S2 = 9.80665
#: How the heading rate is taken: the Euler kinematics of the body rates, or the attitude's heading.
HEADING_RATE_MODES = ("body-rates", "attitude")
_NS = 1_000_000_000
#: The largest body rate and specific force accepted, per axis: the widest full-scale ranges of the
#: MEMS IMUs flown on aircraft (TDK ICM-42686-P: +-4000 deg/s, +-32 g), twice PX4's usual
#: configuration (+-2000 deg/s, +-16 g). A value beyond is no measurement.
MAX_BODY_RATE_RAD_S = math.radians(4000.0)
MAX_SPECIFIC_FORCE_M_S2 = 32.0 * 9.80665
#: The largest speed and altitude magnitude accepted, m/s and m (above any aircraft's: the SR-71's
#: 980 m/s; the Karman line).
MAX_SPEED_M_S = 1000.0
MAX_ALTITUDE_M = 100_000.0
#: Timestamps are accepted from 0 to below this, ns (2^62 ns, 146 years: the UNIX time of 2116, far
#: beyond any time since boot; int64 ns and their differences do not overflow).
MAX_TIME_NS = 2**62
#: A topic read may hold this many samples per step of the step bound (an IMU at 1 kHz against the
#: default 250 Hz step): the step bound applied while reading, before the segment is known.
SAMPLES_PER_STEP = 4
#: Each role's bound on the magnitude of a value's components, and its unit.
_BOUNDS = {
    "body_rates": (MAX_BODY_RATE_RAD_S, "rad/s"),
    "specific_force": (MAX_SPECIFIC_FORCE_M_S2, "m/s^2"),
    "speed": (MAX_SPEED_M_S, "m/s"),
    "altitude": (MAX_ALTITUDE_M, "m"),
}


def max_samples(max_steps: int | None) -> int:
    """The most samples a topic read may hold under the step bound ``max_steps`` (``None``: the default)."""
    return SAMPLES_PER_STEP * (MAX_STEPS if max_steps is None else int(max_steps))


def ns_from_us(path: Path, topic: str, t_us: np.ndarray) -> np.ndarray:
    """Microsecond timestamps as int64 ns, refusing any outside ``[0, MAX_TIME_NS)`` before converting.

    Parameters
    ----------
    path
        The file (for the message).
    topic
        The field, for the message.
    t_us
        The timestamps, us (any integer type).

    Returns
    -------
    numpy.ndarray
        int64 ns.
    """
    t = np.asarray(t_us)
    if t.size and (int(t.min()) < 0 or int(t.max()) >= MAX_TIME_NS // 1000):
        i = int(np.flatnonzero((t < 0) | (t >= MAX_TIME_NS // 1000))[0])
        raise UserInputError(
            f"{path}: {topic} sample {i} is {int(t[i])} us, expected a time from 0 to below "
            f"{MAX_TIME_NS // 1000} us (2^62 ns)"
        )
    return t.astype(np.int64) * 1000


@dataclass(frozen=True)
class Stream:
    """One recorded quantity: its sample times and values, in the project's axes and SI units.

    Parameters
    ----------
    topic
        Where it came from in the file (e.g. ``sensor_combined.gyro_rad``, ``/imu angular_velocity``).
    t_ns
        Sample times, integer ns on the file's clock.
    values
        One row per sample.
    """

    topic: str
    t_ns: np.ndarray
    values: np.ndarray

    @property
    def median_period_s(self) -> float:
        """The median step between samples, s (NaN with fewer than two)."""
        return float(np.median(np.diff(self.t_ns))) / _NS if len(self.t_ns) > 1 else math.nan


@dataclass(frozen=True)
class Dropout:
    """Data the recorder says it lost (a ULog dropout message): when, on the file's clock, and how long."""

    t_s: float
    duration_s: float

    def to_dict(self) -> dict[str, float]:
        """The dropout as a JSON-ready dict (s)."""
        return {"t_s": self.t_s, "duration_s": self.duration_s}


@dataclass(frozen=True)
class RecordedFlight:
    """A flight as a file recorded it, in the project's axes (see :mod:`.attitude`).

    Parameters
    ----------
    path
        The file.
    format
        ``"ulog"`` or ``"mcap"``.
    body_rates
        Body rates p, q, r (FRD), rad/s.
    specific_force
        Specific force (FRD, accelerometer sign), m/s^2.
    attitude
        Unit quaternions ``(w, x, y, z)`` rotating FRD body vectors into NED.
    clock
        What the timestamps are (for the run description).
    frames
        The file's frames and signs and the conversion made, stated for the run description.
    speed
        Speed over the ground, m/s, where the file has it.
    altitude
        Altitude (up), m, where the file has it.
    dropouts
        Data the recorder reports lost.
    notes
        What else the reader decided (samples dropped, topics not used), one sentence each.
    """

    path: Path
    format: str
    body_rates: Stream
    specific_force: Stream
    attitude: Stream
    clock: str
    frames: dict[str, str]
    speed: Stream | None = None
    altitude: Stream | None = None
    dropouts: tuple[Dropout, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def instrument_streams(self) -> dict[str, Stream]:
        """The three streams the instrument needs, by role."""
        return {
            "body_rates": self.body_rates,
            "specific_force": self.specific_force,
            "attitude": self.attitude,
        }

    @property
    def auxiliary_streams(self) -> dict[str, Stream]:
        """The speed and altitude streams the file has, by role."""
        return {k: v for k, v in (("speed", self.speed), ("altitude", self.altitude)) if v is not None}


@dataclass(frozen=True)
class Gap:
    """A step between two samples of a stream longer than :data:`GAP_PERIODS` median periods."""

    topic: str
    start_s: float
    end_s: float
    periods: float
    split: bool

    def to_dict(self) -> dict[str, Any]:
        """The gap as a JSON-ready dict: its topic, its ends on the file's clock (s), its length."""
        return {
            "topic": self.topic,
            "start_s": self.start_s,
            "end_s": self.end_s,
            "duration_s": self.end_s - self.start_s,
            "periods": self.periods,
            "split": self.split,
        }


@dataclass(frozen=True)
class Segment:
    """A stretch that every instrument stream covers without a gap, on the file's clock."""

    start_ns: int
    end_ns: int

    @property
    def duration_s(self) -> float:
        """Its length, s."""
        return (self.end_ns - self.start_ns) / _NS

    def to_dict(self) -> dict[str, float]:
        """The segment as a JSON-ready dict (s on the file's clock)."""
        return {"start_s": self.start_ns / _NS, "end_s": self.end_ns / _NS, "duration_s": self.duration_s}


@dataclass(frozen=True)
class Resampled:
    """The instrument's inputs on the fixed step, and what was found on the way."""

    samples: list[FdmSample]
    dt_s: float
    imu_rate_hz: float
    start_ns: int
    segment: int
    segments: list[Segment]
    gaps: list[Gap]
    streams: list[dict[str, Any]] = field(default_factory=list)


def check_stream(path: Path, s: Stream, role: str = "") -> None:
    """Refuse a stream with fewer than two samples, a value not finite or beyond its role's bound, or a
    time outside ``[0, MAX_TIME_NS)`` or going back.

    Parameters
    ----------
    path
        The file (for the message).
    s
        The stream.
    role
        ``body_rates``, ``specific_force``, ``speed`` or ``altitude`` (bounded), else unbounded.

    Raises
    ------
    UserInputError
        One line naming the file, the topic, the sample and what was expected.
    """
    n = len(s.t_ns)
    if n < 2:
        raise UserInputError(f"{path}: {s.topic} has {n} sample(s), expected a recorded flight (2 or more)")
    bad = np.flatnonzero(~np.isfinite(s.values.reshape(n, -1)).all(axis=1))
    if bad.size:
        i = int(bad[0])
        raise UserInputError(
            f"{path}: {s.topic} sample {i} (t = {s.t_ns[i] / _NS:.6f} s) holds {s.values[i].tolist()}, "
            f"expected finite numbers ({bad.size} such sample(s))"
        )
    if role in _BOUNDS:
        limit, unit = _BOUNDS[role]
        over = np.flatnonzero((np.abs(s.values.reshape(n, -1)) > limit).any(axis=1))
        if over.size:
            i = int(over[0])
            raise UserInputError(
                f"{path}: {s.topic} sample {i} (t = {s.t_ns[i] / _NS:.6f} s) holds {s.values[i].tolist()}, "
                f"expected at most {limit:.6g} {unit} in magnitude ({over.size} such sample(s); the "
                "bounds: docs/import.md)"
            )
    t = np.asarray(s.t_ns)
    out = np.flatnonzero((t < 0) | (t >= MAX_TIME_NS))
    if out.size:
        i = int(out[0])
        raise UserInputError(
            f"{path}: {s.topic} sample {i} is at t = {int(t[i])} ns, expected a time from 0 to below 2^62 ns"
        )
    back = np.flatnonzero(np.diff(s.t_ns) <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise UserInputError(
            f"{path}: {s.topic} timestamps go back at sample {i}: t = {s.t_ns[i] / _NS:.6f} s after "
            f"{s.t_ns[i - 1] / _NS:.6f} s, expected increasing times"
        )


def find_gaps(s: Stream, split: bool = True) -> list[Gap]:
    """The steps of a stream longer than :data:`GAP_PERIODS` median periods.

    Parameters
    ----------
    s
        A checked stream.
    split
        Whether the import splits at these gaps (the instrument's streams) or only reports them.

    Returns
    -------
    list of Gap
        In time order.
    """
    d = np.diff(s.t_ns)
    med = float(np.median(d))
    idx = np.flatnonzero(d > GAP_PERIODS * med)
    return [
        Gap(s.topic, int(s.t_ns[i]) / _NS, int(s.t_ns[i + 1]) / _NS, float(d[i]) / med, split) for i in idx
    ]


def segments(flight: RecordedFlight) -> tuple[list[Segment], list[Gap]]:
    """The stretches every instrument stream covers without a gap, and the gaps that cut them.

    Parameters
    ----------
    flight
        The recorded flight (streams checked).

    Returns
    -------
    tuple
        The segments in time order, and every gap (the instrument streams' first, then the speed's
        and altitude's, reported only).
    """
    streams = list(flight.instrument_streams.values())
    start = max(int(s.t_ns[0]) for s in streams)
    end = min(int(s.t_ns[-1]) for s in streams)
    if end <= start:
        raise UserInputError(
            f"{flight.path}: the body rates, specific force and attitude never overlap in time "
            f"({', '.join(f'{s.topic} {s.t_ns[0] / _NS:.3f}-{s.t_ns[-1] / _NS:.3f} s' for s in streams)}), "
            "expected one flight recorded by all three"
        )
    cuts: list[tuple[int, int]] = []
    gaps: list[Gap] = []
    for s in streams:
        d = np.diff(s.t_ns)
        idx = np.flatnonzero(d > GAP_PERIODS * float(np.median(d)))
        cuts += [(int(s.t_ns[i]), int(s.t_ns[i + 1])) for i in idx]
        gaps += find_gaps(s)
    for aux in flight.auxiliary_streams.values():
        gaps += find_gaps(aux, split=False)
    out: list[Segment] = []
    t = start
    for a, b in sorted(cuts):
        if b <= t:
            continue
        if a > t:
            out.append(Segment(t, min(a, end)))
        t = b
        if t >= end:
            break
    if t < end:
        out.append(Segment(t, end))
    return [s for s in out if s.end_ns > s.start_ns], gaps


def _at(s: Stream, t0_ns: int, at_s: np.ndarray) -> np.ndarray:
    """A stream's values interpolated linearly at times ``at_s`` from ``t0_ns`` (held at its ends)."""
    t = (s.t_ns - t0_ns) / _NS
    v = s.values.reshape(len(t), -1)
    return np.column_stack([np.interp(at_s, t, v[:, j]) for j in range(v.shape[1])])


def resample(
    flight: RecordedFlight,
    rate_hz: float | None = None,
    segment: int | None = None,
    heading_rate: str = "body-rates",
    max_steps: int | None = None,
) -> Resampled:
    """The instrument's inputs on a fixed step over one segment of the flight.

    Parameters
    ----------
    flight
        The recorded flight.
    rate_hz
        The step's rate, Hz (default: the body-rate stream's median rate, capped at
        :data:`MAX_DEFAULT_RATE_HZ`).
    segment
        Which segment, 0 = the first in time (default: the longest).
    heading_rate
        ``"body-rates"`` (the Euler kinematics of the resampled body rates and attitude) or
        ``"attitude"`` (central differences of the resampled, unwrapped heading).
    max_steps
        Refuse a segment of more steps (``--max-steps``; ``None``: the default bound).

    Returns
    -------
    Resampled
        One :class:`~horizon_plugin.core.samples.FdmSample` per step (t from 0 at the segment's start),
        and the segments, gaps and streams found.
    """
    p = flight.path
    for role, s in (*flight.instrument_streams.items(), *flight.auxiliary_streams.items()):
        check_stream(p, s, role)
    segs, gaps = segments(flight)
    imu_rate = 1.0 / flight.body_rates.median_period_s
    rate = min(imu_rate, MAX_DEFAULT_RATE_HZ) if rate_hz is None else float(rate_hz)
    if not (math.isfinite(rate) and MIN_RATE_HZ <= rate <= MAX_RATE_HZ):
        raise UserInputError(
            f"--rate-hz {rate:g}: expected a rate from {MIN_RATE_HZ:g} to {MAX_RATE_HZ:g} Hz"
        )
    dt_s = 1.0 / rate
    usable = [i for i, s in enumerate(segs) if s.duration_s >= dt_s]
    if not usable:
        raise UserInputError(
            f"{p}: no stretch of at least one step ({dt_s:.6g} s) without a gap "
            f"({len(gaps)} gap(s)), expected a continuous recording"
        )
    if segment is None:
        k_seg = max(usable, key=lambda i: segs[i].duration_s)
    elif segment in usable:
        k_seg = segment
    else:
        raise UserInputError(
            f"--segment {segment}: expected one of {', '.join(map(str, usable))} "
            f"(segments of at least one step, in time order; {len(segs)} in all)"
        )
    if heading_rate not in HEADING_RATE_MODES:
        raise UserInputError(
            f"--heading-rate {heading_rate!r}: expected one of {', '.join(HEADING_RATE_MODES)}"
        )
    seg = segs[k_seg]
    check_steps(str(p), seg.duration_s, dt_s, max_steps)
    n = int(math.floor(seg.duration_s / dt_s + 1e-9)) + 1
    at = np.arange(n) * dt_s
    t0 = seg.start_ns
    w = _at(flight.body_rates, t0, at)
    f = _at(flight.specific_force, t0, at)
    q = slerp((flight.attitude.t_ns - t0) / _NS, flight.attitude.values, at)
    roll, pitch, heading = euler_zyx(q)
    if heading_rate == "body-rates":
        psi_dot = heading_rate_from_body_rates(roll, pitch, w[:, 1], w[:, 2])
    else:
        psi_dot = heading_rate_from_heading(heading, dt_s)
    wild = ~(np.abs(psi_dot) <= MAX_BODY_RATE_RAD_S)
    if wild.any():
        k = int(np.flatnonzero(wild)[0])
        raise UserInputError(
            f"{p}: the heading rate is {psi_dot[k]:.6g} rad/s at t = {at[k]:.6f} s (pitch "
            f"{math.degrees(pitch[k]):.3f} deg), expected at most {MAX_BODY_RATE_RAD_S:.6g} rad/s (the body "
            "rates' bound) and a flight away from vertical pitch, where heading is undefined"
        )
    speed = _at(flight.speed, t0, at)[:, 0] if flight.speed is not None else np.zeros(n)
    alt = _at(flight.altitude, t0, at)[:, 0] if flight.altitude is not None else np.zeros(n)
    nz = -f[:, 2] / STANDARD_GRAVITY_M_S2
    cols = [
        c.tolist() for c in (at, roll, pitch, heading, w[:, 0], w[:, 1], w[:, 2], psi_dot, speed, alt, nz)
    ]
    forces = f.tolist()
    samples = [
        FdmSample(t, r, th, h, pp, qq, rr, pd, tuple(forces[k]), v, z, 0.0, 0.0, g)  # type: ignore[arg-type]
        for k, (t, r, th, h, pp, qq, rr, pd, v, z, g) in enumerate(zip(*cols))
    ]
    streams = [
        {
            "role": role,
            "topic": s.topic,
            "samples": len(s.t_ns),
            "median_rate_hz": 1.0 / s.median_period_s,
            "start_s": int(s.t_ns[0]) / _NS,
            "end_s": int(s.t_ns[-1]) / _NS,
        }
        for role, s in (*flight.instrument_streams.items(), *flight.auxiliary_streams.items())
    ]
    return Resampled(samples, dt_s, imu_rate, t0, k_seg, segs, gaps, streams)
