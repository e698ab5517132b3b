# Over 600 lines: pick, place and rail motions share one collision checker (not split: issue 10 works here).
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

Configurations: always elbow up with the shoulder facing its target (pan ~0 at the bins,
~+-pi at the belt); of the two wrist configurations the clearer and quicker one is taken.
Every path is sampled (every 5 ms of its timed motion, ~1 cm of travel) against the clearance
model of :mod:`agile_cell.kinematics.clearance` (bins, belt, rail, shipping boxes, held part); lateral
moves go through via poses above the bin or box when the direct move is not clear, and
blends are dropped where they would cut a corner into an obstacle.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from agile_cell.cell.pose_rules import MAX_PART_TILT_RAD
from agile_cell.kinematics import ur10
from agile_cell.kinematics.clearance import CellClearance, bin_frame, box_frame_at, dh_frames, dh_frames_batch
from agile_cell.kinematics.grasp import (PRE_GRASP_HEIGHT_M, PRESS_DEPTH_M, RELEASE_HEIGHT_M, GraspOffset,
                                         MotionError, PoseLike, as_matrix, grasp_face_pose, grasp_from_poses,
                                         max_grasp_shift_m, nominal_grasp, part_size, rotation_about_z,
                                         translation)
from agile_cell.kinematics.trajectory import JointPath, MotionLimits, PathPoint, Piece, build_path
from agile_cell.cell import layout

__all__ = [
    "ARM_STATIONS", "DiscardMotion", "DurationEstimates", "FACING_BELT", "FACING_BINS", "GraspOffset", "JointPath",
    "MotionError", "MotionLimits", "PICK_RAIL_SHIFTS_M", "PathPoint", "PickMotion", "PlaceMotion", "RELEASE_DWELL_S",
    "StationReach", "estimate_durations", "folded_pose", "grasp_from_poses", "grasp_shifts", "plan_move_rail",
    "plan_discard", "plan_pick", "plan_place", "reachable_places", "station_rail_position", "transport_pose",
]

# Rail stops: station <bin> puts base_link beside that bin and belt position <bin>, this far along
# the rail from their centre line: the UR10's wrist 1 sticks out to the +y side of the cup over a
# bin, and 10 cm toward -y turns it away from the bin's +y wall (parts near it become pickable).
STATION_OFFSET_M = -0.10
ARM_STATIONS: Dict[str, float] = {name: ur10.rail_position_for(layout.BIN_Y_M[name], STATION_OFFSET_M)
                                  for name in layout.BIN_NAMES}
FACING_BINS = "bins"
FACING_BELT = "belt"

# Transport pose: suction face this far from base_link's axis (toward the bins or the belt) and
# above it, suction axis down: the arm is folded and a held part hangs far above bins and boxes.
TRANSPORT_REACH_M = 0.55
TRANSPORT_HEIGHT_M = 0.1
# Cartesian speeds: a descend onto a part or a box floor, and a lift / retreat.
DESCEND_SPEED_MPS = 0.4
DESCEND_ACCELERATION_MPS2 = 3.0
LIFT_SPEED_MPS = 0.6
LIFT_ACCELERATION_MPS2 = 4.0
CARTESIAN_STEP_M = 0.03     # IK knots this far apart: joint-space interpolation between them strays < 0.2 mm
# Pick: back out this far along the part's axis before turning toward the transport pose (the
# first 2 cm without checking the part, which starts on the bin floor).
LIFT_HEIGHT_M = 0.10
LIFT_UNCHECKED_M = 0.02
# Place: pre-place this far above the release pose; retreat this far up before folding.
PLACE_APPROACH_HEIGHT_M = 0.04
RETREAT_HEIGHT_M = 0.08
# Via poses for lateral moves: this much higher than the pre-grasp / pre-place pose.
VIA_RISE_M = 0.08
# Release heights tried in turn (the part's bottom above its target) until the wrist clears the box.
RELEASE_HEIGHTS_M: Tuple[float, ...] = (RELEASE_HEIGHT_M, 0.01, 0.015, 0.02, 0.025, 0.03, 0.04)
RELEASE_DWELL_S = 0.05
# A cup face lower than this (world z) is down among the bins or boxes: paths from there start by
# backing out along the cup axis (so nothing just put down or lying in a bin is swept aside).
LOW_FACE_Z_M = 0.95
# Paths are checked every 5 ms of motion: at most ~1 cm of travel of the cup between checks.
CHECK_PERIOD_S = 0.005
_MAX_KNOT_JUMP_RAD = 0.35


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


def station_rail_position(station_name: str) -> float:
    """Rail position (m) of an arm station (``bin1``..``bin5``); MotionError if unknown."""
    try:
        return ARM_STATIONS[station_name]
    except KeyError:
        raise MotionError(f"unknown arm station '{station_name}' (known: {', '.join(ARM_STATIONS)})") from None


# ---- configurations -----------------------------------------------------------------------

def _checked_q7(q7: Sequence[float]) -> np.ndarray:
    q = np.asarray(q7, dtype=float)
    if q.shape != (7,) or not np.all(np.isfinite(q)):
        raise MotionError(f"need 7 finite joint values {ur10.JOINT_NAMES}, got {q7!r}")
    return q


def _closest_equivalent(angle: float, seed: float, lower: float, upper: float) -> Optional[float]:
    best: Optional[float] = None
    k_centre = round((seed - angle) / ur10.TWO_PI)
    for k in range(k_centre - 2, k_centre + 3):
        value = angle + ur10.TWO_PI * k
        if lower - 1e-9 <= value <= upper + 1e-9 and (best is None or abs(value - seed) < abs(best - seed)):
            best = min(max(value, lower), upper)
    return best


def _move_cost(q: np.ndarray, seed: np.ndarray) -> float:
    """Sum of squared joint move times from ``seed`` to ``q``: small for quick, small moves."""
    return float(np.sum(((q - seed) / ur10.VELOCITY_LIMITS[:len(q)]) ** 2))


