"""An MCAP file written a chunk at a time from pre-built message records, on mcap's public API.

mcap's ``Writer.add_message`` costs several microseconds a message; a step of this project's log is
four messages. :class:`ChunkFileWriter` takes a whole chunk's message records as one buffer (built by
one vectorised numpy operation, :mod:`.cdr`) with its message index, and writes the file's records
with mcap's public ``mcap.records`` classes and ``mcap.data_stream.RecordBuilder``: the header,
schemas and channels (in the data section, before any chunk, so that a cut file keeps them),
attachments, chunks and their message indexes, metadata, and the summary (schemas, channels,
statistics, chunk, attachment and metadata indexes, summary offsets, a footer with its CRC) laid out
as mcap's own writer lays it out.
"""

from __future__ import annotations

import struct
import zlib
from typing import IO

import lz4.frame
import numpy as np
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    AttachmentIndex,
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

__all__ = ["COMPRESSIONS", "MAGIC", "MESSAGE_HEADER_BYTES", "ChunkFileWriter"]

MAGIC = b"\x89MCAP0\r\n"
#: A message record's bytes before its data: opcode, length, channel id, sequence, log and publish time.
MESSAGE_HEADER_BYTES = 1 + 8 + 2 + 4 + 8 + 8
#: The chunk compressions this writer knows (MCAP's names; "" is none).
COMPRESSIONS = ("zstd", "lz4", "")
_MESSAGE_INDEX_HEAD = struct.Struct("<BQHI")


