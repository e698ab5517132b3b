"""The vacuum gripper: ARIAC's attach rule, pick and lift of a 0.5 kg disk, release, drops."""
import math

import numpy as np
import pybullet as p
import pybullet_data
import pytest

from agile_cell.kinematics import ur10
from agile_cell.sim.arm import JOINT_NAMES, TrajectoryPoint, Ur10OnRail
from agile_cell.sim.errors import SimError
from agile_cell.sim.gripper import VacuumGripper

STEP_S = 0.001
TABLE_TOP_Z_M = 0.75
DISK_RADIUS_M, DISK_HEIGHT_M = 0.063, 0.023
DISK_XY = (-0.7, 1.2)
SURFACE_XYZ = np.array(DISK_XY + (TABLE_TOP_Z_M + DISK_HEIGHT_M,))
PRESS_DEPTH_M = 0.002   # aim the cup this far below the part's top face


class PickWorld:
    """Plane, a table (static box), a 0.5 kg disk on it, the arm above the disk, the gripper."""

    def __init__(self, grippable: bool = True) -> None:
        self.client = p.connect(p.DIRECT)
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=self.client)
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=self.client)
        p.setTimeStep(STEP_S, physicsClientId=self.client)
        p.loadURDF("plane.urdf", physicsClientId=self.client)
        table_shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=(0.25, 0.3, TABLE_TOP_Z_M / 2),
                                             physicsClientId=self.client)
        self.table = p.createMultiBody(0.0, table_shape, basePosition=(-0.7, 1.13, TABLE_TOP_Z_M / 2),
                                       physicsClientId=self.client)
        disk_shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=DISK_RADIUS_M, height=DISK_HEIGHT_M,
                                            physicsClientId=self.client)
        self.disk = p.createMultiBody(0.5, disk_shape, basePosition=DISK_XY + (TABLE_TOP_Z_M + DISK_HEIGHT_M / 2,),
                                      physicsClientId=self.client)
        self.arm = Ur10OnRail(self.client)
        self.gripper = VacuumGripper(self.client, self.arm, lambda body: grippable and body == self.disk)
        self.now_s = 0.0

    def cup_target(self, height_above_surface_m: float, tilt_deg: float = 0.0) -> np.ndarray:
        """Seven joints putting the cup face above the disk centre, tilted about world x."""
        tilt = math.radians(tilt_deg)
        tilt_about_x = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(tilt), -math.sin(tilt)],
                                 [0.0, math.sin(tilt), math.cos(tilt)]])
        target = ur10.pose_matrix(SURFACE_XYZ + (0.0, 0.0, height_above_surface_m),
                                  tilt_about_x @ ur10.top_pick_rotation())
        q7 = ur10.solve_with_rail(target, 0.0, self.arm.desired_state(self.now_s)[0])
        assert q7 is not None
        return q7

    def step(self) -> None:
        self.arm.update(self.now_s)
        p.stepSimulation(physicsClientId=self.client)
        self.now_s += STEP_S
        self.gripper.update(self.now_s)

    def move(self, q7: np.ndarray, duration_s: float, settle_s: float = 0.1) -> None:
        self.arm.command_trajectory(JOINT_NAMES, [TrajectoryPoint(duration_s, tuple(q7))], self.now_s)
        for _ in range(int(round((duration_s + settle_s) / STEP_S))):
            self.step()

    def start_above_disk(self, tilt_deg: float = 0.0) -> None:
        self.arm.reset_joints(self.cup_target(0.03, tilt_deg))
        for _ in range(200):   # the disk settles on the table
            self.step()

    def press_onto_disk(self, tilt_deg: float = 0.0) -> None:
        self.move(self.cup_target(-PRESS_DEPTH_M, tilt_deg), duration_s=0.6)

    def lift(self, height_m: float = 0.2) -> None:
        self.move(self.cup_target(height_m), duration_s=0.8, settle_s=0.3)

    def disk_xyz(self) -> np.ndarray:
        return np.array(p.getBasePositionAndOrientation(self.disk, physicsClientId=self.client)[0])

    def wait_until_disk_rests(self, timeout_s: float) -> None:
        end_s = self.now_s + timeout_s
        for _ in range(50):   # let it start falling
            self.step()
        while np.linalg.norm(p.getBaseVelocity(self.disk, physicsClientId=self.client)[0]) > 1e-3:
            assert self.now_s < end_s, "the disk did not come to rest"
            self.step()


