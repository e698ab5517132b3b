"""Suction grasps in plain numpy: part sizes (``cell.part_types``), pose conversions, where the cup
goes on a part, and how a held part sits on the cup (:class:`GraspOffset`).

Frames (as in :mod:`agile_cell.cell.part_types` and :mod:`agile_cell.kinematics.ur10`):

* a part's frame is the centre of its bottom face, z along the part's axis (up when it lies
  as spawned); its top face is ``height_m`` along that z;
* the suction face frame has its +z along the suction axis, i.e. pointing *into* the part at
  a pick, so at a grasp the face z is the part's -z.

Poses are 4x4 numpy transforms or ``(xyz, quat_xyzw)`` pairs; :func:`as_matrix` takes either.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence, Tuple, Union

import numpy as np

from agile_cell.cell.part_types import PartShape, UnknownPartType, part_shape
from agile_cell.cell.poses import Quat
from agile_cell.cell.ur10_spec import SUCTION_CUP_RADIUS_M

Pose = Tuple[Sequence[float], Sequence[float]]
PoseLike = Union[np.ndarray, Pose]


class MotionError(Exception):
    """Base class of every error raised by the motion generation (no IK, no clear path, bad input)."""


# How far the cup face is pushed below the part's top face at the end of a descend: the
# gripper attaches at first contact, so this only covers sensing noise (camera sigma 1 mm).
PRESS_DEPTH_M = 0.0025
# Pre-grasp: the cup face this far above the part's top face, along the part's axis.
PRE_GRASP_HEIGHT_M = 0.08
# Release: the part's bottom this far above its target (the box floor); it drops the rest.
RELEASE_HEIGHT_M = 0.005


def part_size(part_type: str) -> PartShape:
    """The shape of ``part_type`` (``cell.part_types``); raises MotionError for an unknown type."""
    try:
        return part_shape(part_type)
    except UnknownPartType as error:
        raise MotionError(str(error)) from None


# ---- pose conversions ---------------------------------------------------------------------

def quat_to_matrix(quat_xyzw: Sequence[float]) -> np.ndarray:
    """3x3 rotation of a quaternion (x, y, z, w); normalises it first."""
    x, y, z, w = (float(c) for c in quat_xyzw)
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if norm < 1e-12:
        raise MotionError("zero quaternion")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_to_quat(rotation: np.ndarray) -> Quat:
    """Quaternion (x, y, z, w, with w >= 0) of a 3x3 rotation."""
    m = np.asarray(rotation, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        quat = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + m[i, i] - m[j, j] - m[k, k], 1e-12))
        quat = [0.0, 0.0, 0.0, (m[k, j] - m[j, k]) / s]
        quat[i] = 0.25 * s
        quat[j] = (m[j, i] + m[i, j]) / s
        quat[k] = (m[k, i] + m[i, k]) / s
    if quat[3] < 0.0:
        quat = [-c for c in quat]
    return tuple(float(c) for c in quat)  # type: ignore[return-value]


def as_matrix(pose: PoseLike) -> np.ndarray:
    """4x4 transform of a 4x4 array or an ``(xyz, quat_xyzw)`` pair."""
    if isinstance(pose, np.ndarray) and pose.shape == (4, 4):
        return pose.astype(float)
    try:
        xyz, quat = pose
        transform = np.eye(4)
        transform[:3, :3] = quat_to_matrix(quat)
        transform[:3, 3] = np.asarray(xyz, dtype=float).reshape(3)
    except (TypeError, ValueError) as error:
        raise MotionError(f"a pose is a 4x4 array or (xyz, quat_xyzw), got {pose!r}") from error
    return transform


def invert(transform: np.ndarray) -> np.ndarray:
    """Inverse of a rigid 4x4 transform."""
    inverse = np.eye(4)
    inverse[:3, :3] = transform[:3, :3].T
    inverse[:3, 3] = -transform[:3, :3].T @ transform[:3, 3]
    return inverse


def translation(xyz: Sequence[float]) -> np.ndarray:
    """4x4 pure translation."""
    transform = np.eye(4)
    transform[:3, 3] = np.asarray(xyz, dtype=float)
    return transform


def rotation_about_z(angle_rad: float) -> np.ndarray:
    """4x4 rotation about the local z axis."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    transform = np.eye(4)
    transform[:2, :2] = [[c, -s], [s, c]]
    return transform


# A half turn about x: turns the part frame (z out of the top face) into a face frame (z into it).
FLIP_ABOUT_X = np.diag([1.0, -1.0, -1.0, 1.0])


def yaw_of_matrix(transform: np.ndarray) -> float:
    """Gazebo-style yaw of a 4x4 (or 3x3) rotation: atan2(r10, r00)."""
    return math.atan2(float(transform[1, 0]), float(transform[0, 0]))


