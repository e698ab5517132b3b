"""The motions of agile_cell.kinematics.motion driven through the in-process Cell.

Picks from the tilted bins with the suction axis along each part's axis, places at order poses
in the shipping boxes (beside the arm's station and after a one-station rail move), for disks,
a gear and a piston rod; the arm never touches a bin, box or the belt, and parts left in the
bins do not move. Also checks the motion module's geometry against the simulation's.
"""
import math
import os
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import pybullet as p
import pytest

from agile_cell.kinematics import arm_poses, clearance, grasp as grasp_math, motion, ur10
from agile_cell.kinematics.trajectory import JointPath
from agile_cell.sim import world as sim_world
from agile_cell.sim.cell import Cell
from agile_cell.cell.poses import yaw_of_quat
from agile_cell.sim.scorer import BoxProduct, pose_matches
from agile_cell.sim.trial import load_trial
from agile_cell.sim.trial_model import ProductSpec

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TRIALS = os.path.join(REPO_ROOT, "config", "trials")
SETTLED_RAD = 0.004                 # a path is done when every joint is this close to its end
PLACE_TOLERANCE_M = 0.01
YAW_TOLERANCE_RAD = 0.05
KNOCK_TOLERANCE_M = 0.003           # parts left in the bins move less than this
CAMERA_READINGS = 3                 # part poses are averaged over this many camera readings


def average_pose(poses: Sequence[np.ndarray]) -> np.ndarray:
    """Mean of nearby poses (positions averaged, rotations averaged and re-orthonormalised)."""
    mean = np.eye(4)
    mean[:3, 3] = np.mean([pose[:3, 3] for pose in poses], axis=0)
    u, _, vt = np.linalg.svd(np.sum([pose[:3, :3] for pose in poses], axis=0))
    mean[:3, :3] = u @ vt
    return mean


class Executor:
    """Runs the motions as the action layer will: command a path, step until it is done.

    While stepping it records every contact of the arm with a bin, a box or the belt.
    """

    def __init__(self, cell: Cell) -> None:
        self.cell = cell
        self.obstacles = {cell.world.belt_id: "belt"}
        self.obstacles.update({body: name for name, body in cell.world.bin_ids.items()})
        self.obstacles.update({body: name for name, body in cell.world.box_ids.items()})
        self.touches: List[str] = []
        self.durations_s: Dict[str, float] = {}
        self._steps = 0

    def q(self) -> np.ndarray:
        return np.array(self.cell.joint_state()[1])

    def _watch_contacts(self) -> None:
        self._steps += 1
        if self._steps % 10:
            return
        for body, name in self.obstacles.items():
            for contact in p.getContactPoints(bodyA=self.cell.arm.body_id, bodyB=body,
                                              physicsClientId=self.cell.client):
                self.touches.append(f"arm link {contact[3]} touched {name}")

    def run(self, path: JointPath, until: Optional[Callable[[], bool]] = None, grace_s: float = 1.0) -> bool:
        """Command ``path`` and step until it is done (or ``until`` holds); False on timeout."""
        if not path.points:
            return True
        start_s = self.cell.sim_time_s
        ok, message = self.cell.command_arm(ur10.JOINT_NAMES, path.points)
        assert ok, message
        end = path.end

        def done() -> bool:
            self._watch_contacts()
            if until is not None and until():
                return True
            return (self.cell.sim_time_s >= start_s + path.duration_s
                    and float(np.max(np.abs(self.q() - end))) < SETTLED_RAD)

        return self.cell.step_until(done, path.duration_s + grace_s)

    def part_pose(self, camera: str, name: str) -> np.ndarray:
        """World pose of a part's frame from a logical camera (averaged readings)."""
        readings = []
        for _ in range(CAMERA_READINGS):
            image = self.cell.logical_camera(camera)
            found = [model for model in image.models if model.name == name]
            assert found, f"{camera} does not see {name}"
            readings.append(grasp_math.as_matrix(image.camera_pose)
                            @ grasp_math.as_matrix((found[0].xyz, found[0].quat_xyzw)))
        return average_pose(readings)

    def move(self, station: str, facing: str, grasp: Optional[grasp_math.GraspOffset] = None) -> None:
        start_s = self.cell.sim_time_s
        path = motion.plan_move_rail(self.q(), motion.station_rail_position(station), facing, grasp)
        assert self.run(path), "rail move did not finish"
        self.durations_s["move"] = self.cell.sim_time_s - start_s

    def pick(self, camera: str, name: str, part_type: str) -> grasp_math.GraspOffset:
        start_s = self.cell.sim_time_s
        plan = motion.plan_pick(self.q(), self.part_pose(camera, name), part_type)
        assert self.run(plan.approach), "approach did not finish"
        self.cell.set_gripper(True)
        self.run(plan.descend, until=lambda: self.cell.gripper_state()[1], grace_s=0.3)
        assert self.cell.gripper_state()[1], f"{name} was not attached"
        grasp = motion.grasp_from_poses(ur10.suction_face_pose_world(self.q()),
                                        self.part_pose(camera, name), part_type)
        assert self.run(plan.lift), "lift did not finish"
        self.durations_s["pick"] = self.cell.sim_time_s - start_s
        return grasp

    def place(self, box: str, product: ProductSpec, grasp: grasp_math.GraspOffset) -> motion.PlaceMotion:
        start_s = self.cell.sim_time_s
        box_pose = self.cell.box_poses()[box]
        target = grasp_math.as_matrix(box_pose) @ grasp_math.as_matrix((product.xyz, product.quat_xyzw))
        plan = motion.plan_place(self.q(), target, grasp, [box_pose])
        assert self.run(plan.approach), "approach did not finish"
        assert self.run(plan.descend), "descend did not finish"
        self.cell.set_gripper(False)
        self.cell.step(int(round(motion.RELEASE_DWELL_S / self.cell.physics_dt_s)))
        assert self.run(plan.retreat), "retreat did not finish"
        self.durations_s["place"] = self.cell.sim_time_s - start_s
        return plan


