"""Agility: parts anywhere in a bin are pickable (plain numpy).

Poses at the trial loader's limits (the footprint touching a wall) at odd yaws, for all five part
types, planned from the bin's station folded toward the belt (as after a place) with the grasps
and rail shifts the action interface uses.
"""
import math
import os

import pytest

from agile_cell.cell.part_types import PART_TYPES, part_shape
from agile_cell.kinematics import motion, pick_sweep
from agile_cell.kinematics.clearance import bin_frame, box_frame_at
from agile_cell.kinematics.grasp import max_grasp_shift_m, rotation_about_z, translation
from agile_cell.kinematics.pick_grasps import grasp_shifts
from agile_cell.sim.trial import load_trial

TRIALS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                      "config", "trials")

#: Per type, poses against each wall at an odd yaw (bin frame x, y as a fraction of the loader's
#: limit). The full grid sweep (positions x yaws, every bin) is ``python -m
#: agile_cell.kinematics.pick_sweep``, which prints the rates.
WALL_POSES = ((0.0, 1.0), (-1.0, 0.0), (1.0, -1.0))


@pytest.mark.parametrize("part_type", PART_TYPES)
def test_parts_against_every_wall_at_odd_yaws_are_pickable(part_type):
    rail = motion.ARM_STATIONS["bin3"]
    limit_x, limit_y = (half - part_shape(part_type).check_radius_m
                        for half in (pick_sweep.INNER_HALF_X_M, pick_sweep.INNER_HALF_Y_M))
    failed = []
    for (fx, fy), yaw in zip(WALL_POSES, (0.7, 2.5, -2.2)):
        part = (bin_frame("bin3") @ translation((fx * limit_x, fy * limit_y, 0.0))
                @ rotation_about_z(yaw))
        try:
            motion.plan_pick(motion.folded_pose(rail), part, part_type, rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
        except motion.MotionError as error:
            failed.append((fx, fy, str(error)))
    assert failed == []


def test_the_sweep_reports_the_rate_and_where_it_failed():
    result = pick_sweep.sweep_bin("bin3", "disk_part", grid=2, yaws_rad=(0.3,))
    assert (result.tried, result.succeeded, result.failed_xy, result.rate) == (4, 4, (), 1.0)
    assert len(pick_sweep.sweep_positions("gear_part", 3)) == 9


def test_off_centre_grasps_lead_toward_the_bin_centre_and_keep_the_cup_on_the_part():
    part = bin_frame("bin3") @ translation((0.0, 0.25, 0.0))
    shifts = grasp_shifts(part, "gear_part")
    assert shifts[0] == (0.0, 0.0)
    assert shifts[1][1] < 0.0 and abs(shifts[1][0]) < 1e-6      # first away from the +y wall
    reach = max_grasp_shift_m("gear_part")[0]
    assert all(math.hypot(*s) <= reach + 1e-6 for s in shifts)
    assert grasp_shifts(part, "piston_rod_part")[1:] and all(
        abs(s[1]) < 1e-9 for s in grasp_shifts(part, "piston_rod_part"))   # a rod is too narrow across


def test_a_part_near_a_wall_is_picked_off_centre_and_the_lift_returns_to_the_station():
    rail = motion.ARM_STATIONS["bin3"]
    part = bin_frame("bin3") @ translation((0.0, -0.251, 0.0))
    pick = motion.plan_pick(motion.folded_pose(rail), part, "gear_part", rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
    face_in_part = pick.nominal_grasp.part_to_face
    off_axis = math.hypot(float(face_in_part[0, 3]), float(face_in_part[1, 3]))
    tilt = math.acos(min(1.0, abs(float(face_in_part[2, 2]))))
    assert off_axis > 0.005 or tilt > math.radians(5.0)     # not the centred grasp (its wrist hits the wall)
    assert tilt < math.radians(18.0)                          # ARIAC's gripper takes it
    assert abs(float(pick.lift.end[0]) - rail) < 1e-6        # the arm ends where it started


def test_a_gear_picked_tilted_near_a_wall_is_placed_into_a_box_corner_slot():
    # a gear near bin5's wall (as in agility_combined) is held tilted; from station bin5 it must
    # still go into the corner slot (-0.12, -0.22) of a box at bin5, which needs a rail shift
    rail = motion.ARM_STATIONS["bin5"]
    part = bin_frame("bin5") @ translation((0.191, -0.251, 0.0)) @ rotation_about_z(1.6)
    pick = motion.plan_pick(motion.folded_pose(rail), part, "gear_part", rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
    tilt = math.acos(min(1.0, abs(float(pick.nominal_grasp.part_to_face[2, 2]))))
    assert tilt > math.radians(5.0)                                  # held tilted
    box = box_frame_at("bin5")
    target = box @ translation((-0.12, -0.22, 0.0))
    place = motion.plan_place(pick.lift.end, target, pick.nominal_grasp, [box], rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
    assert place.release_height_m <= max(motion.PLACE_EXTRA_RELEASE_HEIGHTS_M) + 1e-9
    released = pick.nominal_grasp.part_pose(place.release_face_pose)
    assert released[:2, 3] == pytest.approx(target[:2, 3], abs=1e-6)  # the part right above its slot
    assert abs(float(place.retreat.end[0]) - rail) < 1e-6            # the arm ends where it started


def _trial_slots(trial, part_type):
    return sorted({(p.xyz[0], p.xyz[1], p.rpy[2]) for order in trial.orders for p in order.products
                   if p.type == part_type})


def test_every_reachable_gear_of_the_combined_trial_is_placed_into_every_gear_slot():
    trial = load_trial(os.path.join(TRIALS, "agility_combined.yaml"))
    rail = motion.ARM_STATIONS["bin5"]
    box = box_frame_at("bin5")
    failed, placed = [], 0
    for part in trial.parts_in_bin("bin5"):
        pose = (bin_frame("bin5") @ translation((part.xyz_in_bin[0], part.xyz_in_bin[1], 0.0))
                @ rotation_about_z(part.rpy[2]))
        try:
            pick = motion.plan_pick(motion.folded_pose(rail), pose, part.type, rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
        except motion.MotionError:
            continue                                                   # gear_part_3: out of reach
        start = motion.transport_pose(rail, motion.FACING_BINS, pick.lift.end)
        for x, y, yaw in _trial_slots(trial, part.type):
            target = box @ translation((x, y, 0.0)) @ rotation_about_z(yaw)
            try:
                motion.plan_place(start, target, pick.nominal_grasp, [box], rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)
                placed += 1
            except motion.MotionError as error:
                failed.append((part.name, (x, y, yaw), str(error)))
    assert failed == [] and placed >= 4 * 3


def test_the_pick_place_sweep_reports_the_rate_per_belt_position():
    (result,) = pick_sweep.sweep_pick_place("bin3", "disk_part", ["bin3"], grid=2, yaws_rad=(0.3,),
                                            slots=pick_sweep.PLACE_SLOTS[:1])
    assert (result.position, result.tried, result.succeeded, result.failed, result.rate) == ("bin3", 4, 4, (), 1.0)
