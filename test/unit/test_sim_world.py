"""The simulated world without the arm: bins and parts, belt, break beams, cameras, drone."""
from __future__ import annotations

import math
import os
from typing import Callable, List, Tuple

import numpy as np
import pybullet as p
import pytest

from agile_cell.cell import layout
from agile_cell.sim.conveyor import Conveyor, speed_for_power, validate_power
from agile_cell.sim.drone import COLLECTED_S, COLLECTING_S, RETURNING_S, Drone, DroneState
from agile_cell.sim.sensors import (BreakBeams, LogicalCamera, SensorBlackoutTimer,
                                    default_camera_specs, quality_control_specs)
from agile_cell.sim.trial import load_trial, load_trial_text
from agile_cell.sim.world import World, bin_pose, connect, from_frame, to_frame

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_TRIAL = os.path.join(REPO_ROOT, "config", "trials", "default.yaml")
DT_S = 0.001
IDENTITY = (0.0, 0.0, 0.0, 1.0)


def boxes_trial(**positions: str):
    """A trial without bin parts and with the given boxes (name=position)."""
    lines = "\n".join(f"  {name}: {position}" for name, position in positions.items())
    return load_trial_text(f"shipping_boxes:\n{lines}\n")


class Rig:
    """World + belt + beams stepped like the Cell does, without the arm."""

    def __init__(self, trial) -> None:
        self.client = connect(False, DT_S)
        self.world = World(self.client, trial.bin_parts, trial.shipping_boxes, trial.faulty_products)
        self.conveyor = Conveyor(self.client, self.world.belt_id, self.world.is_loose, DT_S,
                                 is_guided=self.world.is_box)
        self.conveyor.set_enabled(True)
        self.beams = BreakBeams(self.client)
        self.steps = 0
        self.beams.sample(0.0)

    @property
    def now_s(self) -> float:
        return self.steps * DT_S

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.conveyor.apply()
            p.stepSimulation(physicsClientId=self.client)
            self.steps += 1
            self.beams.update(self.now_s)

    def run(self, duration_s: float) -> None:
        self.step(int(round(duration_s / DT_S)))

    def step_until(self, condition: Callable[[], bool], timeout_s: float) -> bool:
        deadline = self.steps + int(timeout_s / DT_S)
        while not condition():
            if self.steps >= deadline:
                return False
            self.step()
        return True

    def box_y(self, name: str) -> float:
        return self.world.box_pose(name)[0][1]

    def put_in_box(self, box: str, name: str, part_type: str, xy: Tuple[float, float],
                   yaw: float = 0.0) -> None:
        """Test set-up: a part lying on the box base at (x, y) of the box frame."""
        quat = p.getQuaternionFromEuler((0.0, 0.0, yaw))
        xyz, q = from_frame(self.world.box_pose(box), (xy[0], xy[1], 0.0005), quat)
        self.world.add_part(name, part_type, xyz, q)

    def close(self) -> None:
        p.disconnect(physicsClientId=self.client)


@pytest.fixture
def make_rig():
    rigs: List[Rig] = []

    def factory(trial) -> Rig:
        rigs.append(Rig(trial))
        return rigs[-1]

    yield factory
    for rig in rigs:
        rig.close()


def distance(a, b) -> float:
    return math.dist(a, b)


# ---- bins and parts -------------------------------------------------------------------------
def test_default_trial_puts_fifteen_disks_in_the_bins_and_they_stay_there(make_rig):
    trial = load_trial(DEFAULT_TRIAL)
    rig = make_rig(trial)
    start = {name: rig.world.part_pose(name)[0] for name in rig.world.parts}
    rig.world.settle(2.0, DT_S)

    assert len(rig.world.parts) == 15
    for placement in trial.bin_parts:
        xyz, quat = rig.world.part_pose(placement.name)
        assert rig.world.bin_of_point(xyz) == placement.bin
        assert distance(xyz, start[placement.name]) < 0.005
        in_bin, _ = to_frame(bin_pose(placement.bin), xyz, quat)
        assert abs(in_bin[2]) < 0.003          # lying on the tilted floor
    assert rig.world.material_locations("disk_part") == list(layout.BIN_NAMES)
    assert rig.world.material_locations("gear_part") == []


