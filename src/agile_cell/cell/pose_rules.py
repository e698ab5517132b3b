"""ARIAC 2018's pose checks of a product against its ordered pose, in the box frame (pure).

One definition for the scorer (``agile_cell.sim.scorer``) and for the action layer's reading of
what lies in a box (``agile_cell.actions.box_contents``): a product is where it was ordered when
its xy distance is within :data:`DISTANCE_THRESHOLD_M` (z ignored), its orientation is not
flipped (``|q . q_target| >=`` :data:`QUATERNION_DOT_THRESHOLD`) and its yaw is within
:data:`YAW_THRESHOLD_RAD` (a 2 pi wrap allowed).

And the cell's own rule of which parts its vacuum gripper can pick at all (:func:`liftable`): the
kinematics plan no pick of any other, and the action layer takes none out of a box.
"""
from __future__ import annotations

import math
from typing import Sequence

from agile_cell.cell.poses import quat_dot, quat_normalize, rotate_vector, yaw_of_quat

DISTANCE_THRESHOLD_M = 0.03
QUATERNION_DOT_THRESHOLD = 0.95          # ARIAC: 1 - quaternionDiffThresh (0.05)
YAW_THRESHOLD_RAD = 0.1


def yaw_difference_ok(yaw_a: float, yaw_b: float, threshold_rad: float = YAW_THRESHOLD_RAD) -> bool:
    """ARIAC's yaw check: |a - b| <= threshold, or within it after a 2 pi wrap."""
    difference = abs(yaw_a - yaw_b)
    return difference <= threshold_rad or abs(difference - 2.0 * math.pi) <= threshold_rad


def position_ok(xyz: Sequence[float], target_xyz: Sequence[float]) -> bool:
    """ARIAC's position check: xy distance within 0.03 m; z is ignored."""
    return math.hypot(xyz[0] - target_xyz[0], xyz[1] - target_xyz[1]) <= DISTANCE_THRESHOLD_M


def orientation_ok(quat: Sequence[float], target_quat: Sequence[float]) -> bool:
    """ARIAC's orientation checks: no flip (quaternion dot), then the yaw check."""
    actual = quat_normalize(quat)
    wanted = quat_normalize(target_quat)
    if abs(quat_dot(actual, wanted)) < QUATERNION_DOT_THRESHOLD:
        return False
    return yaw_difference_ok(yaw_of_quat(actual), yaw_of_quat(wanted))


# The part's axis must be within this angle of up to be picked (no flipped parts).
MAX_PART_TILT_RAD = math.radians(35.0)


def liftable(quat: Sequence[float]) -> bool:
    """A part at this orientation (in a level frame: world, bin floor or box) can be picked: its axis
    within :data:`MAX_PART_TILT_RAD` of up."""
    return rotate_vector(quat, (0.0, 0.0, 1.0))[2] >= math.cos(MAX_PART_TILT_RAD)
