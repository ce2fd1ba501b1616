"""A recorded flight through the instrument: the file read, resampled, flown and written as an
ordinary log of this project (``horizon import FILE --out LOG``).

The log holds /fdm, /horizon and /tf as every other log; its ``run.json`` says ``source: import``
and names the file (its name, size and SHA-256), its format, the topics used, the frames
converted, the heading rate's origin, the clock, the original time of step 0, the gaps and
segments found and the recorder's dropouts. The file itself is attached when it is smaller than
:data:`ATTACH_MAX_BYTES` (so the log alone holds the flight's raw data); above that only its hash.

Bounds (``docs/import.md``): a file larger than :data:`MAX_FILE_BYTES` is refused before it is
read (``max_file_bytes`` raises it); each reader streams the file and applies the step bound while
reading. A log left half-written by an import that was killed (a hidden ``.partial`` file of the
same ``--out``) is removed, and said so, by the next import to that ``--out``.

The instrument starts erect (on the true vertical) at the segment's first step, as if it had been
caged until then; ``--position X,Y,Z`` is measured from the IMU (the accelerometer's point).
"""

from __future__ import annotations

import glob
import hashlib
import math
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.outputs import written_whole
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.instrument.rows import ROW
from horizon_plugin.log import RUN_ATTACHMENT, LogWriter
from horizon_plugin.loop.runner import drive, instrument_step, sample_blocks

from .common import RecordedFlight, Resampled, resample
from .rosbag import MCAP_MAGIC, read_mcap
from .ulog import ULOG_MAGIC, read_ulog

__all__ = [
    "ATTACH_MAX_BYTES",
    "FORMATS",
    "MAX_FILE_BYTES",
    "ImportResult",
    "Peaks",
    "detect_format",
    "import_flight",
    "read_flight",
    "run_description",
    "summary_text",
]

#: The original file is attached to the log below this size, bytes (20 MiB); above, its hash only.
ATTACH_MAX_BYTES = 20 * 2**20
#: A file larger than this is refused before it is read, bytes (1 GiB: hours of a PX4 log at its
#: default profile, millions of ROS 2 Imu messages).
MAX_FILE_BYTES = 2**30
#: The formats read, by the name ``run.json`` gives them.
FORMATS = {"ulog": "PX4 ULog", "mcap": "ROS 2 MCAP (sensor_msgs/msg/Imu, CDR)"}
_HEADING_RATE = {
    "body-rates": "Euler kinematics of the body rates: psi_dot = (q sin(phi) + r cos(phi)) / cos(theta), "
    "phi and theta from the attitude (the gyro's rate at the IMU's rate, no differencing; JSBSim's "
    "psidot is the same formula)",
    "attitude": "d(heading)/dt: central differences of the resampled, unwrapped heading of the attitude",
}


def detect_format(path: Path) -> str:
    """The file's format from its first bytes: ``"ulog"`` or ``"mcap"``.

    Parameters
    ----------
    path
        The file.

    Returns
    -------
    str
        A key of :data:`FORMATS`.

    Raises
    ------
    UserInputError
        Missing, not a file, or another format.
    """
    if not path.exists():
        raise UserInputError(f"{path}: no such file, expected a PX4 ULog (.ulg) or a ROS 2 MCAP (.mcap)")
    if not path.is_file():
        raise UserInputError(f"{path}: not a file, expected a PX4 ULog (.ulg) or a ROS 2 MCAP (.mcap)")
    with open(path, "rb") as fh:
        head = fh.read(8)
    if head[:7] == ULOG_MAGIC:
        return "ulog"
    if head == MCAP_MAGIC:
        return "mcap"
    raise UserInputError(
        f"{path}: unknown format (first bytes {head!r}), expected a PX4 ULog (starts with 'ULog') or an MCAP "
        "file (starts with '\\x89MCAP0')"
    )


