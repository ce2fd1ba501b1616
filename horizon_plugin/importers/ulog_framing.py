"""A ULog's framing walked before ``pyulog`` reads it: streamed, in bounded memory, refusing early.

Every message's 3-byte header (``uint16 size, uint8 type``) is read from the 16-byte file header on,
in blocks of :data:`BLOCK_BYTES`; only the small definition messages are looked into. Refused:

* a file that ends inside a message, or before its data section (no ``add_logged`` message), or
  shorter than the offsets of appended data its flag bits announce: truncated. A ULog has no end
  marker, so a cut exactly at a message boundary after data cannot be told from the logger's end;
* a message of type 0 or size 0 (``pyulog`` calls either corruption and searches the rest of the
  file byte by byte for a sync marker), a data message for a message id never subscribed, or a
  message shorter than its type's fixed fields;
* a format that nests itself, nests formats more than :data:`MAX_DEPTH` deep, or whose nested
  fields expand to more than :data:`MAX_FIELDS`;
* more than ``max_samples`` data messages of one topic the importer reads (the step bound applied
  while reading), or more than :data:`MAX_OTHER_MESSAGES` messages that are neither data nor sync
  (definitions, parameters, log text, dropouts: ``pyulog`` keeps each as a Python object).
"""

from __future__ import annotations

import struct
from pathlib import Path

from horizon_plugin.core.errors import UserInputError

__all__ = ["BLOCK_BYTES", "MAX_DEPTH", "MAX_FIELDS", "MAX_OTHER_MESSAGES", "ULOG_MAGIC", "check_framing"]

#: The first seven bytes of every ULog file.
ULOG_MAGIC = b"ULog\x01\x12\x35"
#: The walk reads the file in blocks of this size, bytes.
BLOCK_BYTES = 1 << 20
#: Messages other than data and sync accepted (real logs hold a few thousand: formats, parameters,
#: info, log text).
MAX_OTHER_MESSAGES = 1_000_000
#: The flattened fields one topic's format may expand to (PX4's largest hold a few hundred).
MAX_FIELDS = 100_000
#: The depth of nested formats accepted (PX4's are a few deep).
MAX_DEPTH = 100
_HEADER = struct.Struct("<HB")
_U16 = struct.Struct("<H")
#: The fixed fields of each message type, bytes (a message shorter than this is corrupt).
_MIN_SIZE = {
    ord("B"): 40,
    ord("F"): 2,
    ord("I"): 2,
    ord("M"): 3,
    ord("P"): 2,
    ord("Q"): 3,
    ord("A"): 4,
    ord("R"): 2,
    ord("D"): 2,
    ord("L"): 9,
    ord("C"): 11,
    ord("S"): 8,
    ord("O"): 2,
}
_BASE_TYPES = {
    "int8_t",
    "uint8_t",
    "int16_t",
    "uint16_t",
    "int32_t",
    "uint32_t",
    "int64_t",
    "uint64_t",
    "float",
    "double",
    "bool",
    "char",
}


def _format_fields(text: str) -> tuple[str, list[tuple[str, int]]]:
    """A format message's name and its fields' types with their array lengths (1 for a scalar)."""
    name, _, body = text.partition(":")
    fields = []
    for decl in body.split(";"):
        kind = decl.strip().split(" ")[0]
        if not kind:
            continue
        n = 1
        if "[" in kind:
            kind, _, rest = kind.partition("[")
            digits = rest.rstrip("]")
            n = int(digits) if digits.isdigit() else 1
        fields.append((kind, n))
    return name, fields


def _check_formats(path: Path, formats: dict[str, list[tuple[str, int]]], topics: set[str]) -> None:
    """Refuse a subscribed format that nests itself, too deep, or to more than :data:`MAX_FIELDS` fields."""
    expanded: dict[str, int] = {}

    def count(name: str, chain: list[str]) -> int:
        if name in expanded:
            return expanded[name]
        if name in chain:
            loop = " -> ".join([*chain[chain.index(name) :], name])
            raise UserInputError(
                f"{path}: ULog format {name!r} nests itself ({loop}), expected finite formats"
            )
        if len(chain) > MAX_DEPTH:
            raise UserInputError(
                f"{path}: ULog format {chain[0]!r} nests formats more than {MAX_DEPTH} deep, "
                "expected a PX4 message format"
            )
        total = 0
        for kind, n in formats.get(name, []):
            total += n * (1 if kind in _BASE_TYPES or kind not in formats else count(kind, [*chain, name]))
            if total > MAX_FIELDS:
                raise UserInputError(
                    f"{path}: ULog format {name!r} expands to more than {MAX_FIELDS} fields, "
                    "expected a PX4 message format"
                )
        expanded[name] = total
        return total

    for name in sorted(topics):
        count(name, [])