# ---- grasps ---------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class GraspOffset:
    """A held part's pose in the suction face frame (``face_to_part``, 4x4) and its type."""

    part_type: str
    face_to_part: np.ndarray

    @property
    def part_to_face(self) -> np.ndarray:
        """The inverse transform: the suction face in the part frame."""
        return invert(self.face_to_part)

    def part_pose(self, face_pose_world: PoseLike) -> np.ndarray:
        """World pose of the held part for a world pose of the suction face."""
        return as_matrix(face_pose_world) @ self.face_to_part

    def face_pose_for(self, part_pose_world: PoseLike) -> np.ndarray:
        """World pose of the suction face that puts the held part at ``part_pose_world``."""
        return as_matrix(part_pose_world) @ self.part_to_face


def grasp_from_poses(face_pose_world: PoseLike, part_pose_world: PoseLike, part_type: str) -> GraspOffset:
    """The grasp of a part attached at ``part_pose_world`` while the face was at ``face_pose_world``.

    Use the suction face pose at the moment of attachment (forward kinematics of the measured
    joints: ``ur10.suction_face_pose_world(q7)``) and the part's sensed pose (a logical camera,
    ideally read again right after the attach, before lifting).
    """
    part_size(part_type)
    return GraspOffset(part_type, invert(as_matrix(face_pose_world)) @ as_matrix(part_pose_world))


def grasp_face_pose(part_pose_world: PoseLike, part_type: str, height_above_top_m: float,
                    yaw_about_axis_rad: float = 0.0,
                    shift_xy_m: Tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """World pose of the suction face above a part's top face, suction axis along -part z.

    ``height_above_top_m`` is measured along the part's axis (negative: pressed into the part);
    ``yaw_about_axis_rad`` turns the face about the suction axis (free for a round cup);
    ``shift_xy_m`` moves the face off the top-face centre (part frame x, y; see
    :func:`max_grasp_shift_m` for how far the cup stays wholly on the part).
    """
    height = part_size(part_type).height_m
    return (as_matrix(part_pose_world) @ translation((shift_xy_m[0], shift_xy_m[1], height + height_above_top_m))
            @ FLIP_ABOUT_X @ rotation_about_z(yaw_about_axis_rad))


#: An off-centre grasp keeps the cup's rim at least this far inside the part's top face.
GRASP_RIM_MARGIN_M = 0.004


def max_grasp_shift_m(part_type: str) -> Tuple[float, float]:
    """How far (part frame x, y; m) the cup's centre may move off the top-face centre with the
    whole cup face still on the part (a round part: the same both ways)."""
    size = part_size(part_type)
    if size.radius_m is not None:
        reach = max(size.radius_m - SUCTION_CUP_RADIUS_M - GRASP_RIM_MARGIN_M, 0.0)
        return reach, reach
    side_x, side_y = size.size_xy_m
    return (max(side_x / 2.0 - SUCTION_CUP_RADIUS_M - GRASP_RIM_MARGIN_M, 0.0),
            max(side_y / 2.0 - SUCTION_CUP_RADIUS_M - GRASP_RIM_MARGIN_M, 0.0))


def nominal_grasp(part_type: str, yaw_about_axis_rad: float = 0.0,
                  press_depth_m: float = 0.0, shift_xy_m: Tuple[float, float] = (0.0, 0.0)) -> GraspOffset:
    """The grasp a pick plans for: face on the top face (centred unless ``shift_xy_m``), flat,
    ``press_depth_m`` deep."""
    identity = np.eye(4)
    face = grasp_face_pose(identity, part_type, -press_depth_m, yaw_about_axis_rad, shift_xy_m)
    return GraspOffset(part_type, invert(face))


def part_collision_points(part_type: str) -> Tuple[np.ndarray, float]:
    """Points in the part frame and a sphere radius whose spheres cover the part (for clearance).

    The spheres sit on the part's mid-plane, at most 1.5 radii apart, so together they cover
    the part up to a few millimetres at its rim: use a clearance margin on top.
    """
    size = part_size(part_type)
    radius = max(size.height_m / 2.0, 0.008)
    z = size.height_m / 2.0
    spacing = 1.5 * radius
    points = [(0.0, 0.0, z)]
    if size.radius_m is not None:
        outer = max(size.radius_m - radius, 0.0)
        rings = max(int(math.ceil(outer / spacing)), 1)
        for ring_index in range(1, rings + 1):
            ring = outer * ring_index / rings
            count = max(int(math.ceil(2.0 * math.pi * ring / spacing)), 6)
            for k in range(count):
                angle = 2.0 * math.pi * k / count
                points.append((ring * math.cos(angle), ring * math.sin(angle), z))
    else:
        half_x = max(size.size_xy_m[0] / 2.0 - radius, 0.0)
        half_y = max(size.size_xy_m[1] / 2.0 - radius, 0.0)
        count_x = max(int(math.ceil(2.0 * half_x / spacing)), 1) + 1
        count_y = max(int(math.ceil(2.0 * half_y / spacing)), 1) + 1
        points = [(x, y, z) for x in np.linspace(-half_x, half_x, count_x)
                  for y in np.linspace(-half_y, half_y, count_y)]
    return np.array(points), radius