def _elbow_up_and_facing(q7s: np.ndarray) -> np.ndarray:
    """Per configuration (K x 7): elbow above the shoulder-wrist line, and pan facing the wrist."""
    frames = dh_frames_batch(q7s)
    shoulder, elbow, wrist = frames[:, 1, :3, 3], frames[:, 2, :3, 3], frames[:, 3, :3, 3]
    reach = wrist - shoulder
    direction = reach / np.maximum(np.linalg.norm(reach, axis=1, keepdims=True), 1e-9)
    along = np.sum((elbow - shoulder) * direction, axis=1, keepdims=True)
    elbow_up = ((elbow - shoulder) - along * direction)[:, 2] > 0.0
    forward = np.stack([-np.cos(q7s[:, 1]), -np.sin(q7s[:, 1])], axis=1)
    facing = np.sum(forward * (frames[:, 4, :2, 3] - frames[:, 0, :2, 3]), axis=1) > 0.0
    return elbow_up & facing


def is_elbow_up(q7: Sequence[float]) -> bool:
    """True when the elbow lies above the line from the shoulder to wrist 1."""
    frames = dh_frames(q7)
    shoulder, elbow, wrist = frames[1][:3, 3], frames[2][:3, 3], frames[3][:3, 3]
    reach = wrist - shoulder
    direction = reach / max(np.linalg.norm(reach), 1e-9)
    offset = (elbow - shoulder) - float(np.dot(elbow - shoulder, direction)) * direction
    return bool(offset[2] > 0.0)


def is_facing(q7: Sequence[float]) -> bool:
    """True when shoulder pan points the arm toward its wrist (not reaching back over the shoulder)."""
    frames = dh_frames(q7)
    forward = np.array([-math.cos(q7[1]), -math.sin(q7[1])])
    wrist = frames[4][:2, 3] - frames[0][:2, 3]
    return bool(float(np.dot(forward, wrist)) > 0.0)


# The shoulder pan is planned within +-1.25 pi (the bins at ~0, the belt at ~+-pi), so it never
# drifts a turn away and always has room to swing either way; the other joints use their limits.
PAN_RANGE_RAD = 1.25 * math.pi
_PLAN_LOWER = np.concatenate(([-PAN_RANGE_RAD], ur10.ARM_LOWER_LIMITS[1:]))
_PLAN_UPPER = np.concatenate(([PAN_RANGE_RAD], ur10.ARM_UPPER_LIMITS[1:]))


def ik_candidates(face_pose_world: np.ndarray, rail_m: float, seed_q7: Sequence[float]) -> List[np.ndarray]:
    """Elbow-up, facing IK solutions (7 joints) for a suction face pose, quickest from the seed first."""
    seed = np.asarray(seed_q7, dtype=float)
    base = ur10.rail_base_pose_world(rail_m)
    tool0 = ur10.invert_transform(base) @ face_pose_world @ ur10.invert_transform(ur10.tool0_to_suction_face())
    found: List[np.ndarray] = []
    for solution in ur10.inverse(tool0, q6_singular=float(seed[6])):
        shifted = [_closest_equivalent(solution[i], seed[i + 1], _PLAN_LOWER[i], _PLAN_UPPER[i]) for i in range(6)]
        if all(value is not None for value in shifted):
            found.append(np.array([rail_m] + shifted, dtype=float))
    if not found:
        return []
    keep = _elbow_up_and_facing(np.array(found))
    return sorted((q for q, ok in zip(found, keep) if ok), key=lambda q: _move_cost(q, seed))


def _follow_line(face_poses: Sequence[np.ndarray], rail_m: float, q_start: np.ndarray) -> Optional[np.ndarray]:
    """IK knots (K x 7) along face poses, each the solution nearest the previous one."""
    knots = [q_start]
    for pose in face_poses[1:]:
        candidates = ik_candidates(pose, rail_m, knots[-1])
        if not candidates:
            return None
        best = min(candidates, key=lambda q: float(np.max(np.abs(q - knots[-1]))))
        if float(np.max(np.abs(best - knots[-1]))) > _MAX_KNOT_JUMP_RAD:
            return None
        knots.append(best)
    return np.array(knots)


def _face_line(face_from: np.ndarray, face_to: np.ndarray) -> List[np.ndarray]:
    """Face poses every ~CARTESIAN_STEP_M on the straight line between two poses of the same orientation."""
    distance = float(np.linalg.norm(face_to[:3, 3] - face_from[:3, 3]))
    count = max(int(math.ceil(distance / CARTESIAN_STEP_M)), 1)
    poses = []
    for k in range(count + 1):
        pose = face_to.copy()
        pose[:3, 3] = face_from[:3, 3] + (face_to[:3, 3] - face_from[:3, 3]) * k / count
        poses.append(pose)
    return poses


def _cartesian_piece(q_start: np.ndarray, face_from: np.ndarray, face_to: np.ndarray, speed_mps: float,
                     acceleration_mps2: float, label: str, check_part: bool = True) -> Optional[Piece]:
    """A Cartesian straight line of the face from ``q_start`` (at ``face_from``) to ``face_to``."""
    poses = _face_line(face_from, face_to)
    knots = _follow_line(poses, float(q_start[0]), q_start)
    if knots is None:
        return None
    stations = np.array([float(np.linalg.norm(p[:3, 3] - face_from[:3, 3])) for p in poses])
    return Piece(knots, stations, speed_mps, acceleration_mps2, check_part, label)


