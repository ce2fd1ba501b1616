"""Axes, quaternions and Euler angles of recorded flights: pure numpy, vectorised over samples.

The project's frames (``samples.FdmSample``): body axes forward-right-down (FRD), the earth frame
north-east-down (NED), Euler angles z-y-x (heading, pitch, roll), the accelerometer's sign (the
specific force: level flight about ``(0, 0, -9.8)`` in FRD).

* PX4 (ULog) uses the same axes: ``vehicle_attitude.q`` is the Hamilton quaternion
  ``(w, x, y, z)`` that rotates FRD body vectors into NED; no conversion.
* ROS (REP-103, REP-145) uses body forward-left-up (FLU) and the world east-north-up (ENU);
  ``geometry_msgs/Quaternion`` is ``(x, y, z, w)`` (Hamilton), rotating FLU body vectors into ENU.
  Vectors go FLU -> FRD as ``(x, -y, -z)``; the attitude as
  ``R_ned_frd = M R_enu_flu F`` with ``M = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]`` (ENU -> NED) and
  ``F = diag(1, -1, -1)`` (FRD -> FLU), i.e. the quaternion product
  ``q_ned_frd = q_M * q_enu_flu * q_F`` with ``q_M = (0, 1/sqrt 2, 1/sqrt 2, 0)`` (pi about the
  north-east diagonal) and ``q_F = (0, 1, 0, 0)`` (pi about x).

Quaternions here are arrays ``(n, 4)`` in the order ``(w, x, y, z)``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "FLU_TO_FRD",
    "Q_ENU_TO_NED",
    "Q_FRD_TO_FLU",
    "enu_flu_to_ned_frd",
    "euler_zyx",
    "flu_to_frd",
    "heading_rate_from_body_rates",
    "heading_rate_from_heading",
    "quat_multiply",
    "slerp",
    "unit_quaternions",
]

#: FLU vector components to FRD (and back: the map is its own inverse).
FLU_TO_FRD = np.array([1.0, -1.0, -1.0])
#: The rotation ENU -> NED (pi about the north-east diagonal), (w, x, y, z).
Q_ENU_TO_NED = np.array([0.0, math.sqrt(0.5), math.sqrt(0.5), 0.0])
#: The rotation FRD -> FLU (pi about the forward axis), (w, x, y, z).
Q_FRD_TO_FLU = np.array([0.0, 1.0, 0.0, 0.0])


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Hamilton product ``a * b`` of quaternions ``(w, x, y, z)`` (rows, or one broadcast).

    Parameters
    ----------
    a, b
        Quaternions, shape ``(n, 4)`` or ``(4,)``.

    Returns
    -------
    numpy.ndarray
        ``a * b``: the rotation ``b`` first, then ``a``.
    """
    aw, ax, ay, az = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def unit_quaternions(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Quaternions normalised and made continuous in sign (``q`` and ``-q`` are one rotation).

    Parameters
    ----------
    q
        Quaternions ``(n, 4)``, any scale.

    Returns
    -------
    tuple of numpy.ndarray
        The unit quaternions, each in the hemisphere of the one before it, and the norms the input
        had (a zero norm is no rotation: the caller refuses it).
    """
    q = np.asarray(q, dtype=float)
    with np.errstate(invalid="ignore", over="ignore"):  # an inf or NaN one is the caller's to refuse
        norm = np.linalg.norm(q, axis=1)
        safe = np.where(norm > 0, norm, 1.0)
        u = q / safe[:, None]
        flip = np.einsum("ij,ij->i", u[1:], u[:-1]) < 0 if len(u) > 1 else np.zeros(0, bool)
    if len(u) > 1:
        sign = np.concatenate([[1.0], np.cumprod(np.where(flip, -1.0, 1.0))])
        u = u * sign[:, None]
    return u, norm


def enu_flu_to_ned_frd(q_enu_flu: np.ndarray) -> np.ndarray:
    """A ROS attitude (FLU body in ENU) as the project's (FRD body in NED), both ``(w, x, y, z)``.

    Parameters
    ----------
    q_enu_flu
        Unit quaternions ``(n, 4)`` rotating FLU body vectors into ENU.

    Returns
    -------
    numpy.ndarray
        ``q_M * q * q_F``: unit quaternions rotating FRD body vectors into NED.
    """
    return quat_multiply(quat_multiply(Q_ENU_TO_NED, q_enu_flu), Q_FRD_TO_FLU)


def flu_to_frd(v: np.ndarray) -> np.ndarray:
    """Body vectors ``(n, 3)`` from FLU to FRD components: ``(x, -y, -z)``.

    Parameters
    ----------
    v
        Vectors in FLU (a ROS body frame).

    Returns
    -------
    numpy.ndarray
        The same vectors in FRD.
    """
    return np.asarray(v, dtype=float) * FLU_TO_FRD


def euler_zyx(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roll, pitch and heading (z-y-x Euler angles) of FRD -> NED quaternions ``(w, x, y, z)``.

    Parameters
    ----------
    q
        Unit quaternions ``(n, 4)``.

    Returns
    -------
    tuple of numpy.ndarray
        Roll in (-pi, pi], pitch in [-pi/2, pi/2], heading in [0, 2 pi), rad.
    """
    w, x, y, z = q.T
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    heading = np.mod(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)), 2.0 * math.pi)
    return roll, pitch, heading


