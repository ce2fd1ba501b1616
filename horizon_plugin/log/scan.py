"""A log's linear scan: every record in order up to a cut or damage, then the summary's checks."""

from __future__ import annotations

import io
import stat
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

import zstandard
from mcap.exceptions import McapError
from mcap.records import Attachment, Channel, Chunk, Footer, Message, Metadata, Schema, Statistics
from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk

from .checks import LogError
from .schema import MAX_CHUNK_BYTES

__all__ = ["ScanResult", "scan", "scan_bytes"]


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
        st = p.stat()
        if not stat.S_ISREG(st.st_mode):  # a FIFO or a device would block or never end
            raise LogError(f"{p}: not a regular file, expected an MCAP log")
        size = st.st_size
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
    """Why a log whose records read to the footer is still not whole, or None."""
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