def _cartesian_piece_into(q_goal: np.ndarray, face_from: np.ndarray, face_goal: np.ndarray, speed_mps: float,
                          acceleration_mps2: float, label: str, check_part: bool = True) -> Optional[Piece]:
    """A Cartesian straight line from ``face_from`` ending exactly in ``q_goal`` (at ``face_goal``)."""
    backwards = _cartesian_piece(q_goal, face_goal, face_from, speed_mps, acceleration_mps2, label, check_part)
    if backwards is None:
        return None
    length = float(backwards.stations[-1])
    return Piece(backwards.knots[::-1].copy(), (length - backwards.stations[::-1]).copy(), speed_mps,
                 acceleration_mps2, check_part, label)


def _face_pose(q7: np.ndarray) -> np.ndarray:
    return ur10.suction_face_pose_world(q7)


def _shifted_along_axis(face_pose: np.ndarray, distance_m: float) -> np.ndarray:
    """The face pose moved ``distance_m`` back along its suction axis (away from what it points at)."""
    moved = face_pose.copy()
    moved[:3, 3] = face_pose[:3, 3] - distance_m * face_pose[:3, 2]
    return moved


def _raised(face_pose: np.ndarray, height_m: float) -> np.ndarray:
    moved = face_pose.copy()
    moved[:3, 3] += (0.0, 0.0, height_m)
    return moved


def transport_pose(rail_m: float, facing: str, near_q7: Sequence[float]) -> np.ndarray:
    """The folded transport pose (7 joints) at ``rail_m``, facing ``bins`` or ``belt``.

    Of its IK configurations, the one quickest from ``near_q7`` (wrist 3 is kept at
    ``near_q7``'s value: it only turns the cup about its axis).
    """
    near = _checked_q7(near_q7)
    if facing not in (FACING_BINS, FACING_BELT):
        raise MotionError(f"facing must be '{FACING_BINS}' or '{FACING_BELT}', got '{facing}'")
    sign = -1.0 if facing == FACING_BINS else 1.0
    base = ur10.rail_base_pose_world(rail_m)
    face = ur10.pose_matrix(base[:3, 3] + (sign * TRANSPORT_REACH_M, 0.0, TRANSPORT_HEIGHT_M),
                            ur10.top_pick_rotation(0.0))
    candidates = ik_candidates(face, rail_m, near)
    if not candidates:
        raise MotionError(f"no IK for the transport pose at rail {rail_m:.3f} m")
    best = min(candidates, key=lambda q: _move_cost(q[:6], near[:6]))
    best = best.copy()
    best[6] = near[6]
    return best


def _facing_of(q7: np.ndarray) -> str:
    return FACING_BINS if math.cos(q7[1]) > 0.0 else FACING_BELT


def _side_of(face_pose: np.ndarray) -> str:
    """The side (bins or belt) of the rail a face pose lies on."""
    return FACING_BINS if face_pose[0, 3] < layout.RAIL_X_M else FACING_BELT


# ---- checked, timed paths -----------------------------------------------------------------

class _Checker:
    """Times piece chains and checks them against a clearance model."""

    def __init__(self, clearance: CellClearance, limits: MotionLimits) -> None:
        self.clearance = clearance
        self.limits = limits

    def is_clear(self, q7: np.ndarray, grasp: Optional[GraspOffset], check_part: bool = True) -> bool:
        return self.clearance.clearance_m(q7, grasp, ignore_part=not check_part) >= 0.0

    def first_collision_s(self, path: JointPath, grasp: Optional[GraspOffset]) -> Optional[float]:
        """Time of the first sample of ``path`` that is not clear, or None."""
        times = np.array(path.sample_times_s(CHECK_PERIOD_S))
        q, _ = path.sample_many(times)
        check_part = np.ones(len(times), dtype=bool)
        for start_s, piece in zip(path.start_times_s, path.pieces):
            if not piece.check_part:
                check_part &= ~((times >= start_s - 1e-9) & (times <= start_s + piece.profile.duration_s + 1e-9))
        # every 4th sample first (a colliding path usually fails there), then the rest
        for indices in (np.arange(0, len(times), 4), np.arange(len(times))):
            clear = self.clearance.clearances(q[indices], grasp, check_part[indices]) >= 0.0
            if not np.all(clear):
                return float(times[int(indices[int(np.argmin(clear))])])
        return None

    def timed(self, start: np.ndarray, pieces: Sequence[Piece], grasp: Optional[GraspOffset],
              blend: float = 1.0) -> Optional[JointPath]:
        """The pieces timed with blends, unblending junctions that cut into obstacles; None if not clear."""
        if any(piece is None for piece in pieces):
            return None
        blends = [blend] * (len(pieces) - 1)
        for _ in range(len(pieces) + 1):
            path = build_path(start, pieces, blends, self.limits)
            collision_s = self.first_collision_s(path, grasp)
            if collision_s is None:
                return path
            junctions = path.blended_junctions_at(collision_s, CHECK_PERIOD_S)
            if not junctions or all(blends[j] == 0.0 for j in junctions):
                return None
            for j in junctions:
                blends[j] = 0.0
        return None


def _connect(checker: _Checker, q_now: np.ndarray, q_goal: np.ndarray, via_face: Optional[np.ndarray],
             grasp: Optional[GraspOffset]) -> Optional[JointPath]:
    """A clear path q_now -> q_goal, the first clear of (roughly quickest first): direct; swinging
    high over the rail; through ``via_face`` and down; both; the same after backing out first.

    ``via_face`` is a face pose straight above (along the suction axis) the goal's face pose;
    from it the goal is approached along a Cartesian line.
    """
    down = None
    if via_face is not None:
        down = _cartesian_piece_into(q_goal, via_face, _face_pose(q_goal), LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2,
                                     "via-down")
    tries: List[List[Piece]] = []
    backed = _back_out_piece(q_now)
    heads = [[backed]] if backed is not None else []
    if not _is_low(q_now) or backed is None:
        heads.insert(0, [])
    for head in heads:
        q_from = head[-1].end if head else q_now
        swing = _swing_via(q_from, q_goal)
        tries.append(head + [Piece.line(q_from, q_goal, "direct")])
        if swing is not None:
            tries.append(head + [Piece.line(q_from, swing, "swing"), Piece.line(swing, q_goal, "swing-to-goal")])
        if down is not None:
            tries.append(head + [Piece.line(q_from, down.start, "to-via"), down])
            swing_via = _swing_via(q_from, down.start)
            if swing_via is not None:
                tries.append(head + [Piece.line(q_from, swing_via, "swing"),
                                     Piece.line(swing_via, down.start, "swing-to-via"), down])
    for pieces in tries:
        path = checker.timed(q_now, pieces, grasp)
        if path is not None:
            return path
    return None


