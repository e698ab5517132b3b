"""Tiny rotation helpers shared by the trial loader and the scorer (pure python, no numpy).

Conventions are ROS / Gazebo ones: quaternions are tuples ``(x, y, z, w)``; roll-pitch-yaw
are fixed-axis X-Y-Z angles, i.e. ``R = Rz(yaw) * Ry(pitch) * Rx(roll)`` (the SDF/URDF ``rpy``).
``yaw_of_quat`` extracts yaw exactly as Gazebo's ``Quaternion::GetYaw`` does, which is what the
ARIAC scorer compares.
"""
from __future__ import annotations

import math
from typing import Sequence, Tuple

Quat = Tuple[float, float, float, float]
Vec3 = Tuple[float, float, float]

IDENTITY_QUAT: Quat = (0.0, 0.0, 0.0, 1.0)


def rpy_to_quat(roll: float, pitch: float, yaw: float) -> Quat:
    """Quaternion (x, y, z, w) of fixed-axis roll, pitch, yaw (radians)."""
    cr, sr = math.cos(roll / 2.0), math.sin(roll / 2.0)
    cp, sp = math.cos(pitch / 2.0), math.sin(pitch / 2.0)
    cy, sy = math.cos(yaw / 2.0), math.sin(yaw / 2.0)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def quat_multiply(a: Sequence[float], b: Sequence[float]) -> Quat:
    """Hamilton product ``a * b`` (apply ``b`` first, then ``a``), both (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_normalize(q: Sequence[float]) -> Quat:
    """Unit quaternion in the direction of ``q``; the identity for a zero quaternion."""
    norm = math.sqrt(sum(c * c for c in q))
    if norm == 0.0:
        return IDENTITY_QUAT
    x, y, z, w = (c / norm for c in q)
    return (x, y, z, w)


def quat_dot(a: Sequence[float], b: Sequence[float]) -> float:
    """Four-component dot product; ``|dot| == 1`` means the same orientation."""
    return sum(ca * cb for ca, cb in zip(a, b))


def yaw_of_quat(q: Sequence[float]) -> float:
    """Yaw (rotation about z, in (-pi, pi]) of the ZYX Euler decomposition, as Gazebo computes it."""
    x, y, z, w = q
    return math.atan2(2.0 * (x * y + w * z), w * w + x * x - y * y - z * z)


def quat_to_rpy(q: Sequence[float]) -> Vec3:
    """Fixed-axis roll, pitch, yaw of a unit quaternion (x, y, z, w); pitch clamped at +-pi/2."""
    x, y, z, w = q
    roll = math.atan2(2.0 * (w * x + y * z), w * w - x * x - y * y + z * z)
    sin_pitch = max(-1.0, min(1.0, 2.0 * (w * y - x * z)))
    pitch = math.asin(sin_pitch)
    return (roll, pitch, yaw_of_quat(q))


def rotate_vector(q: Sequence[float], v: Sequence[float]) -> Vec3:
    """``v`` rotated by the unit quaternion ``q``."""
    rotated = quat_multiply(quat_multiply(q, (v[0], v[1], v[2], 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return (rotated[0], rotated[1], rotated[2])
