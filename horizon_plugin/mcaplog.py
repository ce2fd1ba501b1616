"""The log format (DESIGN.md): MCAP with JSON messages, JSON Schemas, zstd chunks.

Channels, one message per instrument step on ``/fdm`` and ``/horizon`` and two
on ``/tf`` (``world -> aircraft`` and ``world -> gyro``, Foxglove's own
``foxglove.FrameTransform``). ``log_time = publish_time = step * dt_ns``,
integer nanoseconds from the run's start.

The run's description (``run.json``: source, dt, parameters, the ramp or
script) is attached at the start of the file, so that even a truncated log
can be recovered and replayed; the ``horizon_plugin`` metadata record, with
the final ``status``, is written when the file is finished.

Writing goes to ``<name>.partial`` next to the requested path, created
exclusively (a second writer aimed at the same path is refused), and is
renamed to the requested path when finished. Chunks are closed at least once
per simulated second, so a writer killed mid-way loses at most about a second:
``horizon recover`` rebuilds a valid log from the ``.partial`` file.
"""

from __future__ import annotations

import contextlib
import errno
import io
import math
import os
import struct
import zlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np
import orjson
import zstandard
from mcap._chunk_builder import ChunkBuilder
from mcap.exceptions import McapError
from mcap.records import (
    Attachment,
    Channel,
    Chunk,
    Footer,
    Message,
    MessageIndex,
    Metadata,
    Schema,
    Statistics,
)
from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk
from mcap.writer import CompressionType, IndexType, Writer

from . import __version__
from .errors import RunFailedError, UserInputError
from .instrument import HorizonOutput
from .samples import CONTROL_FIELDS, FDM_REQUIRED, FDM_SCALAR_FIELDS, FdmSample

#: Version of the log schema written here; a reader refuses logs from a newer one.
SCHEMA_VERSION = 1
PROFILE = "horizon_plugin"
METADATA_NAME = "horizon_plugin"
RUN_ATTACHMENT = "run.json"

TOPIC_FDM = "/fdm"
TOPIC_HORIZON = "/horizon"
TOPIC_TF = "/tf"

FRAME_WORLD = "world"
FRAME_AIRCRAFT = "aircraft"
FRAME_GYRO = "gyro"

NS_PER_S = 1_000_000_000
#: A chunk is closed every simulated second (at a step boundary, so a chunk always holds whole
#: steps); this size limit only matters for very small steps.
CHUNK_SIZE_BYTES = 16 * 1024 * 1024
#: Largest uncompressed chunk a reader accepts (the writer's chunks are ~0.1-0.5 MiB); a chunk must
#: also not claim more than 100x its compressed size (+1 MiB): a damaged size cannot allocate without bound.
MAX_CHUNK_BYTES = 64 * 1024 * 1024

_NUM = {"type": "number"}
_BOOL = {"type": "boolean"}

FDM_SCHEMA: dict[str, Any] = {
    "title": "horizon_plugin.Fdm",
    "description": "Truth and instrument inputs at one step (SI units; body axes forward-right-down).",
    "type": "object",
    "properties": {
        "t_s": _NUM,
        "roll_rad": _NUM,
        "pitch_rad": _NUM,
        "heading_rad": _NUM,
        "p_rad_s": _NUM,
        "q_rad_s": _NUM,
        "r_rad_s": _NUM,
        "turn_rate_rad_s": {"type": "number", "description": "heading rate, right positive"},
        "specific_force_body_m_s2": {
            "type": "array",
            "items": _NUM,
            "minItems": 3,
            "maxItems": 3,
            "description": "accelerometer sign: level flight ~ [0, 0, -9.8]",
        },
        "tas_m_s": _NUM,
        "altitude_m": _NUM,
        "alpha_rad": _NUM,
        "beta_rad": _NUM,
        "load_factor": _NUM,
        "controls": {
            "type": "object",
            "description": "normalized commands; absent for runs without an FDM",
            "properties": {k: _NUM for k in CONTROL_FIELDS},
        },
    },
    "required": list(FDM_REQUIRED),
}

HORIZON_FLOAT_FIELDS = (
    "indicated_roll_rad",
    "indicated_pitch_rad",
    "roll_error_rad",
    "pitch_error_rad",
    "tilt_rad",
    "tilt_x_rad",
    "tilt_y_rad",
    "apparent_vertical_tilt_rad",
)

HORIZON_SCHEMA: dict[str, Any] = {
    "title": "horizon_plugin.Horizon",
    "description": "The gyro horizon's indication and state at one step (rad).",
    "type": "object",
    "properties": {
        "t_s": _NUM,
        **{k: _NUM for k in HORIZON_FLOAT_FIELDS},
        "regime": {"type": "string", "enum": ["I", "II", "III", "IV"]},
        "tumbled": _BOOL,
        "spin_axis": {
            "type": "array",
            "items": _NUM,
            "minItems": 3,
            "maxItems": 3,
            "description": "unit spin axis (right, forward, up) in the heading-turning level frame",
        },
    },
    "required": ["t_s", *HORIZON_FLOAT_FIELDS, "regime", "tumbled"],
}

