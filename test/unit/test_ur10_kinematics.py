"""UR10 kinematics: closed-form IK against FK, limits, the rail helpers, and the URDF in PyBullet."""
import math

import numpy as np
import pybullet as p
import pytest

from agile_cell.kinematics import ur10
from agile_cell.cell import layout
from agile_cell.sim import robot_urdf
from agile_cell.sim.arm import HOME_POSITIONS


def _random_arm_q(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(ur10.ARM_LOWER_LIMITS, ur10.ARM_UPPER_LIMITS)


def _angle_gaps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(np.arctan2(np.sin(a - b), np.cos(a - b)))


def test_zero_pose_is_the_standard_ur_stretched_pose():
    tool0 = ur10.forward(np.zeros(6))
    assert np.allclose(tool0[:3, 3], (ur10.A2 + ur10.A3, -(ur10.D4 + ur10.D6), ur10.D1 - ur10.D5))


def test_inverse_reproduces_the_pose_and_contains_the_original_joints():
    rng = np.random.default_rng(7)
    for _ in range(300):
        q = _random_arm_q(rng)
        target = ur10.forward(q)
        solutions = ur10.inverse(target)
        assert 1 <= len(solutions) <= 8
        for solution in solutions:
            assert np.allclose(ur10.forward(solution), target, atol=1e-9)
            assert np.all(solution >= ur10.ARM_LOWER_LIMITS) and np.all(solution <= ur10.ARM_UPPER_LIMITS)
        assert min(float(np.max(_angle_gaps(s, q))) for s in solutions) < 1e-6


def test_generic_pose_has_eight_solutions():
    q = np.array([0.3, -1.2, 1.4, -1.9, -1.3, 0.4])
    assert len(ur10.inverse(ur10.forward(q))) == 8


def test_out_of_reach_pose_has_no_solution():
    assert ur10.inverse(ur10.pose_matrix((2.0, 0.0, 0.5))) == []
    assert ur10.best_inverse(ur10.pose_matrix((2.0, 0.0, 0.5)), np.zeros(6)) is None


def test_best_inverse_returns_the_solution_near_the_seed_even_beyond_pi():
    rng = np.random.default_rng(11)
    for _ in range(100):
        q = _random_arm_q(rng)
        q[2] = rng.uniform(-3.0, 3.0)  # keep away from the +-pi elbow limit
        best = ur10.best_inverse(ur10.forward(q), q + rng.normal(0.0, 0.02, 6))
        assert best is not None
        assert np.allclose(ur10.forward(best), ur10.forward(q), atol=1e-9)
        assert np.max(np.abs(best - q)) < 1e-6  # the same joint values, not just 2*pi equivalents


def test_best_inverse_respects_the_joint_limits():
    q = np.array([6.0, -1.0, 1.2, -1.7, -1.57, -6.1])
    best = ur10.best_inverse(ur10.forward(q), np.array([7.0, -1.0, 1.2, -1.7, -1.57, -7.0]))
    assert best is not None
    assert np.all(best <= ur10.ARM_UPPER_LIMITS) and np.all(best >= ur10.ARM_LOWER_LIMITS)
    assert best[0] == pytest.approx(6.0) and best[5] == pytest.approx(-6.1)


def test_wrist_singularity_keeps_the_seed_wrist_3():
    q = np.array([0.2, -1.3, 1.5, -1.0, 0.0, 0.7])
    best = ur10.best_inverse(ur10.forward(q), q)
    assert best is not None
    assert np.allclose(ur10.forward(best), ur10.forward(q), atol=1e-9)
    assert best[5] == pytest.approx(0.7)


@pytest.mark.parametrize("target_xyz", [
    (layout.BIN_X_M, layout.BIN_Y_M["bin1"], 0.80),
    (layout.BIN_X_M - 0.2, layout.BIN_Y_M["bin5"] + 0.2, 0.85),
    (layout.BIN_X_M + 0.2, layout.BIN_Y_M["bin3"], 0.78),
    (layout.BELT_X_M, layout.BELT_POSITION_Y_M["bin2"], layout.BELT_TOP_Z_M + 0.03),
    (layout.BELT_X_M + 0.2, layout.BELT_POSITION_Y_M["bin5"], layout.BELT_TOP_Z_M + 0.13),
])
def test_top_picks_at_the_bins_and_the_belt_are_reachable(target_xyz):
    target = ur10.pose_matrix(target_xyz, ur10.top_pick_rotation(0.3))
    rail = ur10.rail_position_for(target_xyz[1])
    q7 = ur10.solve_with_rail(target, rail, HOME_POSITIONS)
    assert q7 is not None
    assert q7[0] == rail
    assert np.all(q7 >= ur10.LOWER_LIMITS) and np.all(q7 <= ur10.UPPER_LIMITS)
    face = ur10.suction_face_pose_world(q7)
    assert np.allclose(face, target, atol=1e-9)
    assert np.allclose(face[:3, 2], (0.0, 0.0, -1.0))  # suction axis points down at the part


def test_solve_with_rail_refuses_a_rail_position_beyond_the_limits():
    target = ur10.pose_matrix((layout.BIN_X_M, 1.0, 0.8), ur10.top_pick_rotation())
    assert ur10.solve_with_rail(target, layout.RAIL_LIMIT_M + 0.01, HOME_POSITIONS) is None


def test_rail_position_for_is_clipped_to_the_rail():
    assert ur10.rail_position_for(layout.RAIL_Y_CENTER_M + 0.5) == pytest.approx(0.5)
    assert ur10.rail_position_for(100.0) == layout.RAIL_LIMIT_M
    assert ur10.rail_position_for(-100.0) == -layout.RAIL_LIMIT_M


def test_home_pose_is_folded_above_the_rail_with_suction_down():
    face = ur10.suction_face_pose_world(HOME_POSITIONS)
    assert np.dot(face[:3, 2], (0.0, 0.0, -1.0)) > math.cos(math.radians(1.0))
    assert abs(face[0, 3] - layout.RAIL_X_M) < 0.5
    assert face[2, 3] > layout.RAIL_Z_M + 0.2


def test_checked_in_urdf_is_the_generator_output():
    with open(robot_urdf.URDF_PATH, encoding="utf-8") as stream:
        assert stream.read() == robot_urdf.urdf_text()


@pytest.fixture
def urdf_body():
    client = p.connect(p.DIRECT)
    origin = (layout.RAIL_X_M, layout.RAIL_Y_CENTER_M, layout.RAIL_Z_M)
    body = p.loadURDF(robot_urdf.URDF_PATH, origin, useFixedBase=True, physicsClientId=client)
    links = {p.getJointInfo(body, j, physicsClientId=client)[12].decode(): j
             for j in range(p.getNumJoints(body, physicsClientId=client))}
    yield client, body, links
    p.disconnect(client)


def test_numpy_kinematics_agree_with_pybullet_on_the_urdf(urdf_body):
    client, body, links = urdf_body
    rng = np.random.default_rng(3)
    for _ in range(30):
        q7 = rng.uniform(ur10.LOWER_LIMITS, ur10.UPPER_LIMITS)
        for joint, value in enumerate(q7):
            p.resetJointState(body, joint, float(value), physicsClientId=client)
        for link, expected in ((robot_urdf.SUCTION_LINK, ur10.suction_face_pose_world(q7)),
                               (robot_urdf.TOOL0_LINK, ur10.rail_base_pose_world(q7[0]) @ ur10.forward(q7[1:]))):
            state = p.getLinkState(body, links[link], computeForwardKinematics=True, physicsClientId=client)
            rotation = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
            assert np.max(np.abs(np.array(state[4]) - expected[:3, 3])) < 1e-4
            assert np.max(np.abs(rotation - expected[:3, :3])) < 1e-4


def test_urdf_joints_carry_the_ur10_names_and_limits(urdf_body):
    client, body, _ = urdf_body
    infos = [p.getJointInfo(body, j, physicsClientId=client) for j in range(7)]
    assert tuple(info[1].decode() for info in infos) == ur10.JOINT_NAMES
    assert infos[0][2] == p.JOINT_PRISMATIC
    for info, lower, upper, speed in zip(infos, ur10.LOWER_LIMITS, ur10.UPPER_LIMITS, ur10.VELOCITY_LIMITS):
        assert info[8] == pytest.approx(lower) and info[9] == pytest.approx(upper)
        assert info[11] == pytest.approx(speed)
