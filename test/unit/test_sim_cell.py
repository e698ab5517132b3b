"""The Cell facade: competition states, orders, drone and scoring, blackout, drops, arm."""
from __future__ import annotations

import os
from types import SimpleNamespace
from typing import List

import pybullet as p
import pytest

from agile_cell.cell import layout
from agile_cell.sim.arm import JOINT_NAMES, TrajectoryPoint
from agile_cell.sim.cell import Cell, DropChallenge
from agile_cell.sim.errors import SimError
from agile_cell.sim.scorer import SubmitStatus
from agile_cell.sim.trial import load_trial, load_trial_text
from agile_cell.sim.trial_model import DropRegion
from agile_cell.sim.world import World, connect, from_frame, to_frame

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_TRIAL = os.path.join(REPO_ROOT, "config", "trials", "default.yaml")
IDENTITY = (0.0, 0.0, 0.0, 1.0)

ONE_DISK_ORDER = """
  order_0:
    announcement_condition: time
    announcement_condition_value: 0
    products:
      d: {type: disk_part, pose: {xyz: [0.0, 0.0, 0], rpy: [0, 0, 0]}}
"""

WANTED_TRIAL = "orders:\n" + ONE_DISK_ORDER + """
  order_1:
    announcement_condition: wanted_products
    announcement_condition_value: 1
    products:
      g: {type: disk_part, pose: {xyz: [0.1, 0.1, 0], rpy: [0, 0, 0]}}
"""


@pytest.fixture
def make_cell():
    cells: List[Cell] = []

    def factory(trial_text: str = None, **kwargs) -> Cell:
        trial = load_trial(DEFAULT_TRIAL) if trial_text is None else load_trial_text(trial_text)
        cells.append(Cell(trial, settle_s=0.1, **kwargs))
        return cells[-1]

    yield factory
    for cell in cells:
        cell.close()


def put_disk_in_box(cell: Cell, box: str, name: str, xy=(0.0, 0.0)) -> None:
    """Test set-up before the start: a disk lying on the box base."""
    xyz, quat = from_frame(cell.world.box_pose(box), (xy[0], xy[1], 0.0005), IDENTITY)
    cell.world.add_part(name, "disk_part", xyz, quat)


def start(cell: Cell) -> None:
    assert cell.start_competition()[0]
    cell.step()
    assert cell.competition_state == "go"


def test_competition_goes_init_ready_go_end_game_done(make_cell):
    cell = make_cell()
    assert cell.competition_state == "init"
    assert cell.set_conveyor_power(50)[0] is False          # belt disabled before the start
    assert cell.conveyor_state() == (0.0, False)
    assert cell.drone_ship("order_0_shipment_0")[0] is False

    assert cell.start_competition() == (True, "competition started successfully!")
    assert cell.competition_state == "ready"
    assert cell.start_competition() == (False, "cannot start if not in 'init' state")
    cell.step()
    assert cell.competition_state == "go"
    assert [order.order_id for order in cell.pop_announced_orders()] == ["order_0", "order_1"]
    assert cell.pop_announced_orders() == []
    assert cell.conveyor_state() == (0.0, True)             # 2018: enabled with power 0
    assert cell.set_conveyor_power(-100) == (True, "")

    assert cell.end_competition()[0]
    assert cell.competition_state == "end_game"
    assert cell.conveyor_state() == (0.0, False)
    cell.step()
    assert cell.competition_state == "done"


def test_time_limit_ends_the_game(make_cell):
    cell = make_cell("time_limit: 0.3\norders:\n" + ONE_DISK_ORDER)
    start(cell)
    assert cell.step_until(lambda: cell.competition_state == "done", 1.0)
    assert cell.game_score().total_process_time_s == pytest.approx(0.3, abs=0.002)


