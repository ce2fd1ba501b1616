"""An MCAP file's data section read as a stream, in bounded memory, every checksum it carries checked.

Records are read one at a time with ``mcap``'s :class:`~mcap.stream_reader.StreamReader` (no offset
of the file is trusted: no seeking). Each chunk is decompressed here, bounded: at most
:data:`MAX_CHUNK_BYTES` and its declared size (no more is decompressed than declared), and all
chunks together at most :data:`MAX_EXPANSION` times the file's size; its CRC (the uncompressed
data's) is checked, as are the data section's and the summary section's CRCs where the writer
wrote them (a CRC of 0 means none). A record longer than the file, a chunk whose data is not its
declared size, or a bad CRC is refused.

Only the schemas, channels and messages of the data section are handed on; the summary section
(indexes, statistics, copies of the channels) is checked, not used.
"""

from __future__ import annotations

import io
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from horizon_plugin.core.errors import UserInputError

__all__ = ["MAX_CHUNK_BYTES", "MAX_EXPANSION", "MCAP_MAGIC", "MIN_MCAP_BYTES", "data_records"]

#: The first (and last) eight bytes of every MCAP file.
MCAP_MAGIC = b"\x89MCAP0\r\n"
#: The smallest MCAP file: the magic, a header record, a footer record, the magic, bytes.
MIN_MCAP_BYTES = 8 + 17 + 29 + 8
#: The largest chunk decompressed, bytes (writers chunk at 1 to 8 MiB; one huge message may make
#: a larger chunk).
MAX_CHUNK_BYTES = 256 * 2**20
#: All chunks together decompress to at most this many times the file's size (recorded messages
#: compress 2 to 10 times).
MAX_EXPANSION = 100
_FOOTER_BYTES = 29


def _decompress(path: Path, chunk: Any) -> bytes:
    size = int(chunk.uncompressed_size)
    if size > MAX_CHUNK_BYTES:
        raise UserInputError(
            f"{path}: an MCAP chunk declares {size} bytes uncompressed, more than {MAX_CHUNK_BYTES}, "
            "expected a recorded chunk"
        )
    if chunk.compression == "zstd":
        import zstandard

        with zstandard.ZstdDecompressor().stream_reader(io.BytesIO(chunk.data)) as r:
            data = r.read(size + 1)
    elif chunk.compression == "lz4":
        import lz4.frame

        data = lz4.frame.LZ4FrameDecompressor().decompress(chunk.data, max_length=size + 1)
    elif chunk.compression == "":
        data = chunk.data
    else:
        raise UserInputError(
            f"{path}: an MCAP chunk is compressed with {chunk.compression!r}, expected zstd, lz4 or none"
        )
    if len(data) != size:
        raise UserInputError(
            f"{path}: corrupt MCAP: a chunk holds {len(data)}{'+' if len(data) > size else ''} bytes, "
            f"it declares {size}, expected an undamaged file"
        )
    if chunk.uncompressed_crc != 0 and zlib.crc32(data) != chunk.uncompressed_crc:
        raise UserInputError(
            f"{path}: corrupt MCAP: a chunk's CRC is {zlib.crc32(data):#010x}, it declares "
            f"{chunk.uncompressed_crc:#010x}, expected an undamaged file"
        )
    return bytes(data)


def _chunk_records(data: bytes) -> Iterator[Any]:
    from mcap.data_stream import ReadDataStream
    from mcap.opcode import Opcode
    from mcap.records import Channel, Message, Schema

    stream = ReadDataStream(io.BytesIO(data))
    while stream.count < len(data):
        opcode = stream.read1()
        length = stream.read8()
        if length > len(data) - stream.count:
            raise ValueError("a record inside a chunk is longer than the chunk")
        start = stream.count
        if opcode == Opcode.CHANNEL:
            yield Channel.read(stream)
        elif opcode == Opcode.MESSAGE:
            yield Message.read(stream, length)
        elif opcode == Opcode.SCHEMA:
            yield Schema.read(stream)
        rest = length - (stream.count - start)
        if rest > 0:
            stream.read(rest)


def _check_summary_crc(path: Path, footer: Any, size: int) -> None:
    if footer.summary_start == 0 or footer.summary_crc == 0:
        return
    end = size - len(MCAP_MAGIC) - 4  # through the footer's summary_offset_start field
    if not 0 < footer.summary_start < end:
        raise UserInputError(
            f"{path}: corrupt MCAP: the footer places the summary at byte {footer.summary_start} of "
            f"{size}, expected an undamaged file"
        )
    crc = 0
    with open(path, "rb") as fh:
        fh.seek(footer.summary_start)
        left = end - footer.summary_start
        while left > 0:
            block = fh.read(min(left, 1 << 20))
            if not block:
                break
            crc = zlib.crc32(block, crc)
            left -= len(block)
    if crc != footer.summary_crc:
        raise UserInputError(
            f"{path}: corrupt MCAP: the summary's CRC is {crc:#010x}, the footer declares "
            f"{footer.summary_crc:#010x}, expected an undamaged file"
        )


def data_records(path: Path) -> Iterator[Any]:
    """The schemas, channels and messages of an MCAP's data section, in file order, checked.

    Parameters
    ----------
    path
        The file (it ends with the MCAP magic: the caller checked).

    Yields
    ------
    mcap.records.Schema, mcap.records.Channel or mcap.records.Message
        Each record as ``mcap`` reads it.

    Raises
    ------
    UserInputError
        A bound exceeded or a CRC that does not match. ``mcap``'s own errors (a record it cannot
        read) pass through: the caller words them.
    """
    from mcap.records import Channel, Chunk, DataEnd, Footer, Message, Schema
    from mcap.stream_reader import StreamReader

    size = path.stat().st_size
    if size < MIN_MCAP_BYTES:
        raise UserInputError(
            f"{path}: truncated MCAP: {size} bytes, shorter than the smallest MCAP file "
            f"({MIN_MCAP_BYTES}: magic, header, footer, magic), expected a finished MCAP file"
        )
    expanded = 0
    in_data = True
    with open(path, "rb") as fh:
        reader = StreamReader(fh, emit_chunks=True, validate_crcs=True, record_size_limit=size)
        for rec in reader.records:
            if isinstance(rec, DataEnd):
                in_data = False
            elif isinstance(rec, Footer):
                _check_summary_crc(path, rec, size)
            elif not in_data:
                continue
            elif isinstance(rec, Chunk):
                expanded += int(rec.uncompressed_size)
                if expanded > MAX_EXPANSION * size:
                    raise UserInputError(
                        f"{path}: the MCAP's chunks decompress to more than {MAX_EXPANSION} times its "
                        f"size ({size} bytes), expected recorded messages"
                    )
                yield from _chunk_records(_decompress(path, rec))
            elif isinstance(rec, (Schema, Channel, Message)):
                yield rec