_VEC3 = {"type": "object", "properties": {"x": _NUM, "y": _NUM, "z": _NUM}, "required": ["x", "y", "z"]}
#: Foxglove's foxglove.FrameTransform, JSON encoding (field names and structure as Foxglove defines them).
FRAME_TRANSFORM_SCHEMA: dict[str, Any] = {
    "title": "foxglove.FrameTransform",
    "description": "A transform between two reference frames in 3D space",
    "type": "object",
    "properties": {
        "timestamp": {
            "type": "object",
            "title": "time",
            "properties": {
                "sec": {"type": "integer", "minimum": 0},
                "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
            },
        },
        "parent_frame_id": {"type": "string"},
        "child_frame_id": {"type": "string"},
        "translation": {"title": "foxglove.Vector3", **_VEC3},
        "rotation": {
            "title": "foxglove.Quaternion",
            "type": "object",
            "properties": {"x": _NUM, "y": _NUM, "z": _NUM, "w": _NUM},
            "required": ["x", "y", "z", "w"],
        },
    },
    "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"],
}


# -- frames for Foxglove --------------------------------------------------------
def _quat_mul(
    a: tuple[float, float, float, float], b: tuple[float, float, float, float]
) -> tuple[float, float, float, float]:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def aircraft_quaternion(roll_rad: float, pitch_rad: float, heading_rad: float) -> tuple[float, ...]:
    """Attitude of the aircraft's FLU body frame in the ENU world frame, as (x, y, z, w).

    ENU yaw = pi/2 - heading; a nose-up pitch is a negative rotation about FLU y; a right-wing-down
    roll is a positive rotation about FLU x.
    """
    yaw = 0.5 * math.pi - heading_rad
    qz = (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))
    qy = (0.0, math.sin(-0.5 * pitch_rad), 0.0, math.cos(-0.5 * pitch_rad))
    qx = (math.sin(0.5 * roll_rad), 0.0, 0.0, math.cos(0.5 * roll_rad))
    return _quat_mul(_quat_mul(qz, qy), qx)


def gyro_quaternion(spin_axis: tuple[float, float, float], heading_rad: float) -> tuple[float, ...]:
    """A frame whose z axis is the gyro's spin axis and whose x axis points along the heading."""
    sx, sy, sz = spin_axis
    # in the heading-level FLU frame the spin axis is (forward, left, up) = (sy, -sx, sz)
    vx, vy, vz = sy, -sx, sz
    # rotation taking z to v: axis z x v = (-vy, vx, 0), angle acos(vz)
    s = math.hypot(vx, vy)
    ang = math.atan2(s, vz)
    if s > 0.0:
        h = math.sin(0.5 * ang) / s
        q_tilt = (-vy * h, vx * h, 0.0, math.cos(0.5 * ang))
    else:
        q_tilt = (0.0, 0.0, 0.0, 1.0) if vz >= 0 else (1.0, 0.0, 0.0, 0.0)
    yaw = 0.5 * math.pi - heading_rad
    qz = (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))
    return _quat_mul(qz, q_tilt)


# -- writing --------------------------------------------------------------------
def _frame_transform(stamp: dict[str, int], child: str, q: tuple[float, ...]) -> dict[str, Any]:
    """A ``foxglove.FrameTransform`` message from the world frame to ``child`` (at the origin)."""
    return {
        "timestamp": stamp,
        "parent_frame_id": FRAME_WORLD,
        "child_frame_id": child,
        "translation": {"x": 0.0, "y": 0.0, "z": 0.0},
        "rotation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]},
    }


_MESSAGE_HEAD = struct.Struct(
    "<BQHIQQ"
)  # opcode, record length, channel id, sequence, log time, publish time


class _FastChunkBuilder(ChunkBuilder):
    """mcap's chunk builder with a message path that packs the record header in one call.

    The bytes appended and the message index kept are exactly those of ``ChunkBuilder.add_message``
    (a test writes the same run both ways and compares the files).
    """

    def add_message_fields(
        self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int
    ) -> None:
        if self.num_messages == 0 or log_time < self.message_start_time:
            self.message_start_time = log_time
        if log_time > self.message_end_time:
            self.message_end_time = log_time
        index = self.message_indices.get(channel_id)
        if index is None:
            index = self.message_indices[channel_id] = MessageIndex(channel_id=channel_id, records=[])
        buf = self.record_writer._buffer
        index.records.append((log_time, buf.tell()))
        self.num_messages += 1
        buf.write(_MESSAGE_HEAD.pack(0x05, 22 + len(data), channel_id, sequence, log_time, publish_time))
        buf.write(data)