def test_drone_ships_a_box_at_right_nomansland_and_the_scorer_records_it(make_cell):
    cell = make_cell("shipping_boxes: {shipping_box_0: bin5, shipping_box_1: right_nomansland}\n"
                     "orders:\n" + ONE_DISK_ORDER)
    put_disk_in_box(cell, "shipping_box_1", "disk_part_1")
    start(cell)
    cell.step(200)                                           # the disk settles
    assert cell.drone_state == "ready_to_collect"

    ok, message = cell.drone_ship("order_0_shipment_0")
    assert ok, message
    assert "shipping_box_1" not in cell.box_poses()
    assert cell.drone_state == "collecting"
    shipment = cell.game_score().order("order_0").shipment("order_0_shipment_0")
    assert shipment.is_submitted and shipment.is_complete
    assert shipment.total == pytest.approx(3.0)               # presence + bonus + pose
    assert cell.current_score() == pytest.approx(3.0)

    cell.step()                                              # every order shipped, none left
    assert cell.competition_state in ("end_game", "done")
    cell.step()
    assert cell.competition_state == "done"
    assert "Total game score: [3]" in cell.score_report()


def test_wanted_products_order_waits_until_a_box_holds_enough(make_cell):
    cell = make_cell(WANTED_TRIAL)
    start(cell)
    assert [order.order_id for order in cell.pop_announced_orders()] == ["order_0"]
    cell.step(300)
    assert cell.pop_announced_orders() == []


def test_wanted_products_order_is_announced_when_a_box_holds_enough(make_cell):
    cell = make_cell(WANTED_TRIAL)
    put_disk_in_box(cell, "shipping_box_0", "disk_part_1", (0.1, 0.1))
    start(cell)
    assert cell.step_until(lambda: len(cell.announced_orders) == 2, 0.5)
    assert [order.order_id for order in cell.pop_announced_orders()] == ["order_0", "order_1"]


def test_submit_shipment_cheat_scores_a_box_without_shipping_it(make_cell):
    cell = make_cell("orders:\n" + ONE_DISK_ORDER)
    put_disk_in_box(cell, "shipping_box_0", "disk_part_1", (0.2, 0.0))   # 20 cm off target
    assert cell.submit_shipment("shipping_box_0", "order_0_shipment_0") == (SubmitStatus.NOT_RUNNING, 0.0)
    start(cell)
    cell.step(200)
    assert cell.box_contents("shipping_box_0")[0].name == "disk_part_1"
    assert cell.submit_shipment("shipping_box_0", "order_0_shipment_0") == (SubmitStatus.SCORED, 2.0)
    assert "shipping_box_0" in cell.box_poses()
    assert cell.submit_shipment("shipping_box_0", "order_0_shipment_0") == (SubmitStatus.ALREADY_SUBMITTED, 2.0)


def test_sensor_blackout_mutes_beams_and_cameras_for_its_duration(make_cell):
    cell = make_cell("sensor_blackout: {product_count: 1, duration: 0.5}\norders:\n" + ONE_DISK_ORDER)
    put_disk_in_box(cell, "shipping_box_0", "disk_part_1")
    assert cell.break_beams()["break_beam_bin1"] is True
    start(cell)
    assert cell.step_until(lambda: not cell.sensors_enabled, 0.3)
    assert cell.break_beams() == {}
    assert cell.logical_camera("logical_camera_bin1") is None
    assert cell.quality_control(1) is None
    assert cell.step_until(lambda: cell.sensors_enabled, 0.6)
    assert cell.break_beams()["break_beam_bin1"] is True


