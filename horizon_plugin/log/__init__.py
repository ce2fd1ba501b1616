"""The log format: MCAP files on mcap's public API.

Channels, one message per instrument step on ``/fdm`` and ``/horizon`` and two on ``/tf``
(``world -> aircraft`` and ``world -> gyro``, Foxglove's own FrameTransform).
``log_time = publish_time = step * dt_ns``, integer nanoseconds from the run's start.

The run's description (``run.json``: source, dt, parameters, the ramp or script) is attached at the
start of the file, so that even a truncated log can be recovered and replayed; the
``horizon_plugin`` metadata record, with the final ``status``, is written when the file is finished.

Modules, one job each: :mod:`.schema` (topics, frames, versions, schemas, the metadata record),
:mod:`.frames` (quaternions, FrameTransform), :mod:`.writer` (:class:`LogWriter`, partial files),
:mod:`.scan` (the records up to a cut or damage, the summary's checks), :mod:`.checks` (the
contents' checks, the errors), :mod:`.reader` (:class:`LogData`, :func:`read_log`), :mod:`.recover`.
"""

from __future__ import annotations

from .frames import aircraft_quaternion, frame_transform, gyro_quaternion
from .reader import (
    LogData,
    LogError,
    ScanResult,
    TruncatedLogError,
    iter_fdm_samples,
    read_log,
    scan,
    scan_bytes,
)
from .recover import RecoveryReport, recover
from .schema import (
    FDM_SCHEMA,
    FRAME_AIRCRAFT,
    FRAME_GYRO,
    FRAME_TRANSFORM_SCHEMA,
    FRAME_WORLD,
    HORIZON_FLOAT_FIELDS,
    HORIZON_SCHEMA,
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
from .writer import LogWriter, partial_path

__all__ = [
    "FDM_SCHEMA",
    "FRAME_AIRCRAFT",
    "FRAME_GYRO",
    "FRAME_TRANSFORM_SCHEMA",
    "FRAME_WORLD",
    "HORIZON_FLOAT_FIELDS",
    "HORIZON_SCHEMA",
    "METADATA_NAME",
    "NS_PER_S",
    "PROFILE",
    "RUN_ATTACHMENT",
    "SCHEMA_VERSION",
    "TOPIC_FDM",
    "TOPIC_HORIZON",
    "TOPIC_TF",
    "LogData",
    "LogError",
    "LogWriter",
    "RecoveryReport",
    "ScanResult",
    "TruncatedLogError",
    "aircraft_quaternion",
    "frame_transform",
    "gyro_quaternion",
    "iter_fdm_samples",
    "metadata_record",
    "partial_path",
    "read_log",
    "recover",
    "scan",
    "scan_bytes",
]