class _FastWriter(Writer):
    """The plain mcap writer, with :meth:`add_message_fast` for the hot path (same file, byte for byte).

    It reaches the writer's private state by its mangled names; if a future mcap release changes
    them, ``fast`` is False and every message goes through ``Writer.add_message``.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.fast = all(
            hasattr(self, n)
            for n in (
                "_Writer__statistics",
                "_Writer__chunk_builder",
                "_Writer__chunk_size",
                "_Writer__finalize_chunk",
            )
        )
        if self.fast:
            self._Writer__chunk_builder = _FastChunkBuilder()

    def add_message_fast(
        self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int
    ) -> None:
        if not self.fast:
            self.add_message(channel_id, log_time, data, publish_time, sequence)
            return
        st = self._Writer__statistics  # type: ignore[attr-defined]
        if st.message_count == 0 or log_time < st.message_start_time:
            st.message_start_time = log_time
        if log_time > st.message_end_time:
            st.message_end_time = log_time
        st.channel_message_counts[channel_id] += 1
        st.message_count += 1
        cb = self._Writer__chunk_builder  # type: ignore[attr-defined]
        cb.add_message_fields(channel_id, log_time, data, publish_time, sequence)
        if cb.count > self._Writer__chunk_size:  # type: ignore[attr-defined]
            self._Writer__finalize_chunk()  # type: ignore[attr-defined]


def partial_path(path: Path) -> Path:
    """Where a log is written until it is finished."""
    return path.with_name(path.name + ".partial")


class _GuardedFile(io.RawIOBase):
    """A file wrapper that turns any write error into one ``RunFailedError`` naming the file."""

    def __init__(self, fh: IO[bytes], name: str) -> None:
        self._fh = fh
        self._name = name
        self.failed: OSError | None = None

    def writable(self) -> bool:
        return True

    def write(self, b: Any) -> int:  # type: ignore[override]
        try:
            return self._fh.write(b)
        except OSError as exc:
            self.failed = exc
            why = "no space left on device" if exc.errno == errno.ENOSPC else (exc.strerror or str(exc))
            raise RunFailedError(f"{self._name}: writing the log failed: {why}") from None

    def tell(self) -> int:
        return self._fh.tell()

    def flush(self) -> None:
        try:
            self._fh.flush()
        except OSError as exc:
            self.failed = exc
            raise RunFailedError(f"{self._name}: writing the log failed: {exc.strerror or exc}") from None


class LogWriter:
    """Writes one run's log. A context manager that always finishes the file.

    Parameters
    ----------
    path
        The log's final path. Written as ``<path>.partial`` (created exclusively) and renamed when
        finished.
    run
        The run's description (JSON-ready dict: ``source``, ``dt_s``, ``roll_in_start_s``,
        ``instrument``, ...), attached as ``run.json`` and repeated in the metadata.
    attachments
        Further ``(name, media_type, data)`` attachments (the script, the aircraft file).
    stream
        Write to this binary stream instead of a file (tests; no rename then).
    fast
        Messages through :class:`_FastWriter`'s packed path (the same bytes as the plain
        ``Writer.add_message``, faster); ``False`` uses the plain path throughout.
    partial
        Write here (created exclusively) instead of ``<path>.partial`` until finished (recovery of
        ``X.partial`` into ``X`` must not use its own input's name).
    """

    def __init__(
        self,
        path: str | Path | None,
        run: dict[str, Any],
        attachments: Sequence[tuple[str, str, bytes]] = (),
        stream: IO[bytes] | None = None,
        fast: bool = True,
        partial: str | Path | None = None,
    ) -> None:
        self.path = Path(path) if path is not None else None
        self.run = dict(run)
        dt_s = float(run["dt_s"])
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise UserInputError(f"dt_s = {dt_s!r}: expected a positive step")
        self.dt_ns = int(round(dt_s * NS_PER_S))
        self._last_t_s = math.nan
        self._last_step = -1
        self._raw_messages = 0
        self._closed = False
        self.status = "incomplete"
        self._tmp: Path | None = None
        if stream is None:
            if self.path is None:
                raise UserInputError("a log needs a path or a stream")
            self._tmp = Path(partial) if partial is not None else partial_path(self.path)
            if self.path.parent and not self.path.parent.exists():
                raise UserInputError(f"{self.path}: folder {self.path.parent} does not exist")
            if self.path.exists() and self.path.is_dir():
                raise UserInputError(f"{self.path}: is a directory, expected a log file path")
            try:
                fd = os.open(self._tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                raise UserInputError(
                    f"{self.path}: another run is writing it ({self._tmp.name} exists; remove it if that run "
                    "is dead, or recover it with 'horizon recover')"
                ) from None
            except OSError as exc:
                raise UserInputError(f"{self.path}: cannot write here: {exc.strerror}") from None
            self._fh: IO[bytes] = os.fdopen(fd, "wb", buffering=0)
        else:
            self._fh = stream
        self._guard = _GuardedFile(self._fh, str(self.path) if self.path else "log stream")
        self._buf = io.BufferedWriter(self._guard, buffer_size=1 << 16)
        self._w = (_FastWriter if fast else Writer)(
            self._buf,
            chunk_size=CHUNK_SIZE_BYTES,
            compression=CompressionType.ZSTD,
            index_types=IndexType.ALL,
            enable_crcs=True,
            enable_data_crcs=True,
        )
        self._add = self._w.add_message_fast if fast else self._w.add_message  # type: ignore[attr-defined]
        w = self._w
        w.start(profile=PROFILE, library=f"horizon_plugin {__version__}")
        dumps = orjson.dumps
        s_fdm = w.register_schema("horizon_plugin.Fdm", "jsonschema", dumps(FDM_SCHEMA))
        s_hor = w.register_schema("horizon_plugin.Horizon", "jsonschema", dumps(HORIZON_SCHEMA))
        s_tf = w.register_schema("foxglove.FrameTransform", "jsonschema", dumps(FRAME_TRANSFORM_SCHEMA))
        self._ch_fdm = w.register_channel(TOPIC_FDM, "json", s_fdm)
        self._ch_hor = w.register_channel(TOPIC_HORIZON, "json", s_hor)
        self._ch_tf = w.register_channel(TOPIC_TF, "json", s_tf)
        self._channel_of = {TOPIC_FDM: self._ch_fdm, TOPIC_HORIZON: self._ch_hor, TOPIC_TF: self._ch_tf}
        run_json = orjson.dumps({"schema_version": SCHEMA_VERSION, **self.run}, option=orjson.OPT_INDENT_2)
        w.add_attachment(0, 0, RUN_ATTACHMENT, "application/json", run_json)
        for name, media, data in attachments:
            w.add_attachment(0, 0, name, media, data)
        self._next_flush_ns = NS_PER_S

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(self, exc_type: Any, exc: BaseException | None, tb: Any) -> None:
        if self._closed:
            return
        if exc is None:
            self.close("complete")
        elif isinstance(exc, KeyboardInterrupt) and self._last_step < 0 and self._raw_messages == 0:
            self.abort()  # interrupted before the first step: no empty log at the final path
        else:
            reason = "interrupted" if isinstance(exc, KeyboardInterrupt) else f"{exc}"
            self.close("incomplete", reason=reason)

    @property
    def steps_written(self) -> int:
        return self._last_step + 1

    def write_step(self, step: int, fdm: FdmSample, out: HorizonOutput) -> None:
        """Write one step on every channel (log time ``step * dt_ns``)."""
        spin_axis = out.spin_axis
        if step <= self._last_step:
            raise ValueError(f"step {step} after step {self._last_step}: log time must grow")
        t_ns = step * self.dt_ns
        f = fdm.specific_force_body_m_s2
        msg_fdm: dict[str, Any] = {
            "t_s": fdm.t_s,
            "roll_rad": fdm.roll_rad,
            "pitch_rad": fdm.pitch_rad,
            "heading_rad": fdm.heading_rad,
            "p_rad_s": fdm.p_rad_s,
            "q_rad_s": fdm.q_rad_s,
            "r_rad_s": fdm.r_rad_s,
            "turn_rate_rad_s": fdm.turn_rate_rad_s,
            "specific_force_body_m_s2": [f[0], f[1], f[2]],
            "tas_m_s": fdm.tas_m_s,
            "altitude_m": fdm.altitude_m,
            "alpha_rad": fdm.alpha_rad,
            "beta_rad": fdm.beta_rad,
            "load_factor": fdm.load_factor,
        }
        if fdm.controls is not None:
            c = fdm.controls
            msg_fdm["controls"] = {"aileron": c[0], "elevator": c[1], "rudder": c[2], "throttle": c[3]}
        msg_hor: dict[str, Any] = {
            "t_s": fdm.t_s,
            "indicated_roll_rad": out.indicated_roll_rad,
            "indicated_pitch_rad": out.indicated_pitch_rad,
            "roll_error_rad": out.roll_error_rad,
            "pitch_error_rad": out.pitch_error_rad,
            "tilt_rad": out.tilt_rad,
            "tilt_x_rad": out.tilt_x_rad,
            "tilt_y_rad": out.tilt_y_rad,
            "apparent_vertical_tilt_rad": out.apparent_vertical_tilt_rad,
            "regime": out.regime,
            "tumbled": out.tumbled,
        }
        msg_hor["spin_axis"] = [spin_axis[0], spin_axis[1], spin_axis[2]]
        sec, nsec = divmod(t_ns, NS_PER_S)
        stamp = {"sec": sec, "nsec": nsec}
        tf_air = _frame_transform(
            stamp, FRAME_AIRCRAFT, aircraft_quaternion(fdm.roll_rad, fdm.pitch_rad, fdm.heading_rad)
        )
        dumps = orjson.dumps
        add = self._add
        add(self._ch_fdm, t_ns, dumps(msg_fdm), t_ns, step)
        add(self._ch_hor, t_ns, dumps(msg_hor), t_ns, step)
        add(self._ch_tf, t_ns, dumps(tf_air), t_ns, 2 * step)
        tf_gyro = _frame_transform(stamp, FRAME_GYRO, gyro_quaternion(spin_axis, fdm.heading_rad))
        add(self._ch_tf, t_ns, dumps(tf_gyro), t_ns, 2 * step + 1)
        self._last_step = step
        self._last_t_s = fdm.t_s
        self._maybe_flush(t_ns)

    def _maybe_flush(self, t_ns: int) -> None:
        if t_ns >= self._next_flush_ns:
            # close the chunk once per simulated second: a killed run loses at most ~1 s
            self._w.flush()
            self._next_flush_ns = (t_ns // NS_PER_S + 1) * NS_PER_S

    def write_raw(self, topic: str, log_time_ns: int, data: bytes, sequence: int) -> None:
        """Copy an already encoded message (recovery). Messages must come in whole steps, in time order."""
        self._maybe_flush(log_time_ns)
        self._add(self._channel_of[topic], log_time_ns, data, log_time_ns, sequence)
        self._raw_messages += 1
        self._last_t_s = log_time_ns / NS_PER_S

    def close(self, status: str = "complete", reason: str | None = None, **extra: Any) -> None:
        """Write the metadata record, finish the file and move it to its final path."""
        if self._closed:
            return
        self._closed = True
        self.status = status
        meta = metadata_record(
            self.run,
            status=status,
            reason=reason,
            stopped_at_s=None if status == "complete" else self._last_t_s,
            **extra,
        )
        try:
            self._w.add_metadata(METADATA_NAME, meta)
            self._w.finish()
            self._buf.flush()
            if self._tmp is not None:
                self._fh.flush()
                os.fsync(self._fh.fileno())
                self._fh.close()
                assert self.path is not None
                os.replace(self._tmp, self.path)
        except (RunFailedError, OSError) as exc:
            # the log cannot be finished (disk full, I/O error): remove the partial file
            if self._tmp is not None:
                with contextlib.suppress(OSError):
                    self._fh.close()
                with contextlib.suppress(OSError):
                    self._tmp.unlink()
            if isinstance(exc, RunFailedError):
                raise
            raise RunFailedError(f"{self.path}: finishing the log failed: {exc.strerror or exc}") from None

    def abort(self) -> None:
        """Drop the log: close and remove the partial file (for a run that failed before any step)."""
        if self._closed:
            return
        self._closed = True
        if self._tmp is not None:
            with contextlib.suppress(Exception):
                self._fh.close()
            with contextlib.suppress(OSError):
                self._tmp.unlink()


def metadata_record(
    run: dict[str, Any],
    *,
    status: str,
    reason: str | None = None,
    stopped_at_s: float | None = None,
    **extra: Any,
) -> dict[str, str]:
    """The ``horizon_plugin`` metadata record: strings, nested values as JSON."""
    meta: dict[str, str] = {
        "version": __version__,
        "schema_version": str(SCHEMA_VERSION),
        "status": status,
    }
    if status != "complete":
        meta["stopped_at_s"] = repr(float(stopped_at_s)) if stopped_at_s is not None else "nan"
        meta["reason"] = reason or "unknown"
    for k, v in {**run, **extra}.items():
        if isinstance(v, str):
            meta[k] = v
        elif isinstance(v, float):
            meta[k] = repr(v)
        else:
            meta[k] = orjson.dumps(v).decode()
    return meta


# -- reading ----------------------------------------------------------------------
class LogError(UserInputError):
    """A log that cannot be read as asked (exit status 2)."""


class TruncatedLogError(LogError):
    """A log cut mid-write or damaged: ``messages`` could be read, up to ``last_time_s``."""

    def __init__(self, message: str, messages: int, last_time_s: float) -> None:
        super().__init__(message)
        self.messages = messages
        self.last_time_s = last_time_s


class _StrictStream:
    """A read stream that raises on a short read instead of returning fewer bytes."""

    def __init__(self, fh: IO[bytes], size: int) -> None:
        self._fh = fh
        self.size = size

    def read(self, n: int = -1) -> bytes:
        data = self._fh.read(n)
        if n is not None and n > 0 and len(data) != n:
            raise EOFError(f"short read: wanted {n} bytes, got {len(data)}")
        return data

    def tell(self) -> int:
        return self._fh.tell()


@dataclass
class ScanResult:
    """Everything a linear scan of a log found, and where it stopped."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    attachments: list[Attachment] = field(default_factory=list)
    metadata: list[Metadata] = field(default_factory=list)
    complete: bool = False
    error: str | None = None
    profile: str | None = None
    #: What could not be checked in a log read as complete (e.g. a summary written without a CRC).
    unverified: list[str] = field(default_factory=list)


_READ_ERRORS = (
    McapError,
    EOFError,
    struct.error,
    CRCValidationError,
    zstandard.ZstdError,
    zlib.error,
    ValueError,
    UnicodeDecodeError,
    KeyError,
    IndexError,
    OverflowError,
    MemoryError,
)


def scan(path: str | Path) -> ScanResult:
    """Read every record of a log in order, stopping cleanly at a cut or damage.

    Record lengths are bounded by the file's size and chunk sizes by :data:`MAX_CHUNK_BYTES`, so a
    damaged length field cannot make the reader allocate without bound; CRCs are checked.
    """
    p = Path(path)
    try:
        size = p.stat().st_size
        fh = open(p, "rb")  # noqa: SIM115
    except OSError as exc:
        raise LogError(f"{p}: cannot open: {exc.strerror}") from None
    with fh:
        return _scan_stream(fh, size, str(p))


def scan_bytes(data: bytes) -> ScanResult:
    """:func:`scan` of a log held in memory."""
    return _scan_stream(io.BytesIO(data), len(data), "<bytes>")


def _scan_stream(fh: IO[bytes], size: int, p: str) -> ScanResult:
    res = ScanResult()
    if True:  # (the body of scan, on any seekable binary stream)
        if size == 0:
            raise LogError(f"{p}: empty file, expected an MCAP log")
        head = fh.read(8)
        fh.seek(0)
        if head != b"\x89MCAP0\r\n"[: len(head)] or len(head) < 8:
            raise LogError(f"{p}: not an MCAP file (bad magic), expected an MCAP log")
        reader = StreamReader(
            _StrictStream(fh, size),  # type: ignore[arg-type]
            emit_chunks=True,
            validate_crcs=True,  # type: ignore[arg-type]
            record_size_limit=size,
        )
        footer: Footer | None = None
        stats: Statistics | None = None
        try:
            for rec in reader.records:
                if isinstance(rec, Chunk):
                    limit = min(MAX_CHUNK_BYTES, 100 * len(rec.data) + (1 << 20))
                    if rec.uncompressed_size > limit:
                        raise ValueError(
                            f"chunk claims {rec.uncompressed_size} bytes uncompressed from "
                            f"{len(rec.data)} compressed (more than {limit})"
                        )
                    inner = breakup_chunk(rec, validate_crc=True)
                    new_schemas = {}
                    new_channels = {}
                    new_msgs = []
                    for r in inner:
                        if isinstance(r, Message):
                            new_msgs.append(r)
                        elif isinstance(r, Schema):
                            new_schemas[r.id] = r
                        elif isinstance(r, Channel):
                            new_channels[r.id] = r
                    # a chunk counts whole or not at all
                    res.schemas.update(new_schemas)
                    res.channels.update(new_channels)
                    res.messages.extend(new_msgs)
                elif isinstance(rec, Message):
                    res.messages.append(rec)
                elif isinstance(rec, Schema):
                    res.schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    res.channels[rec.id] = rec
                elif isinstance(rec, Attachment):
                    res.attachments.append(rec)
                elif isinstance(rec, Metadata):
                    res.metadata.append(rec)
                elif isinstance(rec, Footer):
                    res.complete = True
                    footer = rec
                elif isinstance(rec, Statistics):
                    stats = rec
                elif res.profile is None and hasattr(rec, "profile"):
                    res.profile = rec.profile  # type: ignore[attr-defined]
        except _READ_ERRORS as exc:
            res.complete = False
            res.error = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        if res.complete and footer is not None:
            damage = _check_summary(fh, size, footer, stats, len(res.messages), res.unverified)
            if damage is not None:
                res.complete = False
                res.error = f"damaged summary: {damage}"
    return res


_MAGIC = b"\x89MCAP0\r\n"
#: A footer record: opcode, length, summary_start, summary_offset_start, summary_crc.
_FOOTER = struct.Struct("<BQQQI")


def _check_summary(
    fh: IO[bytes], size: int, footer: Footer, stats: Statistics | None, messages: int, unverified: list[str]
) -> str | None:
    """Why a log whose records read to the footer is still not whole, or None.

    The footer must be the file's last record (closing magic at the very end: nothing appended, no
    second copy), its summary CRC must match the summary bytes, and the summary's statistics must
    count the messages read. What cannot be checked (a summary written without a CRC, no summary
    at all) is appended to ``unverified``.
    """
    end = fh.tell()
    if end != size:
        return f"{size - end} bytes follow the footer's closing magic (data appended, or a doubled file)"
    footer_at = size - len(_MAGIC) - _FOOTER.size
    fh.seek(footer_at)
    raw = fh.read(_FOOTER.size)
    if len(raw) != _FOOTER.size:
        return "the footer is not at the end of the file"
    op, length, summary_start, offset_start, crc = _FOOTER.unpack(raw)
    if op != 0x02 or length != 20 or summary_start != footer.summary_start or crc != footer.summary_crc:
        return "the footer is not at the end of the file"
    if summary_start == 0:
        unverified.append("no summary section: the index and statistics cannot be checked")
        return None
    if not (len(_MAGIC) <= summary_start <= footer_at) or not (
        offset_start == 0 or summary_start <= offset_start <= footer_at
    ):
        return f"summary offset {summary_start} is outside the file"
    if crc == 0:
        unverified.append("the summary has no CRC: its bytes cannot be checked")
    else:
        fh.seek(summary_start)
        got = zlib.crc32(fh.read(footer_at + _FOOTER.size - 4 - summary_start))
        if got != crc:
            return f"summary CRC mismatch (recorded {crc:#010x}, computed {got:#010x})"
    if stats is None:
        unverified.append("no statistics record: the message count cannot be checked")
    elif stats.message_count != messages:
        return f"the summary counts {stats.message_count} messages, the data section holds {messages}"
    return None


@dataclass(frozen=True)
class LogData:
    """A log read back: the run's description, the metadata and every topic as columns."""

    path: Path
    run: dict[str, Any]
    metadata: dict[str, str]
    topics: dict[str, dict[str, np.ndarray]]
    message_counts: dict[str, int]
    log_time_ns: dict[str, np.ndarray]
    attachments: dict[str, bytes]
    complete: bool
    #: What the reader could not verify of a complete log (see :class:`ScanResult`).
    unverified: tuple[str, ...] = ()

    def topic(self, name: str) -> dict[str, np.ndarray]:
        """A topic's columns, named as the fields; raises a one-line error if absent."""
        if name not in self.topics or self.message_counts.get(name, 0) == 0:
            raise LogError(f"{self.path}: no {name} messages in this log")
        return self.topics[name]

    @property
    def dt_s(self) -> float:
        return float(self.run["dt_s"])

    @property
    def roll_in_start_s(self) -> float:
        return float(self.run.get("roll_in_start_s", 0.0))

    @property
    def status(self) -> str:
        return self.metadata.get("status", "incomplete")


def _columns(payloads: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """Turn a list of JSON objects into columns; nested objects become ``parent.child``."""
    if not payloads:
        return {}
    keys: list[str] = []
    for p in payloads[:1] + payloads[-1:]:
        for k in p:
            if k not in keys:
                keys.append(k)
    cols: dict[str, np.ndarray] = {}
    for k in keys:
        vals = [p.get(k) for p in payloads]
        first = next((v for v in vals if v is not None), None)
        if isinstance(first, dict):
            sub = _columns([v if isinstance(v, dict) else {} for v in vals])
            for sk, sv in sub.items():
                cols[f"{k}.{sk}"] = sv
        elif isinstance(first, list):
            width = len(first)
            cols[k] = np.array(
                [v if isinstance(v, list) and len(v) == width else [np.nan] * width for v in vals],
                dtype=float,
            )
        elif isinstance(first, bool):
            cols[k] = np.array([bool(v) for v in vals])
        elif isinstance(first, str):
            cols[k] = np.array([v if isinstance(v, str) else "" for v in vals])
        else:
            cols[k] = np.array([np.nan if v is None else v for v in vals], dtype=float)
    return cols


def _check_schema_version(p: Path, run: dict[str, Any]) -> None:
    v = run.get("schema_version", SCHEMA_VERSION)
    try:
        v_int = int(v)
    except (TypeError, ValueError):
        raise LogError(f"{p}: schema_version {v!r} is not a number") from None
    if v_int > SCHEMA_VERSION:
        raise LogError(
            f"{p}: log schema version {v_int} is newer than this horizon_plugin reads "
            f"(version {SCHEMA_VERSION}); upgrade horizon_plugin"
        )


def _run_description(p: Path, res: ScanResult) -> tuple[dict[str, Any], dict[str, str]]:
    meta: dict[str, str] = {}
    for m in res.metadata:
        if m.name == METADATA_NAME:
            meta = dict(m.metadata)
    run: dict[str, Any] = {}
    for a in res.attachments:
        if a.name == RUN_ATTACHMENT:
            try:
                obj = orjson.loads(a.data)
            except orjson.JSONDecodeError:
                raise LogError(f"{p}: attachment {RUN_ATTACHMENT} is not valid JSON") from None
            if not isinstance(obj, dict):
                raise LogError(f"{p}: attachment {RUN_ATTACHMENT} is not a JSON object")
            run = obj
    if not run:
        if res.profile is not None and res.profile != PROFILE and not meta:
            raise LogError(f"{p}: not a horizon_plugin log (profile {res.profile!r}, no {RUN_ATTACHMENT})")
        if not meta:
            raise LogError(f"{p}: not a horizon_plugin log (no {RUN_ATTACHMENT} attachment, no metadata)")
    if "schema_version" in meta:
        _check_schema_version(p, {"schema_version": meta["schema_version"]})
    _check_schema_version(p, run)
    return run, meta


def _decode_messages(
    p: Path, res: ScanResult, topics: Sequence[str] | None
) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, int], dict[str, np.ndarray]]:
    by_topic: dict[str, list[dict[str, Any]]] = {}
    times: dict[str, list[int]] = {}
    counts: dict[str, int] = {}
    for m in res.messages:
        ch = res.channels.get(m.channel_id)
        if ch is None:
            raise LogError(f"{p}: message on unknown channel id {m.channel_id}")
        counts[ch.topic] = counts.get(ch.topic, 0) + 1
        times.setdefault(ch.topic, []).append(m.log_time)
        if topics is not None and ch.topic not in topics:
            continue
        if ch.message_encoding != "json":
            raise LogError(f"{p}: channel {ch.topic} has encoding {ch.message_encoding!r}, expected 'json'")
        try:
            obj = orjson.loads(m.data)
        except orjson.JSONDecodeError:
            raise LogError(
                f"{p}: a {ch.topic} message at log time {m.log_time} ns is not valid JSON"
            ) from None
        if not isinstance(obj, dict):
            raise LogError(f"{p}: a {ch.topic} message at log time {m.log_time} ns is not a JSON object")
        by_topic.setdefault(ch.topic, []).append(obj)
    cols = {t: _columns(v) for t, v in by_topic.items()}
    return cols, counts, {t: np.array(v, dtype=np.int64) for t, v in times.items()}


