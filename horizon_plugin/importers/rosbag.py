"""ROS 2 recordings in MCAP: a ``sensor_msgs/msg/Imu`` topic and its attitude.

Decoded with ``mcap`` and ``mcap-ros2-support`` (CDR, ``ros2msg`` schemas).

ROS frames (REP-103, REP-145): the body ``base_link`` forward-left-up (FLU), the world
east-north-up (ENU), ``geometry_msgs/Quaternion`` ``(x, y, z, w)`` (Hamilton) rotating FLU body
vectors into ENU; ``Imu.linear_acceleration`` is the specific force (at rest about
``(0, 0, +9.8)`` in FLU), ``angular_velocity`` the body rates in FLU. Converted to the project's
(:mod:`.attitude`): vectors ``(x, -y, -z)``, the attitude ``q_ned_frd = q_M * q_enu_flu * q_F``.
Data recorded in other frames (a ``*_ned`` world, an FRD body) must be converted first.

The attitude comes from ``--attitude-topic`` (an ``Imu``, ``geometry_msgs/msg/PoseStamped``,
``geometry_msgs/msg/PoseWithCovarianceStamped`` or ``nav_msgs/msg/Odometry`` topic) or, without
it, from the Imu's own orientation where the Imu gives one (not all zero, and
``orientation_covariance[0] != -1``, REP-145's "no orientation"), else from the first PoseStamped,
PoseWithCovarianceStamped or Odometry topic of the file (channel order). An Odometry topic also
gives the speed ``|twist.linear|`` and the altitude ``pose.position.z``; a pose topic the altitude.
Times are the messages' ``header.stamp``; where any used message has a zero stamp, every topic's
MCAP ``log_time`` (the recorder's) instead.

The file is read once, as a stream (:mod:`.mcap_stream`: bounded, every CRC checked); each message
of an Imu, pose or odometry topic is decoded as it comes and only its numbers are kept, at most
:data:`~.common.SAMPLES_PER_STEP` per step of the step bound per topic. A schema ``mcap_ros2``
cannot parse, or whose messages lack a field read here or hold a non-number there, is refused.
"""

from __future__ import annotations

import contextlib
import io
from array import array
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core.errors import UserInputError

from .attitude import enu_flu_to_ned_frd, flu_to_frd, unit_quaternions
from .common import MAX_TIME_NS, RecordedFlight, Stream, max_samples
from .mcap_stream import MCAP_MAGIC, data_records

__all__ = ["ATTITUDE_TYPES", "IMU_TYPE", "MCAP_MAGIC", "read_mcap"]

IMU_TYPE = "sensor_msgs/msg/Imu"
#: Message types an attitude is taken from, in the order they are looked for.
ATTITUDE_TYPES = (
    IMU_TYPE,
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "nav_msgs/msg/Odometry",
)
#: The numbers read from each type, by field (the orientation as w, x, y, z).
_FIELDS = {
    IMU_TYPE: (
        "orientation.w",
        "orientation.x",
        "orientation.y",
        "orientation.z",
        "orientation_covariance[0]",
        "angular_velocity.x",
        "angular_velocity.y",
        "angular_velocity.z",
        "linear_acceleration.x",
        "linear_acceleration.y",
        "linear_acceleration.z",
    ),
    "geometry_msgs/msg/PoseStamped": (*(f"pose.orientation.{c}" for c in "wxyz"), "pose.position.z"),
    "geometry_msgs/msg/PoseWithCovarianceStamped": (
        *(f"pose.pose.orientation.{c}" for c in "wxyz"),
        "pose.pose.position.z",
    ),
    "nav_msgs/msg/Odometry": (
        *(f"pose.pose.orientation.{c}" for c in "wxyz"),
        "pose.pose.position.z",
        *(f"twist.twist.linear.{c}" for c in "xyz"),
    ),
}
_STAMP = ("header.stamp.sec", "header.stamp.nanosec")
_FRAMES = {
    "body": "FLU (REP-103 base_link), converted to FRD: (x, y, z) -> (x, -y, -z)",
    "earth": "ENU (REP-103), converted to NED",
    "quaternion": "geometry_msgs/Quaternion (x, y, z, w), Hamilton, rotating FLU body vectors into ENU; "
    "q_ned_frd = q_M * q_enu_flu * q_F, q_M = (w 0, x 1/sqrt 2, y 1/sqrt 2, z 0) (ENU -> NED), "
    "q_F = (w 0, x 1, y 0, z 0) (FRD -> FLU)",
    "accelerometer": "Imu.linear_acceleration is the specific force (REP-145: at rest about (0, 0, +9.8) "
    "in FLU), in FRD (0, 0, -9.8): the project's sign",
    "conversion": "vectors (x, -y, -z); attitude R_ned_frd = M R_enu_flu F",
}