@pytest.fixture
def make_cell():
    cells: List[Cell] = []

    def factory(trial_file: str, station: Optional[str] = None) -> Cell:
        cell = Cell(load_trial(os.path.join(TRIALS, trial_file)), settle_s=0.3)
        cells.append(cell)
        if station is not None:     # start folded at a station instead of at home
            rail = motion.station_rail_position(station)
            cell.arm.reset_joints(motion.transport_pose(rail, motion.FACING_BINS, cell.joint_state()[1]))
        assert cell.start_competition()[0]
        cell.step()
        return cell

    yield factory
    for cell in cells:
        cell.close()


def bin_part_positions(cell: Cell) -> Dict[str, np.ndarray]:
    return {name: np.array(pose[0]) for name, pose in cell.part_poses().items()
            if cell.world.bin_of_point(pose[0]) is not None}


def assert_not_knocked(before: Dict[str, np.ndarray], cell: Cell, moved: Sequence[str]) -> None:
    after = cell.part_poses()
    for name, xyz in before.items():
        if name not in moved:
            shift = float(np.linalg.norm(np.array(after[name][0]) - xyz))
            assert shift < KNOCK_TOLERANCE_M, f"{name} was knocked {shift * 1000:.1f} mm"


def assert_placed(cell: Cell, box: str, placed: Dict[str, ProductSpec]) -> List[Tuple[float, float]]:
    """Every placed part lies in the box within 1 cm / 0.05 rad of its order pose, scored as matching."""
    assert cell.step_until(lambda: len(cell.box_contents(box)) == len(placed), 1.0)
    errors = []
    for item in cell.box_contents(box):
        target = placed[item.name]
        error_m = math.hypot(item.xyz[0] - target.xyz[0], item.xyz[1] - target.xyz[1])
        yaw_error = abs(math.remainder(yaw_of_quat(item.quat_xyzw) - target.rpy[2], 2.0 * math.pi))
        assert error_m < PLACE_TOLERANCE_M, f"{item.name} is {error_m * 1000:.1f} mm off its target"
        assert yaw_error < YAW_TOLERANCE_RAD, f"{item.name}'s yaw is {yaw_error:.3f} rad off"
        assert pose_matches(BoxProduct(item.type, item.xyz, item.quat_xyzw), target)
        errors.append((error_m, yaw_error))
    return errors


def test_disks_from_bins_reach_their_order_poses_one_station_away_and_beside(make_cell):
    cell = make_cell("default.yaml")
    executor = Executor(cell)
    products = cell.trial.orders[0].products
    before = bin_part_positions(cell)

    executor.move("bin3", motion.FACING_BINS)
    grasp = executor.pick("logical_camera_bin3", "disk_part_11", "disk_part")
    executor.move("bin2", motion.FACING_BELT, grasp)             # the box is one station away
    executor.place("shipping_box_1", products[0], grasp)
    grasp = executor.pick("logical_camera_bin2", "disk_part_14", "disk_part")
    executor.place("shipping_box_1", products[1], grasp)         # the box is beside the station

    errors = assert_placed(cell, "shipping_box_1", {"disk_part_11": products[0], "disk_part_14": products[1]})
    print(f"\nplace errors (m, rad): {errors}; last pick {executor.durations_s['pick']:.2f} s, "
          f"place {executor.durations_s['place']:.2f} s")
    assert executor.touches == []
    assert_not_knocked(before, cell, ["disk_part_11", "disk_part_14"])


