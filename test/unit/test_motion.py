"""Pure motion generation (agile_cell.kinematics.motion and its helpers): no PyBullet, no ROS."""
import math

import numpy as np
import pytest

from agile_cell.kinematics import arm_poses, clearance, grasp as grasp_math, motion, ur10
from agile_cell.kinematics.durations import estimate_durations
from agile_cell.kinematics.reach import reachable_places
from agile_cell.kinematics.grasp import MotionError
from agile_cell.kinematics.trajectory import MotionLimits, Piece, build_path
from agile_cell.cell import layout

HOME = np.array([0.0, 0.0, -2.2, 2.3, -math.pi / 2 - 0.1, -math.pi / 2, 0.0])
STATION = "bin3"
RAIL = motion.station_rail_position(STATION)
FOLDED_TO_BINS = motion.transport_pose(RAIL, motion.FACING_BINS, HOME)
FOLDED_TO_BELT = motion.transport_pose(RAIL, motion.FACING_BELT, HOME)


def disk_in_bin(bin_name: str = "bin3", x: float = 0.0, y: float = 0.0) -> np.ndarray:
    return clearance.bin_frame(bin_name) @ grasp_math.translation((x, y, 0.0))


def target_in_box(position: str = "bin3", x: float = 0.0, y: float = 0.0, yaw: float = 0.0) -> np.ndarray:
    return clearance.box_frame_at(position) @ grasp_math.translation((x, y, 0.0)) @ grasp_math.rotation_about_z(yaw)


def sampled(path, step_s: float = 0.01) -> np.ndarray:
    times = np.arange(0.0, path.duration_s, step_s).tolist() + [path.duration_s]
    return np.array([path.sample(t)[0] for t in times])


def hermite(point_a, point_b, time_s):
    """The cell's trajectory follower between two points with velocities (cubic Hermite)."""
    span = point_b[0] - point_a[0]
    u = (time_s - point_a[0]) / span
    q_a, v_a, q_b, v_b = (np.asarray(x) for x in (point_a[1], point_a[2], point_b[1], point_b[2]))
    return ((2 * u ** 3 - 3 * u ** 2 + 1) * q_a + (u ** 3 - 2 * u ** 2 + u) * span * v_a
            + (-2 * u ** 3 + 3 * u ** 2) * q_b + (u ** 3 - u ** 2) * span * v_b)


def same_pose(q_a, q_b) -> bool:
    """Equal arm joints (pan and wrist 3 may differ by whole turns)."""
    difference = np.asarray(q_a[1:6], dtype=float) - np.asarray(q_b[1:6], dtype=float)
    difference[0] = math.remainder(difference[0], 2.0 * math.pi)
    return bool(np.all(np.abs(difference) < 1e-6))


def assert_clear_and_elbow_up(path, grasp=None, boxes=()) -> None:
    model = clearance.CellClearance.for_cell(boxes)
    for q in sampled(path, 0.02):
        assert arm_poses.is_elbow_up(q) and arm_poses.is_facing(q)
        assert model.clearance_m(q, grasp, ignore_part=True) >= 0.0


@pytest.fixture(scope="module")
def pick():
    return motion.plan_pick(FOLDED_TO_BELT, disk_in_bin(y=0.18), "disk_part")


# ---- stations ---------------------------------------------------------------------------------

def test_every_bin_has_a_station_on_the_rail_beside_it():
    assert list(motion.ARM_STATIONS) == list(layout.BIN_NAMES)
    for name, rail in motion.ARM_STATIONS.items():
        assert abs(rail) <= layout.RAIL_LIMIT_M
        base_y = layout.RAIL_Y_CENTER_M + rail
        assert abs(base_y - layout.BIN_Y_M[name]) <= 0.15
    with pytest.raises(MotionError, match="unknown arm station"):
        motion.station_rail_position("bin9")


