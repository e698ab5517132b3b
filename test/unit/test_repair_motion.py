"""The repair operators' motions and durations (kinematics.motion, .discard, .durations, model_source;
the sim for drops).

Take-outs: a product lying at any order pose of the trials in a box at any position the arm
places into is taken out (from the station that places there). Discards: from every station,
the held part is carried to that station's discard point (cell.layout), which lies on the floor
between the rail and the bins, clear of bins and belt, and a part let go there lands on the
floor where no camera sees it.
"""
import glob
import os
from typing import List, Tuple

import numpy as np
import pytest

from agile_cell.actions.duration_model import ACTION_KINDS, DurationModel, duration_kind, load_duration_model
from agile_cell.actions.model_source import build_cell_model
from agile_cell.cell import layout, naming
from agile_cell.cell.part_types import part_shape
from agile_cell.kinematics import arm_poses, clearance, discard as discard_motion, grasp as grasp_math, motion, ur10
from agile_cell.kinematics.durations import TAKE_SAMPLE_XY_IN_BOX
from agile_cell.kinematics.pick_grasps import grasp_shifts
from agile_cell.kinematics.reach import reachable_places
from agile_cell.sim.cell import Cell
from agile_cell.sim.trial import load_trial

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TRIALS = os.path.join(REPO_ROOT, "config", "trials")
SETTLED_RAD = 0.004
#: The one order pose a take-out cannot reach, and why: a thin gear in the rail-side -y corner of a
#: box at bin1; wrist 1 hangs over a box wall unless the rail stands beyond the part toward -y,
#: and the rail ends 4 cm short of that (its -1.8 m limit). The handler then fails and excludes it.
UNREACHABLE_TAKE_OUTS = {("bin1", "gear_part", (-0.12, -0.22))}


def order_poses() -> List[Tuple[str, Tuple[float, float], float]]:
    """(type, (x, y) in the box, yaw) of every product of every trial's orders."""
    seen = set()
    for path in sorted(glob.glob(os.path.join(TRIALS, "*.yaml"))):
        for order in load_trial(path).orders:
            for product in order.products:
                seen.add((product.type, (round(product.xyz[0], 3), round(product.xyz[1], 3)),
                          round(product.rpy[2], 3)))
    return sorted(seen)


def place_pairs() -> List[Tuple[str, str]]:
    """(station, belt position) for every position a station places into."""
    return [(station, position) for station in motion.ARM_STATIONS
            for position in reachable_places(station).belt_positions]


def take_out(station: str, position: str, part_type: str, xy: Tuple[float, float], yaw: float = 0.0):
    box = clearance.box_frame_at(position)
    part = box @ grasp_math.translation((xy[0], xy[1], 0.0)) @ grasp_math.rotation_about_z(yaw)
    start = motion.folded_pose(motion.ARM_STATIONS[station], motion.FACING_BINS)
    return motion.plan_pick(start, part, part_type, box_poses_world=[box], rail_shifts_m=motion.PICK_RAIL_SHIFTS_M)


@pytest.mark.parametrize("station, position", place_pairs())
def test_a_product_at_any_order_pose_is_taken_out_of_a_box_the_station_places_into(station, position):
    missed = []
    for part_type, xy, yaw in order_poses():
        if (position, part_type, xy) in UNREACHABLE_TAKE_OUTS:
            with pytest.raises(motion.MotionError, match="no clear pick"):
                take_out(station, position, part_type, xy, yaw)
            continue
        try:
            taken = take_out(station, position, part_type, xy, yaw)
        except motion.MotionError as error:
            missed.append(f"{part_type} at {xy}: {error}")
            continue
        assert taken.lift.end[0] == pytest.approx(motion.ARM_STATIONS[station])     # back at the station
        assert arm_poses.side_of(ur10.suction_face_pose_world(taken.lift.end)) == motion.FACING_BELT
    assert missed == []


def test_a_part_against_a_box_wall_is_grasped_on_its_side_toward_the_box_centre():
    box = clearance.box_frame_at("bin3")
    part = box @ grasp_math.translation((0.0, -0.3, 0.0))
    shifts = grasp_shifts(part, "disk_part", [box])
    assert shifts[0] == (0.0, 0.0) and shifts[1][1] > 0.0          # first off-centre grasp: toward +y


@pytest.fixture(scope="module")
def taken_out():
    """Per station: a disk taken out of the box beside it (the arm folded facing the belt, holding it)."""
    return {station: take_out(station, station, "disk_part", TAKE_SAMPLE_XY_IN_BOX)
            for station in motion.ARM_STATIONS}


