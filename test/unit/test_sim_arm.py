"""The simulated UR10 on its rail: trajectory following at 1 kHz, time-stretching, refusals, accuracy."""
import numpy as np
import pybullet as p
import pybullet_data
import pytest

from agile_cell.kinematics import ur10
from agile_cell.cell import layout
from agile_cell.sim.arm import (HOME_POSITIONS, JOINT_NAMES, TrajectoryPoint, Ur10OnRail,
                                smooth_move_points)
from agile_cell.sim.errors import CommandError

STEP_S = 0.001
GOAL = (0.6, 0.8, -1.3, 1.6, -1.9, -1.4, 0.5)


class Sim:
    """A 1 kHz PyBullet world with a plane and the arm; ``run`` steps and samples every step."""

    def __init__(self) -> None:
        self.client = p.connect(p.DIRECT)
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=self.client)
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=self.client)
        p.setTimeStep(STEP_S, physicsClientId=self.client)
        p.loadURDF("plane.urdf", physicsClientId=self.client)
        self.arm = Ur10OnRail(self.client)
        self.now_s = 0.0
        self.max_speed_ratio = 0.0   # highest |velocity| / limit seen at any step
        self.positions = []          # measured positions, one row per step

    def step(self) -> None:
        self.arm.update(self.now_s)
        p.stepSimulation(physicsClientId=self.client)
        self.now_s += STEP_S
        _, positions, velocities, _ = self.arm.joint_state()
        self.max_speed_ratio = max(self.max_speed_ratio, float(np.max(np.abs(velocities) / ur10.VELOCITY_LIMITS)))
        self.positions.append(positions)

    def run_for(self, duration_s: float) -> None:
        for _ in range(int(round(duration_s / STEP_S))):
            self.step()

    def run_until_still(self, timeout_s: float) -> None:
        end_s = self.now_s + timeout_s
        while self.arm.is_moving():
            assert self.now_s < end_s, "the arm is still moving after the timeout"
            self.step()


@pytest.fixture
def sim():
    world = Sim()
    yield world
    p.disconnect(world.client)


def _joint_error(sim: Sim, goal) -> float:
    return float(np.max(np.abs(sim.arm.joint_positions() - np.asarray(goal))))


def test_api_names_and_home_pose(sim):
    assert Ur10OnRail.JOINT_NAMES == JOINT_NAMES == ur10.JOINT_NAMES
    names, positions, velocities, efforts = sim.arm.joint_state()
    assert names == list(JOINT_NAMES)
    assert positions == pytest.approx(HOME_POSITIONS, abs=1e-9)
    assert len(velocities) == len(efforts) == 7
    sim.run_for(0.2)
    assert _joint_error(sim, HOME_POSITIONS) < 1e-4  # holds the pose against gravity
    xyz, quat = sim.arm.suction_pose_world()
    assert np.allclose(xyz, ur10.suction_face_pose_world(HOME_POSITIONS)[:3, 3], atol=1e-4)
    assert len(quat) == 4


def test_trajectory_is_followed_within_the_velocity_limits(sim):
    middle = tuple((np.array(HOME_POSITIONS) + np.array(GOAL)) / 2 + 0.1)
    sim.arm.command_trajectory(JOINT_NAMES, [TrajectoryPoint(1.5, middle), TrajectoryPoint(3.0, GOAL)], sim.now_s)
    assert sim.arm.trajectory_finished_time_s == pytest.approx(3.0)  # feasible: not stretched
    sim.run_for(1.5)
    assert _joint_error(sim, middle) < 0.01
    assert sim.arm.is_moving()
    sim.run_until_still(timeout_s=3.0)
    assert sim.now_s >= 3.0
    assert sim.max_speed_ratio <= 1.0
    assert _joint_error(sim, GOAL) < 1e-4


