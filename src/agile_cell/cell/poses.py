"""The cell's one set of pose helpers: ``Vec3``, ``Quat``, ``Pose`` and rigid-transform maths
on tuples (pure python, no numpy).

Conventions are ROS / Gazebo ones: quaternions are tuples ``(x, y, z, w)``; roll-pitch-yaw
are fixed-axis X-Y-Z angles, i.e. ``R = Rz(yaw) * Ry(pitch) * Rx(roll)`` (the SDF/URDF ``rpy``).
``yaw_of_quat`` extracts yaw exactly as Gazebo's ``Quaternion::GetYaw`` does, which is what the
ARIAC scorer compares.
"""
from __future__ import annotations

import math
from typing import Sequence, Tuple

Vec3 = Tuple[float, float, float]
Quat = Tuple[float, float, float, float]
Pose = Tuple[Vec3, Quat]

IDENTITY_QUAT: Quat = (0.0, 0.0, 0.0, 1.0)
IDENTITY: Pose = ((0.0, 0.0, 0.0), IDENTITY_QUAT)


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


def conjugate(quat: Sequence[float]) -> Quat:
    """Inverse rotation of a unit quaternion."""
    return (-quat[0], -quat[1], -quat[2], quat[3])


def compose(a: Pose, b: Pose) -> Pose:
    """``a * b``: pose ``b`` given in frame ``a``, expressed where ``a`` is given."""
    rotated = rotate_vector(a[1], b[0])
    xyz = (a[0][0] + rotated[0], a[0][1] + rotated[1], a[0][2] + rotated[2])
    return xyz, quat_normalize(quat_multiply(a[1], b[1]))


def invert(pose: Pose) -> Pose:
    """The inverse transform."""
    inverse_quat = conjugate(pose[1])
    moved = rotate_vector(inverse_quat, pose[0])
    return (-moved[0], -moved[1], -moved[2]), inverse_quat


def relative(frame: Pose, pose: Pose) -> Pose:
    """``pose`` (in world) expressed in ``frame`` (in world)."""
    return compose(invert(frame), pose)


def distance(a: Sequence[float], b: Sequence[float]) -> float:
    """Euclidean distance of two points."""
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def planar_distance(a: Sequence[float], b: Sequence[float]) -> float:
    """Distance of two points in x and y only."""
    return math.hypot(a[0] - b[0], a[1] - b[1])


def yaw_difference(a: Sequence[float], b: Sequence[float]) -> float:
    """|yaw(a) - yaw(b)| wrapped to [0, pi]."""
    delta = (yaw_of_quat(a) - yaw_of_quat(b) + math.pi) % (2.0 * math.pi) - math.pi
    return abs(delta)
