"""Where and how a suction pick may hold a part, in the order the pick tries them (plain numpy).

The centred grasp first; then off-centre points of the top face toward the centre of the bin
(or box) the part lies in, so the wrist clears a wall the part lies against; then the same with
the cup tilted toward that centre. :func:`agile_cell.kinematics.motion.plan_pick` plans each
in turn until one has a clear motion.
"""
from __future__ import annotations

import math
from typing import List, Sequence, Tuple

import numpy as np

from agile_cell.cell import layout
from agile_cell.kinematics import ur10
from agile_cell.kinematics.clearance import bin_frame
from agile_cell.kinematics.grasp import PRESS_DEPTH_M, grasp_face_pose, max_grasp_shift_m

#: Off-centre grasps tried after the centred one: fractions of the largest shift, and how many
#: directions (the ones pointing most toward the bin's centre first) at each.
GRASP_SHIFT_FRACTIONS: Tuple[float, ...] = (1.0, 0.5)
GRASP_SHIFT_DIRECTIONS = 8
GRASP_SHIFT_TRIES: Tuple[int, ...] = (5, 3)
#: Cup tilts tried last (the wrist leans toward the bin's centre). ARIAC's vacuum gripper takes a
#: contact within ~18 deg of the suction axis (sim.gripper: dot > 0.95); these stay inside it.
GRASP_TILTS_RAD: Tuple[float, ...] = (math.radians(8.0), math.radians(14.0), math.radians(17.0))


def _inward_directions(part_pose: np.ndarray, containers: Sequence[np.ndarray] = ()) -> List[np.ndarray]:
    """Unit world vectors (in the part's top plane) away from the walls of the part's bin (or of
    the nearer of ``containers``, e.g. the shipping box it lies in; frames at the floor's centre):
    toward its centre, then straight away from the nearer x wall and from the nearer y wall."""
    frame = min([bin_frame(name) for name in layout.BIN_NAMES] + list(containers),
                key=lambda f: float(np.linalg.norm(f[:2, 3] - part_pose[:2, 3])))
    axis = part_pose[:3, 2]
    to_centre = frame[:3, 3] - part_pose[:3, 3]
    local = frame[:3, :3].T @ to_centre
    found: List[np.ndarray] = []
    for vector in (to_centre, frame[:3, 0] * local[0], frame[:3, 1] * local[1]):
        vector = vector - float(np.dot(vector, axis)) * axis
        norm = float(np.linalg.norm(vector))
        if norm > 1e-3:
            found.append(vector / norm)
    return found


def _inward(part_pose: np.ndarray, containers: Sequence[np.ndarray] = ()) -> np.ndarray:
    """Unit world vector (in the part's top plane) from the part toward its bin's (box's) centre."""
    found = _inward_directions(part_pose, containers)
    return found[0] if found else np.zeros(3)


def grasp_shifts(part_pose: np.ndarray, part_type: str,
                 containers: Sequence[np.ndarray] = ()) -> List[Tuple[float, float]]:
    """Where on the part's top face (part frame x, y; m) the cup may go, in the order a pick tries
    them: the centre, then off-centre points toward the centre of the bin (or of the nearer of
    ``containers``: a shipping box) the part lies in (a part against a wall is taken by its far
    side, so the wrist clears the wall)."""
    max_x, max_y = max_grasp_shift_m(part_type)
    shifts: List[Tuple[float, float]] = [(0.0, 0.0)]
    if max_x <= 0.0 and max_y <= 0.0:
        return shifts
    inward = part_pose[:3, :3].T @ _inward(part_pose, containers)
    directions = [(math.cos(a), math.sin(a)) for a in
                  np.linspace(0.0, 2.0 * math.pi, GRASP_SHIFT_DIRECTIONS, endpoint=False)]
    directions.sort(key=lambda d: -(d[0] * inward[0] + d[1] * inward[1]))
    for fraction, tries in zip(GRASP_SHIFT_FRACTIONS, GRASP_SHIFT_TRIES):
        for dx, dy in directions[:tries]:
            shift = (round(fraction * max_x * dx, 4), round(fraction * max_y * dy, 4))
            if shift not in shifts and math.hypot(*shift) > 1e-3:
                shifts.append(shift)
    return shifts


def pick_grasps(part: np.ndarray, part_type: str,
                 containers: Sequence[np.ndarray] = ()) -> List[Tuple[Tuple[float, float], float, int]]:
    """(shift on the top face, cup tilt, tilt direction: index into ``_inward_directions``) in the
    order a pick tries them."""
    shifts = grasp_shifts(part, part_type, containers)
    grasps: List[Tuple[Tuple[float, float], float, int]] = [(shift, 0.0, 0) for shift in shifts]
    directions = len(_inward_directions(part, containers))
    grasps += [(shift, tilt, k) for k in range(directions) for tilt in GRASP_TILTS_RAD for shift in shifts[:4]]
    return grasps


def pick_grasp_pose(part: np.ndarray, part_type: str, yaw: float, shift: Tuple[float, float],
                tilt_rad: float, direction: int = 0, containers: Sequence[np.ndarray] = ()) -> np.ndarray:
    """The suction face at a grasp: on the top face at ``shift``, pressed PRESS_DEPTH_M in at its
    lowest rim point, its axis leaning ``tilt_rad`` so that the wrist moves away from the bin's
    (box's) walls (``direction``: which of ``_inward_directions``)."""
    if tilt_rad == 0.0:
        return grasp_face_pose(part, part_type, -PRESS_DEPTH_M, yaw, shift)
    lift = ur10.SUCTION_CUP_RADIUS_M * math.sin(tilt_rad)
    pose = grasp_face_pose(part, part_type, lift - PRESS_DEPTH_M, yaw, shift)
    up = -pose[:3, 2]
    directions = _inward_directions(part, containers)
    if direction >= len(directions):
        return pose
    axis = np.cross(up, directions[direction])
    norm = float(np.linalg.norm(axis))
    if norm < 1e-6:
        return pose
    tilted = pose.copy()
    tilted[:3, :3] = _axis_rotation(axis / norm, tilt_rad) @ pose[:3, :3]
    return tilted


def _axis_rotation(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """3x3 rotation by ``angle_rad`` about the unit ``axis`` (Rodrigues)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle_rad) * k + (1.0 - math.cos(angle_rad)) * (k @ k)


def pick_wrist_3(wrist_3_now: float) -> float:
    """Wrist 3 at a pick: where it is (the cup is round), or up to pi/2 back toward 0 once it has
    wandered beyond +-pi, so that places never run it into its +-2 pi limits."""
    if abs(wrist_3_now) <= math.pi:
        return wrist_3_now
    return wrist_3_now - math.copysign(min(abs(wrist_3_now) - math.pi, math.pi / 2.0), wrist_3_now)