def test_a_disk_dropped_on_a_disk_asleep_in_a_bin_comes_to_rest_on_top_of_it(make_rig):
    # the bins may sleep like the parts on them (World: so Bullet skips the resting pairs);
    # whatever moves still collides with both
    trial = load_trial(DEFAULT_TRIAL)
    rig = make_rig(trial)
    rig.run(4.0)                                   # every disk at rest long enough to sleep
    name = trial.bin_parts[0].name
    frame = bin_pose(trial.bin_parts[0].bin)
    below = to_frame(frame, *rig.world.part_pose(name))[0]
    rig.world.add_part("disk_part_99", "disk_part", from_frame(frame, (below[0], below[1], 0.1), IDENTITY)[0],
                       frame[1])
    rig.run(2.0)

    lower = to_frame(frame, *rig.world.part_pose(name))[0]
    upper = to_frame(frame, *rig.world.part_pose("disk_part_99"))[0]
    assert lower[2] == pytest.approx(0.0, abs=0.003) and distance(lower, below) < 0.005
    assert upper[2] == pytest.approx(rig.world.parts[name].shape.height_m, abs=0.003)
    assert distance(upper[:2], lower[:2]) < 0.02


def test_bin_frame_x_points_toward_the_rail_and_floor_descends_toward_it():
    (x0, _, z0), quat = bin_pose("bin3")
    toward_rail, _ = from_frame(((x0, 0.0, z0), quat), (0.2, 0.0, 0.0), IDENTITY)
    assert toward_rail[0] > x0 and toward_rail[2] < z0


# ---- conveyor ---------------------------------------------------------------------------------
@pytest.mark.parametrize("power, accepted", [(30, False), (49.9, False), (50, True), (-50, True),
                                              (100, True), (-100, True), (0, True), (100.5, False)])
def test_belt_power_rule_is_ariacs(power, accepted):
    assert validate_power(power)[0] is accepted


def test_belt_refuses_power_while_disabled_and_negative_power_moves_toward_plus_y(make_rig):
    rig = make_rig(boxes_trial(shipping_box_0="bin1"))
    rig.conveyor.set_enabled(False)
    ok, message = rig.conveyor.set_power(50)
    assert not ok and "disabled" in message
    rig.conveyor.set_enabled(True)
    assert rig.conveyor.set_power(30)[0] is False
    assert rig.conveyor.set_power(50)[0]
    assert speed_for_power(-100) == pytest.approx(0.2)
    assert speed_for_power(50) == pytest.approx(-0.1)


def test_full_negative_power_carries_both_boxes_and_their_contents_toward_plus_y(make_rig):
    rig = make_rig(boxes_trial(shipping_box_0="bin1", shipping_box_1="bin2"))
    rig.put_in_box("shipping_box_0", "disk_part_1", "disk_part", (0.1, 0.15), yaw=0.4)
    rig.run(0.2)                                       # the disk settles on the base
    box_frame = rig.world.box_pose("shipping_box_0")
    disk_in_box = to_frame(box_frame, *rig.world.part_pose("disk_part_1"))[0]

    assert rig.conveyor.set_power(-100)[0]
    rig.run(0.5)                                       # past the 0.1 s speed ramp
    start = {box: rig.box_y(box) for box in rig.world.box_ids}
    rig.run(2.0)
    for box in rig.world.box_ids:
        speed = (rig.box_y(box) - start[box]) / 2.0
        assert speed == pytest.approx(0.2, rel=0.05)
        xyz, _ = rig.world.box_pose(box)
        assert abs(xyz[0] - layout.BELT_X_M) < 0.002
    moved_disk = to_frame(rig.world.box_pose("shipping_box_0"), *rig.world.part_pose("disk_part_1"))[0]
    rig.conveyor.set_power(0)
    rig.run(0.5)
    stopped_disk = to_frame(rig.world.box_pose("shipping_box_0"), *rig.world.part_pose("disk_part_1"))[0]
    assert distance(moved_disk, disk_in_box) < 0.01
    assert distance(stopped_disk, disk_in_box) < 0.01
    assert [item.name for item in rig.world.box_contents("shipping_box_0")] == ["disk_part_1"]