def read_flight(
    path: Path,
    imu_topic: str | None = None,
    attitude_topic: str | None = None,
    px4_imu: str = "auto",
    max_steps: int | None = None,
    max_file_bytes: int | None = None,
) -> RecordedFlight:
    """Read a flight file of either format into the project's axes, bounded.

    Parameters
    ----------
    path
        The file.
    imu_topic, attitude_topic
        MCAP only: the topics to use (default: the first suitable).
    px4_imu
        ULog only: ``auto``, ``sensor_combined`` or ``vehicle``.
    max_steps
        The step bound, applied while reading (``None``: the default).
    max_file_bytes
        Refuse a larger file before reading it (``None``: :data:`MAX_FILE_BYTES`).

    Returns
    -------
    RecordedFlight
        The streams.
    """
    fmt = detect_format(path)
    limit = MAX_FILE_BYTES if max_file_bytes is None else int(max_file_bytes)
    size = path.stat().st_size
    if size > limit:
        raise UserInputError(
            f"{path}: {size} bytes, more than the limit of {limit} bytes for an imported file; "
            "pass --max-file-bytes N to allow it"
        )
    if fmt == "ulog":
        for flag, v in (("--imu-topic", imu_topic), ("--attitude-topic", attitude_topic)):
            if v is not None:
                raise UserInputError(f"{flag}: for MCAP files; a ULog's topics are fixed (see --px4-imu)")
        return read_ulog(path, px4_imu, max_steps)
    if px4_imu != "auto":
        raise UserInputError("--px4-imu: for PX4 ULog files; an MCAP's IMU is chosen with --imu-topic")
    return read_mcap(path, imu_topic, attitude_topic, max_steps)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clear_leftovers(dst: Path) -> list[str]:
    """Remove what an import to ``dst`` killed before it finished left: its hidden ``.partial`` files.

    They are named ``.<stem>.<pid>.partial<suffix>`` (the whole-file writer's temporary) and that
    name plus ``.partial`` (the log writer's). One whose process still runs is another import
    writing ``dst`` now: refused.

    Parameters
    ----------
    dst
        The log about to be written.

    Returns
    -------
    list of str
        One note per file removed (its name and size).

    Raises
    ------
    UserInputError
        Another running process is writing ``dst``.
    """
    prefix = f".{dst.stem}."
    pattern = glob.escape(str(dst.with_name(prefix))) + f"*.partial{glob.escape(dst.suffix)}"
    notes = []
    for name in sorted(glob.glob(pattern) + glob.glob(pattern + ".partial")):
        f = Path(name)
        pid_text = f.name[len(prefix) :].split(".partial", 1)[0]
        if not pid_text.isdigit():
            continue
        pid = int(pid_text)
        if pid != os.getpid() and _alive(pid):
            raise UserInputError(
                f"--out {dst}: process {pid} is writing it now ({f.name}); wait for it to finish or "
                "choose another --out"
            )
        size = f.stat().st_size
        f.unlink()
        notes.append(
            f"removed {f.name} ({size} bytes), left by an import to {dst.name} killed before it finished"
        )
    return notes


class Peaks:
    """A sink keeping the largest tilt, the largest errors (signed, with their times) and the largest roll."""

    def __init__(self) -> None:
        self.steps = 0
        self.last_t_s = 0.0
        self.tilt = (0.0, 0.0)
        self.roll_error = (0.0, 0.0)
        self.pitch_error = (0.0, 0.0)
        self.roll = (0.0, 0.0)

    def write_block(self, first_step: int, rows: np.ndarray) -> None:
        """Take a block of rows (the first largest value of each kept, as step by step).

        Parameters
        ----------
        first_step
            The block's first step.
        rows
            Its rows (:data:`~horizon_plugin.instrument.rows.ROW_COLUMNS`).
        """
        n = len(rows)
        if not n:
            return
        t = rows[:, ROW["t_s"]]
        self.steps = first_step + n
        self.last_t_s = float(t[-1])
        self.tilt = _larger(self.tilt, rows[:, ROW["tilt_rad"]], t, signed=False)
        self.roll_error = _larger(self.roll_error, rows[:, ROW["roll_error_rad"]], t)
        self.pitch_error = _larger(self.pitch_error, rows[:, ROW["pitch_error_rad"]], t)
        self.roll = _larger(self.roll, rows[:, ROW["roll_rad"]], t)


def _larger(
    best: tuple[float, float], v: np.ndarray, t: np.ndarray, signed: bool = True
) -> tuple[float, float]:
    """``best`` or the block's first value beyond it (by size where ``signed``), with its time."""
    size = np.abs(v) if signed else v
    size = np.where(np.isnan(size), -np.inf, size)
    i = int(np.argmax(size))
    if size[i] > (abs(best[0]) if signed else best[0]):
        return (float(v[i]), float(t[i]))
    return best