@pytest.mark.parametrize("station", list(motion.ARM_STATIONS))
def test_a_held_part_is_discarded_from_every_station_at_its_discard_point(station, taken_out):
    taken = taken_out[station]
    box = clearance.box_frame_at(station)
    discard = discard_motion.plan_discard(taken.lift.end, taken.nominal_grasp, station, [box])
    x, y, _ = layout.discard_point(station)
    released = ur10.suction_face_pose_world(discard.approach.end) @ taken.nominal_grasp.face_to_part
    assert released[:3, 3] == pytest.approx(discard.release_part_pose[:3, 3], abs=1e-6)
    assert released[:2, 3] == pytest.approx((x, y), abs=1e-6)
    assert released[2, 2] == pytest.approx(1.0, abs=1e-6)                          # held level
    assert discard.approach.end[0] == pytest.approx(motion.ARM_STATIONS[station])  # the rail stays
    assert arm_poses.is_elbow_up(discard.retreat.end)
    assert arm_poses.facing_of(discard.retreat.end) == motion.FACING_BINS
    model = clearance.CellClearance.for_cell([box])
    for q in np.array([discard.approach.sample(t)[0] for t in np.linspace(0, discard.approach.duration_s, 60)]):
        assert model.clearance_m(q, taken.nominal_grasp) >= 0.0


@pytest.mark.parametrize("station", ["bin3", "bin5"])
def test_the_widest_part_is_discarded_beside_the_point_where_nothing_is_clear_at_it(station):
    """A pulley (0.1125 m radius) held from a box: no release at bin3's and bin5's discard points
    is clear, one 5 cm along x is (else a pulley taken out of a box, as in GEAR's qual1a, stays on
    the cup)."""
    taken = take_out(station, station, "pulley_part", TAKE_SAMPLE_XY_IN_BOX)
    discard = discard_motion.plan_discard(taken.lift.end, taken.nominal_grasp, station,
                                          [clearance.box_frame_at(station)])
    x, y, _ = layout.discard_point(station)
    shift = discard.release_part_pose[0, 3] - x
    assert min(abs(shift - s) for s in discard_motion.DISCARD_X_SHIFTS_M) == pytest.approx(0.0, abs=1e-9)
    assert discard.release_part_pose[1, 3] == pytest.approx(y)
    assert layout.BIN_X_M + layout.BIN_DEPTH_M / 2 < x + shift - part_shape("pulley_part").check_radius_m


def test_an_unknown_station_has_no_discard_point(taken_out):
    taken = taken_out["bin3"]
    with pytest.raises(motion.MotionError, match="unknown arm station"):
        discard_motion.plan_discard(taken.lift.end, taken.nominal_grasp, "bin9")


@pytest.mark.parametrize("bin_name", layout.BIN_NAMES)
def test_the_discard_point_lies_on_the_floor_between_rail_and_bins(bin_name):
    x, y, z = layout.discard_point(bin_name)
    largest = max(part_shape(t).check_radius_m for t in ("disk_part", "gear_part", "pulley_part",
                                                           "piston_rod_part", "gasket_part"))
    bins_edge_x = layout.BIN_X_M + layout.BIN_DEPTH_M / 2.0
    rail_edge_x = layout.RAIL_X_M - clearance.RAIL_BOX_HALF_M[0]
    assert z == 0.0
    assert bins_edge_x + largest < x < rail_edge_x - largest                 # a part there touches neither
    assert x < layout.BELT_X_M - layout.BELT_WIDTH_M / 2.0
    assert abs(y - layout.BIN_Y_M[bin_name]) < layout.BIN_WIDTH_M / 2.0     # beside its bin
    rail_base_y = layout.RAIL_Y_CENTER_M + motion.ARM_STATIONS[bin_name]
    assert abs(y - rail_base_y) < 0.5 and abs(x - layout.RAIL_X_M) < 0.5  # well within the UR10's reach


def test_repair_durations_cover_every_place_pair_and_station():
    cell_layout, durations = build_cell_model(DurationModel())
    assert set(durations.take_s) == set(cell_layout.can_place)
    assert set(durations.discard_s) == set(cell_layout.stations)
    assert all(d > 0.0 for d in list(durations.take_s.values()) + list(durations.discard_s.values()))
    assert durations.check_s > 0.0
    # a take-out is a pick out of a box: about as long as a pick from a bin
    for (station, position), seconds in durations.take_s.items():
        bin_name = naming.station_bin(station)
        assert 0.5 * durations.pick_s[(station, bin_name)] < seconds < 2.0 * durations.pick_s[(station, bin_name)]


