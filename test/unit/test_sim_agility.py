"""The sim's agility challenges on the agility trials (no ROS): quality control and drops into a box.

Quality control (ARIAC): the sensors over belt positions bin3 and bin5 report a faulty product
lying in a box resting under them, as type ``model``, and nothing else (good products, faulty
ones elsewhere). Drops (ARIAC's faulty gripper): a held part of the region's type that enters
the region is let go and lies at the destination, in the box frame.
"""
from __future__ import annotations

import dataclasses
import math
import os
from typing import Iterator

import numpy as np
import pybullet as p
import pytest

from agile_cell.cell import layout
from agile_cell.cell.poses import yaw_of_quat
from agile_cell.kinematics import grasp as grasp_math, motion, ur10
from agile_cell.sim.cell import Cell
from agile_cell.sim.sensors import QC_MODEL_TYPE
from agile_cell.sim.trial import load_trial
from agile_cell.sim.trial_model import BoxStart, Trial
from agile_cell.sim.world import from_frame, to_frame

TRIALS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                      "config", "trials")
IDENTITY = (0.0, 0.0, 0.0, 1.0)
SETTLE_S = 0.3


def trial(name: str) -> Trial:
    return load_trial(os.path.join(TRIALS, name))


def boxes_at(base: Trial, **positions: str) -> Trial:
    """The trial with its boxes at other belt positions (box name -> position)."""
    return dataclasses.replace(base, shipping_boxes=tuple(BoxStart(name, position)
                                                          for name, position in positions.items()))


@pytest.fixture
def qc_cell() -> Iterator[Cell]:
    """faulty_products.yaml with boxes under both QC sensors (bin3, bin5) and one between them."""
    base = trial("faulty_products.yaml")
    assert layout.QUALITY_CONTROL_POSITIONS == ("bin3", "bin5")
    cell = Cell(boxes_at(base, shipping_box_0="bin3", shipping_box_1="bin5", shipping_box_2="bin4"),
                settle_s=0.1)
    yield cell
    cell.close()


def put_in_box(cell: Cell, part: str, box: str, xy, yaw: float = 0.0) -> None:
    """Move a bin part onto a box's base (test set-up; the part then settles under physics)."""
    quat = p.getQuaternionFromEuler((0.0, 0.0, yaw))
    cell.world.teleport_part(part, *from_frame(cell.world.box_pose(box), (xy[0], xy[1], 0.002), quat))


def world_xyz(image, model):
    """A QC model's position back in world (the image pose is in the sensor frame)."""
    return p.multiplyTransforms(image.camera_xyz, image.camera_quat_xyzw, model.xyz, model.quat_xyzw)[0]


def test_quality_control_reports_a_faulty_product_in_a_box_resting_under_it(qc_cell):
    cell = qc_cell
    faulty, other = cell.trial.faulty_products
    assert (faulty, other) == ("disk_part_14", "disk_part_5")      # bin2's and bin4's middle disks
    assert cell.quality_control(1).models == [] and cell.quality_control(2).models == []   # faulty in bins
    put_in_box(cell, faulty, "shipping_box_0", (-0.09, 0.2), yaw=0.4)       # under QC 1 (bin3)
    put_in_box(cell, "disk_part_13", "shipping_box_0", (0.09, -0.2))       # a good one beside it
    cell.step(int(SETTLE_S / cell.physics_dt_s))
    assert sorted(item.name for item in cell.box_contents("shipping_box_0")) == sorted(["disk_part_13", faulty])
    image = cell.quality_control(1)
    assert [(m.type, m.name) for m in image.models] == [(QC_MODEL_TYPE, faulty)]
    assert world_xyz(image, image.models[0]) == pytest.approx(cell.part_poses()[faulty][0], abs=0.01)
    assert cell.quality_control(2).models == []
    # anywhere in the box: a faulty disk in a corner of the box under QC 2 (bin5)
    put_in_box(cell, other, "shipping_box_1", (0.15, -0.25), yaw=2.0)
    cell.step(int(SETTLE_S / cell.physics_dt_s))
    assert [(m.type, m.name) for m in cell.quality_control(2).models] == [(QC_MODEL_TYPE, other)]
    assert [m.name for m in cell.quality_control(1).models] == [faulty]