def test_a_box_left_to_rest_on_the_stopped_belt_rides_it_with_its_contents_when_it_starts(make_rig):
    # a box and its contents at rest fall asleep (World: 2 s), and the belt must still carry them
    rig = make_rig(boxes_trial(shipping_box_0="bin1"))
    rig.put_in_box("shipping_box_0", "disk_part_1", "disk_part", (0.1, 0.15), yaw=0.4)
    rig.run(4.0)
    disk_in_box = to_frame(rig.world.box_pose("shipping_box_0"), *rig.world.part_pose("disk_part_1"))[0]
    start_y = rig.box_y("shipping_box_0")

    assert rig.conveyor.set_power(-100)[0]
    rig.run(1.0)
    assert rig.box_y("shipping_box_0") - start_y == pytest.approx(0.2 * 0.95, abs=0.02)
    moved_disk = to_frame(rig.world.box_pose("shipping_box_0"), *rig.world.part_pose("disk_part_1"))[0]
    assert distance(moved_disk, disk_in_box) < 0.01


def test_a_box_reaching_the_belt_end_stops_there(make_rig):
    rig = make_rig(boxes_trial(shipping_box_0="right_nomansland"))
    rig.conveyor.set_power(-100)
    rig.run(3.5)                                        # 0.49 m to go at 0.2 m/s
    (x, y, z), quat = rig.world.box_pose("shipping_box_0")
    assert y + layout.SHIPPING_BOX_OUTER_M[1] / 2 == pytest.approx(layout.BELT_Y_MAX_M, abs=0.006)
    assert z == pytest.approx(layout.BELT_TOP_Z_M + layout.SHIPPING_BOX_BASE_THICKNESS_M, abs=0.002)
    assert abs(quat[2]) < 0.01                          # no yaw


@pytest.mark.parametrize("rest_s", [0.0, 4.0])        # 4 s: the box sleeps when it is bumped
def test_belt_guides_a_bumped_box_back_to_its_lane_and_orientation(make_rig, rest_s):
    rig = make_rig(boxes_trial(shipping_box_0="bin3"))
    rig.run(rest_s)
    box_id = rig.world.box_ids["shipping_box_0"]
    (x, y, z), _ = rig.world.box_pose("shipping_box_0")
    p.resetBasePositionAndOrientation(box_id, (x + 0.04, y, z), p.getQuaternionFromEuler((0, 0, 0.15)),
                                      physicsClientId=rig.client)      # as if the arm had bumped it
    rig.run(1.0)
    (x, y_after, _), quat = rig.world.box_pose("shipping_box_0")
    assert x == pytest.approx(layout.BELT_X_M, abs=0.002)
    assert abs(p.getEulerFromQuaternion(quat)[2]) < 0.005
    assert y_after == pytest.approx(y, abs=0.002)


# ---- break beams -------------------------------------------------------------------------------
@pytest.mark.parametrize("power, box, target", [(-100, "shipping_box_0", "bin2"),
                                                (-50, "shipping_box_0", "bin2"),
                                                (100, "shipping_box_1", "bin1"),
                                                (50, "shipping_box_0", "left_nomansland")])