@dataclass(frozen=True)
class _Channel:
    id: int
    topic: str
    type: str
    encoding: str
    schema_id: int = 0


@dataclass
class _Rows:
    """One topic's messages as numbers: stamps and log times (ns), and the fields of its type."""

    type: str
    stamp_ns: array = field(default_factory=lambda: array("q"))
    log_ns: array = field(default_factory=lambda: array("q"))
    values: array = field(default_factory=lambda: array("d"))

    def __len__(self) -> int:
        return len(self.stamp_ns)

    def table(self) -> np.ndarray:
        """The fields, one row per message (columns in the order of ``_FIELDS``)."""
        return np.frombuffer(self.values, dtype=np.float64).reshape(len(self), len(_FIELDS[self.type]))


def _norm_type(name: str) -> str:
    """``pkg/Name`` and ``pkg/msg/Name`` alike, as ``pkg/msg/Name``."""
    parts = name.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else name


def _getter(name: str) -> Callable[[Any], Any]:
    """A function reading a dotted field (``a.b[0]``) of a decoded message."""
    parts = []
    for p in name.split("."):
        attr, _, idx = p.partition("[")
        parts.append((attr, int(idx[:-1]) if idx else None))

    def get(m: Any) -> Any:
        for attr, i in parts:
            m = getattr(m, attr)
            if i is not None:
                m = m[i]
        return m

    return get


def _check_fields(path: Path, topic: str, type_: str, m: Any) -> None:
    """Refuse a decoded message that lacks a field read here or holds something else than a number there."""
    for name in (*_STAMP, *_FIELDS[type_]):
        try:
            v = _getter(name)(m)
        except (AttributeError, IndexError, TypeError, KeyError):
            raise UserInputError(
                f"{path}: {topic} ({type_}) has no field {name}, expected the standard {type_} definition"
            ) from None
        integer = name in _STAMP
        if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not isinstance(v, int)):
            raise UserInputError(
                f"{path}: {topic} ({type_}) field {name} is {type(v).__name__} {v!r:.40}, expected "
                f"{'an integer' if integer else 'a number'} (the standard {type_} definition)"
            )


class _Topics:
    """The numbers of the Imu, pose and odometry topics, decoded message by message."""

    def __init__(self, path: Path, wanted: set[str] | None, limit: int) -> None:
        from mcap_ros2.decoder import DecoderFactory

        self.path, self.wanted, self.limit = path, wanted, limit
        self.schemas: dict[int, Any] = {}
        self.channels: dict[int, _Channel] = {}
        self.rows: dict[str, _Rows] = {}
        self._factory = DecoderFactory()
        self._decoders: dict[int, tuple[Callable[[bytes], Any], list[Callable[[Any], Any]]]] = {}

    def add(self, rec: Any) -> None:
        """Take one record of the data section (a schema, a channel or a message)."""
        from mcap.records import Channel, Schema

        if isinstance(rec, Schema):
            self.schemas[rec.id] = rec
            return
        if isinstance(rec, Channel):
            schema = self.schemas.get(rec.schema_id)
            self.channels[rec.id] = _Channel(
                rec.id,
                rec.topic,
                _norm_type(schema.name) if schema else "",
                rec.message_encoding,
                rec.schema_id,
            )
            return
        ch = self.channels.get(rec.channel_id)
        if ch is None:
            raise UserInputError(
                f"{self.path}: corrupt MCAP: a message on channel {rec.channel_id}, never defined before it, "
                "expected a channel record first"
            )
        if ch.type not in _FIELDS or ch.encoding != "cdr" or (self.wanted and ch.topic not in self.wanted):
            return
        rows = self.rows.setdefault(ch.topic, _Rows(ch.type))
        if rows.type != ch.type:
            raise UserInputError(
                f"{self.path}: topic {ch.topic} is both {rows.type} and {ch.type}, expected one type"
            )
        if len(rows) >= self.limit:
            raise UserInputError(
                f"{self.path}: {ch.topic} has more than {self.limit} messages, more than the import's bound "
                "(4 samples per step of --max-steps); pass --max-steps N to allow it"
            )
        decode, getters = self._decoder(ch)
        try:
            m = decode(rec.data)
        except Exception as exc:  # the decoder of an arbitrary schema on arbitrary bytes
            raise UserInputError(
                f"{self.path}: {ch.topic} message {len(rows)} cannot be decoded as {ch.type} "
                f"({type(exc).__name__}: {_brief(exc)}), expected CDR of its schema"
            ) from None
        if not len(rows):
            _check_fields(self.path, ch.topic, ch.type, m)
        stamp = int(m.header.stamp.sec) * 1_000_000_000 + int(m.header.stamp.nanosec)
        for what, t in (("header.stamp", stamp), ("log_time", int(rec.log_time))):
            if not 0 <= t < MAX_TIME_NS:
                raise UserInputError(
                    f"{self.path}: {ch.topic} message {len(rows)} has {what} {t} ns, expected a time from 0 "
                    "to below 2^62 ns"
                )
        rows.stamp_ns.append(stamp)
        rows.log_ns.append(int(rec.log_time))
        rows.values.extend(float(g(m)) for g in getters)

    def _decoder(self, ch: _Channel) -> tuple[Callable[[bytes], Any], list[Callable[[Any], Any]]]:
        if ch.id not in self._decoders:
            schema = self.schemas[ch.schema_id]
            try:
                with contextlib.redirect_stderr(io.StringIO()):  # the parser prints what it refuses
                    decode = self._factory.decoder_for("cdr", schema)
            except Exception as exc:  # mcap_ros2's parser on an arbitrary schema text
                raise UserInputError(
                    f"{self.path}: {ch.topic}: its {ch.type} schema cannot be parsed ({type(exc).__name__}: "
                    f"{_brief(exc)}), expected a ros2msg definition"
                ) from None
            if decode is None:
                raise UserInputError(
                    f"{self.path}: {ch.topic}: its schema is encoded as {schema.encoding!r}, expected "
                    "'ros2msg'"
                )
            self._decoders[ch.id] = (decode, [_getter(f) for f in _FIELDS[ch.type]])
        return self._decoders[ch.id]


