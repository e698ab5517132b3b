"""UR10 kinematics on the cell's linear rail, in plain numpy (no ROS, no PyBullet).

The arm's numbers (DH, joint names and limits, the cup) are :mod:`agile_cell.cell.ur10_spec`'s,
re-exported here. Frames follow the URDF written from the same numbers:

* ``base_link`` is the standard UR Denavit-Hartenberg base frame (z up, the arm
  stretches along base -x at q = 0);
* ``tool0`` is DH frame 6 (z out of the flange);
* the suction cup face is ``TOOL0_TO_SUCTION_FACE_M`` further along tool0's +z and
  has the same orientation; its +z is the suction axis.

On the rail, ``base_link`` sits at ``(RAIL_X_M, RAIL_Y_CENTER_M + rail, RAIL_Z_M)``
with the world's orientation (``BASE_YAW_RAD`` = 0): shoulder pan 0 points the arm at
the bins (world -x), pan +-pi points it at the belt (world +x).

Joint vectors: ``q6`` is the six arm joints, ``q7`` is the rail followed by the six.
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence

import numpy as np

from agile_cell.cell import layout
from agile_cell.cell.ur10_spec import (A2, A3, ARM_JOINT_NAMES, BASE_YAW_RAD, D1, D4, D5, D6, DH_A, DH_ALPHA, DH_D,
                                  JOINT_NAMES, RAIL_JOINT_NAME, RAIL_ORIGIN_XYZ, SUCTION_CUP_LENGTH_M,
                                  SUCTION_CUP_RADIUS_M, TOOL0_TO_SUCTION_FACE_M, TWO_PI)  # re-exported
from agile_cell.cell import ur10_spec as _arm

# The limits of ``cell.ur10_spec`` as numpy arrays (rail first), and the six arm joints' alone.
LOWER_LIMITS = np.array(_arm.LOWER_LIMITS)
UPPER_LIMITS = np.array(_arm.UPPER_LIMITS)
VELOCITY_LIMITS = np.array(_arm.VELOCITY_LIMITS)
ARM_LOWER_LIMITS = LOWER_LIMITS[1:]
ARM_UPPER_LIMITS = UPPER_LIMITS[1:]
ARM_VELOCITY_LIMITS = VELOCITY_LIMITS[1:]

_SINGULAR_EPS = 1e-9


def _dh(d: float, a: float, alpha: float, theta: float) -> np.ndarray:
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def _dh_inverse(d: float, a: float, alpha: float, theta: float) -> np.ndarray:
    return invert_transform(_dh(d, a, alpha, theta))


def invert_transform(transform: np.ndarray) -> np.ndarray:
    """Inverse of a rigid 4x4 transform."""
    rotation_t = transform[:3, :3].T
    inverse = np.eye(4)
    inverse[:3, :3] = rotation_t
    inverse[:3, 3] = -rotation_t @ transform[:3, 3]
    return inverse


def forward(q: Sequence[float]) -> np.ndarray:
    """4x4 pose of tool0 in base_link for the six arm joints ``q``."""
    q = np.asarray(q, dtype=float)
    if q.shape != (6,):
        raise ValueError(f"forward() needs 6 arm joint values, got shape {q.shape}")
    transform = np.eye(4)
    for i in range(6):
        transform = transform @ _dh(DH_D[i], DH_A[i], DH_ALPHA[i], q[i])
    return transform


def wrap_to_pi(angle: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    wrapped = math.atan2(math.sin(angle), math.cos(angle))
    return math.pi if wrapped == -math.pi else wrapped


def inverse(transform: np.ndarray, q6_singular: float = 0.0) -> List[np.ndarray]:
    """Closed-form IK of base_link->tool0 ``transform``: up to 8 six-joint solutions.

    Every angle is wrapped to (-pi, pi], which lies inside the joint limits; use
    :func:`best_inverse` to pick the 2*pi-equivalent closest to a seed. At the wrist
    singularity (q5 = 0 or pi), q6 is set to ``q6_singular`` and q4 takes the rest.
    """
    transform = np.asarray(transform, dtype=float)
    rotation, p6 = transform[:3, :3], transform[:3, 3]
    x6, y6, z6 = rotation[:, 0], rotation[:, 1], rotation[:, 2]
    p5 = p6 - D6 * z6
    radius = math.hypot(p5[0], p5[1])
    if radius < abs(D4):
        return []
    phi = math.atan2(p5[1], p5[0])
    offset = math.asin(max(-1.0, min(1.0, D4 / radius)))
    solutions: List[np.ndarray] = []
    for q1 in (phi + offset, phi + math.pi - offset):
        s1, c1 = math.sin(q1), math.cos(q1)
        cos5 = (p6[0] * s1 - p6[1] * c1 - D4) / D6
        if abs(cos5) > 1.0 + 1e-9:
            continue
        base5 = math.acos(max(-1.0, min(1.0, cos5)))
        for q5 in (base5, -base5):
            s5 = math.sin(q5)
            if abs(s5) < _SINGULAR_EPS:
                q6 = q6_singular
            else:
                q6 = math.atan2(-(y6[0] * s1 - y6[1] * c1) / s5, (x6[0] * s1 - x6[1] * c1) / s5)
            t14 = (_dh_inverse(DH_D[0], DH_A[0], DH_ALPHA[0], q1) @ transform
                   @ _dh_inverse(DH_D[5], DH_A[5], DH_ALPHA[5], q6)
                   @ _dh_inverse(DH_D[4], DH_A[4], DH_ALPHA[4], q5))
            px, py = t14[0, 3], t14[1, 3]
            q234 = math.atan2(t14[1, 0], t14[0, 0])
            cos3 = (px * px + py * py - A2 * A2 - A3 * A3) / (2.0 * A2 * A3)
            if abs(cos3) > 1.0 + 1e-9:
                continue
            base3 = math.acos(max(-1.0, min(1.0, cos3)))
            for q3 in (base3, -base3):
                q2 = math.atan2(py, px) - math.atan2(A3 * math.sin(q3), A2 + A3 * math.cos(q3))
                q4 = q234 - q2 - q3
                solutions.append(np.array([wrap_to_pi(a) for a in (q1, q2, q3, q4, q5, q6)]))
    return _unique(solutions)


def _unique(solutions: List[np.ndarray]) -> List[np.ndarray]:
    """``solutions`` without repeats: a solution is dropped when every angle matches a kept one
    within ``np.allclose``'s rule (1e-9 + 1e-5 of the kept angle), tested on plain floats (the IK
    runs in every motion check, and on six values numpy's per-call overhead outweighs the work)."""
    unique: List[np.ndarray] = []
    kept_values: List[List[float]] = []
    for candidate in solutions:
        values = candidate.tolist()
        if not any(all(abs(a - b) <= 1e-9 + 1e-5 * abs(b) for a, b in zip(values, kept))
                   for kept in kept_values):
            unique.append(candidate)
            kept_values.append(values)
    return unique