def _swing_via(q_from: np.ndarray, q_to: np.ndarray) -> Optional[np.ndarray]:
    """For a turn between the bins and the belt: the folded transport shape with the pan halfway.

    Passing it keeps the arm and a held part high over the rail; the two lines through it blend
    into one continuous turn of the shoulder pan.
    """
    if abs(q_to[1] - q_from[1]) < math.pi / 2.0:
        return None
    middle = 0.5 * (q_from + q_to)
    try:
        shape = transport_pose(float(middle[0]), _facing_of(q_from), q_from)
    except MotionError:
        return None
    middle[2:6] = shape[2:6]
    return middle


def _back_out_piece(q_now: np.ndarray, distance_m: float = VIA_RISE_M + PRE_GRASP_HEIGHT_M,
                    label: str = "back-out") -> Optional[Piece]:
    """A Cartesian move of the face back along its suction axis (up, for a cup pointing down).

    A held part is not checked along it: it moves straight back from where it lies (possibly
    on a floor), along its own axis.
    """
    face = _face_pose(q_now)
    if face[2, 2] > -0.5:        # the cup does not point down: no "up" to back out to
        return None
    target = _shifted_along_axis(face, distance_m)
    return _cartesian_piece(q_now, face, target, LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2, label, check_part=False)


def _is_low(q7: np.ndarray) -> bool:
    """True when the cup is down among bins or boxes (below LOW_FACE_Z_M): move out upward first."""
    return float(_face_pose(q7)[2, 3]) < LOW_FACE_Z_M


# ---- public planners ----------------------------------------------------------------------

def _clearance_for(box_poses_world: Optional[Sequence[PoseLike]]) -> CellClearance:
    return CellClearance.for_cell(list(box_poses_world) if box_poses_world is not None else [])


