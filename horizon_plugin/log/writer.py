"""Writing a log: :class:`LogWriter` (a context manager that always finishes the file), the partial
file renamed into place when finished, and the guarded file that turns write errors into one line.

Writing goes to ``<name>.partial`` next to the requested path, created exclusively (a second writer
aimed at the same path is refused), and is renamed to the requested path when finished. Chunks are
closed at least once per simulated second, so a writer killed mid-way loses at most about a second
(two where the producer hands its steps over a second at a time, as every producer does):
``horizon recover`` rebuilds a valid log from the ``.partial`` file. Only mcap's public API is used.
"""

from __future__ import annotations

import contextlib
import errno
import io
import math
import os
import struct
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np
import orjson
from mcap.writer import CompressionType, IndexType, Writer

from horizon_plugin import __version__
from horizon_plugin.core.errors import RunFailedError, UserInputError
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import HorizonOutput, regime_name
from horizon_plugin.instrument.rows import outputs_from_rows, samples_from_rows

from . import cdr
from .frames import aircraft_quaternion, frame_transform, gyro_quaternion
from .mcapfile import COMPRESSIONS, ChunkFileWriter
from .schema import (
    CHUNK_SIZE_BYTES,
    FDM_SCHEMA,
    FRAME_AIRCRAFT,
    FRAME_GYRO,
    FRAME_TRANSFORM_SCHEMA,
    HORIZON_SCHEMA,
    JSON_SCHEMA_VERSION,
    METADATA_NAME,
    NS_PER_S,
    PROFILE,
    RUN_ATTACHMENT,
    SCHEMA_VERSION,
    TOPIC_FDM,
    TOPIC_HORIZON,
    TOPIC_TF,
    metadata_record,
)

__all__ = ["DEFAULT_COMPRESSION", "ENCODINGS", "ZSTD_LEVEL", "GuardedFile", "LogWriter", "partial_path"]

#: The message encodings a log can be written in; the first is the default.
ENCODINGS = ("cdr", "json")
#: The chunk compression of CDR logs, and its zstd level, chosen by measurement (docs/design_notes.md).
DEFAULT_COMPRESSION = "zstd"
ZSTD_LEVEL = 1
#: A message record's header: opcode, record length, channel id, sequence, log time, publish time.
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")


def partial_path(path: Path) -> Path:
    """Where a log is written until it is finished."""
    return path.with_name(path.name + ".partial")