def test_quality_control_reports_nothing_for_good_products_or_boxes_elsewhere(qc_cell):
    cell = qc_cell
    put_in_box(cell, "disk_part_13", "shipping_box_1", (0.0, 0.0))         # good, under QC 2 (bin5)
    # faulty, in the box between the sensors, at the ends nearest each of them
    put_in_box(cell, "disk_part_14", "shipping_box_2", (0.0, -0.25))
    put_in_box(cell, "disk_part_5", "shipping_box_2", (0.0, 0.25))
    cell.step(int(SETTLE_S / cell.physics_dt_s))
    assert len(cell.box_contents("shipping_box_2")) == 2
    assert cell.quality_control(1).models == []
    assert cell.quality_control(2).models == []


def run_path(cell: Cell, path, until=None, grace_s: float = 1.0) -> bool:
    """Command a planned path and step until it is done (or ``until`` holds); False on timeout."""
    ok, message = cell.command_arm(ur10.JOINT_NAMES, path.points)
    assert ok, message
    start_s = cell.sim_time_s

    def done() -> bool:
        if until is not None and until():
            return True
        q = np.array(cell.joint_state()[1])
        return cell.sim_time_s >= start_s + path.duration_s and float(np.max(np.abs(q - path.end))) < 0.004

    return cell.step_until(done, path.duration_s + grace_s)


def test_a_disk_carried_into_the_drop_region_is_dropped_in_the_box_at_the_destination():
    base = trial("drop_in_box.yaml")
    (region,) = base.drop_regions
    assert (region.frame, region.product_type_to_drop) == ("shipping_box_1::box_base", "disk_part")
    cell = Cell(base, settle_s=0.3)
    try:
        rail = motion.station_rail_position("bin2")                 # box_1 rests at bin2
        cell.arm.reset_joints(motion.transport_pose(rail, motion.FACING_BINS, cell.joint_state()[1]))
        assert cell.start_competition()[0]
        cell.step()
        part = grasp_math.as_matrix(cell.part_poses()["disk_part_14"])     # bin2's middle disk
        pick = motion.plan_pick(np.array(cell.joint_state()[1]), part, "disk_part")
        assert run_path(cell, pick.approach)
        cell.set_gripper(True)
        run_path(cell, pick.descend, until=lambda: cell.gripper_state()[1], grace_s=0.3)
        assert cell.gripper_state() == (True, True)
        q = np.array(cell.joint_state()[1])
        held = motion.grasp_from_poses(ur10.suction_face_pose_world(q), cell.part_poses()["disk_part_14"],
                                       "disk_part")
        assert run_path(cell, pick.lift)
        assert cell.drop_challenge.drops == []                      # not over the box yet
        box = grasp_math.as_matrix(cell.box_poses()["shipping_box_1"])
        slot = cell.trial.orders[0].products[0]
        place = motion.plan_place(np.array(cell.joint_state()[1]),
                                  box @ grasp_math.as_matrix((slot.xyz, slot.quat_xyzw)), held, [box])
        assert run_path(cell, place.approach, until=lambda: not cell.gripper_state()[1])
        run_path(cell, place.descend, until=lambda: not cell.gripper_state()[1])
        # dropped on entering the region; suction stays on and does not take the disk again
        assert cell.drop_challenge.drops == [("disk_part_14", "into_shipping_box_1")]
        assert cell.gripper_state() == (True, False)
        assert run_path(cell, place.retreat)
        assert cell.step_until(lambda: [i.name for i in cell.box_contents("shipping_box_1")] == ["disk_part_14"], 1.0)
        cell.step(int(SETTLE_S / cell.physics_dt_s))
        (item,) = cell.box_contents("shipping_box_1")
        assert item.xyz[:2] == pytest.approx(region.destination_xyz[:2], abs=0.01)
        assert yaw_of_quat(item.quat_xyzw) == pytest.approx(region.destination_rpy[2], abs=0.05)
        assert all(math.hypot(item.xyz[0] - s.xyz[0], item.xyz[1] - s.xyz[1]) > 0.10
                   for s in cell.trial.orders[0].products)         # in no slot's place
        assert cell.gripper_state() == (True, False)
    finally:
        cell.close()