def plan_move_rail(q_now7: Sequence[float], rail_target_m: float, facing: Optional[str] = None,
                   grasp: Optional[GraspOffset] = None, box_poses_world: Optional[Sequence[PoseLike]] = None,
                   limits: MotionLimits = MotionLimits()) -> JointPath:
    """Fold into the transport pose and drive the rail to ``rail_target_m`` (m), concurrently.

    ``facing`` (``bins`` / ``belt``) is the side the folded arm faces at the end (default: the
    side it faces now); ``grasp`` a held part, kept clear too. Raises MotionError if the rail
    target is out of range or no clear path is found.
    """
    q_now = _checked_q7(q_now7)
    if not ur10.LOWER_LIMITS[0] <= rail_target_m <= ur10.UPPER_LIMITS[0]:
        raise MotionError(f"rail target {rail_target_m:.3f} m is outside [{ur10.LOWER_LIMITS[0]}, "
                          f"{ur10.UPPER_LIMITS[0]}] m")
    facing = facing or _facing_of(q_now)
    checker = _Checker(_clearance_for(box_poses_world), limits)
    goal = transport_pose(rail_target_m, facing, q_now)
    if not _is_low(q_now):
        path = checker.timed(q_now, [Piece.line(q_now, goal, "move")], grasp)
        if path is not None:
            return path
    fold = transport_pose(float(q_now[0]), facing, q_now)
    tries: List[List[Optional[Piece]]] = []
    if not _is_low(q_now):
        tries.append([Piece.line(q_now, fold, "fold"), Piece.line(fold, goal, "rail")])
    backed = _back_out_piece(q_now)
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
    against the cup; the cup turns about its axis so that wrist 3 does not move (unless it is beyond +-pi: then it turns back by up to pi/2).
    ``box_poses_world``: shipping boxes to keep clear of (default none). Raises MotionError for
    a flipped / steep part, an unknown type, or when no clear, reachable motion exists.
    """
    q_now = _checked_q7(q_now7)
    part = as_matrix(part_pose_world)
    part_size(part_type)
    if float(part[2, 2]) < math.cos(MAX_PART_TILT_RAD):
        tilt_deg = math.degrees(math.acos(max(-1.0, min(1.0, float(part[2, 2])))))
        raise MotionError(f"the {part_type}'s axis is tilted {tilt_deg:.0f} deg from vertical (flipped?); "
                          f"only parts lying right way up are picked")
    home_rail = float(q_now[0])
    checker = _Checker(_clearance_for(box_poses_world), limits)
    wrist_3 = _pick_wrist_3(float(q_now[6]))
    # in stages (the centred grasp without a rail shift, the other grasps, then each rail shift):
    # a stage's grasp configurations are checked in one batch, then only the clear ones are
    # planned in full; the usual pick is planned as quickly as with the centred grasp alone
    tried: List[np.ndarray] = []
    # off-centre grasps lean away from the walls of whatever the part lies in: a bin or a box
    containers = [as_matrix(box) for box in box_poses_world or ()]
    grasps = _pick_grasps(part, part_type, containers)
    stages = [(0.0, grasps[:1]), (0.0, grasps[1:])] if 0.0 in rail_shifts_m else []
    stages += [(float(shift), grasps) for shift in rail_shifts_m if float(shift) != 0.0]
    for rail_shift, stage in stages:
        rail = home_rail + rail_shift
        if not ur10.LOWER_LIMITS[0] <= rail <= ur10.UPPER_LIMITS[0]:
            continue
        options: List[Tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        for shift, tilt_rad, direction in stage:
            for candidate in ik_candidates(_grasp_pose(part, part_type, 0.0, shift, tilt_rad, direction, containers),
                                           rail, q_now):
                q_grasp = candidate.copy()
                q_grasp[6] = wrist_3
                # the cup turns so that wrist 3 stays where it is (its yaw is free)
                grasp_pose = _grasp_pose(part, part_type, float(wrist_3 - candidate[6]), shift, tilt_rad, direction,
                                         containers)
                options.append((q_grasp, grasp_pose,
                                _shifted_along_axis(grasp_pose, PRE_GRASP_HEIGHT_M + PRESS_DEPTH_M)))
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


def _pick_grasps(part: np.ndarray, part_type: str,
                 containers: Sequence[np.ndarray] = ()) -> List[Tuple[Tuple[float, float], float, int]]:
    """(shift on the top face, cup tilt, tilt direction: index into ``_inward_directions``) in the
    order a pick tries them."""
    shifts = grasp_shifts(part, part_type, containers)
    grasps: List[Tuple[Tuple[float, float], float, int]] = [(shift, 0.0, 0) for shift in shifts]
    directions = len(_inward_directions(part, containers))
    grasps += [(shift, tilt, k) for k in range(directions) for tilt in GRASP_TILTS_RAD for shift in shifts[:4]]
    return grasps


def _grasp_pose(part: np.ndarray, part_type: str, yaw: float, shift: Tuple[float, float],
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


def _pick_wrist_3(wrist_3_now: float) -> float:
    """Wrist 3 at a pick: where it is (the cup is round), or up to pi/2 back toward 0 once it has
    wandered beyond +-pi, so that places never run it into its +-2 pi limits."""
    if abs(wrist_3_now) <= math.pi:
        return wrist_3_now
    return wrist_3_now - math.copysign(min(abs(wrist_3_now) - math.pi, math.pi / 2.0), wrist_3_now)


def _pick_from(checker: _Checker, q_now: np.ndarray, q_grasp: np.ndarray, grasp_pose: np.ndarray,
               pre_pose: np.ndarray, part_type: str, held: GraspOffset,
               home_rail: Optional[float] = None) -> Optional[PickMotion]:
    if not checker.is_clear(q_grasp, None):
        return None
    descend_piece = _cartesian_piece_into(q_grasp, pre_pose, grasp_pose, DESCEND_SPEED_MPS,
                                          DESCEND_ACCELERATION_MPS2, "descend")
    if descend_piece is None:
        return None
    q_pre = descend_piece.start
    descend = checker.timed(q_pre, [descend_piece], None)
    if descend is None:
        return None
    approach = _connect(checker, q_now, q_pre, _shifted_along_axis(pre_pose, VIA_RISE_M), None)
    if approach is None:
        return None
    off_floor = _shifted_along_axis(grasp_pose, LIFT_UNCHECKED_M)
    lifted = _shifted_along_axis(grasp_pose, LIFT_HEIGHT_M)
    first = _cartesian_piece(q_grasp, grasp_pose, off_floor, LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2, "lift-off", False)
    if first is None:
        return None
    second = _cartesian_piece(first.end, off_floor, lifted, LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2, "lift-up")
    if second is None:
        return None
    home = transport_pose(float(q_grasp[0]) if home_rail is None else home_rail, _side_of(grasp_pose), second.end)
    lift = _connect_from_pieces(checker, q_grasp, [first, second], home, held)
    if lift is None:
        return None
    return PickMotion(part_type, approach, descend, lift, grasp_pose, held)


def _connect_from_pieces(checker: _Checker, start: np.ndarray, head: Sequence[Piece], q_goal: np.ndarray,
                         grasp: Optional[GraspOffset]) -> Optional[JointPath]:
    """``head`` pieces, then to ``q_goal`` directly or after backing out further (a via above)."""
    last = head[-1].end
    tries: List[List[Piece]] = [list(head) + [Piece.line(last, q_goal, "to-goal")]]
    further = _back_out_piece(last, VIA_RISE_M, "rise")
    if further is not None:
        tries.append(list(head) + [further, Piece.line(further.end, q_goal, "rise-to-goal")])
    for pieces in tries:
        path = checker.timed(start, pieces, grasp)
        if path is not None:
            return path
    return None


def plan_place(q_now7: Sequence[float], target_part_pose_world: PoseLike, grasp: GraspOffset,
               box_poses_world: Optional[Sequence[PoseLike]] = None,
               limits: MotionLimits = MotionLimits(),
               rail_shifts_m: Sequence[float] = (0.0,), budget_s: Optional[float] = None) -> PlaceMotion:
    """Plan putting the held part (``grasp``) down with its bottom-centre frame at ``target_part_pose_world``.

    The target is e.g. box frame pose x order product pose (z on the box floor). The rail stays
    unless the place needs one of ``rail_shifts_m`` (a part held off-centre or tilted, see
    :func:`plan_pick`), or, when those allow the rail to move, one of ``PLACE_EXTRA_RAIL_SHIFTS_M``;
    the retreat then brings it back, so the arm ends where it started. A release that needs the
    other wrist configuration is approached through the folded pose (:func:`_connect_folded`).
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
    q_now = _checked_q7(q_now7)
    target = as_matrix(target_part_pose_world)
    if box_poses_world is None:
        nearest = min(layout.BELT_POSITIONS, key=lambda name: abs(layout.BELT_POSITION_Y_M[name] - target[1, 3]))
        boxes: List[PoseLike] = [box_frame_at(nearest)]
    else:
        boxes = list(box_poses_world)
    checker = _Checker(_clearance_for(boxes), limits)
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


_DIRECT, _FOLDED = "direct", "folded"     # approaches: _connect, _connect_folded


