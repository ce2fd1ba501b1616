"""The binary encoding: fixed-layout ROS 2 CDR records with ``ros2msg`` schemas, a chunk at a time.

Every message of a topic has the same size, so a whole chunk's steps are one numpy structured array
whose items are a step's four MCAP message records (``/fdm``, ``/horizon``, ``/tf`` aircraft,
``/tf`` gyro), header and CDR payload, back to back; the reader turns a topic's concatenated
payloads into columns with one ``np.frombuffer``. CDR payloads start with the little-endian
encapsulation header ``00 01 00 00``; each primitive is aligned to its size counted from the end of
that header (strings: a ``uint32`` length including the terminating NUL, then the bytes).
"""

from __future__ import annotations

import numpy as np

from horizon_plugin.core.samples import CONTROL_FIELDS, FDM_SCALAR_FIELDS
from horizon_plugin.instrument.gyro import REGIME_NAMES, REGIME_OF_INDEX
from horizon_plugin.instrument.rows import ROW

from .frames import tf_rotations
from .mcapfile import MESSAGE_HEADER_BYTES
from .schema import FRAME_AIRCRAFT, FRAME_GYRO, FRAME_WORLD, HORIZON_FLOAT_FIELDS

__all__ = [
    "CDR_HEADER",
    "FDM_DTYPE",
    "FDM_DTYPE_V1",
    "FDM_MSG",
    "FDM_SCHEMA_NAME",
    "FRAME_TRANSFORM_MSG",
    "FRAME_TRANSFORM_SCHEMA_NAME",
    "HORIZON_MSG",
    "HORIZON_SCHEMA_NAME",
    "StepBlock",
    "decode_fdm",
    "decode_horizon",
    "decode_tf",
    "payload_dtype",
    "regime_numbers",
]

#: The CDR encapsulation header: little-endian plain CDR, no options.
CDR_HEADER = b"\x00\x01\x00\x00"
#: ``regime`` (1-4: I, II, III, IV) of each of the instrument's regime indices (rows' ``regime_index``)
_REGIME_CODE_OF_INDEX = np.array(REGIME_OF_INDEX, dtype=np.uint8)

_SEP = "=" * 80
_VECTOR3 = f"{_SEP}\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
_QUATERNION = f"{_SEP}\nMSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"

FDM_SCHEMA_NAME = "horizon_plugin_msgs/msg/Fdm"
#: /fdm: truth and instrument inputs (SI units; body axes forward-right-down).
FDM_MSG = (
    "# Truth and instrument inputs at one step (SI units; body axes forward-right-down)\n"
    + "".join(f"float64 {k}\n" for k in FDM_SCALAR_FIELDS[:8])
    + "# accelerometer sign: level flight ~ (0, 0, -9.8)\n"
    + "geometry_msgs/Vector3 specific_force_body_m_s2\n"
    + "".join(f"float64 {k}\n" for k in FDM_SCALAR_FIELDS[8:])
    + "# normalized commands; valid only where has_controls (runs without an FDM have none)\n"
    + "horizon_plugin_msgs/Controls controls\n"
    + "bool has_controls\n"
    + "# suction of the instrument's air supply, inHg; NaN where the aircraft has no vacuum system\n"
    + "float64 suction_inhg\n"
    + _VECTOR3
    + f"{_SEP}\nMSG: horizon_plugin_msgs/Controls\n"
    + "".join(f"float64 {k}\n" for k in CONTROL_FIELDS)
)

HORIZON_SCHEMA_NAME = "horizon_plugin_msgs/msg/Horizon"
#: /horizon: the gyro horizon's indication and state (rad).
HORIZON_MSG = (
    "# The gyro horizon's indication and state at one step (rad)\n"
    + "float64 t_s\n"
    + "".join(f"float64 {k}\n" for k in HORIZON_FLOAT_FIELDS)
    + "# unit spin axis (right, forward, up) in the heading-turning level frame\n"
    + "geometry_msgs/Vector3 spin_axis\n"
    + "# the paper's regime: 1 = I, 2 = II, 3 = III, 4 = IV\n"
    + "uint8 regime\n"
    + "bool tumbled\n"
    + _VECTOR3
)