class GuardedFile(io.RawIOBase):
    """A file wrapper that turns any write error into one ``RunFailedError`` naming the file."""

    def __init__(self, fh: IO[bytes], name: str) -> None:
        self._fh = fh
        self._name = name
        self.failed: OSError | None = None

    def writable(self) -> bool:
        """Always True: the wrapper is for writing."""
        return True

    def write(self, b: Any) -> int:  # type: ignore[override]
        """Write ``b`` to the file; an ``OSError`` becomes one ``RunFailedError`` naming the file."""
        try:
            return self._fh.write(b)
        except OSError as exc:
            self.failed = exc
            why = "no space left on device" if exc.errno == errno.ENOSPC else (exc.strerror or str(exc))
            raise RunFailedError(f"{self._name}: writing the log failed: {why}") from None

    def tell(self) -> int:
        """The file's position."""
        return self._fh.tell()

    def flush(self) -> None:
        """Flush the file; an ``OSError`` becomes one ``RunFailedError`` naming the file."""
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
    partial
        Write here (created exclusively) instead of ``<path>.partial`` until finished (recovery of
        ``X.partial`` into ``X`` must not use its own input's name).
    encoding
        ``"cdr"`` (the default: fixed-layout ROS 2 CDR messages with ``ros2msg`` schemas, each chunk
        encoded in one vectorised operation, schema version 2) or ``"json"`` (JSON messages with
        JSON Schemas through mcap's ``Writer``, schema version 1, as every log before version 2).
    compression
        The chunk compression of a CDR log: ``"zstd"`` (default), ``"lz4"`` or ``""``; JSON logs
        are always zstd.
    """

    def __init__(
        self,
        path: str | Path | None,
        run: dict[str, Any],
        attachments: Sequence[tuple[str, str, bytes]] = (),
        stream: IO[bytes] | None = None,
        partial: str | Path | None = None,
        encoding: str = "cdr",
        compression: str = DEFAULT_COMPRESSION,
    ) -> None:
        if encoding not in ENCODINGS:
            raise UserInputError(f"log encoding {encoding!r}: expected one of {', '.join(ENCODINGS)}")
        if compression not in COMPRESSIONS:
            raise UserInputError(f"log compression {compression!r}: expected zstd, lz4 or none ('')")
        self.encoding = encoding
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
        self._guard = GuardedFile(self._fh, str(self.path) if self.path else "log stream")
        self._buf = io.BufferedWriter(self._guard, buffer_size=1 << 16)
        self._next_flush_ns = NS_PER_S
        self._pending_blocks: list[tuple[np.ndarray, np.ndarray]] = []
        self._pending_raw: list[tuple[int, int, bytes, int]] = []
        if encoding == "cdr":
            self._start_cdr(attachments, compression)
            return
        self._w = Writer(
            self._buf,
            chunk_size=CHUNK_SIZE_BYTES,
            compression=CompressionType.ZSTD,
            index_types=IndexType.ALL,
            enable_crcs=True,
            enable_data_crcs=True,
        )
        self._add = self._w.add_message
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
        run_json = orjson.dumps(
            {"schema_version": JSON_SCHEMA_VERSION, **self.run}, option=orjson.OPT_INDENT_2
        )
        w.add_attachment(0, 0, RUN_ATTACHMENT, "application/json", run_json)
        for name, media, data in attachments:
            w.add_attachment(0, 0, name, media, data)

    def _start_cdr(self, attachments: Sequence[tuple[str, str, bytes]], compression: str) -> None:
        cw = self._cw = ChunkFileWriter(self._buf, compression, ZSTD_LEVEL)
        cw.start(profile=PROFILE, library=f"horizon_plugin {__version__}")
        s_fdm = cw.register_schema(cdr.FDM_SCHEMA_NAME, "ros2msg", cdr.FDM_MSG.encode())
        s_hor = cw.register_schema(cdr.HORIZON_SCHEMA_NAME, "ros2msg", cdr.HORIZON_MSG.encode())
        s_tf = cw.register_schema(
            cdr.FRAME_TRANSFORM_SCHEMA_NAME, "ros2msg", cdr.FRAME_TRANSFORM_MSG.encode()
        )
        self._ch_fdm = cw.register_channel(TOPIC_FDM, "cdr", s_fdm)
        self._ch_hor = cw.register_channel(TOPIC_HORIZON, "cdr", s_hor)
        self._ch_tf = cw.register_channel(TOPIC_TF, "cdr", s_tf)
        self._channel_of = {TOPIC_FDM: self._ch_fdm, TOPIC_HORIZON: self._ch_hor, TOPIC_TF: self._ch_tf}
        self._block = cdr.StepBlock((self._ch_fdm, self._ch_hor, self._ch_tf), self.dt_ns)
        self.run = {k: v for k, v in self.run.items() if k != "schema_version"}
        run_json = orjson.dumps({"schema_version": SCHEMA_VERSION, **self.run}, option=orjson.OPT_INDENT_2)
        cw.add_attachment(RUN_ATTACHMENT, "application/json", run_json)
        for name, media, data in attachments:
            cw.add_attachment(name, media, data)

    def _flush_cdr(self) -> None:
        """Encode the pending steps (or copied messages) as one chunk and write it."""
        if self._pending_blocks:
            blocks, self._pending_blocks = self._pending_blocks, []
            steps = np.concatenate([b[0] for b in blocks])
            self._write_rows(steps, np.concatenate([b[1] for b in blocks]))
        elif self._pending_raw:
            raw, self._pending_raw = self._pending_raw, []
            parts, index, pos = [], {}, 0
            for ch, t, data, seq in raw:
                parts.append(_MESSAGE_HEAD.pack(0x05, 22 + len(data), ch, seq, t, t))
                parts.append(data)
                index.setdefault(ch, []).append((t, pos))
                pos += 31 + len(data)
            arrays = {ch: np.array(v, dtype=np.uint64) for ch, v in index.items()}
            self._cw.write_chunk(b"".join(parts), arrays, raw[0][1], max(r[1] for r in raw))
        self._cw.flush()

    def _write_rows(self, steps: np.ndarray, rows: np.ndarray) -> None:
        """Encode these steps' rows as one chunk and write it."""
        records, index = self._block.encode(steps, rows)
        t0, t1 = int(steps[0]) * self.dt_ns, int(steps[-1]) * self.dt_ns
        self._cw.write_chunk(memoryview(records).cast("B"), index, t0, t1)

    def write_block(self, first_step: int, rows: np.ndarray) -> None:
        """Write a block of consecutive steps' rows on every channel (log time ``step * dt_ns``).

        The chunks close after the first step at or past each simulated second, however the
        blocks fall, so a flight gives the same file whatever its blocks.

        Parameters
        ----------
        first_step
            The index of the block's first step; it must follow the last step written.
        rows
            ``(n, ROW_SIZE)`` rows (:data:`~horizon_plugin.instrument.rows.ROW_COLUMNS`); copied.
        """
        n = len(rows)
        if not n:
            return
        if first_step <= self._last_step:
            raise ValueError(f"step {first_step} after step {self._last_step}: log time must grow")
        if self.encoding != "cdr":
            for j, (f, o) in enumerate(zip(samples_from_rows(rows), outputs_from_rows(rows))):
                self._json_step(first_step + j, f, o)
            return
        steps = np.arange(first_step, first_step + n, dtype=np.int64)
        t_ns = steps * self.dt_ns
        j = 0
        while j < n:
            # the chunk closes after the first step at or past the next simulated second
            end = j + int(np.searchsorted(t_ns[j:], self._next_flush_ns))
            self._pending_blocks.append((steps[j : end + 1], np.array(rows[j : end + 1], dtype=np.float64)))
            if end >= n:
                break
            self._flush_cdr()
            self._next_flush_ns = (int(t_ns[end]) // NS_PER_S + 1) * NS_PER_S
            j = end + 1
        self._last_step = first_step + n - 1
        self._last_t_s = float(rows[-1, 0])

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

    def _json_step(self, step: int, fdm: FdmSample, out: HorizonOutput) -> None:
        """Write one step of a JSON log: its sample on ``/fdm``, the output on ``/horizon`` and ``/tf``."""
        spin_axis = out.spin_axis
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
        if fdm.suction_inhg == fdm.suction_inhg:  # measured (not NaN): JSON has no NaN
            msg_fdm["suction_inhg"] = fdm.suction_inhg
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
            "regime": regime_name(out.regime),
            "tumbled": out.tumbled,
        }
        msg_hor["spin_axis"] = [spin_axis[0], spin_axis[1], spin_axis[2]]
        sec, nsec = divmod(t_ns, NS_PER_S)
        stamp = {"sec": sec, "nsec": nsec}
        tf_air = frame_transform(
            stamp, FRAME_AIRCRAFT, aircraft_quaternion(fdm.roll_rad, fdm.pitch_rad, fdm.heading_rad)
        )
        dumps = orjson.dumps
        add = self._add
        add(self._ch_fdm, t_ns, dumps(msg_fdm), t_ns, step)
        add(self._ch_hor, t_ns, dumps(msg_hor), t_ns, step)
        add(self._ch_tf, t_ns, dumps(tf_air), t_ns, 2 * step)
        tf_gyro = frame_transform(stamp, FRAME_GYRO, gyro_quaternion(spin_axis, fdm.heading_rad))
        add(self._ch_tf, t_ns, dumps(tf_gyro), t_ns, 2 * step + 1)
        self._last_step = step
        self._last_t_s = fdm.t_s
        self._maybe_flush(t_ns)

    def _maybe_flush(self, t_ns: int) -> None:
        if t_ns >= self._next_flush_ns:
            # close the chunk once per simulated second: a killed run loses at most ~1 s
            if self.encoding == "cdr":
                self._flush_cdr()
            else:
                self._w.flush()
            self._next_flush_ns = (t_ns // NS_PER_S + 1) * NS_PER_S

    def write_raw(self, topic: str, log_time_ns: int, data: bytes, sequence: int) -> None:
        """Copy an already encoded message (recovery). Messages must come in whole steps, in time order.

        Parameters
        ----------
        topic
            The message's topic (``/fdm``, ``/horizon`` or ``/tf``).
        log_time_ns
            Its log time (and publish time), integer nanoseconds.
        data
            The encoded message.
        sequence
            Its sequence number.
        """
        self._maybe_flush(log_time_ns)
        if self.encoding == "cdr":
            self._pending_raw.append((self._channel_of[topic], log_time_ns, data, sequence))
        else:
            self._add(self._channel_of[topic], log_time_ns, data, log_time_ns, sequence)
        self._raw_messages += 1
        self._last_t_s = log_time_ns / NS_PER_S

    def close(self, status: str = "complete", reason: str | None = None, **extra: Any) -> None:
        """Write the metadata record, finish the file and move it to its final path.

        Parameters
        ----------
        status
            ``complete``, or ``incomplete`` for a run that was interrupted or failed.
        reason
            Why an incomplete run stopped.
        **extra
            Further metadata entries.
        """
        if self._closed:
            return
        self._closed = True
        self.status = status
        meta = metadata_record(
            self.run,
            status=status,
            reason=reason,
            stopped_at_s=None if status == "complete" else self._last_t_s,
            schema_version=SCHEMA_VERSION if self.encoding == "cdr" else JSON_SCHEMA_VERSION,
            **extra,
        )
        try:
            if self.encoding == "cdr":
                self._flush_cdr()
                self._cw.add_metadata(METADATA_NAME, meta)
                self._cw.finish()
            else:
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