def _pick(
    path: Path, chans: list[_Channel], topic: str | None, types: tuple[str, ...], what: str
) -> _Channel:
    listing = ", ".join(f"{c.topic} ({c.type or 'no schema'})" for c in chans) or "none"
    if topic is not None:
        found = [c for c in chans if c.topic == topic]
        if not found:
            raise UserInputError(f"{path}: no topic {topic!r}; topics: {listing}")
        c = found[0]
        if c.type not in types:
            raise UserInputError(
                f"{path}: {topic} is {c.type or 'untyped'}, expected {' or '.join(types)} ({what})"
            )
    else:
        cands = [c for c in chans if c.type in types]
        if not cands:
            raise UserInputError(f"{path}: {what}: expected a {' or '.join(types)} topic; topics: {listing}")
        c = cands[0]
    if c.encoding != "cdr":
        raise UserInputError(f"{path}: {c.topic} is encoded as {c.encoding!r}, expected ROS 2 CDR ('cdr')")
    return c


def read_mcap(
    path: Path, imu_topic: str | None = None, attitude_topic: str | None = None, max_steps: int | None = None
) -> RecordedFlight:
    """A ROS 2 MCAP's Imu (and attitude topic), in the project's axes.

    Parameters
    ----------
    path
        The ``.mcap`` file.
    imu_topic
        The ``sensor_msgs/msg/Imu`` topic (default: the first in the file).
    attitude_topic
        Where the attitude comes from (default: see the module's docstring).
    max_steps
        The step bound (``--max-steps``; ``None``: the default), applied to each topic while reading.

    Returns
    -------
    RecordedFlight
        The streams (timestamps in ns: the header stamps' clock, or the recorder's).

    Raises
    ------
    UserInputError
        Not a readable MCAP, no Imu topic, no attitude, a schema or message not an Imu's: one line.
    """
    with open(path, "rb") as fh:
        fh.seek(max(path.stat().st_size - len(MCAP_MAGIC), 0))
        if fh.read() != MCAP_MAGIC:
            raise UserInputError(
                f"{path}: truncated MCAP: the file does not end with MCAP's closing magic (an unfinished "
                "or cut recording), expected a finished MCAP file"
            )
    wanted = {imu_topic, attitude_topic} if imu_topic and attitude_topic else None
    found = _Topics(path, wanted, max_samples(max_steps))
    try:
        for rec in data_records(path):
            found.add(rec)
    except UserInputError:
        raise
    except Exception as exc:  # mcap's reader on arbitrary bytes: any failure is a file it cannot read
        raise UserInputError(
            f"{path}: not a readable MCAP file ({type(exc).__name__}: {_brief(exc)}), expected a finished "
            "ROS 2 recording"
        ) from None
    chans = sorted(found.channels.values(), key=lambda c: c.id)
    imu = _pick(path, chans, imu_topic, (IMU_TYPE,), "no IMU")
    att = _pick(path, chans, attitude_topic, ATTITUDE_TYPES, "no attitude") if attitude_topic else None
    fb = None
    if att is None:
        fb = next((c for c in chans if c.type in ATTITUDE_TYPES[1:] and c.encoding == "cdr"), None)
    topics = [imu.topic] + [c.topic for c in (att, fb) if c is not None and c.topic != imu.topic]
    rows = {t: found.rows.get(t, _Rows(_type_of(chans, t))) for t in topics}
    zero_stamps = sum(int((np.frombuffer(rows[t].stamp_ns, dtype=np.int64) == 0).sum()) for t in topics)

    def times(r: _Rows) -> np.ndarray:
        return np.frombuffer(r.log_ns if zero_stamps else r.stamp_ns, dtype=np.int64).copy()

    clock = (
        f"MCAP log_time (the recorder's clock, ns): {zero_stamps} message(s) had a zero header.stamp"
        if zero_stamps
        else "header.stamp of each message (sec, nanosec), as ns"
    )
    imu_rows = rows[imu.topic]
    if not len(imu_rows):
        raise UserInputError(f"{path}: {imu.topic} has no messages, expected an IMU recording")
    t_imu = times(imu_rows)
    tab = imu_rows.table()
    w = flu_to_frd(tab[:, 5:8])
    f = flu_to_frd(tab[:, 8:11])
    notes: list[str] = []
    speed = altitude = None
    source = att
    has = (tab[:, 4] != -1.0) & (tab[:, 0:4] != 0.0).any(axis=1)
    if source is None:
        if has.any():
            source = imu
            if not has.all():
                notes.append(
                    f"{imu.topic}: {int((~has).sum())} message(s) without an orientation skipped for the "
                    "attitude"
                )
        elif fb is not None:
            source = fb
        else:
            raise UserInputError(
                f"{path}: no attitude: {imu.topic} gives no orientation (covariance[0] = -1 or a zero "
                f"quaternion) and there is no {' or '.join(ATTITUDE_TYPES[1:])} topic; name one with "
                "--attitude-topic"
            )
    src = rows[source.topic]
    src_tab = src.table()
    t_src = times(src)
    if source.type == IMU_TYPE:
        keep = (src_tab[:, 4] != -1.0) & (src_tab[:, 0:4] != 0.0).any(axis=1)
        if not keep.any():
            raise UserInputError(
                f"{path}: no attitude: {source.topic} gives no orientation (covariance[0] = -1 or a zero "
                "quaternion in every message), expected an Imu with one or a pose topic"
            )
        q_ros = src_tab[keep, 0:4]
        t_att = t_src[keep]
        att_topic = f"{source.topic} orientation"
    else:
        q_ros = src_tab[:, 0:4]
        t_att = t_src
        att_topic = f"{source.topic} pose orientation"
        if len(src) >= 2:
            altitude = Stream(f"{source.topic} pose.position.z", t_src, src_tab[:, 4].copy())
            if source.type == "nav_msgs/msg/Odometry":
                speed = Stream(
                    f"{source.topic} |twist.linear|", t_src, np.linalg.norm(src_tab[:, 5:8], axis=1)
                )
    q_unit, norm = unit_quaternions(q_ros)
    finite = np.isfinite(q_ros).all(axis=1)
    zero = np.flatnonzero(finite & (norm < 1e-6))
    if zero.size:
        i = int(zero[0])
        raise UserInputError(
            f"{path}: {att_topic} message {i} is {q_ros[i].tolist()} (w, x, y, z), expected a unit quaternion"
        )
    q = np.where(finite[:, None], enu_flu_to_ned_frd(q_unit), q_ros)
    q, _ = unit_quaternions(np.where(finite[:, None], q, 1.0))
    q = np.where(finite[:, None], q, np.nan)
    return RecordedFlight(
        path=path,
        format="mcap",
        body_rates=Stream(f"{imu.topic} angular_velocity", t_imu, w),
        specific_force=Stream(f"{imu.topic} linear_acceleration", t_imu, f),
        attitude=Stream(att_topic, t_att, q),
        clock=clock,
        frames=dict(_FRAMES),
        speed=speed,
        altitude=altitude,
        notes=tuple(notes),
    )


def _type_of(chans: list[_Channel], topic: str) -> str:
    return next(c.type for c in chans if c.topic == topic)


def _brief(exc: BaseException) -> str:
    """An exception's text on one line, at most 160 characters."""
    text = " ".join(str(exc).split())
    return text if len(text) <= 160 else text[:157] + "..."