def _truncation_message(p: Path, res: ScanResult) -> str:
    last = max((m.log_time for m in res.messages), default=None)
    upto = f"up to t = {last / NS_PER_S:.3f} s" if last is not None else "none"
    why = f" ({res.error})" if res.error else ""
    return (
        f"{p}: truncated or damaged log{why}: {len(res.messages)} messages could be read, {upto}; "
        f"run 'horizon recover {p} --out FIXED.mcap' to save them"
    )


def read_log(path: str | Path, topics: Sequence[str] | None = None, allow_truncated: bool = False) -> LogData:
    """Read a log: the run description, metadata, attachments and topics as numpy columns.

    Raises
    ------
    TruncatedLogError
        If the file was cut or damaged (unless ``allow_truncated``).
    LogError
        If the file is not a horizon_plugin MCAP log, or is from a newer schema version.
    """
    p = Path(path)
    res = scan(p)
    if not res.complete and not allow_truncated:
        last = max((m.log_time for m in res.messages), default=0)
        raise TruncatedLogError(_truncation_message(p, res), len(res.messages), last / NS_PER_S)
    run, meta = _run_description(p, res)
    if not run:
        # a complete log whose run.json attachment was lost: rebuild from metadata
        run = {k: _meta_value(v) for k, v in meta.items()}
    _check_run(p, run)
    cols, counts, times = _decode_messages(p, res, topics)
    _check_columns(p, cols, res.complete)
    atts = {a.name: a.data for a in res.attachments}
    return LogData(p, run, meta, cols, counts, times, atts, res.complete, tuple(res.unverified))