def slerp(t_s: np.ndarray, q: np.ndarray, at_s: np.ndarray) -> np.ndarray:
    """Quaternions interpolated on the great circle between the samples around each time.

    Parameters
    ----------
    t_s
        Sample times, increasing, s.
    q
        Unit quaternions ``(n, 4)``, sign-continuous (:func:`unit_quaternions`).
    at_s
        Times within ``[t_s[0], t_s[-1]]``, s.

    Returns
    -------
    numpy.ndarray
        Unit quaternions ``(m, 4)`` at ``at_s``.
    """
    i = np.clip(np.searchsorted(t_s, at_s, side="right") - 1, 0, len(t_s) - 2)
    u = np.clip((at_s - t_s[i]) / (t_s[i + 1] - t_s[i]), 0.0, 1.0)
    q0, q1 = q[i], q[i + 1]
    cos_a = np.clip(np.einsum("ij,ij->i", q0, q1), -1.0, 1.0)
    a = np.arccos(cos_a)
    sin_a = np.sin(a)
    small = sin_a < 1e-9
    safe = np.where(small, 1.0, sin_a)
    w0 = np.where(small, 1.0 - u, np.sin((1.0 - u) * a) / safe)
    w1 = np.where(small, u, np.sin(u * a) / safe)
    out = w0[:, None] * q0 + w1[:, None] * q1
    return out / np.linalg.norm(out, axis=1)[:, None]


def heading_rate_from_body_rates(
    roll_rad: np.ndarray, pitch_rad: np.ndarray, q_rad_s: np.ndarray, r_rad_s: np.ndarray
) -> np.ndarray:
    """The Euler kinematics' heading rate ``psi_dot = (q sin(phi) + r cos(phi)) / cos(theta)``.

    Parameters
    ----------
    roll_rad, pitch_rad
        The attitude, rad.
    q_rad_s, r_rad_s
        Body pitch and yaw rates (FRD), rad/s.

    Returns
    -------
    numpy.ndarray
        The heading rate, rad/s (JSBSim's ``velocities/psidot-rad_sec`` is the same formula).
    """
    return (q_rad_s * np.sin(roll_rad) + r_rad_s * np.cos(roll_rad)) / np.cos(pitch_rad)


def heading_rate_from_heading(heading_rad: np.ndarray, dt_s: float) -> np.ndarray:
    """The heading's time derivative on a fixed step: central differences of the unwrapped heading.

    Parameters
    ----------
    heading_rad
        The heading at each step, rad.
    dt_s
        The step, s.

    Returns
    -------
    numpy.ndarray
        d(heading)/dt, rad/s (one-sided at the ends).
    """
    if len(heading_rad) < 2:
        return np.zeros_like(heading_rad)
    return np.gradient(np.unwrap(heading_rad), dt_s)
