"""How long the domain's actions take in the sim, estimated from planned motions (plain numpy).

:func:`estimate_durations` plans a rail move, a pick, a place, a take-out and a discard of a
sample part from every station to everything it reaches (:mod:`agile_cell.kinematics.reach`);
the planning model's action durations come from these.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Tuple

from agile_cell.cell import layout
from agile_cell.kinematics.arm_poses import ARM_STATIONS, FACING_BELT, FACING_BINS, folded_pose, transport_pose
from agile_cell.kinematics.clearance import bin_frame, box_frame_at
from agile_cell.kinematics.discard import plan_discard
from agile_cell.kinematics.grasp import PRESS_DEPTH_M, nominal_grasp, part_size, translation
from agile_cell.kinematics.motion import PICK_RAIL_SHIFTS_M, PickMotion, plan_move_rail, plan_pick, plan_place
from agile_cell.kinematics.reach import REACH_SAMPLE_PART, reachable_places

#: Where (box frame, m) the take-out estimate's part lies: beside a slot, 9 cm toward the belt's far side.
TAKE_SAMPLE_XY_IN_BOX: Tuple[float, float] = (0.09, 0.0)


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
        folded_bins = folded_pose(rail, FACING_BINS)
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