def test_each_station_reaches_its_own_bin_and_belt_position_only():
    for station in motion.ARM_STATIONS:
        reach = reachable_places(station)
        assert reach.bins == (station,)
        assert reach.belt_positions == (station,)
        neighbours = [name for name in layout.BELT_POSITIONS if name != station]
        assert all(0.0 <= reach.belt_coverage[name] < 1.0 for name in neighbours)
    assert reachable_places("bin2") is reachable_places("bin2")     # cached


def test_duration_estimates_follow_the_geometry():
    estimates = estimate_durations()
    assert estimates.move_s[("bin1", "bin2")] < estimates.move_s[("bin1", "bin3")] < estimates.move_s[("bin1", "bin5")]
    assert estimates.move_s[("bin2", "bin4")] == pytest.approx(estimates.move_s[("bin4", "bin2")])
    assert set(estimates.pick_s) == {(name, name) for name in layout.BIN_NAMES}
    assert set(estimates.place_s) == {(name, name) for name in layout.BIN_NAMES}
    for duration in list(estimates.pick_s.values()) + list(estimates.place_s.values()):
        assert 1.0 < duration < 5.0


# ---- grasps and poses -------------------------------------------------------------------------

def test_quaternions_and_matrices_convert_both_ways():
    rng = np.random.default_rng(1)
    for _ in range(20):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        back = grasp_math.matrix_to_quat(grasp_math.quat_to_matrix(quat))
        assert abs(abs(float(np.dot(back, quat))) - 1.0) < 1e-9
    pose = grasp_math.as_matrix(((0.1, 0.2, 0.3), (0.0, 0.0, math.sin(0.4), math.cos(0.4))))
    assert grasp_math.yaw_of_matrix(pose) == pytest.approx(0.8)
    with pytest.raises(MotionError):
        grasp_math.as_matrix("not a pose")


def test_grasp_from_poses_puts_the_part_back_where_it_was():
    face = grasp_math.as_matrix(((0.3, 1.0, 0.9), (1.0, 0.0, 0.0, 0.0)))
    part = grasp_math.as_matrix(((0.302, 1.001, 0.877), (0.0, 0.0, 0.1, 0.995)))
    held = motion.grasp_from_poses(face, part, "disk_part")
    assert np.allclose(held.part_pose(face), part)
    assert np.allclose(held.face_pose_for(part), face)


def test_a_nominal_grasp_holds_the_part_flat_under_the_cup():
    held = grasp_math.nominal_grasp("gear_part", yaw_about_axis_rad=0.3, press_depth_m=0.002)
    part_in_face = held.face_to_part
    assert part_in_face[:3, 3] == pytest.approx((0.0, 0.0, 0.012 - 0.002))     # top face 2 mm inside
    assert part_in_face[:3, 2] == pytest.approx((0.0, 0.0, -1.0))               # part axis against the cup


# ---- timed paths --------------------------------------------------------------------------------

def test_paths_respect_the_speed_limits_and_end_at_rest():
    start = np.array([0.0, 0.0, -1.0, 1.0, -1.0, -1.5, 0.0])
    middle = start + (0.8, 2.5, 0.3, -0.4, 0.0, 0.5, 3.0)
    goal = middle + (0.0, -0.5, 0.9, 0.2, 1.0, 0.0, 0.0)
    limits = MotionLimits(speed_fraction=0.8)
    path = build_path(start, [Piece.line(start, middle), Piece.line(middle, goal)], [1.0], limits)
    times = np.linspace(0.0, path.duration_s, 3001)
    speeds = np.array([np.abs(path.sample(t)[1]) for t in times])
    assert np.all(speeds <= limits.velocity_limits * (1.0 + 1e-9))
    assert np.allclose(path.sample(0.0)[1], 0.0) and np.allclose(path.sample(path.duration_s)[1], 0.0)
    assert np.allclose(path.end, goal)
    assert path.points[-1].time_from_start_s == pytest.approx(path.duration_s)
    assert path.points[-1].positions == pytest.approx(tuple(goal))
    assert path.points[-1].velocities == (0.0,) * 7
    stopped = build_path(start, [Piece.line(start, middle), Piece.line(middle, goal)], [0.0], limits)
    assert path.duration_s < stopped.duration_s