FRAME_TRANSFORM_SCHEMA_NAME = "foxglove_msgs/msg/FrameTransform"
#: Foxglove's ROS 2 FrameTransform, with its dependencies.
FRAME_TRANSFORM_MSG = (
    "# foxglove_msgs/msg/FrameTransform\n"
    "# A transform between two reference frames in 3D space\n"
    "builtin_interfaces/Time timestamp\n"
    "string parent_frame_id\n"
    "string child_frame_id\n"
    "geometry_msgs/Vector3 translation\n"
    "geometry_msgs/Quaternion rotation\n"
    f"{_SEP}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n" + _VECTOR3 + _QUATERNION
)


def payload_dtype(fields: list[tuple[str, str]]) -> np.dtype:
    """A CDR payload's numpy layout, the encapsulation header first and CDR's alignment respected.

    Parameters
    ----------
    fields
        ``(name, numpy format)`` in schema order: ``<f8``, ``<i4``, ``<u4``, ``u1``, ``?``, or
        ``S<n>`` for a string's bytes (its NUL included; the ``uint32`` length before it is a field
        of its own).
    """
    names, formats, offsets = ["cdr_header"], ["S4"], [0]
    pos = 0  # counted from the end of the encapsulation header
    for name, fmt in fields:
        dt = np.dtype(fmt)
        align = 1 if dt.kind == "S" else dt.itemsize
        pos += -pos % align
        names.append(name)
        formats.append(fmt)
        offsets.append(4 + pos)
        pos += dt.itemsize
    return np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": 4 + pos})


def _vec(name: str, axes: str = "xyz") -> list[tuple[str, str]]:
    return [(f"{name}.{a}", "<f8") for a in axes]


_FDM_FIELDS_V1 = (
    [(k, "<f8") for k in FDM_SCALAR_FIELDS[:8]]
    + _vec("specific_force_body_m_s2")
    + [(k, "<f8") for k in FDM_SCALAR_FIELDS[8:]]
    + [(f"controls.{k}", "<f8") for k in CONTROL_FIELDS]
    + [("has_controls", "?")]
)
#: /fdm as the project writes it (since the suction field: 180 bytes with the encapsulation header).
FDM_DTYPE = payload_dtype([*_FDM_FIELDS_V1, ("suction_inhg", "<f8")])
#: /fdm as version 0.x logs before the suction field hold it (165 bytes); still read.
FDM_DTYPE_V1 = payload_dtype(_FDM_FIELDS_V1)
HORIZON_DTYPE = payload_dtype(
    [("t_s", "<f8")]
    + [(k, "<f8") for k in HORIZON_FLOAT_FIELDS]
    + _vec("spin_axis")
    + [("regime", "u1"), ("tumbled", "?")]
)


def _tf_dtype(child: str) -> np.dtype:
    return payload_dtype(
        [
            ("timestamp.sec", "<i4"),
            ("timestamp.nanosec", "<u4"),
            ("parent_len", "<u4"),
            ("parent_frame_id", f"S{len(FRAME_WORLD) + 1}"),
            ("child_len", "<u4"),
            ("child_frame_id", f"S{len(child) + 1}"),
            *_vec("translation"),
            *_vec("rotation", "xyzw"),
        ]
    )


TF_DTYPES = {FRAME_AIRCRAFT: _tf_dtype(FRAME_AIRCRAFT), FRAME_GYRO: _tf_dtype(FRAME_GYRO)}
_HEAD = [("opcode", "u1"), ("length", "<u8"), ("channel_id", "<u2"), ("sequence", "<u4")]
_HEAD += [("log_time", "<u8"), ("publish_time", "<u8")]


def _record(payload: np.dtype) -> np.dtype:
    return np.dtype([*_HEAD, ("data", payload)])