def test_repair_durations_scale_with_their_calibrated_factors():
    _, plain = build_cell_model(DurationModel())
    _, slower = build_cell_model(DurationModel({"ur_take_out": 2.0, "ur_discard": 1.5, "qc_check": 3.0}))
    key = next(iter(plain.take_s))
    assert slower.take_s[key] == pytest.approx(2.0 * plain.take_s[key])
    assert slower.discard_s["station_bin3"] == pytest.approx(1.5 * plain.discard_s["station_bin3"])
    assert slower.check_s == pytest.approx(3.0 * plain.check_s)


def test_the_repair_kinds_are_calibrated_and_a_cleared_slot_counts_as_a_take_out():
    assert {"ur_take_out", "ur_discard", "qc_check"} <= set(ACTION_KINDS)
    assert duration_kind("ur_clear_slot") == "ur_take_out" and duration_kind("ur_pick") == "ur_pick"
    model = load_duration_model(os.path.join(REPO_ROOT, "config", "duration_model.yaml"))
    assert model.factor("ur_take_out") == 1.0 and model.factor("qc_check") == 1.0


# ---- in the simulated cell ------------------------------------------------------------------

def test_parts_let_go_at_the_discard_points_land_on_the_floor_unseen():
    cell = Cell(load_trial(os.path.join(TRIALS, "default.yaml")), settle_s=0.1)
    try:
        dropped = {}
        for index, (bin_name, part_type) in enumerate(zip(layout.BIN_NAMES, ("disk_part", "gear_part", "pulley_part",
                                                                              "piston_rod_part", "gasket_part"))):
            x, y, _ = layout.discard_point(bin_name)
            name = f"discarded_{index}"
            cell.world.add_part(name, part_type, (x, y, layout.DISCARD_RELEASE_Z_M), (0.0, 0.0, 0.0, 1.0))
            dropped[name] = bin_name
        cell.step(int(round(1.5 / cell.physics_dt_s)))
        images = [cell.logical_camera(camera) for camera in cell.camera_names]
        seen = {model.name for image in images if image is not None for model in image.models}
        for name, bin_name in dropped.items():
            xyz = cell.part_poses()[name][0]
            assert xyz[2] < 0.05, f"{name} did not reach the floor"
            assert cell.world.bin_of_point(xyz) is None and not cell.world.is_over_belt(xyz)
            assert abs(xyz[1] - layout.BIN_Y_M[bin_name]) < layout.BIN_SPACING_M / 2.0
            assert name not in seen
        assert not any(set(dropped) & set(cell.world.parts_inside_box(box)) for box in cell.world.box_ids)
    finally:
        cell.close()


def test_a_disk_taken_from_a_bin_and_discarded_falls_to_the_floor():
    cell = Cell(load_trial(os.path.join(TRIALS, "default.yaml")), settle_s=0.3)
    try:
        rail = motion.station_rail_position("bin3")
        cell.arm.reset_joints(motion.transport_pose(rail, motion.FACING_BINS, cell.joint_state()[1]))
        assert cell.start_competition()[0]
        cell.step()
        name = "disk_part_11"                                    # bin3's middle disk
        part = grasp_math.as_matrix(cell.part_poses()[name])
        pick = motion.plan_pick(q(cell), part, "disk_part")
        run(cell, pick.approach)
        cell.set_gripper(True)
        run(cell, pick.descend, until=lambda: cell.gripper_state()[1])
        assert cell.gripper_state()[1]
        grasp = motion.grasp_from_poses(ur10.suction_face_pose_world(q(cell)), part, "disk_part")
        run(cell, pick.lift)
        discard = discard_motion.plan_discard(q(cell), grasp, "bin3", list(cell.box_poses().values()))
        run(cell, discard.approach)
        assert cell.gripper_state()[1]
        cell.set_gripper(False)
        run(cell, discard.retreat)
        assert cell.step_until(lambda: cell.part_poses()[name][0][2] < 0.05, 2.0)
        xyz = cell.part_poses()[name][0]
        assert cell.world.bin_of_point(xyz) is None and not cell.world.is_over_belt(xyz)
        assert not cell.gripper_state()[1]
    finally:
        cell.close()


def q(cell: Cell) -> np.ndarray:
    return np.array(cell.joint_state()[1])


def run(cell: Cell, path, until=None) -> None:
    """Command ``path`` and step until the arm settles at its end (or ``until`` holds)."""
    if not path.points:
        return
    start_s = cell.sim_time_s
    ok, message = cell.command_arm(ur10.JOINT_NAMES, path.points)
    assert ok, message

    def done() -> bool:
        if until is not None and until():
            return True
        return cell.sim_time_s >= start_s + path.duration_s and float(np.max(np.abs(q(cell) - path.end))) < SETTLED_RAD

    assert cell.step_until(done, path.duration_s + 1.0) or until is not None