def test_too_fast_trajectory_is_time_stretched_on_the_same_path(sim):
    start = np.array(HOME_POSITIONS)
    goal = np.array(GOAL)
    slowest_s = float(np.max(np.abs(goal - start) / ur10.VELOCITY_LIMITS))
    sim.arm.command_trajectory(JOINT_NAMES, [TrajectoryPoint(0.1, tuple(goal))], sim.now_s)
    assert sim.arm.trajectory_finished_time_s >= slowest_s
    sim.run_until_still(timeout_s=slowest_s + 2.0)
    assert sim.max_speed_ratio <= 1.0
    assert _joint_error(sim, goal) < 1e-4
    # Every sample lies on the straight joint-space line from start to goal (no clipping per joint).
    direction = (goal - start) / np.linalg.norm(goal - start)
    offsets = np.array(sim.positions) - start
    off_path = offsets - np.outer(offsets @ direction, direction)
    assert np.max(np.linalg.norm(off_path, axis=1)) < 0.02
    reached = np.max(np.abs(np.array(sim.positions) - goal), axis=1) < 1e-3
    assert int(np.argmax(reached)) * STEP_S >= slowest_s - 0.01  # arrives late, not teleported


def test_cubic_points_with_velocities_are_followed(sim):
    points = smooth_move_points(HOME_POSITIONS, GOAL, speed_fraction=0.5)
    sim.arm.command_trajectory(JOINT_NAMES, points, sim.now_s)
    assert sim.arm.trajectory_finished_time_s == pytest.approx(points[-1].time_from_start_s)
    sim.run_until_still(timeout_s=points[-1].time_from_start_s + 1.0)
    assert 0.45 < sim.max_speed_ratio <= 0.51
    assert _joint_error(sim, GOAL) < 1e-4


def test_joints_missing_from_the_command_hold_and_names_may_come_in_any_order(sim):
    names = ("elbow_joint", "linear_arm_actuator_joint")
    sim.arm.command_trajectory(names, [TrajectoryPoint(1.0, (1.9, -0.5))], sim.now_s)
    sim.run_until_still(timeout_s=2.0)
    expected = list(HOME_POSITIONS)
    expected[0], expected[3] = -0.5, 1.9
    assert _joint_error(sim, expected) < 1e-4


def test_new_command_replaces_the_current_one_from_its_start_time(sim):
    sim.arm.command_trajectory(JOINT_NAMES, [TrajectoryPoint(2.0, GOAL)], sim.now_s)
    sim.run_for(0.8)
    second = (-0.4,) + HOME_POSITIONS[1:]
    sim.arm.command_trajectory(JOINT_NAMES, [TrajectoryPoint(0.0, tuple(sim.arm.desired_state(sim.now_s)[0])),
                                             TrajectoryPoint(1.5, second)], sim.now_s)
    sim.run_until_still(timeout_s=3.0)
    assert _joint_error(sim, second) < 1e-4
    assert sim.max_speed_ratio <= 1.0


def test_points_in_the_past_are_skipped_and_a_command_may_start_later(sim):
    sim.run_for(0.5)
    past_start_s = sim.now_s - 1.0
    sim.arm.command_trajectory(JOINT_NAMES, [TrajectoryPoint(0.5, GOAL), TrajectoryPoint(0.9, HOME_POSITIONS)],
                               past_start_s)
    sim.run_for(0.3)
    assert _joint_error(sim, HOME_POSITIONS) < 1e-4  # only the past points: stay at the last one
    later_s = sim.now_s + 0.5
    sim.arm.command_trajectory(JOINT_NAMES, [TrajectoryPoint(1.0, GOAL)], later_s)
    sim.run_for(0.4)
    assert _joint_error(sim, HOME_POSITIONS) < 1e-4  # not started yet
    sim.run_until_still(timeout_s=3.0)
    assert sim.now_s >= later_s + 1.0
    assert _joint_error(sim, GOAL) < 1e-4