@pytest.mark.parametrize("bin_name", ["bin1", "bin2", "bin3", "bin4", "bin5"])
def test_a_disk_is_picked_from_every_bin_and_lifted_clear(make_cell, bin_name):
    cell = make_cell("default.yaml", station=bin_name)
    executor = Executor(cell)
    name = cell.trial.parts_in_bin(bin_name)[1].name    # the middle disk of the bin
    before = bin_part_positions(cell)

    executor.pick(f"logical_camera_{bin_name}", name, "disk_part")

    assert cell.gripper_state() == (True, True)
    part_xyz = cell.part_poses()[name][0]
    assert cell.world.bin_of_point(part_xyz) is None            # out of the bin, above its walls
    assert part_xyz[2] > sim_world.bin_pose(bin_name)[0][2] + 0.2
    assert executor.touches == []
    assert_not_knocked(before, cell, [name])


def test_a_gear_and_a_piston_rod_reach_their_order_poses(make_cell):
    cell = make_cell("mixed_types.yaml", station="bin1")
    executor = Executor(cell)
    products = {product.name: product for product in cell.trial.orders[0].products}
    before = bin_part_positions(cell)

    grasp = executor.pick("logical_camera_bin1", "gear_part_2", "gear_part")
    executor.place("shipping_box_0", products["gear_a"], grasp)
    executor.move("bin3", motion.FACING_BINS)
    grasp = executor.pick("logical_camera_bin3", "piston_rod_part_1", "piston_rod_part")
    executor.move("bin2", motion.FACING_BELT, grasp)
    executor.place("shipping_box_1", products["piston_rod"], grasp)   # turned by pi/2

    assert_placed(cell, "shipping_box_0", {"gear_part_2": products["gear_a"]})
    assert_placed(cell, "shipping_box_1", {"piston_rod_part_1": products["piston_rod"]})
    assert executor.touches == []
    assert_not_knocked(before, cell, ["gear_part_2", "piston_rod_part_1"])


def test_cell_geometry_matches_the_simulation():
    assert clearance.BIN_FLOOR_THICKNESS_M == sim_world.BIN_FLOOR_THICKNESS_M
    assert clearance.BIN_WALL_THICKNESS_M == sim_world.BIN_WALL_THICKNESS_M
    assert clearance.BOX_WALL_THICKNESS_M == sim_world.SHIPPING_BOX_WALL_THICKNESS_M
    assert clearance.BELT_SLAB_THICKNESS_M == sim_world.BELT_SLAB_THICKNESS_M
    for bin_name in ("bin1", "bin4"):
        xyz, quat = sim_world.bin_pose(bin_name)
        assert np.allclose(clearance.bin_frame(bin_name), grasp_math.as_matrix((xyz, quat)), atol=1e-9)
    xyz, quat = sim_world.box_start_pose("bin2")
    assert np.allclose(clearance.box_frame_at("bin2"), grasp_math.as_matrix((xyz, quat)), atol=1e-9)


def test_clearance_model_is_conservative_against_the_simulated_bodies(make_cell):
    """Arm poses in and over a bin and a box: the model's distance never exceeds PyBullet's."""
    cell = make_cell("default.yaml")
    arm = cell.arm
    box_pose = cell.box_poses()["shipping_box_1"]
    model = clearance.CellClearance.for_cell([box_pose])
    bodies = list(cell.world.bin_ids.values()) + [cell.world.box_ids["shipping_box_1"], cell.world.belt_id]
    rng = np.random.default_rng(3)
    compared = 0
    for _ in range(40):
        rail = motion.station_rail_position("bin2")
        if rng.random() < 0.5:
            frame = clearance.bin_frame("bin2")
            face = frame @ grasp_math.translation((rng.uniform(-0.15, 0.15), rng.uniform(-0.2, 0.2),
                                                   rng.uniform(0.005, 0.12))) @ grasp_math.FLIP_ABOUT_X
        else:
            frame = grasp_math.as_matrix(box_pose)
            face = frame @ grasp_math.translation((rng.uniform(-0.2, 0.2), rng.uniform(-0.3, 0.3),
                                                   rng.uniform(0.005, 0.15))) @ grasp_math.FLIP_ABOUT_X
        face = face @ grasp_math.rotation_about_z(rng.uniform(-math.pi, math.pi))
        for q in arm_poses.ik_candidates(face, rail, np.array([rail, 0.0, -1.0, 1.5, 0.0, 0.0, 0.0])):
            for slot, index in enumerate(arm.joint_indices):
                p.resetJointState(arm.body_id, index, float(q[slot]), physicsClientId=cell.client)
            # links 2.. are the upper arm to the cup (the rail, base and shoulder never come near)
            simulated = min((point[8] for body in bodies for point in p.getClosestPoints(
                arm.body_id, body, 0.2, physicsClientId=cell.client) if point[3] >= 2), default=1.0)
            spheres = clearance.arm_spheres(q)
            modelled = float(np.min(model.point_distances(spheres.centres) - spheres.radii[:, None]))
            if simulated < 0.15:
                assert modelled <= simulated + 0.002, (q, modelled, simulated)
                assert modelled >= simulated - 0.03, (q, modelled, simulated)
                compared += 1
    assert compared > 20
