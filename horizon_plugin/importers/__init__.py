"""Real flights through the instrument: PX4 ULog and ROS 2 MCAP recordings imported as logs.

The IMU recordings become ordinary logs of this project (``horizon import``; ``docs/import.md``).

Modules, one job each: :mod:`.attitude` (axes, quaternions, Euler angles: pure numpy),
:mod:`.common` (the streams a reader hands on, their checks, gaps, segments and the resampling onto
a fixed step), :mod:`.ulog` (PX4 ULog with ``pyulog``, its framing walked first by :mod:`.ulog_framing`),
:mod:`.rosbag` (ROS 2 MCAP with ``mcap`` and ``mcap-ros2-support``, read as a checked stream by
:mod:`.mcap_stream`), :mod:`.flight_import` (the import: read, resample, fly, write the log).
"""

from __future__ import annotations

from .common import (
    GAP_PERIODS,
    HEADING_RATE_MODES,
    MAX_DEFAULT_RATE_HZ,
    RecordedFlight,
    Resampled,
    Stream,
    resample,
)
from .flight_import import (
    ATTACH_MAX_BYTES,
    FORMATS,
    MAX_FILE_BYTES,
    ImportResult,
    detect_format,
    import_flight,
    read_flight,
    summary_text,
)
from .rosbag import read_mcap
from .ulog import PX4_IMU_CHOICES, read_ulog

__all__ = [
    "ATTACH_MAX_BYTES",
    "FORMATS",
    "GAP_PERIODS",
    "HEADING_RATE_MODES",
    "MAX_DEFAULT_RATE_HZ",
    "MAX_FILE_BYTES",
    "PX4_IMU_CHOICES",
    "ImportResult",
    "RecordedFlight",
    "Resampled",
    "Stream",
    "detect_format",
    "import_flight",
    "read_flight",
    "read_mcap",
    "read_ulog",
    "resample",
    "summary_text",
]
