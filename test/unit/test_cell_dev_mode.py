"""The cell's development-mode extras with physics: products spawned into a box settle where GEAR's
scoring tests expect them, submit_shipment scores a box wherever it is, boxes clear, the demo
shipment drops in, belt models appear."""
from __future__ import annotations

from typing import List

import pytest

from agile_cell.sim.cell import Cell
from agile_cell.sim.scorer import SubmitStatus
from agile_cell.sim.trial import load_trial_text

ORDER = """
options:
  spawn_extra_models: true
  start_box_at_belt_center: true
  model_type_aliases: {order_part1: piston_rod_part, order_part2: gear_part}
orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0
    shipment_count: 2
    products:
      a: {type: order_part1, pose: {xyz: [0.1, -0.2, 0], rpy: [0, 0, 0]}}
      b: {type: order_part1, pose: {xyz: [-0.1, -0.2, 0], rpy: [0, 0, 0]}}
      c: {type: order_part2, pose: {xyz: [0.15, 0.15, 0], rpy: [0, 0, 0]}}
      d: {type: order_part2, pose: {xyz: [-0.15, 0.15, 0], rpy: [0, 0, 0]}}
      e: {type: order_part2, pose: {xyz: [0.0, 0.15, 0], rpy: [0, 0, 0]}}
"""

IN_BOX_0 = """
models_to_spawn:
  shipping_box_0::box_base:
    models:
      a: {type: order_part1, pose: {xyz: [0.1, -0.2, 0.05], rpy: [0, 0, 0]}}
      b: {type: order_part1, pose: {xyz: [-0.1, -0.2, 0.05], rpy: [0, 0, 0]}}
      c: {type: order_part2, pose: {xyz: [0.15, 0.15, 0.05], rpy: [0, 0, 0]}}
      d: {type: order_part2, pose: {xyz: [-0.15, 0.15, 0.05], rpy: [0, 0, 0]}}
      e: {type: order_part2, pose: {xyz: [0.0, 0.15, 0.05], rpy: [0, 0, 0]}}
"""


@pytest.fixture
def make_cell():
    cells: List[Cell] = []

    def factory(text: str) -> Cell:
        cells.append(Cell(load_trial_text(text)))
        return cells[-1]

    yield factory
    for cell in cells:
        cell.close()


def start(cell: Cell) -> None:
    assert cell.start_competition()[0]
    cell.step(5)
    assert cell.competition_state == "go"


def test_a_perfect_spawned_shipment_scores_15_and_the_score_shows(make_cell):
    cell = make_cell(ORDER + IN_BOX_0)
    assert sorted(item.type for item in cell.box_contents("shipping_box_0")) == ["gear_part"] * 3 + [
        "piston_rod_part"] * 2
    start(cell)
    assert cell.submit_shipment("shipping_box_0", "order_0_shipment_0") == (
        SubmitStatus.SCORED, 15.0)
    assert cell.current_score() == 15.0
    assert cell.competition_state == "go"                  # the second shipment is still due
    # box 1 is in the cell, but no order has this shipment type: looked at, scores 0
    assert cell.submit_shipment("shipping_box_1", "order_1_shipment_0") == (SubmitStatus.UNKNOWN_SHIPMENT, 0.0)
    assert cell.submit_shipment("shipping_box_9", "order_0_shipment_1") == (SubmitStatus.UNKNOWN_BOX, 0.0)
    assert cell.current_score() == 15.0


def test_the_spawned_box_stays_scored_after_a_minute(make_cell):
    cell = make_cell(ORDER + IN_BOX_0)
    start(cell)
    cell.step(60000)
    assert cell.submit_shipment("shipping_box_0", "order_0_shipment_0") == (SubmitStatus.SCORED, 15.0)


def test_clear_box_takes_its_products_out(make_cell):
    cell = make_cell(ORDER + IN_BOX_0)
    assert cell.clear_box("shipping_box_0")
    assert cell.box_contents("shipping_box_0") == []
    assert not cell.clear_box("shipping_box_9")
    start(cell)
    assert cell.submit_shipment("shipping_box_0", "order_0_shipment_0") == (SubmitStatus.SCORED, 0.0)


def test_fill_demo_shipment_drops_the_first_order_into_box_0_at_the_start(make_cell):
    cell = make_cell(ORDER.replace("spawn_extra_models: true", "fill_demo_shipment: true"))
    assert cell.box_contents("shipping_box_0") == []
    start(cell)
    cell.step(1000)
    names = sorted(item.name for item in cell.box_contents("shipping_box_0"))
    assert names == ["populate_box_0|gear_part_0", "populate_box_0|gear_part_1", "populate_box_0|gear_part_2",
                     "populate_box_0|piston_rod_part_0", "populate_box_0|piston_rod_part_1"]
    assert cell.submit_shipment("shipping_box_0", "order_0_shipment_0") == (SubmitStatus.SCORED, 15.0)


def test_belt_models_appear_on_the_belt_while_it_runs(make_cell):
    cell = make_cell(ORDER + """
belt_models:
  order_part2:
    1.0: {pose: {xyz: [0.0, 0.0, 0.05], rpy: [0, 0, 0]}}
""")
    start(cell)
    assert cell.population_enabled
    cell.step(2000)
    assert "gear_part_2" not in cell.part_types()              # the belt stands: no spawn
    assert cell.set_conveyor_power(-100)[0]
    assert cell.step_until(lambda: "gear_part_2" in cell.part_types(), 1.5)
    assert cell.population_control("pause") and not cell.population_enabled
    assert not cell.population_control("jump")