def test_points_reproduce_the_path_under_the_cells_cubic_interpolation(pick):
    start = np.array([0.0, 0.0, -1.0, 1.0, -1.0, -1.5, 0.0])
    middle, goal = start + (0.5, 2.0, 0.3, 0.0, 0.5, 0.5, 1.0), start + (0.5, 2.0, 1.0, 0.5, 0.5, 0.0, 0.0)
    lines = build_path(start, [Piece.line(start, middle), Piece.line(middle, goal)], [1.0], MotionLimits())
    for path, tolerance in ((lines, 1e-9), (pick.lift, 2e-4)):     # the lift starts along a Cartesian line
        points = [(0.0, tuple(path.start), (0.0,) * 7)] + [
            (point.time_from_start_s, point.positions, point.velocities) for point in path.points]
        for point_a, point_b in zip(points[:-1], points[1:]):
            assert point_b[0] - point_a[0] <= 0.1 + 1e-9
            for fraction in (0.25, 0.5, 0.75):
                time_s = point_a[0] + fraction * (point_b[0] - point_a[0])
                assert np.allclose(hermite(point_a, point_b, time_s), path.sample(time_s)[0], atol=tolerance)


# ---- picks ----------------------------------------------------------------------------------------

def test_a_pick_approaches_along_the_tilted_part_axis_and_presses_into_its_top(pick):
    part = disk_in_bin(y=0.18)
    axis, top = part[:3, 2], part[:3, 3] + 0.023 * part[:3, 2]
    pre_grasp = ur10.suction_face_pose_world(pick.approach.end)
    assert pre_grasp[:3, 2] == pytest.approx(-axis, abs=1e-6)                  # suction axis into the part
    assert pre_grasp[:3, 3] == pytest.approx(top + grasp_math.PRE_GRASP_HEIGHT_M * axis, abs=1e-6)
    grasp_face = ur10.suction_face_pose_world(pick.descend.end)
    assert grasp_face[:3, 3] == pytest.approx(top - grasp_math.PRESS_DEPTH_M * axis, abs=1e-6)
    for q in sampled(pick.descend):                                            # straight down the axis
        offset = ur10.suction_face_pose_world(q)[:3, 3] - top
        assert np.linalg.norm(offset - np.dot(offset, axis) * axis) < 5e-4
    assert pick.descend.end[6] == pytest.approx(FOLDED_TO_BELT[6])            # wrist 3 does not turn
    assert same_pose(pick.lift.end, FOLDED_TO_BINS)                            # folded toward the bins
    assert abs(pick.lift.end[1]) < 1.0                                         # the pan did not go a turn round
    for path in (pick.approach, pick.descend, pick.lift):
        assert_clear_and_elbow_up(path)


def test_a_flipped_part_or_one_out_of_reach_is_refused():
    flipped = disk_in_bin() @ grasp_math.FLIP_ABOUT_X
    with pytest.raises(MotionError, match="flipped"):
        motion.plan_pick(FOLDED_TO_BINS, flipped, "disk_part")
    with pytest.raises(MotionError, match="out of reach"):
        motion.plan_pick(FOLDED_TO_BINS, disk_in_bin("bin5"), "disk_part")
    with pytest.raises(MotionError, match="unknown part type"):
        motion.plan_pick(FOLDED_TO_BINS, disk_in_bin(), "teapot_part")
    with pytest.raises(MotionError, match="7 finite joint values"):
        motion.plan_pick(FOLDED_TO_BINS[:6], disk_in_bin(), "disk_part")


# ---- places ---------------------------------------------------------------------------------------