def _place_search(rail_shifts_m: Sequence[float]) -> List[Tuple[float, float, Tuple[str, ...]]]:
    """(rail shift, release height, approaches) in the order a place tries them: the caller's shifts
    at the usual heights with the direct approaches (exactly as before, so the usual place is planned
    as before and as quickly), the same through the folded pose, then the extra shifts, then every
    shift at the extra heights."""
    shifts = [float(shift) for shift in rail_shifts_m]
    extra = [shift for shift in PLACE_EXTRA_RAIL_SHIFTS_M if shift not in shifts] if any(shifts) else []
    order = [(shift, height, (_DIRECT,)) for shift in shifts for height in RELEASE_HEIGHTS_M]
    order += [(shift, height, (_FOLDED,)) for shift in shifts for height in RELEASE_HEIGHTS_M]
    order += [(shift, height, (_DIRECT, _FOLDED)) for shift in extra for height in RELEASE_HEIGHTS_M]
    return order + [(shift, height, (_DIRECT, _FOLDED)) for shift in shifts + extra
                    for height in PLACE_EXTRA_RELEASE_HEIGHTS_M]


def _place_from(checker: _Checker, q_now: np.ndarray, q_release: np.ndarray, release_pose: np.ndarray,
                release_height: float, grasp: GraspOffset, home_rail: Optional[float] = None,
                approaches: Sequence[str] = (_DIRECT,)) -> Optional[PlaceMotion]:
    pre_pose = _raised(release_pose, PLACE_APPROACH_HEIGHT_M)
    descend_piece = _cartesian_piece_into(q_release, pre_pose, release_pose, DESCEND_SPEED_MPS,
                                          DESCEND_ACCELERATION_MPS2, "descend")
    if descend_piece is None:
        return None
    q_pre = descend_piece.start
    descend = checker.timed(q_pre, [descend_piece], grasp)
    if descend is None:
        return None
    approach = None
    if _DIRECT in approaches:
        approach = _connect(checker, q_now, q_pre, _raised(pre_pose, VIA_RISE_M), grasp)
    if approach is None and _FOLDED in approaches:
        approach = _connect_folded(checker, q_now, q_pre, pre_pose, grasp)
    if approach is None:
        return None
    retreat_top = _raised(release_pose, RETREAT_HEIGHT_M)
    rise = _cartesian_piece(q_release, release_pose, retreat_top, LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2, "retreat-up")
    if rise is None:
        return None
    home = transport_pose(float(q_release[0]) if home_rail is None else home_rail, _side_of(release_pose), rise.end)
    retreat = _connect_from_pieces(checker, q_release, [rise], home, None)
    if retreat is None:
        return None
    return PlaceMotion(approach, descend, retreat, release_height, release_pose)



# ---- discarding a held part ---------------------------------------------------------------

#: Release heights (the part's bottom above the floor) tried in turn at a discard point.
DISCARD_RELEASE_HEIGHTS_M: Tuple[float, ...] = (layout.DISCARD_RELEASE_Z_M, layout.DISCARD_RELEASE_Z_M + 0.1,
                                                 layout.DISCARD_RELEASE_Z_M + 0.2)
#: Turns of the held part about the vertical tried at a discard point (its yaw there does not matter;
#: a part held off-centre or tilted may be clear only at another wrist angle).
DISCARD_YAW_TURNS_RAD: Tuple[float, ...] = (0.0, math.pi / 2, -math.pi / 2, math.pi)
#: Shifts along x of the discard point tried in turn when nothing is clear at it: still between the
#: rail's body and the bins, for the widest part (a pulley, 0.1125 m radius, was clear at bin3's and
#: bin5's stations only 5 cm toward either, and a stuck pulley ended the run).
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


def _discard_approach(checker: _Checker, q_now: np.ndarray, q_release: np.ndarray, release_face: np.ndarray,
                      grasp: GraspOffset) -> Optional[JointPath]:
    """To ``q_release``: over the discard point (directly, or folding facing the bins first; backing
    out first from down in a box), then straight down; else whatever :func:`_connect` finds."""
    above_face = _raised(release_face, DISCARD_DROP_FROM_M)
    down = _cartesian_piece_into(q_release, above_face, release_face, LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2,
                                 "discard-down")
    if down is not None:
        head: List[Piece] = []
        backed = _back_out_piece(q_now) if _is_low(q_now) else None
        if backed is not None:
            head.append(backed)
        q_from = head[-1].end if head else q_now
        fold = transport_pose(float(q_now[0]), FACING_BINS, q_from)
        for pieces in ([Piece.line(q_from, down.start, "over-discard"), down],
                       [Piece.line(q_from, fold, "fold-to-bins"), Piece.line(fold, down.start, "over-discard"), down]):
            path = checker.timed(q_now, head + pieces, grasp)
            if path is not None:
                return path
    return _connect(checker, q_now, q_release, _raised(release_face, VIA_RISE_M), grasp)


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
    q_now = _checked_q7(q_now7)
    if station_name not in layout.BIN_NAMES:
        raise MotionError(f"unknown arm station '{station_name}' (known: {', '.join(ARM_STATIONS)})")
    checker = _Checker(_clearance_for(box_poses_world), limits)
    rail = float(q_now[0])
    held_now = _face_pose(q_now) @ grasp.face_to_part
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
                rise = _cartesian_piece(q_release, release_face, _raised(release_face, DISCARD_DROP_FROM_M),
                                        LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2, "discard-rise")
                retreat = None if rise is None else _connect_from_pieces(checker, q_release, [rise], home, None)
            if retreat is not None:
                return DiscardMotion(approach, retreat, part_pose)
    raise MotionError(f"no clear discard of the {grasp.part_type} at the discard point of station_{station_name} "
                      f"({x:.2f}, {y:.2f}) from rail {rail:.3f} m")