def test_stopping_on_the_beam_of_the_next_position_centres_the_box(make_rig, power, box, target):
    rig = make_rig(boxes_trial(shipping_box_0="bin1", shipping_box_1="bin2"))
    beam = f"break_beam_{target}"
    initially = rig.beams.states
    assert initially["break_beam_bin1"] and initially["break_beam_bin2"]
    assert not initially["break_beam_bin3"] and not initially["break_beam_left_nomansland"]

    rig.conveyor.set_power(power)
    assert rig.step_until(lambda: not rig.beams.states["break_beam_bin1"], 1.0)
    assert rig.step_until(lambda: rig.beams.states[beam], 10.0)
    rig.conveyor.set_power(0)
    assert rig.step_until(lambda: rig.conveyor.is_stopped, 1.0)
    rig.run(0.2)

    assert rig.box_y(box) == pytest.approx(layout.BELT_POSITION_Y_M[target], abs=0.02)
    assert rig.beams.states[beam]


def test_beam_reports_nothing_for_a_box_half_way_between_positions(make_rig):
    rig = make_rig(boxes_trial(shipping_box_0="bin1"))
    rig.conveyor.set_power(-100)
    half_way_y = (layout.BELT_POSITION_Y_M["bin1"] + layout.BELT_POSITION_Y_M["bin2"]) / 2
    assert rig.step_until(lambda: rig.box_y("shipping_box_0") >= half_way_y, 5.0)
    rig.beams.sample(rig.now_s)
    assert not any(rig.beams.states.values())


# ---- cameras ------------------------------------------------------------------------------------
def test_bin_camera_reports_its_bins_parts_at_their_world_poses(make_rig):
    trial = load_trial(DEFAULT_TRIAL)
    rig = make_rig(trial)
    specs = {spec.name: spec for spec in default_camera_specs()}
    camera = LogicalCamera(specs["logical_camera_bin3"], np.random.default_rng(3))
    image = camera.image(rig.world.scene_objects())

    expected = {part.name for part in trial.parts_in_bin("bin3")}
    assert {model.name for model in image.models} == expected
    for model in image.models:
        assert model.type == "disk_part"
        world_xyz, world_quat = from_frame(image.camera_pose, model.xyz, model.quat_xyzw)
        true_xyz, true_quat = rig.world.part_pose(model.name)
        assert distance(world_xyz, true_xyz) < 0.006    # 3 x sigma 0.001 per axis, generously
        assert abs(sum(a * b for a, b in zip(world_quat, true_quat))) > math.cos(0.05)


def test_belt_camera_sees_the_box_and_what_is_in_it(make_rig):
    rig = make_rig(boxes_trial(shipping_box_0="bin2", shipping_box_1="bin3"))
    rig.put_in_box("shipping_box_0", "gear_part_1", "gear_part", (-0.1, 0.25))
    specs = {spec.name: spec for spec in default_camera_specs()}
    camera = LogicalCamera(specs["logical_camera_belt_bin2"], np.random.default_rng(0))
    seen = {(model.type, model.name) for model in camera.image(rig.world.scene_objects()).models}
    assert seen == {("shipping_box", "shipping_box_0"), ("gear_part", "gear_part_1")}


def test_quality_control_sensor_reports_only_faulty_products_as_model(make_rig):
    rig = make_rig(boxes_trial(shipping_box_0="bin3"))
    rig.put_in_box("shipping_box_0", "disk_part_1", "disk_part", (0.1, 0.1))
    rig.put_in_box("shipping_box_0", "disk_part_2", "disk_part", (-0.1, -0.1))
    qc_1 = quality_control_specs()[0]
    assert qc_1.name == "quality_control_sensor_1"
    sensor = LogicalCamera(qc_1, np.random.default_rng(0), report_names=["disk_part_2"],
                           reported_type="model")
    models = sensor.image(rig.world.scene_objects()).models
    assert [(model.type, model.name) for model in models] == [("model", "disk_part_2")]