def check_framing(path: Path, topics: tuple[str, ...], max_samples: int) -> set[str]:
    """Walk a ULog's messages by their headers, streamed; refuse what the module's docstring lists.

    Parameters
    ----------
    path
        The file.
    topics
        The topics the importer reads (their data messages are counted).
    max_samples
        The most data messages of one of these topics accepted.

    Returns
    -------
    set of str
        The topics with data messages in the file.

    Raises
    ------
    UserInputError
        One line naming the file, the message (its number and byte offset) and what was expected.
    """
    size = path.stat().st_size
    with open(path, "rb") as fh:
        head = fh.read(16)
        if len(head) < 16 or head[:7] != ULOG_MAGIC:
            raise UserInputError(f"{path}: not a ULog file (expected the 16-byte ULog header)")
        buf, pos, base = b"", 0, 16  # base: the file offset of buf[0]
        n = other = 0
        subscribed: dict[int, str] = {}
        counts: dict[int, int] = {}
        formats: dict[str, list[tuple[str, int]]] = {}
        appended_end = 0
        eof = False
        while True:
            msg_size = kind = -1
            if pos + 3 <= len(buf):
                msg_size, kind = _HEADER.unpack_from(buf, pos)
            if msg_size < 0 or pos + 3 + msg_size > len(buf):
                if eof:
                    break
                block = fh.read(BLOCK_BYTES)
                eof = not block
                base += pos
                buf, pos = buf[pos:] + block, 0
                _check_counts(path, subscribed, counts, topics, max_samples)
                continue
            body = pos + 3
            if kind == 0 or msg_size == 0 or msg_size < _MIN_SIZE.get(kind, 0):
                raise UserInputError(
                    f"{path}: corrupt ULog: message {n + 1} at byte {base + pos} has type {kind} and "
                    f"size {msg_size}, expected a ULog message (a known type's fixed fields, size > 0)"
                )
            if kind == 68:  # 'D'
                msg_id = _U16.unpack_from(buf, body)[0]
                if msg_id not in subscribed:
                    raise UserInputError(
                        f"{path}: corrupt ULog: data message {n + 1} at byte {base + pos} is for message "
                        f"id {msg_id}, never subscribed (expected an add_logged message before it)"
                    )
                counts[msg_id] = counts.get(msg_id, 0) + 1
            elif kind != 83:  # not 'S' (sync)
                other += 1
                if other > MAX_OTHER_MESSAGES:
                    raise UserInputError(
                        f"{path}: more than {MAX_OTHER_MESSAGES} ULog messages that are neither data nor "
                        "sync, expected a PX4 log (a few thousand definitions, parameters and log lines)"
                    )
                text = buf[body : body + msg_size]
                if kind == 70:  # 'F'
                    name, fields = _format_fields(text.decode("utf-8", "replace"))
                    formats[name] = fields
                elif kind == 65:  # 'A'
                    msg_id = _U16.unpack_from(text, 1)[0]
                    subscribed[msg_id] = text[3:].decode("utf-8", "replace")
                elif kind == 66 and text[8] & 1:  # 'B', DATA_APPENDED
                    appended_end = max(struct.unpack_from("<3Q", text, 16))
            pos = body + msg_size
            n += 1
    end = base + pos
    if end != size:
        raise UserInputError(
            f"{path}: truncated ULog: the file ends inside message {n + 1} (at byte {end} of {size}), "
            "expected whole messages to the end"
        )
    if not subscribed:
        raise UserInputError(
            f"{path}: truncated ULog: the file ends after {n} definition messages, before its data "
            "(no add_logged message), expected a recorded log"
        )
    if appended_end > size:
        raise UserInputError(
            f"{path}: truncated ULog: its flag bits place appended data at byte {appended_end}, "
            f"beyond its end ({size} bytes), expected the whole file"
        )
    _check_counts(path, subscribed, counts, topics, max_samples)
    _check_formats(path, formats, set(subscribed.values()))
    return {subscribed[i] for i in counts}


def _check_counts(
    path: Path, subscribed: dict[int, str], counts: dict[int, int], topics: tuple[str, ...], max_samples: int
) -> None:
    for msg_id, k in counts.items():
        if k > max_samples and subscribed.get(msg_id) in topics:
            raise UserInputError(
                f"{path}: {subscribed[msg_id]} has more than {max_samples} samples (message id {msg_id}), "
                "more than the import's bound (4 samples per step of --max-steps); pass --max-steps N "
                "to allow it"
            )
