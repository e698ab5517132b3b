"""How much of a bin the arm can pick from: a sweep over positions and yaws per part type (pure).

``python -m agile_cell.kinematics.pick_sweep [--bins bin3 bin5] [--grid 5]`` prints the success
rate per bin and type. Positions span what the trial loader accepts (the part's check radius
inside the 2 cm walls, the corners included), yaws are spread over a turn; each pose is planned
with :func:`agile_cell.kinematics.motion.plan_pick` from the bin's station folded toward the belt,
with every grasp and ``PICK_RAIL_SHIFTS_M``, as the action interface does.

``--place`` also measures pick-then-place: every pick that succeeds is followed by a
:func:`~agile_cell.kinematics.motion.plan_place` of the part, held with the grasp the pick chose
(off-centre or tilted near a wall), into each of ``PLACE_SLOTS`` of a box resting at the belt
position of each station in ``--place-at`` (default: the bin's own), starting folded there.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from agile_cell.cell import layout
from agile_cell.cell.part_types import PART_TYPES, part_shape
from agile_cell.kinematics import motion
from agile_cell.kinematics.clearance import bin_frame, box_frame_at
from agile_cell.kinematics.grasp import MotionError, rotation_about_z, translation

#: Half the inner bin floor (m) from its centre: a part's footprint must stay inside (the loader's rule).
INNER_HALF_X_M = layout.BIN_DEPTH_M / 2.0 - layout.BIN_WALL_THICKNESS_M
INNER_HALF_Y_M = layout.BIN_WIDTH_M / 2.0 - layout.BIN_WALL_THICKNESS_M
DEFAULT_YAWS_RAD: Tuple[float, ...] = (0.0, 0.7, 1.6, 2.5, -2.2)


@dataclass(frozen=True)
class SweepResult:
    """Picks tried and succeeded for one bin and type; the (x, y) in the bin frame of each failure."""

    bin: str
    part_type: str
    tried: int
    succeeded: int
    failed_xy: Tuple[Tuple[float, float], ...]

    @property
    def rate(self) -> float:
        """Fraction of the poses that are pickable."""
        return self.succeeded / self.tried if self.tried else 1.0


def sweep_positions(part_type: str, grid: int) -> List[Tuple[float, float]]:
    """``grid`` x ``grid`` positions (bin frame, m) from wall to wall for ``part_type``."""
    radius = part_shape(part_type).check_radius_m
    xs = np.linspace(-(INNER_HALF_X_M - radius), INNER_HALF_X_M - radius, grid)
    ys = np.linspace(-(INNER_HALF_Y_M - radius), INNER_HALF_Y_M - radius, grid)
    return [(round(float(x), 4), round(float(y), 4)) for x in xs for y in ys]


def sweep_bin(bin_name: str, part_type: str, grid: int = 5,
              yaws_rad: Sequence[float] = DEFAULT_YAWS_RAD) -> SweepResult:
    """Plan a pick of ``part_type`` at every sweep pose in ``bin_name``."""
    rail = motion.ARM_STATIONS[bin_name]
    start = motion.folded_pose(rail, motion.FACING_BELT)
    tried = succeeded = 0
    failed: List[Tuple[float, float]] = []
    for x, y in sweep_positions(part_type, grid):
        for yaw in yaws_rad:
            pose = bin_frame(bin_name) @ translation((x, y, 0.0)) @ rotation_about_z(yaw)
            tried += 1
            try:
                motion.plan_pick(start, pose, part_type, rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
                succeeded += 1
            except MotionError:
                if (x, y) not in failed:
                    failed.append((x, y))
    return SweepResult(bin_name, part_type, tried, succeeded, tuple(failed))


#: Order poses (box frame x, y; yaw) a pick-then-place sweep places into: the corners and the centre
#: of the area the trials' orders use (the corners, near two walls, are the hard ones), at odd yaws.
PLACE_SLOTS: Tuple[Tuple[float, float, float], ...] = (
    (-0.12, -0.22, 0.0), (0.12, -0.22, 0.5), (-0.12, 0.22, math.pi / 2), (0.12, 0.22, -2.2), (0.0, 0.0, 2.5))


@dataclass(frozen=True)
class PlaceSweepResult:
    """Places tried and succeeded after the picks of one bin and type, into boxes at ``position``;
    each failure as (bin x, bin y, bin yaw, slot index)."""

    bin: str
    part_type: str
    position: str
    tried: int
    succeeded: int
    failed: Tuple[Tuple[float, float, float, int], ...]

    @property
    def rate(self) -> float:
        """Fraction of the places (after a successful pick) that were planned."""
        return self.succeeded / self.tried if self.tried else 1.0


def sweep_pick_place(bin_name: str, part_type: str, positions: Sequence[str], grid: int = 3,
                     yaws_rad: Sequence[float] = DEFAULT_YAWS_RAD,
                     slots: Sequence[Tuple[float, float, float]] = PLACE_SLOTS) -> List[PlaceSweepResult]:
    """For every sweep pose in ``bin_name`` that can be picked, plan a place into each slot of a box
    resting at each belt position in ``positions``, from that position's station (folded, facing the
    bins, as after a rail move with the part), with ``PICK_RAIL_SHIFTS_M`` as the action interface."""
    rail = motion.ARM_STATIONS[bin_name]
    start = motion.folded_pose(rail, motion.FACING_BELT)
    counts = {position: [0, 0, []] for position in positions}
    for x, y in sweep_positions(part_type, grid):
        for yaw in yaws_rad:
            pose = bin_frame(bin_name) @ translation((x, y, 0.0)) @ rotation_about_z(yaw)
            try:
                pick = motion.plan_pick(start, pose, part_type, rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
            except MotionError:
                continue
            for position in positions:
                q_start = motion.transport_pose(motion.ARM_STATIONS[position], motion.FACING_BINS, pick.lift.end)
                box = box_frame_at(position)
                for index, (slot_x, slot_y, slot_yaw) in enumerate(slots):
                    target = box @ translation((slot_x, slot_y, 0.0)) @ rotation_about_z(slot_yaw)
                    counts[position][0] += 1
                    try:
                        motion.plan_place(q_start, target, pick.nominal_grasp, [box],
                                          rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
                        counts[position][1] += 1
                    except MotionError:
                        counts[position][2].append((x, y, round(float(yaw), 3), index))
    return [PlaceSweepResult(bin_name, part_type, position, tried, succeeded, tuple(failed))
            for position, (tried, succeeded, failed) in counts.items()]


def pickable_in_bin(bin_name: str, part_type: str, xyz_in_bin: Sequence[float], yaw_rad: float) -> bool:
    """True if a part lying right way up at ``xyz_in_bin`` (bin frame, from the floor's centre) with
    ``yaw_rad`` can be picked from the bin's station (any grasp, ``PICK_RAIL_SHIFTS_M``)."""
    pose = bin_frame(bin_name) @ translation((xyz_in_bin[0], xyz_in_bin[1], 0.0)) @ rotation_about_z(yaw_rad)
    try:
        motion.plan_pick(motion.folded_pose(motion.ARM_STATIONS[bin_name]), pose, part_type,
                         rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
    except MotionError:
        return False
    return True


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Print the sweep's success rate per bin and type."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bins", nargs="+", default=["bin3", "bin5"], choices=list(layout.BIN_NAMES))
    parser.add_argument("--types", nargs="+", default=list(PART_TYPES), choices=list(PART_TYPES))
    parser.add_argument("--grid", type=int, default=5)
    parser.add_argument("--place", action="store_true", help="measure pick-then-place (PLACE_SLOTS)")
    parser.add_argument("--place-at", nargs="+", default=None, choices=list(layout.BIN_NAMES),
                        help="stations whose belt position holds the box (default: the bin's own)")
    args = parser.parse_args(argv)
    for bin_name in args.bins:
        for part_type in args.types:
            if args.place:
                for result in sweep_pick_place(bin_name, part_type, args.place_at or [bin_name], args.grid):
                    print(f"{bin_name} -> box at {result.position} {part_type:16s} {result.succeeded:4d}/"
                          f"{result.tried:<4d} {100.0 * result.rate:5.1f} %  failed (x, y, yaw, slot) "
                          f"{list(result.failed)}", flush=True)
                continue
            result = sweep_bin(bin_name, part_type, args.grid)
            print(f"{bin_name} {part_type:16s} {result.succeeded:4d}/{result.tried:<4d} "
                  f"{100.0 * result.rate:5.1f} %  failed at {list(result.failed_xy)}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