_PARTS = (
    ("fdm", FDM_DTYPE),
    ("hor", HORIZON_DTYPE),
    ("tf_air", TF_DTYPES[FRAME_AIRCRAFT]),
    ("tf_gyro", TF_DTYPES[FRAME_GYRO]),
)
STEP_DTYPE = np.dtype([(name, _record(p)) for name, p in _PARTS])
assert _record(FDM_DTYPE).itemsize == MESSAGE_HEADER_BYTES + FDM_DTYPE.itemsize


class StepBlock:
    """Encodes a chunk's steps into MCAP message records of fixed-size CDR payloads, in one go.

    Parameters
    ----------
    channels
        The channel ids of ``/fdm``, ``/horizon`` and ``/tf``.
    dt_ns
        The step in integer nanoseconds (``log_time = publish_time = step * dt_ns``).
    """

    def __init__(self, channels: tuple[int, int, int], dt_ns: int) -> None:
        self.dt_ns = dt_ns
        self._template = np.zeros(1, STEP_DTYPE)
        t = self._template
        for (name, p), ch in zip(_PARTS, (*channels, channels[2])):
            r = t[name]
            r["opcode"] = 0x05
            r["length"] = MESSAGE_HEADER_BYTES - 9 + p.itemsize
            r["channel_id"] = ch
            r["data"]["cdr_header"] = CDR_HEADER
        for name, child in (("tf_air", FRAME_AIRCRAFT), ("tf_gyro", FRAME_GYRO)):
            d = t[name]["data"]
            d["parent_len"], d["parent_frame_id"] = len(FRAME_WORLD) + 1, FRAME_WORLD.encode()
            d["child_len"], d["child_frame_id"] = len(child) + 1, child.encode()
        self.channels = channels
        offs = [STEP_DTYPE.fields[name][1] for name, _ in _PARTS]
        self._offsets = np.array(offs, dtype=np.uint64)

    def encode(self, steps: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, dict[int, np.ndarray]]:
        """The chunk's message records and message index for these steps.

        The fields are written in runs: every run of fields adjacent in the records and in the
        rows (:data:`_GROUPS`) is one array assignment, about 20 for a whole chunk.

        Parameters
        ----------
        steps
            The steps' indices, growing.
        rows
            Their rows (:data:`~horizon_plugin.instrument.rows.ROW_COLUMNS`), ``(n, ROW_SIZE)``.

        Returns
        -------
        records, index
            The records as a structured array (its bytes are the chunk's records) and, per channel
            id, the ``(n, 2)`` array of (log time, offset in the records).
        """
        n = len(steps)
        b = np.repeat(self._template, n)
        g = b.view(_GROUPS)
        k = np.asarray(steps, dtype=np.uint64)
        t_ns = k * np.uint64(self.dt_ns)
        times = np.repeat(t_ns[:, None], 2, axis=1)
        for part, seq in zip(("fdm", "hor", "tf_air", "tf_gyro"), (k, k, 2 * k, 2 * k + np.uint64(1))):
            g[f"{part}.sequence"] = seq
            g[f"{part}.times"] = times
        fdm = rows[:, _FDM_FLOATS]
        has = rows[:, ROW["has_controls"]] != 0.0
        if not has.all():
            fdm = np.array(fdm)
            fdm[~has, len(_FDM_FLOATS) - len(CONTROL_FIELDS) :] = 0.0
        g["fdm.floats"] = fdm
        g["fdm.has_controls"] = has
        g["fdm.suction_inhg"] = rows[:, ROW["suction_inhg"]]
        g["hor.floats"] = rows[:, _HOR_FLOATS]
        flags = np.empty((n, 2), dtype=np.uint8)
        flags[:, 0] = _REGIME_CODE_OF_INDEX[rows[:, ROW["regime_index"]].astype(np.int64)]
        flags[:, 1] = rows[:, ROW["tumbled"]] != 0.0
        g["hor.flags"] = flags
        stamp = np.empty((n, 2), dtype=np.int32)
        sec, nsec = np.divmod(t_ns, np.uint64(1_000_000_000))
        stamp[:, 0] = sec
        stamp[:, 1] = nsec
        o = ROW["spin_x"]
        spin = rows[:, o : o + 3]
        hdg = rows[:, ROW["heading_rad"]]
        q = tf_rotations(rows[:, ROW["roll_rad"]], rows[:, ROW["pitch_rad"]], hdg, spin)
        for j, name in enumerate(("tf_air", "tf_gyro")):
            g[f"{name}.stamp"] = stamp
            g[f"{name}.rotation"] = q[:, j]
        base = np.arange(n, dtype=np.uint64) * np.uint64(STEP_DTYPE.itemsize)
        ch_fdm, ch_hor, ch_tf = self.channels
        index = {
            ch_fdm: np.stack([t_ns, base + self._offsets[0]], axis=1),
            ch_hor: np.stack([t_ns, base + self._offsets[1]], axis=1),
            ch_tf: np.stack(
                [np.repeat(t_ns, 2), (base[:, None] + self._offsets[2:][None, :]).reshape(-1)], axis=1
            ),
        }
        return b, index


