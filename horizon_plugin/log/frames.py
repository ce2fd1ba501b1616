"""Frames for Foxglove's 3D panel: the aircraft's and the gyro's attitude, and FrameTransform.

The attitudes are quaternions in the ENU world frame; the ``foxglove.FrameTransform`` message (JSON
form) is built from them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from horizon_plugin.instrument.compiling import jit

from .schema import FRAME_WORLD

__all__ = [
    "aircraft_quaternion",
    "frame_transform",
    "gyro_quaternion",
    "tf_rotations",
]


@jit()
def _quat_mul(
    ax: float, ay: float, az: float, aw: float, bx: float, by: float, bz: float, bw: float
) -> tuple[float, float, float, float]:
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


@jit()
def _aircraft_q(roll_rad: float, pitch_rad: float, heading_rad: float) -> tuple[float, float, float, float]:
    yaw = 0.5 * math.pi - heading_rad
    x, y, z, w = _quat_mul(
        0.0,
        0.0,
        math.sin(0.5 * yaw),
        math.cos(0.5 * yaw),
        0.0,
        math.sin(-0.5 * pitch_rad),
        0.0,
        math.cos(-0.5 * pitch_rad),
    )
    return _quat_mul(x, y, z, w, math.sin(0.5 * roll_rad), 0.0, 0.0, math.cos(0.5 * roll_rad))


@jit()
def _gyro_q(sx: float, sy: float, sz: float, heading_rad: float) -> tuple[float, float, float, float]:
    # in the heading-level FLU frame the spin axis is (forward, left, up) = (sy, -sx, sz)
    vx, vy, vz = sy, -sx, sz
    # rotation taking z to v: axis z x v = (-vy, vx, 0), angle acos(vz)
    s = math.hypot(vx, vy)
    ang = math.atan2(s, vz)
    if s > 0.0:
        h = math.sin(0.5 * ang) / s
        tx, ty, tz, tw = -vy * h, vx * h, 0.0, math.cos(0.5 * ang)
    elif vz >= 0:
        tx, ty, tz, tw = 0.0, 0.0, 0.0, 1.0
    else:
        tx, ty, tz, tw = 1.0, 0.0, 0.0, 0.0
    yaw = 0.5 * math.pi - heading_rad
    return _quat_mul(0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw), tx, ty, tz, tw)


def aircraft_quaternion(roll_rad: float, pitch_rad: float, heading_rad: float) -> tuple[float, ...]:
    """Attitude of the aircraft's FLU body frame in the ENU world frame, as (x, y, z, w).

    ENU yaw = pi/2 - heading; a nose-up pitch is a negative rotation about FLU y; a right-wing-down
    roll is a positive rotation about FLU x.

    Parameters
    ----------
    roll_rad, pitch_rad, heading_rad
        The aircraft's Euler angles (right wing down, nose up, clockwise from north positive).
    """
    return tuple(_aircraft_q(float(roll_rad), float(pitch_rad), float(heading_rad)))


def gyro_quaternion(spin_axis: tuple[float, float, float], heading_rad: float) -> tuple[float, ...]:
    """A frame whose z axis is the gyro's spin axis and whose x axis points along the heading.

    Parameters
    ----------
    spin_axis
        The unit spin axis (right, forward, up) in the heading-turning level frame.
    heading_rad
        The aircraft's heading (clockwise from north).
    """
    sx, sy, sz = spin_axis
    return tuple(_gyro_q(float(sx), float(sy), float(sz), float(heading_rad)))


def frame_transform(stamp: dict[str, int], child: str, q: tuple[float, ...]) -> dict[str, Any]:
    """A ``foxglove.FrameTransform`` message (JSON form) from the world frame to ``child`` (at the origin).

    Parameters
    ----------
    stamp
        The message's ``timestamp``: ``{"sec": ..., "nsec": ...}``.
    child
        The child frame's id (``aircraft`` or ``gyro``).
    q
        The child frame's rotation in the world frame, as (x, y, z, w).
    """
    return {
        "timestamp": stamp,
        "parent_frame_id": FRAME_WORLD,
        "child_frame_id": child,
        "translation": {"x": 0.0, "y": 0.0, "z": 0.0},
        "rotation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]},
    }


@jit()
def _rotations(
    roll_rad: np.ndarray, pitch_rad: np.ndarray, heading_rad: np.ndarray, spin: np.ndarray, out: np.ndarray
) -> None:
    for i in range(out.shape[0]):
        out[i, 0, 0], out[i, 0, 1], out[i, 0, 2], out[i, 0, 3] = _aircraft_q(
            roll_rad[i], pitch_rad[i], heading_rad[i]
        )
        out[i, 1, 0], out[i, 1, 1], out[i, 1, 2], out[i, 1, 3] = _gyro_q(
            spin[i, 0], spin[i, 1], spin[i, 2], heading_rad[i]
        )


def tf_rotations(
    roll_rad: np.ndarray, pitch_rad: np.ndarray, heading_rad: np.ndarray, spin_axis: np.ndarray
) -> np.ndarray:
    """:func:`aircraft_quaternion` and :func:`gyro_quaternion` of whole arrays of steps, in one compiled loop.

    Parameters
    ----------
    roll_rad, pitch_rad, heading_rad
        The aircraft's Euler angles, one per step.
    spin_axis
        The unit spin axes, shape ``(n, 3)`` (right, forward, up).

    Returns
    -------
    numpy.ndarray
        ``(n, 2, 4)``: per step the aircraft's and the gyro's rotation as (x, y, z, w).
    """
    out = np.empty((len(roll_rad), 2, 4))
    _rotations(
        np.ascontiguousarray(roll_rad, dtype=np.float64),
        np.ascontiguousarray(pitch_rad, dtype=np.float64),
        np.ascontiguousarray(heading_rad, dtype=np.float64),
        np.ascontiguousarray(spin_axis, dtype=np.float64),
        out,
    )
    return out
