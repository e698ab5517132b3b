"""The cell's planning model from the robot's kinematics: stations, reachability, durations.

Stations are the motion model's rail stops (``agile_cell.kinematics.motion.ARM_STATIONS``,
``station_<bin>``). Reachability (``reachable_places``: every sample pose of a bin / of a box
at a belt position has a clear IK from the station) and the geometric duration estimates
(``estimate_durations``: planned motions from the folded arm) come from the motion model.
Each duration is the estimate plus the action layer's fixed overhead (sensing, service calls,
settling), times the calibrated factor of its action kind (config/duration_model.yaml).
"""
from __future__ import annotations

from typing import Dict, Optional, Tuple

from agile_cell.cell import naming
from agile_cell.actions.duration_model import DurationModel
from agile_cell.actions.cell_model import CellLayout, Durations
from agile_cell.actions.kinematics_cache import KinematicFacts, compute
from agile_cell.kinematics import motion
from agile_cell.cell import layout as cell_layout

# Fixed overheads of the action layer (s), on top of the arm's motion time.
MOVE_OVERHEAD_S = 0.05
PICK_OVERHEAD_S = 0.25       # fresh camera image, suction service, attach confirmation
PLACE_OVERHEAD_S = 0.35      # release confirmation, dwell, result check with a camera
TAKE_OVERHEAD_S = 0.3        # belt camera image, suction service, attach confirmation (as a pick)
DISCARD_OVERHEAD_S = 0.15    # suction service, release confirmation
QC_IMAGE_PERIOD_S = 0.1      # a quality-control sensor publishes at 10 Hz: the check waits for a new image
CHECK_OVERHEAD_S = 0.2       # TF lookup, matching the models to the box
BELT_SPEED_MPS = cell_layout.BELT_SPEED_MPS_AT_FULL_POWER
BELT_OVERHEAD_S = 0.3        # ramp up / down, stop latency, one beam sample
DRONE_CYCLE_S = 10.5         # ready -> collecting 5 s -> collected 0.5 s -> returning 5 s -> ready
SHIP_OVERHEAD_S = 0.3
NOMINAL_PART = "disk_part"


def station_rails() -> Dict[str, float]:
    """``station_<bin>`` -> rail position (m), in rail order."""
    return {naming.station_name(b): float(r) for b, r in sorted(motion.ARM_STATIONS.items(), key=lambda i: i[1])}


def build_cell_model(model: DurationModel, facts: Optional[KinematicFacts] = None) -> Tuple[CellLayout, Durations]:
    """Layout (with reachability) and calibrated durations of the cell.

    Reachability and motion estimates come from :func:`agile_cell.kinematics.reach.reachable_places`
    and :func:`~agile_cell.kinematics.durations.estimate_durations` (a disk; other types differ by
    a few millimetres of height), computed unless ``facts`` has them
    (:func:`agile_cell.actions.kinematics_cache.kinematic_facts` with ``NOMINAL_PART``).
    """
    rails = station_rails()
    facts = facts if facts is not None else compute(NOMINAL_PART)
    estimates = facts.estimates
    can_pick, can_place = set(), set()
    for bin_name in motion.ARM_STATIONS:
        reach = facts.reach[bin_name]
        station = naming.station_name(bin_name)
        can_pick.update((station, b) for b in reach.bins)
        can_place.update((station, p) for p in reach.belt_positions)
    pick_s = {(naming.station_name(s), b): model.factor("ur_pick") * (d + PICK_OVERHEAD_S)
              for (s, b), d in estimates.pick_s.items() if (naming.station_name(s), b) in can_pick}
    place_s = {(naming.station_name(s), p): model.factor("ur_place") * (d + PLACE_OVERHEAD_S)
               for (s, p), d in estimates.place_s.items() if (naming.station_name(s), p) in can_place}
    move_s = {(naming.station_name(a), naming.station_name(b)): model.factor("ur_move") * (d + MOVE_OVERHEAD_S)
              for (a, b), d in estimates.move_s.items()}
    take_s = {(naming.station_name(s), p): model.factor("ur_take_out") * (d + TAKE_OVERHEAD_S)
              for (s, p), d in estimates.take_s.items() if (naming.station_name(s), p) in can_place}
    discard_s = {naming.station_name(s): model.factor("ur_discard") * (d + DISCARD_OVERHEAD_S)
                 for s, d in estimates.discard_s.items()}
    check_s = model.factor("qc_check") * (QC_IMAGE_PERIOD_S + CHECK_OVERHEAD_S)
    spacing = cell_layout.BIN_SPACING_M
    belt_s = {n: model.factor("shippingbox_move") * (n * spacing / BELT_SPEED_MPS + BELT_OVERHEAD_S)
              for n in range(1, len(cell_layout.BELT_POSITIONS))}
    layout = CellLayout(tuple(cell_layout.BIN_NAMES), rails, tuple(cell_layout.BELT_POSITIONS),
                        dict(cell_layout.BELT_POSITION_Y_M), frozenset(pick_s), frozenset(place_s),
                        cell_layout.DRONE_POSITION)
    durations = Durations(move_s, pick_s, place_s, belt_s, model.factor("ship_box") * (DRONE_CYCLE_S + SHIP_OVERHEAD_S),
                          take_s, discard_s, check_s)
    return layout, durations


def layout_only() -> CellLayout:
    """The layout without reachability (for the action interfaces: stations and positions)."""
    return CellLayout(tuple(cell_layout.BIN_NAMES), station_rails(), tuple(cell_layout.BELT_POSITIONS),
                      dict(cell_layout.BELT_POSITION_Y_M), frozenset(), frozenset(), cell_layout.DRONE_POSITION)


def pick_problem(bin_name: str, part_pose_world: tuple, part_type: str) -> Optional[str]:
    """Why the arm cannot pick a part lying in ``bin_name`` at ``part_pose_world`` (xyz, quat)
    from that bin's station by any grasp or rail shift (``motion.plan_pick`` with
    ``PICK_RAIL_SHIFTS_M``, from the arm folded toward the belt), or None when it can."""
    rail = motion.ARM_STATIONS[bin_name]
    start = motion.folded_pose(rail, motion.FACING_BELT)
    try:
        motion.plan_pick(start, part_pose_world, part_type, rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
    except motion.MotionError as error:
        return str(error)
    return None