def _check_run(p: Path, run: dict[str, Any]) -> None:
    """The run description's numbers a reader relies on: a positive finite step, a finite roll-in."""
    dt = run.get("dt_s")
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not (math.isfinite(dt) and dt > 0):
        raise LogError(f"{p}: {RUN_ATTACHMENT} dt_s = {dt!r}, expected a positive step in seconds")
    t0 = run.get("roll_in_start_s", 0.0)
    if isinstance(t0, bool) or not isinstance(t0, (int, float)) or not math.isfinite(t0):
        raise LogError(f"{p}: {RUN_ATTACHMENT} roll_in_start_s = {t0!r}, expected a time in seconds")


def _check_columns(p: Path, cols: dict[str, dict[str, np.ndarray]], complete: bool) -> None:
    """/fdm and /horizon as decoded: numeric fields numeric and finite, one message of each per step."""
    wanted = {
        TOPIC_FDM: (*FDM_SCALAR_FIELDS, "specific_force_body_m_s2"),
        TOPIC_HORIZON: ("t_s", *HORIZON_FLOAT_FIELDS),
    }
    for topic, fields in wanted.items():
        c = cols.get(topic)
        if not c:
            continue
        for k in fields:
            v = c.get(k)
            if v is None:
                raise LogError(f"{p}: {topic} has no field {k!r}")
            if v.dtype.kind != "f":
                raise LogError(f"{p}: {topic} field {k} holds {v.dtype.name} values, expected numbers")
            bad = np.flatnonzero(~np.isfinite(v.reshape(v.shape[0], -1)).all(axis=1))
            if bad.size:
                raise LogError(
                    f"{p}: {topic} field {k} is null or not finite in message {int(bad[0])}, expected a number"
                )
    if cols.get(TOPIC_FDM) and cols.get(TOPIC_HORIZON):
        n_fdm, n_hor = len(cols[TOPIC_FDM]["t_s"]), len(cols[TOPIC_HORIZON]["t_s"])
        if abs(n_fdm - n_hor) > (0 if complete else 1):
            raise LogError(
                f"{p}: /horizon has {n_hor} messages but /fdm has {n_fdm}, expected one of each per step"
            )