class ChunkFileWriter:
    """Writes an indexed, chunked MCAP file whose chunks arrive whole.

    Parameters
    ----------
    stream
        The binary stream the file is written to (not closed by :meth:`finish`).
    compression
        ``"zstd"``, ``"lz4"`` or ``""`` (none).
    level
        The zstd level (ignored by the other compressions).
    """

    def __init__(self, stream: IO[bytes], compression: str = "zstd", level: int = 3) -> None:
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression {compression!r}: expected one of {COMPRESSIONS}")
        self._stream = stream
        self._rb = RecordBuilder()
        self._compression = compression
        self._zstd = zstandard.ZstdCompressor(level=level) if compression == "zstd" else None
        self._crc = 0
        self._pos = 0
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._attachment_indexes: list[AttachmentIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._stats = Statistics(
            attachment_count=0,
            channel_count=0,
            channel_message_counts={},
            chunk_count=0,
            message_count=0,
            metadata_count=0,
            message_start_time=0,
            message_end_time=0,
            schema_count=0,
        )

    def _emit(self, data: bytes) -> int:
        """Write data-section bytes; return the offset they start at."""
        at = self._pos
        self._crc = zlib.crc32(data, self._crc)
        self._stream.write(data)
        self._pos += len(data)
        return at

    def _emit_records(self) -> tuple[int, int]:
        """Write what the record builder holds; return its offset and length."""
        data = self._rb.end()
        return self._emit(data), len(data)

    def start(self, profile: str, library: str) -> None:
        """Write the magic and the header record.

        Parameters
        ----------
        profile
            The header's profile.
        library
            The header's library (who wrote the file).
        """
        self._emit(MAGIC)
        Header(profile=profile, library=library).write(self._rb)
        self._emit_records()

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Write a schema record and return its id.

        Parameters
        ----------
        name
            The schema's name (e.g. ``foxglove_msgs/msg/FrameTransform``).
        encoding
            The schema encoding (``ros2msg``, ``jsonschema``).
        data
            The schema text.
        """
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        self._stats.schema_count += 1
        schema.write(self._rb)
        self._emit_records()
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        """Write a channel record and return its id.

        Parameters
        ----------
        topic
            The channel's topic.
        message_encoding
            Its messages' encoding (``cdr``, ``json``).
        schema_id
            The schema of its messages.
        """
        ch = Channel(
            id=len(self._channels) + 1,
            topic=topic,
            message_encoding=message_encoding,
            schema_id=schema_id,
            metadata={},
        )
        self._channels.append(ch)
        self._stats.channel_count += 1
        self._stats.channel_message_counts[ch.id] = 0
        ch.write(self._rb)
        self._emit_records()
        return ch.id

    def add_attachment(self, name: str, media_type: str, data: bytes) -> None:
        """Write an attachment (log and create time 0) and remember its index.

        Parameters
        ----------
        name
            The attachment's name.
        media_type
            Its media type.
        data
            Its bytes.
        """
        Attachment(create_time=0, log_time=0, name=name, media_type=media_type, data=data).write(self._rb)
        at, length = self._emit_records()
        self._attachment_indexes.append(
            AttachmentIndex(
                offset=at,
                length=length,
                log_time=0,
                create_time=0,
                data_size=len(data),
                name=name,
                media_type=media_type,
            )
        )
        self._stats.attachment_count += 1

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Write a metadata record and remember its index.

        Parameters
        ----------
        name
            The record's name.
        data
            Its string entries.
        """
        Metadata(name=name, metadata=data).write(self._rb)
        at, length = self._emit_records()
        self._metadata_indexes.append(MetadataIndex(offset=at, length=length, name=name))
        self._stats.metadata_count += 1

    def write_chunk(
        self, records: bytes | memoryview, index: dict[int, np.ndarray], start_ns: int, end_ns: int
    ) -> None:
        """Compress and write one chunk of message records, then its message indexes.

        Parameters
        ----------
        records
            The chunk's message records, back to back (each :data:`MESSAGE_HEADER_BYTES` of header
            and its data), in log-time order.
        index
            For each channel id, an ``(n, 2)`` ``uint64`` array of (log time, offset of the record in
            ``records``), in log-time order.
        start_ns, end_ns
            The first and last message's log time.
        """
        data = bytes(records)
        n = sum(len(v) for v in index.values())
        if n == 0:
            return
        if self._compression == "zstd":
            assert self._zstd is not None
            packed = self._zstd.compress(data)
        elif self._compression == "lz4":
            packed = lz4.frame.compress(data)
        else:
            packed = data
        chunk = Chunk(
            compression=self._compression,
            data=packed,
            message_start_time=start_ns,
            message_end_time=end_ns,
            uncompressed_crc=zlib.crc32(data),
            uncompressed_size=len(data),
        )
        chunk.write(self._rb)
        chunk_at, chunk_len = self._emit_records()
        parts = []
        offsets: dict[int, int] = {}
        pos = self._pos
        for cid in sorted(index):
            entries = np.ascontiguousarray(index[cid], dtype="<u8")
            body = entries.tobytes()
            offsets[cid] = pos
            head = _MESSAGE_INDEX_HEAD.pack(Opcode.MESSAGE_INDEX, 6 + len(body), cid, len(body))
            parts += [head, body]
            pos += len(head) + len(body)
            self._stats.channel_message_counts[cid] = self._stats.channel_message_counts.get(cid, 0) + len(
                entries
            )
        mi = b"".join(parts)
        self._emit(mi)
        self._chunk_indexes.append(
            ChunkIndex(
                message_start_time=start_ns,
                message_end_time=end_ns,
                chunk_start_offset=chunk_at,
                chunk_length=chunk_len,
                message_index_offsets=offsets,
                message_index_length=len(mi),
                compression=self._compression,
                compressed_size=len(packed),
                uncompressed_size=len(data),
            )
        )
        st = self._stats
        if st.message_count == 0 or start_ns < st.message_start_time:
            st.message_start_time = start_ns
        st.message_end_time = max(st.message_end_time, end_ns)
        st.message_count += n
        st.chunk_count += 1

    def flush(self) -> None:
        """Flush the stream (every chunk is written whole by :meth:`write_chunk`)."""
        self._stream.flush()

    def finish(self) -> None:
        """Write the data end, the summary, the summary offsets, the footer and the closing magic."""
        DataEnd(data_section_crc=self._crc).write(self._rb)
        self._emit_records()
        summary_start = self._pos
        sb = RecordBuilder()
        groups: list[SummaryOffset] = []

        def group(opcode: int, records: list) -> None:
            start = sb.count
            for r in records:
                r.write(sb)
            groups.append(SummaryOffset(opcode, summary_start + start, sb.count - start))

        group(Opcode.SCHEMA, self._schemas)
        group(Opcode.CHANNEL, self._channels)
        group(Opcode.STATISTICS, [self._stats])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.ATTACHMENT_INDEX, self._attachment_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        offsets_start = summary_start + sb.count
        for g in groups:
            g.write(sb)
        summary = sb.end()
        crc = zlib.crc32(summary)
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start, offsets_start), crc)
        self._stream.write(summary)
        Footer(summary_start=summary_start, summary_offset_start=offsets_start, summary_crc=crc).write(
            self._rb
        )
        self._stream.write(self._rb.end())
        self._stream.write(MAGIC)
        self._stream.flush()