def test_sensor_and_frame_queries(make_cell):
    cell = make_cell()
    assert cell.break_beam_names == [f"break_beam_{pos}" for pos in layout.BELT_POSITIONS]
    assert "logical_camera_bin1" in cell.camera_names
    assert "logical_camera_belt_right_nomansland" in cell.camera_names
    assert cell.quality_control_names == ["quality_control_sensor_1", "quality_control_sensor_2"]
    with pytest.raises(SimError):
        cell.logical_camera("no_camera")
    image = cell.logical_camera("logical_camera_bin1")
    assert sorted(model.name for model in image.models) == ["disk_part_7", "disk_part_8", "disk_part_9"]
    assert cell.quality_control(1).models == []
    assert sorted(cell.bin_poses()) == list(layout.BIN_NAMES)
    assert sorted(cell.box_poses()) == ["shipping_box_0", "shipping_box_1"]
    assert cell.belt_pose()[0][2] == pytest.approx(layout.BELT_TOP_Z_M)
    assert cell.material_locations("disk_part") == list(layout.BIN_NAMES)
    poses = cell.sensor_poses()
    assert set(cell.break_beam_names + cell.camera_names + cell.quality_control_names) == set(poses)
    assert poses["break_beam_bin2"][0][1] == pytest.approx(layout.BELT_POSITION_Y_M["bin2"])
    assert cell.gripper_state() == (False, False)
    assert cell.set_gripper(True) and cell.gripper_state() == (True, False)


def test_command_arm_moves_the_rail_on_sim_time(make_cell):
    cell = make_cell()
    names, positions, _, _ = cell.joint_state()
    assert names == list(JOINT_NAMES)
    goal = list(positions)
    goal[0] = positions[0] + 0.3
    ok, message = cell.command_arm(JOINT_NAMES, [TrajectoryPoint(1.0, tuple(goal))])
    assert ok, message
    assert cell.step_until(lambda: abs(cell.joint_state()[1][0] - goal[0]) < 0.005, 3.0)
    ok, message = cell.command_arm(["no_such_joint"], [TrajectoryPoint(1.0, (0.0,))])
    assert not ok and "unknown joint" in message


class StubGripper:
    """Holds one body; records force_detach."""

    def __init__(self, body_id: int) -> None:
        self.attached_body = body_id
        self.detached = 0

    @property
    def attached(self) -> bool:
        return self.attached_body is not None

    def force_detach(self) -> None:
        self.detached += 1
        self.attached_body = None


def test_drop_challenge_drops_a_held_part_once_per_type_at_its_destination():
    client = connect(False, 0.001)
    try:
        boxes = [SimpleNamespace(name="shipping_box_0", position="bin2")]
        world = World(client, [], boxes)
        world.add_part("disk_part_1", "disk_part", (0.8, 0.3, 0.75), IDENTITY)
        world.add_part("disk_part_2", "disk_part", (0.8, 0.35, 0.85), IDENTITY)
        region = DropRegion("over_box", "shipping_box_0::box_base", (-0.3, -0.4, 0.0),
                            (0.3, 0.4, 0.5), (0.1, 0.2, 0.05), (0.0, 0.0, 0.3), "disk_part")
        gripper = StubGripper(world.parts["disk_part_1"].body_id)
        drops = DropChallenge([region], world, gripper)
        drops.update()
        assert gripper.detached == 1
        xyz, quat = to_frame(world.box_pose("shipping_box_0"), *world.part_pose("disk_part_1"))
        assert xyz == pytest.approx((0.1, 0.2, 0.05), abs=1e-6)
        assert p.getEulerFromQuaternion(quat)[2] == pytest.approx(0.3, abs=1e-6)

        gripper.attached_body = world.parts["disk_part_2"].body_id
        drops.update()
        assert gripper.detached == 1 and drops.drops == [("disk_part_1", "over_box")]
        # ARIAC runs a region in a frame that never exists (a box this trial lacks): it never fires
        nowhere = DropRegion("r", "nowhere", (0, 0, 0), (1, 1, 1), (0, 0, 0), (0, 0, 0), "disk_part")
        inactive = DropChallenge([nowhere], world, gripper)
        assert inactive.inactive_regions == ["r"]
        gripper.attached_body = world.parts["disk_part_2"].body_id
        inactive.update()
        assert inactive.drops == []
    finally:
        p.disconnect(physicsClientId=client)