@pytest.fixture
def world():
    pick_world = PickWorld()
    pick_world.start_above_disk()
    yield pick_world
    p.disconnect(pick_world.client)


def test_gripper_starts_disabled_and_empty(world):
    assert not world.gripper.enabled and not world.gripper.attached
    assert world.gripper.attached_body is None and world.gripper.attached_time_s == 0.0


def test_pick_and_lift_keeps_the_disk_attached(world):
    world.gripper.set_enabled(True)
    world.press_onto_disk()
    assert world.gripper.attached and world.gripper.attached_body == world.disk
    assert world.disk_xyz()[2] > TABLE_TOP_Z_M  # pressed lightly, not pushed through the table
    world.lift(0.2)
    assert world.gripper.attached
    assert world.disk_xyz()[2] == pytest.approx(TABLE_TOP_Z_M + DISK_HEIGHT_M / 2 + 0.2, abs=0.005)
    cup_error_m = np.linalg.norm(np.array(world.arm.suction_pose_world()[0]) - (SURFACE_XYZ + (0.0, 0.0, 0.2)))
    assert cup_error_m < 0.002
    assert world.gripper.attached_time_s > 0.8


def test_no_attach_without_suction(world):
    world.press_onto_disk()
    world.lift(0.1)
    assert not world.gripper.attached
    assert world.disk_xyz()[2] < TABLE_TOP_Z_M + DISK_HEIGHT_M


def test_no_attach_to_a_body_that_is_not_grippable():
    pick_world = PickWorld(grippable=False)
    try:
        pick_world.start_above_disk()
        pick_world.gripper.set_enabled(True)
        pick_world.press_onto_disk()
        assert not pick_world.gripper.attached
    finally:
        p.disconnect(pick_world.client)


@pytest.mark.parametrize("tilt_deg, attaches", [(12.0, True), (25.0, False)])
def test_contact_normal_must_lie_within_18_deg_of_the_suction_axis(tilt_deg, attaches):
    pick_world = PickWorld()
    try:
        pick_world.start_above_disk(tilt_deg)
        pick_world.gripper.set_enabled(True)
        pick_world.press_onto_disk(tilt_deg)
        assert pick_world.gripper.attached == attaches
    finally:
        p.disconnect(pick_world.client)


def test_disabling_releases_the_disk_and_it_falls(world):
    world.gripper.set_enabled(True)
    world.press_onto_disk()
    world.lift(0.2)
    travel_s = world.gripper.attached_time_s
    world.gripper.set_enabled(False)
    assert not world.gripper.attached and world.gripper.attached_body is None
    world.wait_until_disk_rests(timeout_s=2.0)
    assert world.disk_xyz()[2] == pytest.approx(TABLE_TOP_Z_M + DISK_HEIGHT_M / 2, abs=0.002)
    assert world.gripper.attached_time_s == travel_s  # counts only while attached


def test_force_detach_drops_the_disk_while_suction_stays_on(world):
    world.gripper.set_enabled(True)
    world.press_onto_disk()
    world.lift(0.2)
    world.gripper.force_detach()
    assert world.gripper.enabled and not world.gripper.attached
    world.wait_until_disk_rests(timeout_s=2.0)
    assert not world.gripper.attached
    assert world.disk_xyz()[2] == pytest.approx(TABLE_TOP_Z_M + DISK_HEIGHT_M / 2, abs=0.002)
    world.press_onto_disk()  # a dropped part can be picked again once it has left the cup
    assert world.gripper.attached


def test_bad_angle_is_refused():
    with pytest.raises(SimError):
        VacuumGripper(0, None, lambda body: True, max_normal_angle_deg=95.0)  # type: ignore[arg-type]
