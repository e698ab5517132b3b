"""Pick, place and rail motions of the cell's UR10 in plain numpy (no ROS, no PyBullet).

Every planner takes the measured joints ``q_now7`` (``ur10.JOINT_NAMES`` order, rail first) and
returns :class:`~agile_cell.kinematics.trajectory.JointPath` segments whose ``points`` go
straight into a JointTrajectory / ``Cell.command_arm(ur10.JOINT_NAMES, path.points)``.

How an executor runs them:

* :func:`plan_move_rail`: command ``path``; the arm folds into the transport pose facing the
  bins or the belt while the rail travels.
* :func:`plan_pick`: command ``approach`` (ends at rest 8 cm above the part, suction axis
  along the part's axis); enable suction; command ``descend`` (ends 2.5 mm inside the part's
  top face, slowing down); as soon as the gripper reports ``attached``, read the part pose
  again (logical camera) and the joints, make the grasp with :func:`grasp_from_poses`
  (``ur10.suction_face_pose_world(q_measured)``, part pose), then command ``lift`` at once
  (it backs out along the axis and ends in the transport pose facing the bins). No attach by
  the end of ``descend``: the pick failed; command ``lift`` anyway to back out.
* :func:`plan_place`: command ``approach`` (ends above the target, part yaw matched);
  ``descend`` (the part ends ``release_height_m`` above its target, 5 mm if the wrist clears
  the box walls there); disable suction; wait ``RELEASE_DWELL_S``; command ``retreat`` (ends
  in the transport pose facing the belt).
* :func:`agile_cell.kinematics.discard.plan_discard` carries a held part to a discard point.

Configurations (:mod:`agile_cell.kinematics.arm_poses`): always elbow up with the shoulder facing
its target (pan ~0 at the bins, ~+-pi at the belt); of the two wrist configurations the clearer
and quicker one is taken. Every path is sampled (every 5 ms of its timed motion, ~1 cm of travel)
against the clearance model (:mod:`agile_cell.kinematics.checked_paths`); lateral moves go
through via poses above the bin or box when the direct move is not clear, and blends are dropped
where they would cut a corner into an obstacle. The grasps a pick tries, in order, come from
:mod:`agile_cell.kinematics.pick_grasps`.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from agile_cell.cell import layout
from agile_cell.cell.pose_rules import MAX_PART_TILT_RAD
from agile_cell.kinematics import ur10
from agile_cell.kinematics.arm_poses import (ARM_STATIONS, FACING_BELT, FACING_BINS, checked_q7, facing_of,
                                             folded_pose, ik_candidates, side_of, station_rail_position,
                                             transport_pose)
from agile_cell.kinematics.checked_paths import (LIFT_ACCELERATION_MPS2, LIFT_SPEED_MPS, VIA_RISE_M, PathChecker,
                                                 back_out_piece, cartesian_piece, cartesian_piece_into,
                                                 clearance_for, connect, connect_folded, connect_from_pieces,
                                                 is_low, raised, shifted_along_axis)
from agile_cell.kinematics.clearance import box_frame_at
from agile_cell.kinematics.grasp import (PRE_GRASP_HEIGHT_M, PRESS_DEPTH_M, RELEASE_HEIGHT_M, GraspOffset,
                                         MotionError, PoseLike, as_matrix, grasp_from_poses, part_size, translation)
from agile_cell.kinematics.pick_grasps import pick_grasp_pose, pick_grasps, pick_wrist_3
from agile_cell.kinematics.trajectory import JointPath, MotionLimits, PathPoint, Piece

# The planners' API: their motions and options, and (from arm_poses, grasp, trajectory) the
# stations, poses, grasps and paths a caller of them starts from or gets back.
__all__ = [
    "ARM_STATIONS", "FACING_BELT", "FACING_BINS", "GraspOffset", "JointPath", "MotionError", "MotionLimits",
    "PICK_RAIL_SHIFTS_M", "PLACE_EXTRA_RAIL_SHIFTS_M", "PLACE_EXTRA_RELEASE_HEIGHTS_M", "PathPoint", "PickMotion",
    "PlaceMotion", "RELEASE_DWELL_S", "RELEASE_HEIGHTS_M", "folded_pose", "grasp_from_poses", "plan_move_rail",
    "plan_pick", "plan_place", "station_rail_position", "transport_pose",
]

# Cartesian speed and acceleration of a descend onto a part or a box floor.
DESCEND_SPEED_MPS = 0.4
DESCEND_ACCELERATION_MPS2 = 3.0
# Pick: back out this far along the part's axis before turning toward the transport pose (the
# first 2 cm without checking the part, which starts on the bin floor).
LIFT_HEIGHT_M = 0.10
LIFT_UNCHECKED_M = 0.02
# Place: pre-place this far above the release pose; retreat this far up before folding.
PLACE_APPROACH_HEIGHT_M = 0.04
RETREAT_HEIGHT_M = 0.08
# Release heights tried in turn (the part's bottom above its target) until the wrist clears the box.
RELEASE_HEIGHTS_M: Tuple[float, ...] = (RELEASE_HEIGHT_M, 0.01, 0.015, 0.02, 0.025, 0.03, 0.04)
RELEASE_DWELL_S = 0.05


@dataclass(frozen=True, eq=False)
class PickMotion:
    """A pick: ``approach`` to the pre-grasp, ``descend`` onto the part, ``lift`` to the transport pose
    facing the part's side (the bins).

    ``grasp_face_pose``: the planned suction face pose at the end of ``descend`` (world 4x4);
    ``nominal_grasp``: the grasp this plan assumes (for a place, prefer :func:`grasp_from_poses`
    with the joints and the part pose sensed at the attach).
    """

    part_type: str
    approach: JointPath
    descend: JointPath
    lift: JointPath
    grasp_face_pose: np.ndarray
    nominal_grasp: GraspOffset

    @property
    def duration_s(self) -> float:
        """Planned time of the three segments (the descend usually ends early, at the attach)."""
        return self.approach.duration_s + self.descend.duration_s + self.lift.duration_s


@dataclass(frozen=True, eq=False)
class PlaceMotion:
    """A place: ``approach`` above the target, ``descend`` to the release pose, ``retreat`` to the
    transport pose facing the target's side (the belt for a box).

    ``release_height_m``: how far above its target the part's bottom is let go;
    ``release_face_pose``: the suction face pose there (world 4x4).
    """

    approach: JointPath
    descend: JointPath
    retreat: JointPath
    release_height_m: float
    release_face_pose: np.ndarray

    @property
    def duration_s(self) -> float:
        """Planned time of the three segments plus the release dwell."""
        return self.approach.duration_s + self.descend.duration_s + RELEASE_DWELL_S + self.retreat.duration_s


def plan_move_rail(q_now7: Sequence[float], rail_target_m: float, facing: Optional[str] = None,
                   grasp: Optional[GraspOffset] = None, box_poses_world: Optional[Sequence[PoseLike]] = None,
                   limits: MotionLimits = MotionLimits()) -> JointPath:
    """Fold into the transport pose and drive the rail to ``rail_target_m`` (m), concurrently.

    ``facing`` (``bins`` / ``belt``) is the side the folded arm faces at the end (default: the
    side it faces now); ``grasp`` a held part, kept clear too. Raises MotionError if the rail
    target is out of range or no clear path is found.
    """
    q_now = checked_q7(q_now7)
    if not ur10.LOWER_LIMITS[0] <= rail_target_m <= ur10.UPPER_LIMITS[0]:
        raise MotionError(f"rail target {rail_target_m:.3f} m is outside [{ur10.LOWER_LIMITS[0]}, "
                          f"{ur10.UPPER_LIMITS[0]}] m")
    facing = facing or facing_of(q_now)
    checker = PathChecker(clearance_for(box_poses_world), limits)
    goal = transport_pose(rail_target_m, facing, q_now)
    if not is_low(q_now):
        path = checker.timed(q_now, [Piece.line(q_now, goal, "move")], grasp)
        if path is not None:
            return path
    fold = transport_pose(float(q_now[0]), facing, q_now)
    tries: List[List[Optional[Piece]]] = []
    if not is_low(q_now):
        tries.append([Piece.line(q_now, fold, "fold"), Piece.line(fold, goal, "rail")])
    backed = back_out_piece(q_now)
    if backed is not None:
        tries.append([backed, Piece.line(backed.end, goal, "backed-move")])
        tries.append([backed, Piece.line(backed.end, fold, "backed-fold"), Piece.line(fold, goal, "rail")])
    for pieces in tries:
        path = checker.timed(q_now, pieces, grasp)
        if path is not None:
            return path
    raise MotionError(f"no clear rail move from rail {q_now[0]:.3f} m to {rail_target_m:.3f} m")


#: Rail shifts (m, from where the arm stands) a pick may take to reach a part near a bin wall, and a
#: place of a part held off-centre or tilted (``rail_shifts_m=PICK_RAIL_SHIFTS_M``); the lift or
#: retreat returns to where it started.
PICK_RAIL_SHIFTS_M: Tuple[float, ...] = (0.0, -0.2, 0.2, -0.35, 0.35)


def plan_pick(q_now7: Sequence[float], part_pose_world: PoseLike, part_type: str,
              box_poses_world: Optional[Sequence[PoseLike]] = None,
              limits: MotionLimits = MotionLimits(),
              rail_shifts_m: Sequence[float] = (0.0,)) -> PickMotion:
    """Plan a suction pick of the part whose bottom-centre frame is at ``part_pose_world``.

    The grasp is tried in turn: centred on the top face, off-centre toward the bin's centre,
    with the cup tilted a little toward it (ARIAC's gripper takes contacts within 18 deg), and
    with the rail shifted by each of ``rail_shifts_m`` during the approach (the lift brings it
    back, so the arm ends where it started; default: the rail stays). The suction axis is
    aligned with the part's axis (the bins are tilted 0.19 rad), so the part is held flat
    against the cup; the cup turns about its axis so that wrist 3 does not move (unless it is
    beyond +-pi: then it turns back by up to pi/2).
    ``box_poses_world``: shipping boxes to keep clear of (default none). Raises MotionError for
    a flipped / steep part, an unknown type, or when no clear, reachable motion exists.
    """
    q_now = checked_q7(q_now7)
    part = as_matrix(part_pose_world)
    part_size(part_type)
    if float(part[2, 2]) < math.cos(MAX_PART_TILT_RAD):
        tilt_deg = math.degrees(math.acos(max(-1.0, min(1.0, float(part[2, 2])))))
        raise MotionError(f"the {part_type}'s axis is tilted {tilt_deg:.0f} deg from vertical (flipped?); "
                          f"only parts lying right way up are picked")
    home_rail = float(q_now[0])
    checker = PathChecker(clearance_for(box_poses_world), limits)
    wrist_3 = pick_wrist_3(float(q_now[6]))
    # in stages (the centred grasp without a rail shift, the other grasps, then each rail shift):
    # a stage's grasp configurations are checked in one batch, then only the clear ones are
    # planned in full; the usual pick is planned as quickly as with the centred grasp alone
    tried: List[np.ndarray] = []
    # off-centre grasps lean away from the walls of whatever the part lies in: a bin or a box
    containers = [as_matrix(box) for box in box_poses_world or ()]
    grasps = pick_grasps(part, part_type, containers)
    stages = [(0.0, grasps[:1]), (0.0, grasps[1:])] if 0.0 in rail_shifts_m else []
    stages += [(float(shift), grasps) for shift in rail_shifts_m if float(shift) != 0.0]
    for rail_shift, stage in stages:
        rail = home_rail + rail_shift
        if not ur10.LOWER_LIMITS[0] <= rail <= ur10.UPPER_LIMITS[0]:
            continue
        options: List[Tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        for shift, tilt_rad, direction in stage:
            pose_at_yaw_0 = pick_grasp_pose(part, part_type, 0.0, shift, tilt_rad, direction, containers)
            for candidate in ik_candidates(pose_at_yaw_0, rail, q_now):
                q_grasp = candidate.copy()
                q_grasp[6] = wrist_3
                # the cup turns so that wrist 3 stays where it is (its yaw is free)
                grasp_pose = pick_grasp_pose(part, part_type, float(wrist_3 - candidate[6]), shift, tilt_rad, direction,
                                         containers)
                options.append((q_grasp, grasp_pose,
                                shifted_along_axis(grasp_pose, PRE_GRASP_HEIGHT_M + PRESS_DEPTH_M)))
        if not options:
            continue
        tried += [q for q, _, _ in options]
        clear = checker.clearance.clearances(np.array([q for q, _, _ in options]), None) >= 0.0
        for (q_grasp, grasp_pose, pre_pose), ok in zip(options, clear):
            if not ok:
                continue
            motion = _pick_from(checker, q_now, q_grasp, grasp_pose, pre_pose, part_type,
                                grasp_from_poses(grasp_pose, part, part_type), home_rail)
            if motion is not None:
                return motion
    if not tried:
        raise MotionError(f"{part_type} at {np.round(part[:3, 3], 3).tolist()} is out of reach "
                          f"from rail {home_rail:.3f} m")
    closest = sorted({checker.clearance.nearest_obstacle(q) for q in tried[:2]})
    raise MotionError(f"no clear pick of the {part_type} at {np.round(part[:3, 3], 3).tolist()} from rail "
                      f"{home_rail:.3f} m ({len(tried)} grasps tried; closest obstacles: {', '.join(closest)})")


def _pick_from(checker: PathChecker, q_now: np.ndarray, q_grasp: np.ndarray, grasp_pose: np.ndarray,
               pre_pose: np.ndarray, part_type: str, held: GraspOffset,
               home_rail: Optional[float] = None) -> Optional[PickMotion]:
    if not checker.is_clear(q_grasp, None):
        return None
    descend_piece = cartesian_piece_into(q_grasp, pre_pose, grasp_pose, DESCEND_SPEED_MPS,
                                          DESCEND_ACCELERATION_MPS2, "descend")
    if descend_piece is None:
        return None
    q_pre = descend_piece.start
    descend = checker.timed(q_pre, [descend_piece], None)
    if descend is None:
        return None
    approach = connect(checker, q_now, q_pre, shifted_along_axis(pre_pose, VIA_RISE_M), None)
    if approach is None:
        return None
    off_floor = shifted_along_axis(grasp_pose, LIFT_UNCHECKED_M)
    lifted = shifted_along_axis(grasp_pose, LIFT_HEIGHT_M)
    first = cartesian_piece(q_grasp, grasp_pose, off_floor, LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2, "lift-off", False)
    if first is None:
        return None
    second = cartesian_piece(first.end, off_floor, lifted, LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2, "lift-up")
    if second is None:
        return None
    home = transport_pose(float(q_grasp[0]) if home_rail is None else home_rail, side_of(grasp_pose), second.end)
    lift = connect_from_pieces(checker, q_grasp, [first, second], home, held)
    if lift is None:
        return None
    return PickMotion(part_type, approach, descend, lift, grasp_pose, held)


def plan_place(q_now7: Sequence[float], target_part_pose_world: PoseLike, grasp: GraspOffset,
               box_poses_world: Optional[Sequence[PoseLike]] = None,
               limits: MotionLimits = MotionLimits(),
               rail_shifts_m: Sequence[float] = (0.0,), budget_s: Optional[float] = None) -> PlaceMotion:
    """Plan putting the held part (``grasp``) down with its bottom-centre frame at ``target_part_pose_world``.

    The target is e.g. box frame pose x order product pose (z on the box floor). The rail stays
    unless the place needs one of ``rail_shifts_m`` (a part held off-centre or tilted, see
    :func:`plan_pick`), or, when those allow the rail to move, one of ``PLACE_EXTRA_RAIL_SHIFTS_M``;
    the retreat then brings it back, so the arm ends where it started. A release that needs the
    other wrist configuration is approached through the folded pose
    (:func:`~agile_cell.kinematics.checked_paths.connect_folded`).
    ``box_poses_world``: the shipping boxes to keep clear of, the target box included (default
    None: one box centred at the logical belt position nearest the target; ``[]``: no box, e.g.
    to put a part back into a bin). The part is released ``RELEASE_HEIGHT_M`` above the target,
    or a little higher where the wrist would otherwise touch a box wall (``RELEASE_HEIGHTS_M``,
    then ``PLACE_EXTRA_RELEASE_HEIGHTS_M``; ``PlaceMotion.release_height_m``). ``budget_s``: CPU s of
    the calling thread the search may take (None: no limit; CPU, not wall time, so a loaded machine
    searches as far as an idle one); the usual place is found in a fraction of a second, a place that
    needs the long search is then given up like one with no motion. Raises MotionError when no clear
    motion exists (or none was found within the budget).
    """
    deadline = None if budget_s is None else time.thread_time() + budget_s
    q_now = checked_q7(q_now7)
    target = as_matrix(target_part_pose_world)
    if box_poses_world is None:
        nearest = min(layout.BELT_POSITIONS, key=lambda name: abs(layout.BELT_POSITION_Y_M[name] - target[1, 3]))
        boxes: List[PoseLike] = [box_frame_at(nearest)]
    else:
        boxes = list(box_poses_world)
    checker = PathChecker(clearance_for(boxes), limits)
    home_rail = float(q_now[0])
    for rail_shift, release_height, approaches in _place_search(rail_shifts_m):
        rail = home_rail + rail_shift
        if not ur10.LOWER_LIMITS[0] <= rail <= ur10.UPPER_LIMITS[0]:
            continue
        release_pose = grasp.face_pose_for(translation((0.0, 0.0, release_height)) @ target)
        for q_release in ik_candidates(release_pose, rail, q_now):
            if deadline is not None and time.thread_time() > deadline:
                raise MotionError(f"no clear place of the {grasp.part_type} at {np.round(target[:3, 3], 3).tolist()} "
                                  f"from rail {home_rail:.3f} m found within {budget_s:.1f} s")
            if not checker.is_clear(q_release, grasp):
                continue
            motion = _place_from(checker, q_now, q_release, release_pose, release_height, grasp, home_rail,
                                 approaches)
            if motion is not None:
                return motion
    raise MotionError(f"no clear place of the {grasp.part_type} at {np.round(target[:3, 3], 3).tolist()} "
                      f"from rail {home_rail:.3f} m")


#: A place that finds no motion with the caller's rail shifts and ``RELEASE_HEIGHTS_M`` (a part held
#: off-centre or tilted near a box wall) tries these too: further rail shifts (only when the caller
#: lets the rail move at all), then a higher release (the part drops a little further, flat).
PLACE_EXTRA_RAIL_SHIFTS_M: Tuple[float, ...] = (-0.1, 0.1, -0.5, 0.5)
PLACE_EXTRA_RELEASE_HEIGHTS_M: Tuple[float, ...] = (0.05, 0.06)


_DIRECT, _FOLDED = "direct", "folded"     # approaches: connect, connect_folded


def _place_search(rail_shifts_m: Sequence[float]) -> List[Tuple[float, float, Tuple[str, ...]]]:
    """(rail shift, release height, approaches) in the order a place tries them, cheapest and most
    common first: the caller's shifts at the usual heights with the direct approaches (where the
    usual place is found, so it costs nothing of the longer search), the same through the folded
    pose, then the extra shifts, then every shift at the extra heights."""
    shifts = [float(shift) for shift in rail_shifts_m]
    extra = [shift for shift in PLACE_EXTRA_RAIL_SHIFTS_M if shift not in shifts] if any(shifts) else []
    order = [(shift, height, (_DIRECT,)) for shift in shifts for height in RELEASE_HEIGHTS_M]
    order += [(shift, height, (_FOLDED,)) for shift in shifts for height in RELEASE_HEIGHTS_M]
    order += [(shift, height, (_DIRECT, _FOLDED)) for shift in extra for height in RELEASE_HEIGHTS_M]
    return order + [(shift, height, (_DIRECT, _FOLDED)) for shift in shifts + extra
                    for height in PLACE_EXTRA_RELEASE_HEIGHTS_M]


def _place_from(checker: PathChecker, q_now: np.ndarray, q_release: np.ndarray, release_pose: np.ndarray,
                release_height: float, grasp: GraspOffset, home_rail: Optional[float] = None,
                approaches: Sequence[str] = (_DIRECT,)) -> Optional[PlaceMotion]:
    pre_pose = raised(release_pose, PLACE_APPROACH_HEIGHT_M)
    descend_piece = cartesian_piece_into(q_release, pre_pose, release_pose, DESCEND_SPEED_MPS,
                                          DESCEND_ACCELERATION_MPS2, "descend")
    if descend_piece is None:
        return None
    q_pre = descend_piece.start
    descend = checker.timed(q_pre, [descend_piece], grasp)
    if descend is None:
        return None
    approach = None
    if _DIRECT in approaches:
        approach = connect(checker, q_now, q_pre, raised(pre_pose, VIA_RISE_M), grasp)
    if approach is None and _FOLDED in approaches:
        approach = connect_folded(checker, q_now, q_pre, pre_pose, grasp)
    if approach is None:
        return None
    retreat_top = raised(release_pose, RETREAT_HEIGHT_M)
    rise = cartesian_piece(q_release, release_pose, retreat_top, LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2, "retreat-up")
    if rise is None:
        return None
    home = transport_pose(float(q_release[0]) if home_rail is None else home_rail, side_of(release_pose), rise.end)
    retreat = connect_from_pieces(checker, q_release, [rise], home, None)
    if retreat is None:
        return None
    return PlaceMotion(approach, descend, retreat, release_height, release_pose)

