"""Collision-checked, timed joint paths of the UR10 and the moves the planners build them from.

A path is a chain of :class:`~agile_cell.kinematics.trajectory.Piece` lines (joint-space, or a
Cartesian straight line of the suction face followed by IK knots), timed with blends by
:func:`~agile_cell.kinematics.trajectory.build_path` and sampled every ``CHECK_PERIOD_S`` against
the clearance model of :mod:`agile_cell.kinematics.clearance` (bins, belt, rail, shipping boxes,
held part). :class:`PathChecker` drops the blends that cut a corner into an obstacle;
:func:`connect` finds a clear way between two configurations (direct, swinging high over the
rail, or through a via pose above the goal, after backing out of a bin or box first).
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence

import numpy as np

from agile_cell.kinematics import ur10
from agile_cell.kinematics.arm_poses import facing_of, ik_candidates, side_of, transport_pose
from agile_cell.kinematics.clearance import CellClearance
from agile_cell.kinematics.grasp import PRE_GRASP_HEIGHT_M, GraspOffset, MotionError, PoseLike
from agile_cell.kinematics.trajectory import JointPath, MotionLimits, Piece, build_path

# Cartesian speed and acceleration of a lift, a retreat and a move down from a via pose.
LIFT_SPEED_MPS = 0.6
LIFT_ACCELERATION_MPS2 = 4.0
CARTESIAN_STEP_M = 0.03     # IK knots this far apart: joint-space interpolation between them strays < 0.2 mm
# Via poses for lateral moves: this much higher than the pre-grasp / pre-place pose.
VIA_RISE_M = 0.08
# A cup face lower than this (world z) is down among the bins or boxes: paths from there start by
# backing out along the cup axis (so nothing just put down or lying in a bin is swept aside).
LOW_FACE_Z_M = 0.95
# Paths are checked every 5 ms of motion: at most ~1 cm of travel of the cup between checks.
CHECK_PERIOD_S = 0.005
# Consecutive IK knots of a Cartesian line this far apart (any joint) mean the IK switched branch or
# passed near a singularity between them (joint interpolation would leave the line): it is refused.
_MAX_KNOT_JUMP_RAD = 0.35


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


def cartesian_piece(q_start: np.ndarray, face_from: np.ndarray, face_to: np.ndarray, speed_mps: float,
                     acceleration_mps2: float, label: str, check_part: bool = True) -> Optional[Piece]:
    """A Cartesian straight line of the face from ``q_start`` (at ``face_from``) to ``face_to``."""
    poses = _face_line(face_from, face_to)
    knots = _follow_line(poses, float(q_start[0]), q_start)
    if knots is None:
        return None
    stations = np.array([float(np.linalg.norm(p[:3, 3] - face_from[:3, 3])) for p in poses])
    return Piece(knots, stations, speed_mps, acceleration_mps2, check_part, label)


def cartesian_piece_into(q_goal: np.ndarray, face_from: np.ndarray, face_goal: np.ndarray, speed_mps: float,
                          acceleration_mps2: float, label: str, check_part: bool = True) -> Optional[Piece]:
    """A Cartesian straight line from ``face_from`` ending exactly in ``q_goal`` (at ``face_goal``)."""
    backwards = cartesian_piece(q_goal, face_goal, face_from, speed_mps, acceleration_mps2, label, check_part)
    if backwards is None:
        return None
    length = float(backwards.stations[-1])
    return Piece(backwards.knots[::-1].copy(), (length - backwards.stations[::-1]).copy(), speed_mps,
                 acceleration_mps2, check_part, label)


def face_pose(q7: np.ndarray) -> np.ndarray:
    return ur10.suction_face_pose_world(q7)


def shifted_along_axis(face_pose: np.ndarray, distance_m: float) -> np.ndarray:
    """The face pose moved ``distance_m`` back along its suction axis (away from what it points at)."""
    moved = face_pose.copy()
    moved[:3, 3] = face_pose[:3, 3] - distance_m * face_pose[:3, 2]
    return moved


def raised(face_pose: np.ndarray, height_m: float) -> np.ndarray:
    moved = face_pose.copy()
    moved[:3, 3] += (0.0, 0.0, height_m)
    return moved



# ---- checked, timed paths -----------------------------------------------------------------

class PathChecker:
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


def connect(checker: PathChecker, q_now: np.ndarray, q_goal: np.ndarray, via_face: Optional[np.ndarray],
             grasp: Optional[GraspOffset]) -> Optional[JointPath]:
    """A clear path q_now -> q_goal, the first clear of (roughly quickest first): direct; swinging
    high over the rail; through ``via_face`` and down; both; the same after backing out first.

    ``via_face`` is a face pose straight above (along the suction axis) the goal's face pose;
    from it the goal is approached along a Cartesian line.
    """
    down = None
    if via_face is not None:
        down = cartesian_piece_into(q_goal, via_face, face_pose(q_goal), LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2,
                                     "via-down")
    tries: List[List[Piece]] = []
    backed = back_out_piece(q_now)
    heads = [[backed]] if backed is not None else []
    if not is_low(q_now) or backed is None:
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
        shape = transport_pose(float(middle[0]), facing_of(q_from), q_from)
    except MotionError:
        return None
    middle[2:6] = shape[2:6]
    return middle


def back_out_piece(q_now: np.ndarray, distance_m: float = VIA_RISE_M + PRE_GRASP_HEIGHT_M,
                    label: str = "back-out") -> Optional[Piece]:
    """A Cartesian move of the face back along its suction axis (up, for a cup pointing down).

    A held part is not checked along it: it moves straight back from where it lies (possibly
    on a floor), along its own axis.
    """
    face = face_pose(q_now)
    if face[2, 2] > -0.5:        # the cup does not point down: no "up" to back out to
        return None
    target = shifted_along_axis(face, distance_m)
    return cartesian_piece(q_now, face, target, LIFT_SPEED_MPS, LIFT_ACCELERATION_MPS2, label, check_part=False)


def is_low(q7: np.ndarray) -> bool:
    """True when the cup is down among bins or boxes (below LOW_FACE_Z_M): move out upward first."""
    return float(face_pose(q7)[2, 3]) < LOW_FACE_Z_M



def clearance_for(box_poses_world: Optional[Sequence[PoseLike]]) -> CellClearance:
    return CellClearance.for_cell(list(box_poses_world) if box_poses_world is not None else [])



def connect_from_pieces(checker: PathChecker, start: np.ndarray, head: Sequence[Piece], q_goal: np.ndarray,
                         grasp: Optional[GraspOffset]) -> Optional[JointPath]:
    """``head`` pieces, then to ``q_goal`` directly or after backing out further (a via above)."""
    last = head[-1].end
    tries: List[List[Piece]] = [list(head) + [Piece.line(last, q_goal, "to-goal")]]
    further = back_out_piece(last, VIA_RISE_M, "rise")
    if further is not None:
        tries.append(list(head) + [further, Piece.line(further.end, q_goal, "rise-to-goal")])
    for pieces in tries:
        path = checker.timed(start, pieces, grasp)
        if path is not None:
            return path
    return None


def connect_folded(checker: PathChecker, q_now: np.ndarray, q_pre: np.ndarray, pre_pose: np.ndarray,
                    grasp: GraspOffset) -> Optional[JointPath]:
    """An approach for a part held off-centre or tilted, whose release needs the other wrist
    configuration: turn (rail, wrist and all) into the folded transport pose over the target's side
    with the release's wrist configuration and cup yaw, high above everything, then go down to the
    pre-place pose directly or through a via above it (the direct turn would swing the part low)."""
    try:
        fold = transport_pose(float(q_pre[0]), side_of(pre_pose), q_pre)
    except MotionError:
        return None
    fold[6] = q_pre[6]
    tries: List[List[Piece]] = [[Piece.line(q_now, fold, "fold"), Piece.line(fold, q_pre, "fold-to-goal")]]
    down = cartesian_piece_into(q_pre, raised(pre_pose, VIA_RISE_M), face_pose(q_pre), LIFT_SPEED_MPS,
                                 LIFT_ACCELERATION_MPS2, "via-down")
    if down is not None:
        tries.append([Piece.line(q_now, fold, "fold"), Piece.line(fold, down.start, "fold-to-via"), down])
    for pieces in tries:
        path = checker.timed(q_now, pieces, grasp)
        if path is not None:
            return path
    return None