def test_a_place_puts_the_held_part_at_the_target_pose_and_yaw(pick):
    target = target_in_box(x=0.09, y=0.2, yaw=math.pi / 2)
    box = clearance.box_frame_at(STATION)
    place = motion.plan_place(pick.lift.end, target, pick.nominal_grasp, [box])
    released = pick.nominal_grasp.part_pose(ur10.suction_face_pose_world(place.descend.end))
    assert place.release_height_m == pytest.approx(grasp_math.RELEASE_HEIGHT_M)
    assert released[:3, 3] == pytest.approx(target[:3, 3] + (0.0, 0.0, place.release_height_m), abs=1e-6)
    assert released[:3, :3] == pytest.approx(target[:3, :3], abs=1e-6)
    assert same_pose(place.retreat.end, FOLDED_TO_BELT)                        # folded toward the belt
    for path in (place.approach, place.descend):
        assert_clear_and_elbow_up(path, pick.nominal_grasp, [box])
    assert_clear_and_elbow_up(place.retreat, None, [box])
    model = clearance.CellClearance.for_cell([box])
    assert all(model.clearance_m(q, pick.nominal_grasp) >= 0.0 for q in sampled(place.approach, 0.02))


def test_the_release_is_raised_only_where_the_wrist_would_touch_a_box_wall():
    held = grasp_math.nominal_grasp("gear_part", press_depth_m=grasp_math.PRESS_DEPTH_M)
    centre = motion.plan_place(FOLDED_TO_BINS, target_in_box(), held)
    near_wall = motion.plan_place(FOLDED_TO_BINS, target_in_box(x=-0.12, y=-0.22), held)
    assert centre.release_height_m == pytest.approx(grasp_math.RELEASE_HEIGHT_M)
    assert grasp_math.RELEASE_HEIGHT_M < near_wall.release_height_m <= max(motion.RELEASE_HEIGHTS_M)


# ---- rail moves -----------------------------------------------------------------------------------

def test_a_rail_move_folds_the_arm_while_the_rail_travels(pick):
    rail_target = motion.station_rail_position("bin2")
    path = motion.plan_move_rail(pick.lift.end, rail_target, motion.FACING_BELT, pick.nominal_grasp)
    assert path.end[0] == pytest.approx(rail_target)
    assert np.allclose(path.end[1:6], motion.transport_pose(rail_target, motion.FACING_BELT, path.end)[1:6])
    assert path.sample(0.3)[0][0] != pytest.approx(RAIL)                    # the rail starts at once
    model = clearance.CellClearance.for_cell()
    for q in sampled(path, 0.02):
        assert model.clearance_m(q, pick.nominal_grasp) >= 0.0
        assert ur10.suction_face_pose_world(q)[2, 3] > layout.RAIL_Z_M - 0.05
    with pytest.raises(MotionError, match="outside"):
        motion.plan_move_rail(pick.lift.end, layout.RAIL_LIMIT_M + 0.1)


def test_the_clearance_model_sees_a_wall_in_the_way():
    model = clearance.CellClearance.for_cell()
    assert model.clearance_m(FOLDED_TO_BINS) > 0.1
    inside_wall = clearance.bin_frame("bin3") @ grasp_math.translation((0.24, 0.0, 0.05)) @ grasp_math.FLIP_ABOUT_X
    q = arm_poses.ik_candidates(inside_wall, RAIL, FOLDED_TO_BINS)[0]
    assert model.clearance_m(q) < 0.0
    assert model.nearest_obstacle(q).startswith("bin3/")


def test_from_a_cup_down_in_a_box_the_next_motion_first_backs_straight_out(pick):
    box = clearance.box_frame_at(STATION)
    place = motion.plan_place(pick.lift.end, target_in_box(), pick.nominal_grasp, [box])
    in_box = place.descend.end                                   # as if the retreat never ran
    next_pick = motion.plan_pick(in_box, disk_in_bin(), "disk_part")
    face_start = ur10.suction_face_pose_world(in_box)
    for q in sampled(next_pick.approach, 0.01)[:20]:            # the first 0.2 s: straight up
        offset = ur10.suction_face_pose_world(q)[:3, 3] - face_start[:3, 3]
        assert np.linalg.norm(offset[:2]) < 1e-3
    rail_move = motion.plan_move_rail(in_box, motion.station_rail_position("bin1"))
    assert rail_move.pieces[0].label == "back-out"
