"""The sim's agility challenges on the agility trials (no ROS): quality control and drops into a box.

Quality control (ARIAC): the sensors over belt positions bin3 and bin5 report a faulty product
lying in a box resting under them, as type ``model``, and nothing else (good products, faulty
ones elsewhere). Drops (ARIAC's faulty gripper): a held part of the region's type that enters
the region is let go and lies at the destination, in the box frame.
"""
from __future__ import annotations

import dataclasses
import os
from typing import Iterator

import pybullet as p
import pytest

from agile_cell.cell import layout
from agile_cell.sim.cell import Cell
from agile_cell.sim.sensors import QC_MODEL_TYPE
from agile_cell.sim.trial import BoxStart, Trial, load_trial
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
    assert (faulty, other) == ("disk_part_5", "disk_part_11")
    assert cell.quality_control(1).models == [] and cell.quality_control(2).models == []   # faulty in bins
    put_in_box(cell, faulty, "shipping_box_0", (-0.09, 0.2), yaw=0.4)       # under QC 1 (bin3)
    put_in_box(cell, "disk_part_4", "shipping_box_0", (0.09, -0.2))        # a good one beside it
    cell.step(int(SETTLE_S / cell.physics_dt_s))
    assert [item.name for item in cell.box_contents("shipping_box_0")] == ["disk_part_4", faulty]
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
    put_in_box(cell, "disk_part_4", "shipping_box_1", (0.0, 0.0))          # good, under QC 2 (bin5)
    # faulty, in the box between the sensors, at the ends nearest each of them
    put_in_box(cell, "disk_part_5", "shipping_box_2", (0.0, -0.25))
    put_in_box(cell, "disk_part_11", "shipping_box_2", (0.0, 0.25))
    cell.step(int(SETTLE_S / cell.physics_dt_s))
    assert len(cell.box_contents("shipping_box_2")) == 2
    assert cell.quality_control(1).models == []
    assert cell.quality_control(2).models == []
