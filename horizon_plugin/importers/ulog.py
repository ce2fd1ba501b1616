"""PX4 ULog files (``.ulg``) read with ``pyulog``: the IMU, the estimator's attitude, the speed.

PX4's frames are the project's: body FRD, earth NED, ``vehicle_attitude.q`` the Hamilton
quaternion ``(w, x, y, z)`` rotating FRD into NED, the accelerometer measuring the specific force
(level: about ``(0, 0, -9.8)``). Topics read (instance 0 of each):

* ``sensor_combined``: ``gyro_rad[0..2]`` at ``timestamp`` and ``accelerometer_m_s2[0..2]`` at
  ``timestamp + accelerometer_timestamp_relative`` (samples whose relative time is PX4's
  "invalid", 2147483647, are dropped and counted);
* ``vehicle_angular_velocity`` / ``vehicle_acceleration`` (``xyz[0..2]``, at ``timestamp_sample``
  where logged): the estimator's bias-corrected, filtered rates and specific force. With
  ``--px4-imu auto`` (the default) each is used where present and logged at least 90 % as fast as
  ``sensor_combined`` (so nothing of the IMU's bandwidth is lost), ``sensor_combined`` otherwise;
  ``sensor_combined`` or ``vehicle`` choose;
* ``vehicle_attitude``: ``q[0..3]`` at ``timestamp_sample`` where logged, else ``timestamp``;
* ``vehicle_local_position``, where present: the speed ``|(vx, vy, vz)|`` and the altitude
  ``ref_alt - z`` (rows with a NaN there are dropped and counted: they are not instrument inputs).

The ULog framing is walked first, streamed (:mod:`.ulog_framing`): a truncated or corrupt file, a
format that nests itself, or more samples than the step bound allows, is refused before ``pyulog``
reads it (it stops silently at a cut).
"""

from __future__ import annotations

import contextlib
import io
import struct
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core.errors import UserInputError

from .attitude import unit_quaternions
from .common import Dropout, RecordedFlight, Stream, max_samples, ns_from_us
from .ulog_framing import ULOG_MAGIC, check_framing

__all__ = ["PX4_IMU_CHOICES", "ULOG_MAGIC", "check_framing", "read_ulog"]

#: ``--px4-imu``: where the body rates and the specific force come from.
PX4_IMU_CHOICES = ("auto", "sensor_combined", "vehicle")
#: PX4's ``RELATIVE_TIMESTAMP_INVALID`` (sensor_combined.accelerometer_timestamp_relative).
_RELATIVE_INVALID = 2147483647
_TOPICS = (
    "sensor_combined",
    "vehicle_angular_velocity",
    "vehicle_acceleration",
    "vehicle_attitude",
    "vehicle_local_position",
)
_NO_IMU = (
    "{path}: no IMU: expected a sensor_combined topic (gyro_rad, accelerometer_m_s2) or both "
    "vehicle_angular_velocity and vehicle_acceleration"
)
_NO_ATTITUDE = "{path}: no attitude: expected a vehicle_attitude topic (q[0..3])"
_FRAMES = {
    "body": "FRD (PX4), as the project's",
    "earth": "NED (PX4), as the project's",
    "quaternion": "vehicle_attitude.q[0..3] = (w, x, y, z), Hamilton, rotating FRD body vectors into NED",
    "accelerometer": "specific force, level flight about (0, 0, -9.8) m/s^2, as the project's",
    "conversion": "none: PX4's axes, order and signs are the project's",
}


def _dataset(ulog: Any, name: str) -> dict[str, np.ndarray] | None:
    for d in ulog.data_list:
        if d.name == name and d.multi_id == 0:
            return d.data  # type: ignore[no-any-return]
    return None


def _times_ns(path: Path, topic: str, d: dict[str, np.ndarray]) -> tuple[np.ndarray, str]:
    key = "timestamp_sample" if "timestamp_sample" in d else "timestamp"
    return ns_from_us(path, f"{topic}.{key}", d[key]), key


