"""Where the cell's UR10 stands and how it is shaped, in plain numpy: the rail stations, the
elbow-up IK solutions facing their target, and the folded transport pose facing the bins or the
belt.

The motion planners (:mod:`agile_cell.kinematics.motion`, :mod:`~agile_cell.kinematics.discard`)
and the reachability model (:mod:`~agile_cell.kinematics.reach`) share these: every path starts,
passes through or ends in one of these configurations.
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence

import numpy as np

from agile_cell.cell import layout
from agile_cell.kinematics import ur10
from agile_cell.kinematics.clearance import dh_frames, dh_frames_batch
from agile_cell.kinematics.grasp import MotionError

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


def station_rail_position(station_name: str) -> float:
    """Rail position (m) of an arm station (``bin1``..``bin5``); MotionError if unknown."""
    try:
        return ARM_STATIONS[station_name]
    except KeyError:
        raise MotionError(f"unknown arm station '{station_name}' (known: {', '.join(ARM_STATIONS)})") from None


def checked_q7(q7: Sequence[float]) -> np.ndarray:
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



def transport_pose(rail_m: float, facing: str, near_q7: Sequence[float]) -> np.ndarray:
    """The folded transport pose (7 joints) at ``rail_m``, facing ``bins`` or ``belt``.

    Of its IK configurations, the one quickest from ``near_q7`` (wrist 3 is kept at
    ``near_q7``'s value: it only turns the cup about its axis).
    """
    near = checked_q7(near_q7)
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


def facing_of(q7: np.ndarray) -> str:
    return FACING_BINS if math.cos(q7[1]) > 0.0 else FACING_BELT


def side_of(face_pose: np.ndarray) -> str:
    """The side (bins or belt) of the rail a face pose lies on."""
    return FACING_BINS if face_pose[0, 3] < layout.RAIL_X_M else FACING_BELT


def folded_pose(rail_m: float, facing: str = FACING_BELT) -> np.ndarray:
    """The arm folded in the transport pose at ``rail_m`` facing ``facing`` (as after a place)."""
    seed = transport_pose(rail_m, FACING_BINS, np.array([rail_m, 0.0, -1.2, 1.9, -2.3, -math.pi / 2, 0.0]))
    return seed if facing == FACING_BINS else transport_pose(rail_m, facing, seed)
