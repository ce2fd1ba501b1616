"""Frames for Foxglove's 3D panel: the aircraft's and the gyro's attitude as quaternions in the ENU
world frame, and the ``foxglove.FrameTransform`` message (JSON form) built from them."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .schema import FRAME_WORLD

__all__ = [
    "aircraft_quaternion",
    "aircraft_quaternions",
    "frame_transform",
    "gyro_quaternion",
    "gyro_quaternions",
]


def _quat_mul(
    a: tuple[float, float, float, float], b: tuple[float, float, float, float]
) -> tuple[float, float, float, float]:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def aircraft_quaternion(roll_rad: float, pitch_rad: float, heading_rad: float) -> tuple[float, ...]:
    """Attitude of the aircraft's FLU body frame in the ENU world frame, as (x, y, z, w).

    ENU yaw = pi/2 - heading; a nose-up pitch is a negative rotation about FLU y; a right-wing-down
    roll is a positive rotation about FLU x.

    Parameters
    ----------
    roll_rad, pitch_rad, heading_rad
        The aircraft's Euler angles (right wing down, nose up, clockwise from north positive).
    """
    yaw = 0.5 * math.pi - heading_rad
    qz = (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))
    qy = (0.0, math.sin(-0.5 * pitch_rad), 0.0, math.cos(-0.5 * pitch_rad))
    qx = (math.sin(0.5 * roll_rad), 0.0, 0.0, math.cos(0.5 * roll_rad))
    return _quat_mul(_quat_mul(qz, qy), qx)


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
    # in the heading-level FLU frame the spin axis is (forward, left, up) = (sy, -sx, sz)
    vx, vy, vz = sy, -sx, sz
    # rotation taking z to v: axis z x v = (-vy, vx, 0), angle acos(vz)
    s = math.hypot(vx, vy)
    ang = math.atan2(s, vz)
    if s > 0.0:
        h = math.sin(0.5 * ang) / s
        q_tilt = (-vy * h, vx * h, 0.0, math.cos(0.5 * ang))
    else:
        q_tilt = (0.0, 0.0, 0.0, 1.0) if vz >= 0 else (1.0, 0.0, 0.0, 0.0)
    yaw = 0.5 * math.pi - heading_rad
    qz = (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))
    return _quat_mul(qz, q_tilt)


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


def _quat_mul_arrays(a: tuple[np.ndarray, ...], b: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def aircraft_quaternions(roll_rad: np.ndarray, pitch_rad: np.ndarray, heading_rad: np.ndarray) -> tuple:
    """:func:`aircraft_quaternion` of whole arrays of steps, as four arrays (x, y, z, w).

    Parameters
    ----------
    roll_rad, pitch_rad, heading_rad
        The aircraft's Euler angles, one per step.
    """
    zero = np.zeros_like(roll_rad)
    yaw = 0.5 * math.pi - heading_rad
    qz = (zero, zero, np.sin(0.5 * yaw), np.cos(0.5 * yaw))
    qy = (zero, np.sin(-0.5 * pitch_rad), zero, np.cos(-0.5 * pitch_rad))
    qx = (np.sin(0.5 * roll_rad), zero, zero, np.cos(0.5 * roll_rad))
    return _quat_mul_arrays(_quat_mul_arrays(qz, qy), qx)


def gyro_quaternions(spin_axis: np.ndarray, heading_rad: np.ndarray) -> tuple:
    """:func:`gyro_quaternion` of whole arrays of steps, as four arrays (x, y, z, w).

    Parameters
    ----------
    spin_axis
        The unit spin axes, shape ``(n, 3)`` (right, forward, up).
    heading_rad
        The aircraft's heading, one per step.
    """
    vx, vy, vz = spin_axis[:, 1], -spin_axis[:, 0], spin_axis[:, 2]
    s = np.hypot(vx, vy)
    ang = np.arctan2(s, vz)
    tilted = s > 0.0
    h = np.where(tilted, np.sin(0.5 * ang) / np.where(tilted, s, 1.0), 0.0)
    flip = ~tilted & (vz < 0)
    zero = np.zeros_like(vx)
    q_tilt = (
        np.where(tilted, -vy * h, np.where(flip, 1.0, 0.0)),
        vx * h,
        zero,
        np.where(tilted, np.cos(0.5 * ang), np.where(flip, 0.0, 1.0)),
    )
    yaw = 0.5 * math.pi - heading_rad
    qz = (zero, zero, np.sin(0.5 * yaw), np.cos(0.5 * yaw))
    return _quat_mul_arrays(qz, q_tilt)
