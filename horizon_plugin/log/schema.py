"""The log's schema: topics, frames, version, JSON Schemas, field lists, the metadata record.

The JSON Schemas are each channel's; the metadata record is ``horizon_plugin``.
"""

from __future__ import annotations

from typing import Any

import orjson

from horizon_plugin import __version__
from horizon_plugin.core.samples import CONTROL_FIELDS, FDM_REQUIRED

__all__ = [
    "CHUNK_SIZE_BYTES",
    "FDM_SCHEMA",
    "FRAME_AIRCRAFT",
    "FRAME_GYRO",
    "FRAME_TRANSFORM_SCHEMA",
    "FRAME_WORLD",
    "HORIZON_FLOAT_FIELDS",
    "HORIZON_SCHEMA",
    "JSON_SCHEMA_VERSION",
    "MAX_CHUNK_BYTES",
    "METADATA_NAME",
    "NS_PER_S",
    "PROFILE",
    "RUN_ATTACHMENT",
    "SCHEMA_VERSION",
    "TOPIC_FDM",
    "TOPIC_HORIZON",
    "TOPIC_TF",
    "metadata_record",
]

#: Version of the log schema written here (2: CDR messages); a reader refuses logs from a newer one.
SCHEMA_VERSION = 2
#: The version of logs written with JSON messages (every log before version 2, and ``encoding="json"``).
JSON_SCHEMA_VERSION = 1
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


def metadata_record(
    run: dict[str, Any],
    *,
    status: str,
    reason: str | None = None,
    stopped_at_s: float | None = None,
    schema_version: int = SCHEMA_VERSION,
    **extra: Any,
) -> dict[str, str]:
    """The ``horizon_plugin`` metadata record: strings, nested values as JSON.

    Parameters
    ----------
    run
        The run description; each entry is repeated in the record.
    status
        ``complete`` or ``incomplete``.
    reason
        Why an incomplete run stopped.
    stopped_at_s
        The simulation time of an incomplete run's last step.
    schema_version
        The log's schema version (:data:`JSON_SCHEMA_VERSION` for a JSON log).
    **extra
        Further entries (e.g. ``recovered_from``).
    """
    meta: dict[str, str] = {
        "version": __version__,
        "schema_version": str(schema_version),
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
