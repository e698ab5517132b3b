"""Rigid transforms as (xyz, quat) tuples, ROS conventions (quat = x, y, z, w); pure python."""
from __future__ import annotations

import math
from typing import Sequence, Tuple

from agile_cell.sim.poses import quat_multiply, quat_normalize, rotate_vector, yaw_of_quat

Vec3 = Tuple[float, float, float]
Quat = Tuple[float, float, float, float]
Pose = Tuple[Vec3, Quat]

IDENTITY: Pose = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))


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