def _at(part: str, *path: str) -> int:
    """A field's byte offset in a step's records (:data:`STEP_DTYPE`)."""
    dt, off = STEP_DTYPE, 0
    for name in (part, *path):
        sub, o = dt.fields[name][:2]
        dt, off = sub, off + o
    return off


def _groups() -> np.dtype:
    """The view of a step's records that writes runs of adjacent fields at once."""
    fields: dict[str, tuple[str | tuple[str, tuple[int]], int]] = {}
    for part in ("fdm", "hor", "tf_air", "tf_gyro"):
        fields[f"{part}.sequence"] = ("<u4", _at(part, "sequence"))
        assert _at(part, "publish_time") == _at(part, "log_time") + 8
        fields[f"{part}.times"] = (("<u8", (2,)), _at(part, "log_time"))
    fields["fdm.floats"] = (("<f8", (len(_FDM_FLOATS),)), _at("fdm", "data", "t_s"))
    fields["fdm.has_controls"] = ("?", _at("fdm", "data", "has_controls"))
    fields["fdm.suction_inhg"] = ("<f8", _at("fdm", "data", "suction_inhg"))
    fields["hor.floats"] = (("<f8", (len(_HOR_FLOATS),)), _at("hor", "data", "t_s"))
    fields["hor.flags"] = (("u1", (2,)), _at("hor", "data", "regime"))
    for part in ("tf_air", "tf_gyro"):
        fields[f"{part}.stamp"] = (("<i4", (2,)), _at(part, "data", "timestamp.sec"))
        fields[f"{part}.rotation"] = (("<f8", (4,)), _at(part, "data", "rotation.x"))
    return np.dtype(
        {
            "names": list(fields),
            "formats": [f for f, _ in fields.values()],
            "offsets": [o for _, o in fields.values()],
            "itemsize": STEP_DTYPE.itemsize,
        }
    )


# /fdm's floats in the payload's order are the rows' first 20 columns, /horizon's are t_s, the
# eight float fields and the spin axis; the checks keep the two layouts in step
_FDM_PAYLOAD_FLOATS = [n for n in FDM_DTYPE.names if FDM_DTYPE.fields[n][0] == np.dtype("<f8")][:-1]
_FDM_FLOATS = [
    ROW[n]
    for n in (
        *FDM_SCALAR_FIELDS[:8],
        *(f"specific_force_{a}_m_s2" for a in "xyz"),
        *FDM_SCALAR_FIELDS[8:],
        *(f"controls.{c}" for c in CONTROL_FIELDS),
    )
]
_HOR_FLOATS = [ROW[n] for n in ("t_s", *HORIZON_FLOAT_FIELDS, "spin_x", "spin_y", "spin_z")]
assert len(_FDM_PAYLOAD_FLOATS) == len(_FDM_FLOATS) and all(
    FDM_DTYPE.fields[n][1] == FDM_DTYPE.fields["t_s"][1] + 8 * i for i, n in enumerate(_FDM_PAYLOAD_FLOATS)
)
assert _at("hor", "data", "tumbled") == _at("hor", "data", "regime") + 1
assert _at("tf_air", "data", "rotation.w") == _at("tf_air", "data", "rotation.x") + 24
_GROUPS = _groups()