def _closest_equivalent(angle: float, seed: float, lower: float, upper: float) -> Optional[float]:
    """The ``angle + 2*pi*k`` inside [lower, upper] closest to ``seed`` (None if none fits)."""
    best: Optional[float] = None
    k_center = round((seed - angle) / TWO_PI)
    for k in range(k_center - 2, k_center + 3):
        value = angle + TWO_PI * k
        if lower - 1e-12 <= value <= upper + 1e-12 and (best is None or abs(value - seed) < abs(best - seed)):
            best = min(max(value, lower), upper)
    return best


def best_inverse(transform: np.ndarray, q_seed: Sequence[float]) -> Optional[np.ndarray]:
    """IK solution (six arm joints) inside the limits closest to ``q_seed``, or None.

    "Closest" is the smallest sum of squared joint moves divided by the joint's
    velocity limit, i.e. roughly the quickest move from the seed.
    """
    seed = np.asarray(q_seed, dtype=float)
    if seed.shape != (6,):
        raise ValueError(f"best_inverse() needs a 6-joint seed, got shape {seed.shape}")
    best: Optional[np.ndarray] = None
    best_cost = math.inf
    for solution in inverse(transform, q6_singular=float(seed[5])):
        shifted = [_closest_equivalent(solution[i], seed[i], ARM_LOWER_LIMITS[i], ARM_UPPER_LIMITS[i])
                   for i in range(6)]
        if any(value is None for value in shifted):
            continue
        candidate = np.array(shifted, dtype=float)
        cost = float(np.sum(((candidate - seed) / ARM_VELOCITY_LIMITS) ** 2))
        if cost < best_cost:
            best, best_cost = candidate, cost
    return best


