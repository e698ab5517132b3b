"""What the arm reaches from each rail station without moving the rail (plain numpy).

:func:`reachable_places` samples pick poses in every bin and place poses in a box at every belt
position, and keeps the bins and positions where all samples have a clear IK. The knowledge
base's ``can_pick`` / ``can_place`` facts come from it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np

from agile_cell.cell import layout
from agile_cell.kinematics.arm_poses import (FACING_BELT, FACING_BINS, folded_pose, ik_candidates, station_rail_position,
                                             transport_pose)
from agile_cell.kinematics.checked_paths import PathChecker
from agile_cell.kinematics.clearance import CellClearance, bin_frame, box_frame_at
from agile_cell.kinematics.grasp import PRE_GRASP_HEIGHT_M, PRESS_DEPTH_M, grasp_face_pose, nominal_grasp, translation
from agile_cell.kinematics.motion import RELEASE_HEIGHTS_M
from agile_cell.kinematics.trajectory import MotionLimits

# Sample poses for the reachability of a bin (part frame in the bin frame, a disk lying flat)
# and of a box (order pose in the box frame). Bin: a cross along the floor's centre lines, where
# the trials' grids lie (a disk in a corner near the rail-side +y wall can be out of reach).
# Box: a 3 x 3 grid spanning the order poses the trials use.
PICK_SAMPLES_XY_IN_BIN: Tuple[Tuple[float, float], ...] = (
    (0.0, -0.18), (0.0, -0.09), (0.0, 0.0), (0.0, 0.09), (0.0, 0.18), (-0.1, 0.0), (0.1, 0.0))
PLACE_SAMPLES_XY_IN_BOX: Tuple[Tuple[float, float], ...] = tuple(
    (x, y) for x in (-0.12, 0.0, 0.12) for y in (-0.22, 0.0, 0.22))
REACH_SAMPLE_PART = "disk_part"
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


def _pick_sample_reachable(checker: PathChecker, part_pose: np.ndarray, rail_m: float, seed: np.ndarray) -> bool:
    for yaw_q in ik_candidates(grasp_face_pose(part_pose, REACH_SAMPLE_PART, -PRESS_DEPTH_M), rail_m, seed):
        if not checker.is_clear(yaw_q, None):
            continue
        pre = grasp_face_pose(part_pose, REACH_SAMPLE_PART, PRE_GRASP_HEIGHT_M)
        if any(checker.is_clear(q, None) for q in ik_candidates(pre, rail_m, yaw_q)):
            return True
    return False


def _place_sample_reachable(checker: PathChecker, target: np.ndarray, rail_m: float, seed: np.ndarray) -> bool:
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
    seed = folded_pose(rail, FACING_BINS)
    bins_checker = PathChecker(CellClearance.for_cell(), MotionLimits())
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
        checker = PathChecker(CellClearance.for_cell([box]), MotionLimits())
        hits = [_place_sample_reachable(checker, box @ translation((x, y, 0.0)), rail, belt_seed)
                for x, y in PLACE_SAMPLES_XY_IN_BOX]
        belt_coverage[position] = sum(hits) / len(hits)
    reach = StationReach(station_name,
                         tuple(name for name in layout.BIN_NAMES if bin_coverage[name] >= 1.0),
                         tuple(name for name in layout.BELT_POSITIONS if belt_coverage[name] >= 1.0),
                         bin_coverage, belt_coverage)
    _REACH_CACHE[station_name] = reach
    return reach