def _connect_folded(checker: _Checker, q_now: np.ndarray, q_pre: np.ndarray, pre_pose: np.ndarray,
                    grasp: GraspOffset) -> Optional[JointPath]:
    """An approach for a part held off-centre or tilted, whose release needs the other wrist
    configuration: turn (rail, wrist and all) into the folded transport pose over the target's side
    with the release's wrist configuration and cup yaw, high above everything, then go down to the
    pre-place pose directly or through a via above it (the direct turn would swing the part low)."""
    try:
        fold = transport_pose(float(q_pre[0]), _side_of(pre_pose), q_pre)
    except MotionError:
        return None
    fold[6] = q_pre[6]
    tries: List[List[Piece]] = [[Piece.line(q_now, fold, "fold"), Piece.line(fold, q_pre, "fold-to-goal")]]
    down = _cartesian_piece_into(q_pre, _raised(pre_pose, VIA_RISE_M), _face_pose(q_pre), LIFT_SPEED_MPS,
                                 LIFT_ACCELERATION_MPS2, "via-down")
    if down is not None:
        tries.append([Piece.line(q_now, fold, "fold"), Piece.line(fold, down.start, "fold-to-via"), down])
    for pieces in tries:
        path = checker.timed(q_now, pieces, grasp)
        if path is not None:
            return path
    return None


# ---- what each station reaches, and how long things take -----------------------------------

# Sample poses for the reachability of a bin (part frame in the bin frame, a disk lying flat)
# and of a box (order pose in the box frame). Bin: a cross along the floor's centre lines, where
# the trials' grids lie (a disk in a corner near the rail-side +y wall can be out of reach).
# Box: a 3 x 3 grid spanning the order poses the trials use.
PICK_SAMPLES_XY_IN_BIN: Tuple[Tuple[float, float], ...] = (
    (0.0, -0.18), (0.0, -0.09), (0.0, 0.0), (0.0, 0.09), (0.0, 0.18), (-0.1, 0.0), (0.1, 0.0))
PLACE_SAMPLES_XY_IN_BOX: Tuple[Tuple[float, float], ...] = tuple(
    (x, y) for x in (-0.12, 0.0, 0.12) for y in (-0.22, 0.0, 0.22))
REACH_SAMPLE_PART = "disk_part"
#: Where (box frame, m) the take-out estimate's part lies: beside a slot, 9 cm toward the belt's far side.
TAKE_SAMPLE_XY_IN_BOX: Tuple[float, float] = (0.09, 0.0)
_REACH_RANGE_Y_M = 1.5      # bins / belt positions farther than this along the rail are out of reach


@dataclass(frozen=True)
class StationReach:
    """What the arm reaches from one station without moving the rail.

    ``bins`` / ``belt_positions``: every sample pose of the bin / of a box centred at the belt
    position has a clear IK for a top-down pick / place. ``*_coverage``: the fraction of
    sample poses that do (1.0 for the listed ones).
    """

    station: str
    bins: Tuple[str, ...]
    belt_positions: Tuple[str, ...]
    bin_coverage: Dict[str, float]
    belt_coverage: Dict[str, float]


def _reach_seed(rail_m: float) -> np.ndarray:
    seed = np.array([rail_m, 0.0, -1.2, 1.9, -2.3, -math.pi / 2, 0.0])
    return transport_pose(rail_m, FACING_BINS, seed)


def folded_pose(rail_m: float, facing: str = FACING_BELT) -> np.ndarray:
    """The arm folded in the transport pose at ``rail_m`` facing ``facing`` (as after a place)."""
    seed = _reach_seed(rail_m)
    return seed if facing == FACING_BINS else transport_pose(rail_m, facing, seed)


def _pick_sample_reachable(checker: _Checker, part_pose: np.ndarray, rail_m: float, seed: np.ndarray) -> bool:
    for yaw_q in ik_candidates(grasp_face_pose(part_pose, REACH_SAMPLE_PART, -PRESS_DEPTH_M), rail_m, seed):
        if not checker.is_clear(yaw_q, None):
            continue
        pre = grasp_face_pose(part_pose, REACH_SAMPLE_PART, PRE_GRASP_HEIGHT_M)
        if any(checker.is_clear(q, None) for q in ik_candidates(pre, rail_m, yaw_q)):
            return True
    return False


def _place_sample_reachable(checker: _Checker, target: np.ndarray, rail_m: float, seed: np.ndarray) -> bool:
    held = nominal_grasp(REACH_SAMPLE_PART, press_depth_m=PRESS_DEPTH_M)
    for release_height in RELEASE_HEIGHTS_M:
        release_pose = held.face_pose_for(translation((0.0, 0.0, release_height)) @ target)
        if any(checker.is_clear(q, held) for q in ik_candidates(release_pose, rail_m, seed)):
            return True
    return False


_REACH_CACHE: Dict[str, StationReach] = {}


