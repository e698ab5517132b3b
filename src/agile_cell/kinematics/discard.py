"""Discarding a held part, in plain numpy: carry it to the discard point beside the arm's
station (``layout.discard_point``: outside every bin and every camera's view), let it fall, and
fold the empty arm back facing the bins.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from agile_cell.cell import layout
from agile_cell.kinematics.arm_poses import ARM_STATIONS, FACING_BINS, checked_q7, ik_candidates, transport_pose
from agile_cell.kinematics.checked_paths import (LIFT_ACCELERATION_MPS2, LIFT_SPEED_MPS, VIA_RISE_M, PathChecker,
                                                 back_out_piece, cartesian_piece, cartesian_piece_into,
                                                 clearance_for, connect, connect_from_pieces, face_pose, is_low,
                                                 raised)
from agile_cell.kinematics.grasp import GraspOffset, MotionError, PoseLike, rotation_about_z, translation
from agile_cell.kinematics.motion import RELEASE_DWELL_S
from agile_cell.kinematics.trajectory import JointPath, MotionLimits, Piece

#: Release heights (the part's bottom above the floor) tried in turn at a discard point.
DISCARD_RELEASE_HEIGHTS_M: Tuple[float, ...] = (layout.DISCARD_RELEASE_Z_M, layout.DISCARD_RELEASE_Z_M + 0.1,
                                                 layout.DISCARD_RELEASE_Z_M + 0.2)
#: Turns of the held part about the vertical tried at a discard point (its yaw there does not matter;
#: a part held off-centre or tilted may be clear only at another wrist angle).
DISCARD_YAW_TURNS_RAD: Tuple[float, ...] = (0.0, math.pi / 2, -math.pi / 2, math.pi)
#: Shifts along x of the discard point tried in turn when nothing is clear at it: still between the
#: rail's body and the bins, for the widest part (a pulley, 0.1125 m radius, is clear at bin3's and
#: bin5's stations only 5 cm toward either; a part that cannot be discarded stays on the cup).
DISCARD_X_SHIFTS_M: Tuple[float, ...] = (0.0, 0.05, -0.05)


@dataclass(frozen=True, eq=False)
class DiscardMotion:
    """A discard: ``approach`` carries the held part over the discard point (released there: it
    falls to the floor), ``retreat`` folds the empty arm into the transport pose facing the bins.

    ``release_part_pose``: where the part's bottom-centre frame is when it is let go (world 4x4).
    """

    approach: JointPath
    retreat: JointPath
    release_part_pose: np.ndarray

    @property
    def duration_s(self) -> float:
        """Planned time of the two segments plus the release dwell."""
        return self.approach.duration_s + RELEASE_DWELL_S + self.retreat.duration_s


#: A discard approach comes down onto the discard point from this high above the release pose (the arm
#: stays clear of the rail's body while it swings over), and its retreat rises as far again.
DISCARD_DROP_FROM_M = 0.3


def _discard_approach(checker: PathChecker, q_now: np.ndarray, q_release: np.ndarray, release_face: np.ndarray,
                      grasp: GraspOffset) -> Optional[JointPath]:
    """To ``q_release``: over the discard point (directly, or folding facing the bins first; backing
    out first from down in a box), then straight down; else whatever :func:`connect` finds."""
    above_face = raised(release_face, DISCARD_DROP_FROM_M)
    down = cartesian_piece_into(q_release, above_face, release_face, LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2,
                                 "discard-down")
    if down is not None:
        head: List[Piece] = []
        backed = back_out_piece(q_now) if is_low(q_now) else None
        if backed is not None:
            head.append(backed)
        q_from = head[-1].end if head else q_now
        fold = transport_pose(float(q_now[0]), FACING_BINS, q_from)
        for pieces in ([Piece.line(q_from, down.start, "over-discard"), down],
                       [Piece.line(q_from, fold, "fold-to-bins"), Piece.line(fold, down.start, "over-discard"), down]):
            path = checker.timed(q_now, head + pieces, grasp)
            if path is not None:
                return path
    return connect(checker, q_now, q_release, raised(release_face, VIA_RISE_M), grasp)


def plan_discard(q_now7: Sequence[float], grasp: GraspOffset, station_name: str,
                 box_poses_world: Optional[Sequence[PoseLike]] = None,
                 limits: MotionLimits = MotionLimits()) -> DiscardMotion:
    """Plan carrying the held part (``grasp``) from where the arm is to the discard point of the
    station beside bin ``station_name`` (``layout.discard_point``) and folding back after the release.

    The arm stays at its rail position (a discard point lies beside its station), else goes to the
    station's; the part is held level, with its current yaw or turned by ``DISCARD_YAW_TURNS_RAD``
    (where a discarded part lies does not matter), ``DISCARD_RELEASE_HEIGHTS_M`` above the floor
    (the lowest clear one), then at the point shifted by ``DISCARD_X_SHIFTS_M``, first found first
    taken. ``box_poses_world``: shipping boxes to keep clear of. Raises MotionError when no clear
    motion exists (unknown station, out of reach).
    """
    q_now = checked_q7(q_now7)
    if station_name not in layout.BIN_NAMES:
        raise MotionError(f"unknown arm station '{station_name}' (known: {', '.join(ARM_STATIONS)})")
    checker = PathChecker(clearance_for(box_poses_world), limits)
    rail = float(q_now[0])
    held_now = face_pose(q_now) @ grasp.face_to_part
    yaw = math.atan2(float(held_now[1, 0]), float(held_now[0, 0]))
    x, y, floor_z = layout.discard_point(station_name)
    station_rail = ARM_STATIONS.get(station_name, rail)
    tries = [(shift, r, height, turn) for shift in DISCARD_X_SHIFTS_M for r in dict.fromkeys((rail, station_rail))
             for turn in DISCARD_YAW_TURNS_RAD for height in DISCARD_RELEASE_HEIGHTS_M]
    for shift, try_rail, height, turn in tries:
        part_pose = translation((x + shift, y, floor_z + height)) @ rotation_about_z(yaw + turn)
        release_face = grasp.face_pose_for(part_pose)
        for q_release in ik_candidates(release_face, try_rail, q_now):
            if not checker.is_clear(q_release, grasp):
                continue
            approach = _discard_approach(checker, q_now, q_release, release_face, grasp)
            if approach is None:
                continue
            home = transport_pose(try_rail, FACING_BINS, q_release)
            retreat = checker.timed(q_release, [Piece.line(q_release, home, "discard-retreat")], None)
            if retreat is None:
                rise = cartesian_piece(q_release, release_face, raised(release_face, DISCARD_DROP_FROM_M),
                                        LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2, "discard-rise")
                retreat = None if rise is None else connect_from_pieces(checker, q_release, [rise], home, None)
            if retreat is not None:
                return DiscardMotion(approach, retreat, part_pose)
    raise MotionError(f"no clear discard of the {grasp.part_type} at the discard point of station_{station_name} "
                      f"({x:.2f}, {y:.2f}) from rail {rail:.3f} m")