def _vector(d: dict[str, np.ndarray], name: str, n: int = 3) -> np.ndarray:
    return np.column_stack([d[f"{name}[{i}]"].astype(np.float64) for i in range(n)])


def _fields(path: Path, topic: str, d: dict[str, np.ndarray], names: tuple[str, ...]) -> None:
    missing = [f for f in names if f not in d]
    if missing:
        raise UserInputError(f"{path}: {topic} has no field {missing[0]}, expected PX4's {topic} message")


def _rate_hz(t_ns: np.ndarray) -> float:
    return 1e9 / float(np.median(np.diff(t_ns))) if len(t_ns) > 1 else 0.0


def read_ulog(path: Path, px4_imu: str = "auto", max_steps: int | None = None) -> RecordedFlight:
    """A PX4 ULog's IMU, attitude and (where logged) speed and altitude, in the project's axes.

    Parameters
    ----------
    path
        The ``.ulg`` file.
    px4_imu
        ``auto``, ``sensor_combined`` or ``vehicle`` (see the module's docstring).
    max_steps
        The step bound (``--max-steps``; ``None``: the default): each topic read may hold
        :data:`~.common.SAMPLES_PER_STEP` samples per step, counted before ``pyulog`` reads them.

    Returns
    -------
    RecordedFlight
        The streams (timestamps in ns since the autopilot's boot, ULog's clock).

    Raises
    ------
    UserInputError
        Not a ULog, truncated, no IMU, no attitude, or a field missing: one line.
    """
    from pyulog import ULog
    from pyulog.exceptions import ULogException

    if px4_imu not in PX4_IMU_CHOICES:
        raise UserInputError(f"--px4-imu {px4_imu!r}: expected one of {', '.join(PX4_IMU_CHOICES)}")
    logged = check_framing(path, _TOPICS, max_samples(max_steps))
    imu = {"sensor_combined", "vehicle_angular_velocity", "vehicle_acceleration"}
    if "sensor_combined" not in logged and not imu - {"sensor_combined"} <= logged:
        raise UserInputError(_NO_IMU.format(path=path))
    if "vehicle_attitude" not in logged:
        raise UserInputError(_NO_ATTITUDE.format(path=path))
    chatter = io.StringIO()  # pyulog prints its warnings: keep stdout for --json
    try:
        with contextlib.redirect_stdout(chatter):
            ulog = ULog(str(path), list(_TOPICS), disable_str_exceptions=True)
    except (ULogException, ValueError, KeyError, IndexError, struct.error, RecursionError) as exc:
        raise UserInputError(
            f"{path}: not a readable ULog ({type(exc).__name__}: {exc}), expected a PX4 log"
        ) from None
    if ulog.file_corruption:
        said = chatter.getvalue().strip().splitlines()
        raise UserInputError(
            f"{path}: corrupt ULog ({said[0] if said else 'pyulog found bytes it had to skip'}), "
            "expected an undamaged log"
        )
    notes: list[str] = []
    sc = _dataset(ulog, "sensor_combined")
    av = _dataset(ulog, "vehicle_angular_velocity")
    va = _dataset(ulog, "vehicle_acceleration")
    if sc is None and (av is None or va is None):
        raise UserInputError(_NO_IMU.format(path=path))
    gyro = accel = None
    sc_rate = 0.0
    if sc is not None:
        _fields(path, "sensor_combined", sc, ("timestamp", "gyro_rad[0]", "accelerometer_m_s2[0]"))
        t = ns_from_us(path, "sensor_combined.timestamp", sc["timestamp"])
        sc_rate = _rate_hz(t)
        gyro = Stream("sensor_combined.gyro_rad", t, _vector(sc, "gyro_rad"))
        rel = sc.get("accelerometer_timestamp_relative")
        rel = np.zeros(len(t), np.int64) if rel is None else rel.astype(np.int64)
        ok = rel != _RELATIVE_INVALID
        if not ok.all():
            notes.append(f"sensor_combined: {int((~ok).sum())} accelerometer samples marked invalid dropped")
        accel = Stream(
            "sensor_combined.accelerometer_m_s2", (t + rel * 1000)[ok], _vector(sc, "accelerometer_m_s2")[ok]
        )
    for name, d, role in (("vehicle_angular_velocity", av, "gyro"), ("vehicle_acceleration", va, "accel")):
        if d is None:
            if px4_imu == "vehicle":
                raise UserInputError(f"{path}: --px4-imu vehicle: no {name} topic in this log")
            continue
        _fields(path, name, d, ("timestamp", "xyz[0]"))
        t, _ = _times_ns(path, name, d)
        wanted = px4_imu == "vehicle" or (px4_imu == "auto" and (sc is None or _rate_hz(t) >= 0.9 * sc_rate))
        if wanted:
            s = Stream(f"{name}.xyz", t, _vector(d, "xyz"))
            if role == "gyro":
                gyro = s
            else:
                accel = s
        elif px4_imu == "auto":
            notes.append(
                f"{name} logged at {_rate_hz(t):.1f} Hz, slower than sensor_combined ({sc_rate:.1f} Hz): "
                "sensor_combined used"
            )
    if px4_imu == "sensor_combined" and sc is None:
        raise UserInputError(f"{path}: --px4-imu sensor_combined: no sensor_combined topic in this log")
    att = _dataset(ulog, "vehicle_attitude")
    if att is None:
        raise UserInputError(_NO_ATTITUDE.format(path=path))
    _fields(path, "vehicle_attitude", att, ("timestamp", "q[0]", "q[1]", "q[2]", "q[3]"))
    t_att, _ = _times_ns(path, "vehicle_attitude", att)
    q_raw = _vector(att, "q", 4)
    q, norm = unit_quaternions(q_raw)
    finite = np.isfinite(q_raw).all(axis=1)
    zero = np.flatnonzero(finite & (norm < 1e-6))
    if zero.size:
        i = int(zero[0])
        raise UserInputError(
            f"{path}: vehicle_attitude.q sample {i} (t = {t_att[i] / 1e9:.6f} s) is {q_raw[i].tolist()}, "
            "expected a unit quaternion"
        )
    attitude = Stream("vehicle_attitude.q", t_att, np.where(finite[:, None], q, q_raw))
    speed = altitude = None
    lp = _dataset(ulog, "vehicle_local_position")
    if lp is not None and all(k in lp for k in ("vx", "vy", "vz", "z")):
        t_lp, _ = _times_ns(path, "vehicle_local_position", lp)
        v = np.column_stack([lp[k].astype(np.float64) for k in ("vx", "vy", "vz")])
        ok = np.isfinite(v).all(axis=1) & (np.diff(t_lp, prepend=t_lp[0] - 1) > 0)
        if ok.sum() >= 2:
            speed = Stream("vehicle_local_position |vx, vy, vz|", t_lp[ok], np.linalg.norm(v[ok], axis=1))
        z = -lp["z"].astype(np.float64) + (lp["ref_alt"].astype(np.float64) if "ref_alt" in lp else 0.0)
        okz = np.isfinite(z) & (np.diff(t_lp, prepend=t_lp[0] - 1) > 0)
        if okz.sum() >= 2:
            altitude = Stream("vehicle_local_position ref_alt - z", t_lp[okz], z[okz])
        dropped = int((~ok).sum()) + int((~okz).sum())
        if dropped:
            notes.append(f"vehicle_local_position: {dropped} non-finite speed/altitude values dropped")
    assert gyro is not None and accel is not None
    return RecordedFlight(
        path=path,
        format="ulog",
        body_rates=gyro,
        specific_force=accel,
        attitude=attitude,
        clock="ULog timestamps: microseconds since the autopilot's boot (SITL: its own clock), as ns",
        frames=dict(_FRAMES),
        speed=speed,
        altitude=altitude,
        dropouts=tuple(Dropout(d.timestamp / 1e6, d.duration / 1e3) for d in ulog.dropouts),
        notes=tuple(notes),
    )