def _meta_value(v: str) -> Any:
    try:
        return orjson.loads(v)
    except orjson.JSONDecodeError:
        return v


def iter_fdm_samples(log: LogData) -> Iterator[FdmSample]:
    """The log's /fdm messages as the samples the instrument consumed."""
    fdm = log.topic(TOPIC_FDM)
    n = len(fdm["t_s"])
    for k in FDM_REQUIRED:
        if k not in fdm:
            raise LogError(f"{log.path}: /fdm has no field {k!r}")
    f = fdm["specific_force_body_m_s2"]
    if f.ndim != 2 or f.shape[1] != 3:
        raise LogError(f"{log.path}: /fdm specific_force_body_m_s2 is not a 3-vector")
    has_controls = "controls.aileron" in fdm
    cols = [fdm[k].tolist() for k in FDM_SCALAR_FIELDS]
    fl = f.tolist()
    ctrl = None
    if has_controls:
        ctrl = list(zip(*(fdm[f"controls.{k}"].tolist() for k in CONTROL_FIELDS)))
    for i in range(n):
        t, roll, pitch, hdg, p, q, r, w, tas, alt, a, b, nz = (c[i] for c in cols)
        yield FdmSample(
            t,
            roll,
            pitch,
            hdg,
            p,
            q,
            r,
            w,
            tuple(fl[i]),
            tas,
            alt,
            a,
            b,
            nz,  # type: ignore[arg-type]
            ctrl[i] if ctrl is not None else None,
        )