def reachable_places(station_name: str) -> StationReach:
    """Bins and belt positions reachable from a station (computed once per station, then cached).

    A bin counts when every pick sample in it (``PICK_SAMPLES_XY_IN_BIN``, a disk) has a
    collision-free elbow-up IK at the grasp and pre-grasp pose; a belt position when every
    place sample of a box centred there (``PLACE_SAMPLES_XY_IN_BOX``) has one at a release
    height of at most 4 cm. The knowledge base's can_pick / can_place facts come from this.
    """
    if station_name in _REACH_CACHE:
        return _REACH_CACHE[station_name]
    rail = station_rail_position(station_name)
    base_y = layout.RAIL_Y_CENTER_M + rail
    seed = _reach_seed(rail)
    bins_checker = _Checker(CellClearance.for_cell(), MotionLimits())
    bin_coverage: Dict[str, float] = {}
    for bin_name in layout.BIN_NAMES:
        if abs(layout.BIN_Y_M[bin_name] - base_y) > _REACH_RANGE_Y_M:
            bin_coverage[bin_name] = 0.0
            continue
        frame = bin_frame(bin_name)
        hits = [_pick_sample_reachable(bins_checker, frame @ translation((x, y, 0.0)), rail, seed)
                for x, y in PICK_SAMPLES_XY_IN_BIN]
        bin_coverage[bin_name] = sum(hits) / len(hits)
    belt_coverage: Dict[str, float] = {}
    belt_seed = transport_pose(rail, FACING_BELT, seed)
    for position in layout.BELT_POSITIONS:
        if abs(layout.BELT_POSITION_Y_M[position] - base_y) > _REACH_RANGE_Y_M:
            belt_coverage[position] = 0.0
            continue
        box = box_frame_at(position)
        checker = _Checker(CellClearance.for_cell([box]), MotionLimits())
        hits = [_place_sample_reachable(checker, box @ translation((x, y, 0.0)), rail, belt_seed)
                for x, y in PLACE_SAMPLES_XY_IN_BOX]
        belt_coverage[position] = sum(hits) / len(hits)
    reach = StationReach(station_name,
                         tuple(name for name in layout.BIN_NAMES if bin_coverage[name] >= 1.0),
                         tuple(name for name in layout.BELT_POSITIONS if belt_coverage[name] >= 1.0),
                         bin_coverage, belt_coverage)
    _REACH_CACHE[station_name] = reach
    return reach


@dataclass(frozen=True)
class DurationEstimates:
    """Expected sim durations (s) of the domain's actions, from planned motions.

    ``move_s[(from, to)]``: rail move between stations (arm folded); ``pick_s[(station, bin)]``:
    approach + descend + lift of a disk at the bin centre, starting folded toward the belt;
    ``place_s[(station, belt_position)]``: approach + descend + release dwell + retreat of a disk
    at the centre of a box there, starting folded toward the bins. Only reachable pairs appear.
    ``take_s[(station, belt_position)]`` (every place pair): taking a disk out of a box there
    (TAKE_SAMPLE_XY_IN_BOX, off the centre where a stray lies beside the slots), starting folded
    toward the bins, ending folded toward the belt; ``discard_s[station]``: from there to the
    station's discard point, release dwell, fold back toward the bins.
    """

    move_s: Dict[Tuple[str, str], float]
    pick_s: Dict[Tuple[str, str], float]
    place_s: Dict[Tuple[str, str], float]
    take_s: Dict[Tuple[str, str], float] = field(default_factory=dict)
    discard_s: Dict[str, float] = field(default_factory=dict)


_DURATION_CACHE: Dict[str, DurationEstimates] = {}


def estimate_durations(part_type: str = REACH_SAMPLE_PART) -> DurationEstimates:
    """Model durations of move / pick / place / take-out / discard for every station (cached).

    They depend only on the geometry relative to the station (the rail travel of a move, the
    bin's or box position's offset along the rail for a pick or place), so each distinct
    offset is planned once.
    """
    if part_type in _DURATION_CACHE:
        return _DURATION_CACHE[part_type]
    part_size(part_type)
    move_by_travel: Dict[float, float] = {}
    pick_by_offset: Dict[float, float] = {}
    place_by_offset: Dict[float, float] = {}
    move_s: Dict[Tuple[str, str], float] = {}
    pick_s: Dict[Tuple[str, str], float] = {}
    place_s: Dict[Tuple[str, str], float] = {}
    take_by_offset: Dict[float, PickMotion] = {}
    take_s: Dict[Tuple[str, str], float] = {}
    discard_s: Dict[str, float] = {}
    for station, rail in ARM_STATIONS.items():
        base_y = layout.RAIL_Y_CENTER_M + rail
        folded_bins = _reach_seed(rail)
        folded_belt = transport_pose(rail, FACING_BELT, folded_bins)
        for other, other_rail in ARM_STATIONS.items():
            if other == station:
                continue
            travel = round(abs(other_rail - rail), 3)
            if travel not in move_by_travel:
                move_by_travel[travel] = plan_move_rail(folded_bins, other_rail).duration_s
            move_s[(station, other)] = move_by_travel[travel]
        reach = reachable_places(station)
        for bin_name in reach.bins:
            offset = round(layout.BIN_Y_M[bin_name] - base_y, 3)
            if offset not in pick_by_offset:
                part = bin_frame(bin_name)
                pick_by_offset[offset] = plan_pick(folded_belt, part, part_type).duration_s
            pick_s[(station, bin_name)] = pick_by_offset[offset]
        for position in reach.belt_positions:
            offset = round(layout.BELT_POSITION_Y_M[position] - base_y, 3)
            if offset not in place_by_offset:
                box = box_frame_at(position)
                held = nominal_grasp(part_type, press_depth_m=PRESS_DEPTH_M)
                place_by_offset[offset] = plan_place(folded_bins, box, held, [box]).duration_s
            place_s[(station, position)] = place_by_offset[offset]
            if offset not in take_by_offset:
                box = box_frame_at(position)
                stray = box @ translation((*TAKE_SAMPLE_XY_IN_BOX, 0.0))
                take_by_offset[offset] = plan_pick(folded_bins, stray, part_type, box_poses_world=[box],
                                                   rail_shifts_m=PICK_RAIL_SHIFTS_M)
            take_s[(station, position)] = take_by_offset[offset].duration_s
        # a discard follows a take-out from the box beside the station (the same geometry at every station)
        taken = take_by_offset.get(round(layout.BELT_POSITION_Y_M[station] - base_y, 3))
        start, held = ((taken.lift.end.copy(), taken.nominal_grasp) if taken is not None
                       else (folded_belt.copy(), nominal_grasp(part_type, press_depth_m=PRESS_DEPTH_M)))
        start[0] = rail             # the take-out may have been planned at another station
        discard_s[station] = plan_discard(start, held, station, [box_frame_at(station)]).duration_s
    estimates = DurationEstimates(move_s, pick_s, place_s, take_s, discard_s)
    _DURATION_CACHE[part_type] = estimates
    return estimates