@dataclass(frozen=True)
class ImportResult:
    """What an import made: the log, the numbers of the flown segment, and what was found in the file."""

    log: str
    file: str
    format: str
    sha256: str
    steps: int
    dt_s: float
    duration_s: float
    start_time_s: float
    max_tilt_rad: float
    max_tilt_t_s: float
    largest_roll_error_rad: float
    largest_roll_error_t_s: float
    largest_pitch_error_rad: float
    largest_pitch_error_t_s: float
    largest_roll_rad: float
    largest_roll_t_s: float
    imu_rate_hz: float
    segment: int
    segments: list[dict[str, float]]
    gaps: list[dict[str, Any]]
    dropouts: list[dict[str, float]]
    topics: dict[str, str]
    notes: list[str]
    attached: bool
    wall_s: float

    def to_dict(self) -> dict[str, Any]:
        """The run summary as a JSON-ready dict (times of the peaks from the log's start, s)."""
        d = asdict(self)
        d["rate_hz"] = 1.0 / self.dt_s
        d["steps_per_s"] = self.steps / self.wall_s if self.wall_s > 0 else math.nan
        return d


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def run_description(
    flight: RecordedFlight, res: Resampled, params: HorizonParams, sha: str, attached: bool, heading_rate: str
) -> dict[str, Any]:
    """The run description an imported log carries (``run.json`` and the metadata).

    Parameters
    ----------
    flight
        The flight read.
    res
        Its resampled segment.
    params
        The instrument's parameters.
    sha
        The file's SHA-256.
    attached
        Whether the file is attached to the log.
    heading_rate
        How the heading rate was taken (a key of :data:`~.common.HEADING_RATE_MODES`).

    Returns
    -------
    dict
        ``source: import`` and the fields listed in the module's docstring.
    """
    p = flight.path
    unmeasured = {"alpha_rad": "0: no air data in an imported flight", "beta_rad": "0: as alpha_rad"}
    for name, s in (("tas_m_s", flight.speed), ("altitude_m", flight.altitude)):
        unmeasured[name] = f"from {s.topic}" if s is not None else "0: not in the file"
    unmeasured["load_factor"] = "-specific_force_z / 9.80665"
    return {
        "source": "import",
        "aircraft": None,
        "script": None,
        "dt_s": res.dt_s,
        "roll_in_start_s": 0.0,
        "instrument": params.to_dict(),
        "file": p.name,
        "sha256": sha,
        "size_bytes": p.stat().st_size,
        "format": flight.format,
        "format_name": FORMATS[flight.format],
        "file_attached": attached,
        "topics": {
            "body_rates": flight.body_rates.topic,
            "specific_force": flight.specific_force.topic,
            "attitude": flight.attitude.topic,
            **{k: s.topic for k, s in flight.auxiliary_streams.items()},
        },
        "frames": flight.frames,
        "heading_rate": _HEADING_RATE[heading_rate],
        "fields": unmeasured,
        "clock": flight.clock,
        "start_time_ns": res.start_ns,
        "start_time_s": res.start_ns / 1e9,
        "imu_rate_hz": res.imu_rate_hz,
        "resampling": "linear (body rates, specific force, speed, altitude), slerp (attitude), "
        f"onto t = start_time_s + k dt_s; split at every gap of more than 3 median periods, "
        f"segment {res.segment} of {len(res.segments)} imported",
        "segment": res.segment,
        "segments": [s.to_dict() for s in res.segments],
        "gaps": [g.to_dict() for g in res.gaps],
        "dropouts": [d.to_dict() for d in flight.dropouts],
        "streams": res.streams,
        "notes": list(flight.notes),
        "instrument_start": "erect on the true vertical at step 0 (the segment's start)",
        "position_from": "--position X,Y,Z is measured from the IMU",
    }