# -- recovery -------------------------------------------------------------------------
@dataclass(frozen=True)
class RecoveryReport:
    messages: int
    last_time_s: float
    was_complete: bool
    error: str | None


def recover(src: str | Path, dst: str | Path, force: bool = False) -> RecoveryReport:
    """Write a valid, indexed log of everything in ``src`` before its cut (whole chunks only).

    ``src`` is only read, never moved or removed. The copy is written to its own partial file
    (created exclusively: a path another writer holds is refused) and renamed to ``dst`` once
    whole; an existing ``dst`` is refused unless ``force``.
    """
    sp, dp = Path(src), Path(dst)
    if sp.resolve() == dp.resolve():
        raise UserInputError(f"--out {dp}: must differ from the log being recovered")
    if dp.exists() and not force:
        raise UserInputError(f"--out {dp}: exists; pass --force to replace it")
    tmp = partial_path(dp)
    if tmp.resolve() == sp.resolve():
        # recovering X.partial into X: never write over (or remove) the input
        tmp = dp.with_name(dp.name + ".recovering.partial")
    res = scan(sp)
    run, meta = _run_description(sp, res)
    if not run:
        run = {k: _meta_value(v) for k, v in meta.items()}
    if "dt_s" not in run:
        raise LogError(f"{sp}: no dt_s in the run description; cannot rebuild log times")
    _check_run(sp, run)
    chan_topic = {cid: ch.topic for cid, ch in res.channels.items()}
    msgs = [m for m in res.messages if chan_topic.get(m.channel_id) in (TOPIC_FDM, TOPIC_HORIZON, TOPIC_TF)]
    # keep whole steps only: a step is whole when /fdm, /horizon and both /tf messages are there
    per_time: dict[int, int] = {}
    for m in msgs:
        per_time[m.log_time] = per_time.get(m.log_time, 0) + 1
    whole = sorted(t for t, n in per_time.items() if n >= 4)
    cut_ns = whole[-1] if whole else -1
    msgs = [m for m in msgs if m.log_time <= cut_ns]
    last_ns = max(cut_ns, 0)
    extra_att = [(a.name, a.media_type, a.data) for a in res.attachments if a.name != RUN_ATTACHMENT]
    run_clean = {k: v for k, v in run.items() if k != "schema_version"}
    status = meta.get("status", "incomplete") if res.complete else "incomplete"
    reason = meta.get("reason") if res.complete else f"recovered from a truncated log ({res.error})"
    w = LogWriter(dp, run_clean, extra_att, partial=tmp)
    try:
        msgs.sort(key=lambda m: m.log_time)  # stable: keeps the per-step order of the original
        for m in msgs:
            w.write_raw(chan_topic[m.channel_id], m.log_time, m.data, m.sequence)
        extra: dict[str, Any] = {"recovered_from": sp.name}
        w.close(status, reason=reason, **extra)
    except BaseException:
        w.abort()
        raise
    return RecoveryReport(len(msgs), last_ns / NS_PER_S, res.complete, res.error)