# --- the arm on the rail, in the world frame -------------------------------------------------

def pose_matrix(position: Sequence[float], rotation: Optional[np.ndarray] = None) -> np.ndarray:
    """4x4 transform from a position and a 3x3 rotation (identity if omitted)."""
    transform = np.eye(4)
    transform[:3, 3] = np.asarray(position, dtype=float)
    if rotation is not None:
        transform[:3, :3] = np.asarray(rotation, dtype=float)
    return transform


def rotation_z(yaw_rad: float) -> np.ndarray:
    """3x3 rotation about z."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def top_pick_rotation(yaw_rad: float = 0.0) -> np.ndarray:
    """Suction-face rotation for a pick from above: suction axis (+z) along world -z.

    ``yaw_rad`` turns the face about the world vertical (its x axis is world
    (cos yaw, sin yaw, 0)); for a round cup it only matters for the wrist-3 angle.
    """
    flip_about_x = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    return rotation_z(yaw_rad) @ flip_about_x


def rail_base_pose_world(rail_position_m: float,
                         rail_origin_xyz: Sequence[float] = RAIL_ORIGIN_XYZ) -> np.ndarray:
    """World pose of base_link when the rail joint is at ``rail_position_m`` (+y)."""
    origin = np.asarray(rail_origin_xyz, dtype=float) + np.array([0.0, rail_position_m, 0.0])
    return pose_matrix(origin, rotation_z(BASE_YAW_RAD))


def tool0_to_suction_face() -> np.ndarray:
    """Constant 4x4 transform tool0 -> suction cup face."""
    return pose_matrix((0.0, 0.0, TOOL0_TO_SUCTION_FACE_M))


def suction_face_pose_world(q7: Sequence[float],
                            rail_origin_xyz: Sequence[float] = RAIL_ORIGIN_XYZ) -> np.ndarray:
    """World 4x4 pose of the suction cup face for the seven joints (rail first)."""
    q7 = np.asarray(q7, dtype=float)
    if q7.shape != (7,):
        raise ValueError(f"needs 7 joint values (rail first), got shape {q7.shape}")
    return rail_base_pose_world(q7[0], rail_origin_xyz) @ forward(q7[1:]) @ tool0_to_suction_face()


def solve_with_rail(face_pose_world: np.ndarray, rail_position_m: float, q_seed: Sequence[float],
                    rail_origin_xyz: Sequence[float] = RAIL_ORIGIN_XYZ) -> Optional[np.ndarray]:
    """Seven joint values (rail first) putting the suction face at ``face_pose_world``.

    ``face_pose_world`` is a world 4x4 pose of the cup face whose +z (the suction axis)
    points at the part, e.g. ``pose_matrix(xyz, top_pick_rotation())``. ``q_seed`` holds
    7 values (rail first, rail ignored) or the 6 arm joints. Returns None when the rail
    position is outside its limits or the pose is out of reach.
    """
    if not LOWER_LIMITS[0] <= rail_position_m <= UPPER_LIMITS[0]:
        return None
    seed = np.asarray(q_seed, dtype=float)
    if seed.shape == (7,):
        seed = seed[1:]
    base = rail_base_pose_world(rail_position_m, rail_origin_xyz)
    tool0_in_base = invert_transform(base) @ np.asarray(face_pose_world, dtype=float) \
        @ invert_transform(tool0_to_suction_face())
    arm = best_inverse(tool0_in_base, seed)
    if arm is None:
        return None
    return np.concatenate(([rail_position_m], arm))


def rail_position_for(target_y_m: float, offset_m: float = 0.0) -> float:
    """Rail position that puts base_link at world y ``target_y_m + offset_m``, clipped to the limits."""
    wanted = target_y_m + offset_m - layout.RAIL_Y_CENTER_M
    return float(min(max(wanted, LOWER_LIMITS[0]), UPPER_LIMITS[0]))