def import_flight(
    path: str | Path,
    out: str | Path,
    params: HorizonParams | None = None,
    rate_hz: float | None = None,
    segment: int | None = None,
    heading_rate: str = "body-rates",
    imu_topic: str | None = None,
    attitude_topic: str | None = None,
    px4_imu: str = "auto",
    max_steps: int | None = None,
    max_file_bytes: int | None = None,
) -> ImportResult:
    """Import a PX4 ULog or ROS 2 MCAP flight, fly the instrument on it and write the log.

    Everything the file can be refused for is found before the log is started; the log is written
    whole (a hidden temporary file renamed when finished, removed on any error or interrupt).

    Parameters
    ----------
    path
        The flight file.
    out
        The log to write (an existing one is replaced: the caller checks ``--force``).
    params
        The instrument (default: the paper's).
    rate_hz
        The step's rate, Hz (default: the IMU's median rate, capped at 250 Hz).
    segment
        Which gap-free segment (default: the longest).
    heading_rate
        ``"body-rates"`` or ``"attitude"``.
    imu_topic, attitude_topic
        MCAP: the topics to use.
    px4_imu
        ULog: ``auto``, ``sensor_combined`` or ``vehicle``.
    max_steps
        Refuse a segment of more steps (``None``: the default bound); applied while reading too.
    max_file_bytes
        Refuse a larger file before reading it (``None``: :data:`MAX_FILE_BYTES`).

    Returns
    -------
    ImportResult
        The run summary.
    """
    t_wall = time.perf_counter()
    src, dst = Path(path), Path(out)
    if dst.resolve() == src.resolve():
        raise UserInputError(f"--out {out}: must differ from the file imported")
    params = params if params is not None else HorizonParams()
    flight = read_flight(src, imu_topic, attitude_topic, px4_imu, max_steps, max_file_bytes)
    res = resample(flight, rate_hz, segment, heading_rate, max_steps)
    sha = _sha256(src)
    size = src.stat().st_size
    attached = size < ATTACH_MAX_BYTES
    run = run_description(flight, res, params, sha, attached, heading_rate)
    name = src.name if src.name != RUN_ATTACHMENT else f"original_{src.name}"
    media = "application/x-ulog" if flight.format == "ulog" else "application/x-mcap"
    atts = [(name, media, src.read_bytes())] if attached else []
    from horizon_plugin.instrument.compiled import make_instrument

    cleared = clear_leftovers(dst)
    peaks = Peaks()
    with written_whole(dst) as tmp, LogWriter(tmp, run, atts) as w:
        drive(sample_blocks(res.samples, instrument_step(make_instrument(params)), res.dt_s), [w, peaks])
    return ImportResult(
        log=str(dst),
        file=src.name,
        format=flight.format,
        sha256=sha,
        steps=max(peaks.steps - 1, 0),
        dt_s=res.dt_s,
        duration_s=peaks.last_t_s,
        start_time_s=res.start_ns / 1e9,
        max_tilt_rad=peaks.tilt[0],
        max_tilt_t_s=peaks.tilt[1],
        largest_roll_error_rad=peaks.roll_error[0],
        largest_roll_error_t_s=peaks.roll_error[1],
        largest_pitch_error_rad=peaks.pitch_error[0],
        largest_pitch_error_t_s=peaks.pitch_error[1],
        largest_roll_rad=peaks.roll[0],
        largest_roll_t_s=peaks.roll[1],
        imu_rate_hz=res.imu_rate_hz,
        segment=res.segment,
        segments=[s.to_dict() for s in res.segments],
        gaps=[g.to_dict() for g in res.gaps],
        dropouts=[d.to_dict() for d in flight.dropouts],
        topics=run["topics"],
        notes=[*flight.notes, *cleared],
        attached=attached,
        wall_s=time.perf_counter() - t_wall,
    )


def summary_text(r: ImportResult) -> str:
    """The run summary for a terminal.

    Parameters
    ----------
    r
        The import's result.

    Returns
    -------
    str
        Lines ending in a newline.
    """
    d = math.degrees
    split = [g for g in r.gaps if g["split"]]
    lines = [
        f"{r.log}: {r.file} ({FORMATS[r.format]}), {r.steps} steps at dt = {r.dt_s:.6g} s "
        f"({1 / r.dt_s:.1f} Hz; IMU {r.imu_rate_hz:.1f} Hz), "
        f"{r.duration_s:.3f} s from t = {r.start_time_s:.6f} s "
        f"of the file's clock",
        f"  segment {r.segment} of {len(r.segments)}; {len(split)} gap(s) split at"
        + "".join(f"; {g['topic']} {g['start_s']:.3f}-{g['end_s']:.3f} s" for g in split[:5])
        + (f"; {len(r.dropouts)} recorder dropout(s)" if r.dropouts else ""),
        f"  largest roll       {d(r.largest_roll_rad):+.3f} deg at t = {r.largest_roll_t_s:.3f} s",
        f"  max tilt           {r.max_tilt_rad:.4e} rad ({d(r.max_tilt_rad):.3f} deg) "
        f"at t = {r.max_tilt_t_s:.3f} s",
        f"  roll error         {d(r.largest_roll_error_rad):+.3f} deg "
        f"at t = {r.largest_roll_error_t_s:.3f} s",
        f"  pitch error        {d(r.largest_pitch_error_rad):+.3f} deg "
        f"at t = {r.largest_pitch_error_t_s:.3f} s",
    ]
    lines += [f"  note: {n}" for n in r.notes]
    return "\n".join(lines) + "\n"