def _columns(payload: np.ndarray, skip: tuple[str, ...] = (), group: bool = True) -> dict[str, np.ndarray]:
    """The payload array's fields as columns; ``name.x/y/z`` groups become ``(n, 3)`` arrays if ``group``."""
    cols: dict[str, np.ndarray] = {}
    names = [n for n in payload.dtype.names if n != "cdr_header" and n not in skip]
    for name in names:
        if group and name.endswith((".y", ".z", ".w")) and name.split(".")[0] in cols:
            continue
        base = name.split(".")[0]
        if group and name.endswith(".x") and f"{base}.y" in names and base != "controls":
            axes = "xyzw" if f"{base}.w" in names else "xyz"
            cols[base] = np.stack([payload[f"{base}.{a}"] for a in axes], axis=1)
        else:
            cols[name] = np.array(payload[name])
    return cols


def decode_fdm(data: bytes, n: int) -> dict[str, np.ndarray]:
    """``/fdm`` columns from ``n`` concatenated CDR payloads (controls only if any message has them).

    Payloads of :data:`FDM_DTYPE_V1`'s size (logs written before the suction field) decode with
    it, their suction NaN.

    Parameters
    ----------
    data
        The payloads, back to back, all of one of the two sizes.
    n
        How many.
    """
    legacy = n > 0 and len(data) == n * FDM_DTYPE_V1.itemsize
    p = np.frombuffer(data, dtype=FDM_DTYPE_V1 if legacy else FDM_DTYPE, count=n)
    cols = _columns(p, skip=("has_controls",))
    if legacy:
        cols["suction_inhg"] = np.full(n, np.nan)
    has = p["has_controls"]
    if has.any():
        for k in CONTROL_FIELDS:
            cols[f"controls.{k}"] = np.where(has, cols[f"controls.{k}"], np.nan)
    else:
        for k in CONTROL_FIELDS:
            del cols[f"controls.{k}"]
    return cols


def decode_horizon(data: bytes, n: int) -> dict[str, np.ndarray]:
    """``/horizon`` columns from ``n`` concatenated CDR payloads (``regime`` as its number 1-4).

    Parameters
    ----------
    data
        The payloads, back to back.
    n
        How many.
    """
    p = np.frombuffer(data, dtype=HORIZON_DTYPE, count=n)
    cols = _columns(p)
    codes = cols["regime"].astype(np.int64)
    if n and (codes.min() < 1 or codes.max() > 4):
        raise ValueError(f"regime code {int(codes[(codes < 1) | (codes > 4)][0])}, expected 1-4")
    cols["regime"] = codes
    return cols


def decode_tf(data: bytes, n: int, child: str) -> dict[str, np.ndarray]:
    """``/tf`` columns of one child frame from ``n`` concatenated CDR payloads.

    Parameters
    ----------
    data
        The payloads, back to back.
    n
        How many.
    child
        The child frame (``aircraft`` or ``gyro``), which fixes the payload's size.
    """
    p = np.frombuffer(data, dtype=TF_DTYPES[child], count=n)
    cols = _columns(p, skip=("parent_len", "child_len", "parent_frame_id", "child_frame_id"), group=False)
    cols["parent_frame_id"] = np.full(n, FRAME_WORLD)
    cols["child_frame_id"] = np.full(n, child)
    return cols


def regime_numbers(names: np.ndarray) -> np.ndarray:
    """The JSON encoding's ``regime`` names ("I"-"IV") as the numbers 1-4 the CDR encoding holds.

    Raises
    ------
    ValueError
        For any other value, naming the first.
    """
    names = np.asarray(names).astype(str)
    codes = np.zeros(len(names), dtype=np.int64)
    for number, name in enumerate(REGIME_NAMES, 1):
        codes[names == name] = number
    if (codes == 0).any():
        raise ValueError(f"regime {str(names[codes == 0][0])!r}, expected I, II, III or IV")
    return codes