def test_sensor_blackout_starts_once_at_the_product_count_and_lasts_its_duration():
    blackout = SensorBlackoutTimer(product_count=2, duration_s=10.0)
    blackout.update(1.0, 1)
    assert not blackout.active(1.0)
    blackout.update(2.0, 2)
    assert blackout.active(2.0) and blackout.active(11.9)
    assert not blackout.active(12.0)
    blackout.update(20.0, 3)
    assert not blackout.active(20.0)


# ---- box contents and drone -------------------------------------------------------------------------
def test_box_contents_count_parts_on_the_base_but_not_parts_stacked_on_parts(make_rig):
    rig = make_rig(boxes_trial(shipping_box_0="bin2"))
    rig.put_in_box("shipping_box_0", "disk_part_1", "disk_part", (0.05, -0.1), yaw=0.3)
    rig.run(0.2)
    disk_top, quat = from_frame(rig.world.box_pose("shipping_box_0"), (0.05, -0.1, 0.024), IDENTITY)
    rig.world.add_part("gear_part_1", "gear_part", disk_top, quat)
    rig.run(0.3)

    contents = rig.world.box_contents("shipping_box_0")
    assert [item.name for item in contents] == ["disk_part_1"]
    item = contents[0]
    assert item.xyz[0] == pytest.approx(0.05, abs=0.003) and item.xyz[1] == pytest.approx(-0.1, abs=0.003)
    assert item.xyz[2] == pytest.approx(0.0, abs=0.002)
    assert 2 * math.atan2(item.quat_xyzw[2], item.quat_xyzw[3]) == pytest.approx(0.3, abs=0.01)
    assert not item.is_faulty


def test_drone_ships_the_box_waiting_at_right_nomansland(make_rig):
    rig = make_rig(boxes_trial(shipping_box_0="bin5", shipping_box_1="right_nomansland"))
    rig.put_in_box("shipping_box_1", "disk_part_1", "disk_part", (0.0, 0.0))
    rig.run(0.2)
    submitted = []

    def submit(shipment_type, contents, time_s) -> bool:
        submitted.append((shipment_type, [item.name for item in contents], time_s))
        return True

    drone = Drone(rig.world, rig.conveyor, submit)
    assert drone.waiting_box() == "shipping_box_1"
    rig.conveyor.set_power(-50)
    rig.step(10)
    ok, message = drone.ship("order_0_shipment_0", rig.now_s)
    assert not ok and "stopped" in message
    rig.conveyor.set_power(0)
    assert rig.step_until(lambda: rig.conveyor.is_stopped, 1.0)

    ok, message = drone.ship("order_0_shipment_0", rig.now_s)
    assert ok, message
    assert submitted == [("order_0_shipment_0", ["disk_part_1"], rig.now_s)]
    assert "shipping_box_1" not in rig.world.box_ids and "disk_part_1" not in rig.world.parts
    assert drone.state == DroneState.COLLECTING
    assert drone.ship("order_1_shipment_0", rig.now_s)[0] is False

    start_s = rig.now_s
    for state, after_s in ((DroneState.COLLECTED, COLLECTING_S),
                           (DroneState.RETURNING, COLLECTING_S + COLLECTED_S),
                           (DroneState.READY_TO_COLLECT, COLLECTING_S + COLLECTED_S + RETURNING_S)):
        drone.update(start_s + after_s + 0.01)
        assert drone.state == state
    ok, message = drone.ship("order_1_shipment_0", start_s + 20.0)
    assert not ok and "no shipping box" in message


def test_drone_removes_a_box_of_an_unknown_shipment_type_unscored(make_rig):
    rig = make_rig(boxes_trial(shipping_box_0="right_nomansland"))
    drone = Drone(rig.world, rig.conveyor, lambda shipment_type, contents, time_s: False)
    ok, message = drone.ship("no_such_shipment", 0.0)
    assert ok and "unscored" in message
    assert rig.world.box_ids == {}