@pytest.mark.parametrize("names, points, message", [
    (("shoulder_pan_joint", "nose_joint"), [TrajectoryPoint(1.0, (0.0, 0.0))], "unknown joint"),
    (("shoulder_pan_joint",), [TrajectoryPoint(1.0, (0.0, 0.0))], "positions"),
    (("shoulder_pan_joint",), [TrajectoryPoint(1.0, (0.0,), (0.0, 1.0))], "velocities"),
    (("shoulder_pan_joint",), [TrajectoryPoint(1.0, (0.0,)), TrajectoryPoint(1.0, (0.1,))], "does not increase"),
    (("shoulder_pan_joint",), [TrajectoryPoint(2.0, (0.0,)), TrajectoryPoint(1.0, (0.1,))], "does not increase"),
    (("elbow_joint",), [TrajectoryPoint(1.0, (3.5,))], "outside its limits"),
    (("linear_arm_actuator_joint",), [TrajectoryPoint(1.0, (-2.0,))], "outside its limits"),
    (("shoulder_pan_joint",), [TrajectoryPoint(1.0, (0.0,), (0.0,)), TrajectoryPoint(2.0, (0.1,))], "velocities"),
    (("shoulder_pan_joint",), [], "no points"),
    ((), [TrajectoryPoint(1.0, ())], "no joint_names"),
    (("shoulder_pan_joint", "shoulder_pan_joint"), [TrajectoryPoint(1.0, (0.0, 0.0))], "duplicates"),
    (("shoulder_pan_joint",), [TrajectoryPoint(1.0, (float("nan"),))], "finite"),
])
def test_bad_commands_are_refused_and_the_arm_keeps_still(sim, names, points, message):
    with pytest.raises(CommandError, match=message):
        sim.arm.command_trajectory(names, points, sim.now_s)
    sim.run_for(0.1)
    assert _joint_error(sim, HOME_POSITIONS) < 1e-4
    assert sim.arm.trajectory_finished_time_s is None


def test_reset_joints_checks_its_input(sim):
    with pytest.raises(CommandError):
        sim.arm.reset_joints(HOME_POSITIONS[:6])
    with pytest.raises(CommandError, match="outside its limits"):
        sim.arm.reset_joints((3.0,) + HOME_POSITIONS[1:])


def test_best_inverse_pose_is_reached_within_2_mm_with_a_half_kilo_part_held(sim):
    # A 0.5 kg disk welded under the suction cup stands in for a held part.
    cup_xyz, cup_quat = sim.arm.suction_pose_world()
    disk = p.createMultiBody(0.5, p.createCollisionShape(p.GEOM_CYLINDER, radius=0.063, height=0.023,
                                                         physicsClientId=sim.client),
                             basePosition=(cup_xyz[0], cup_xyz[1], cup_xyz[2] - 0.0115),
                             physicsClientId=sim.client)
    cup_com = p.getLinkState(sim.arm.body_id, sim.arm.suction_link_index, physicsClientId=sim.client)
    inverse = p.invertTransform(cup_com[0], cup_com[1])
    relative = p.multiplyTransforms(inverse[0], inverse[1], *p.getBasePositionAndOrientation(
        disk, physicsClientId=sim.client))
    p.createConstraint(sim.arm.body_id, sim.arm.suction_link_index, disk, -1, p.JOINT_FIXED, (0, 0, 0),
                       relative[0], (0, 0, 0), relative[1], physicsClientId=sim.client)
    for target_xyz in ((layout.BELT_X_M, 1.6, layout.BELT_TOP_Z_M + 0.2),
                       (layout.BIN_X_M, layout.BIN_Y_M["bin2"], layout.BIN_Z_M + 0.15)):
        target = ur10.pose_matrix(target_xyz, ur10.top_pick_rotation(0.5))
        start = sim.arm.desired_state(sim.now_s)[0]
        goal = ur10.solve_with_rail(target, ur10.rail_position_for(target_xyz[1]), start)
        assert goal is not None
        sim.arm.command_trajectory(JOINT_NAMES, smooth_move_points(start, goal), sim.now_s)
        sim.run_until_still(timeout_s=6.0)
        error_m = np.linalg.norm(np.array(sim.arm.suction_pose_world()[0]) - np.array(target_xyz))
        assert error_m < 0.002
    assert sim.max_speed_ratio <= 1.0
