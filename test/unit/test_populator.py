"""The population's sequence of reads and updates (no ROS: fake sensors and knowledge base)."""
from __future__ import annotations

from types import SimpleNamespace
from typing import Dict, List

import pytest

from agile_cell.actions.cell_model import Durations
from agile_cell.actions.errors import PopulationError
from agile_cell.actions.model_source import layout_only
from agile_cell.actions.orders import OrderSpec, ProductSpec, ShipmentSpec
from agile_cell.actions.part_registry import PartSighting
from agile_cell.actions.population.box_reader import BoxesRead
from agile_cell.actions.population.policy import Event, Level, Note
from agile_cell.actions.population.populator import Populator
from agile_cell.cell import layout as cell_layout
from agile_cell.planning.knowledge.items import Fact, Instance, UpdateType

UPRIGHT = (0.0, 0.0, 0.0, 1.0)
LAYOUT = layout_only()
BOX_Y = {"shipping_box_0": LAYOUT.belt_position_y_m[LAYOUT.belt_positions[0]]}


class FakeKb:
    """Keeps the facts it is sent (``facts("")``: all of them) and every batch of updates."""

    def __init__(self) -> None:
        self.batches: List[list] = []
        self.refuse = False
        self.known: Dict[Fact, None] = {}

    def update(self, updates):
        self.batches.append(list(updates))
        for update in updates:
            if isinstance(update.item, Fact) and update.update_type == UpdateType.ADD_KNOWLEDGE:
                self.known[update.item] = None
            elif isinstance(update.item, Fact) and update.update_type == UpdateType.REMOVE_KNOWLEDGE:
                self.known.pop(update.item, None)
        return not self.refuse

    def facts(self, predicate):
        return [fact for fact in self.known if not predicate or fact.predicate == predicate]


def fake_sensors(products_in_box: int = 0):
    boxes = SimpleNamespace(read=lambda *args: BoxesRead(), peek=lambda *args: None,
                            watch=SimpleNamespace(strays={}, lost_slots=lambda: set()),
                            product_counts={"shipping_box_0": products_in_box})
    io = SimpleNamespace(joint_positions=lambda: [next(iter(LAYOUT.stations.values()))] + [0.0] * 6,
                         gripper_state=lambda: (True, False), conveyor_power=lambda: 0.0)
    sightings = [PartSighting("disk_part", "bin1", (-0.775, cell_layout.BIN_Y_M["bin1"], 0.75), UPRIGHT)]
    return SimpleNamespace(io=io, boxes=boxes, bin_sightings=lambda since_s, timeout_s=1.0: list(sightings),
                           box_frames=lambda names: {b: ((0.0, y, 0.0), UPRIGHT) for b, y in BOX_Y.items()
                                                     if b in names},
                           belt_still=lambda: True)


def durations() -> Durations:
    move = {(a, b): 1.0 for a in LAYOUT.stations for b in LAYOUT.stations if a != b}
    return Durations(move, {}, {}, {n: 4.0 * n for n in range(1, 8)}, 10.5, {}, {s: 2.0 for s in LAYOUT.stations})


def populator(kb: FakeKb, events: List[Event], products_in_box: int = 0) -> Populator:
    return Populator(LAYOUT, durations(), fake_sensors(products_in_box), kb, publish=lambda model: None,
                     report=events.append, clock=lambda: 100.0, pick_problem=lambda record: None)


def test_the_first_fill_sends_the_cell_then_the_sensed_state_and_checks_empty_boxes():
    kb, events = FakeKb(), []
    population = populator(kb, events)
    population.fill_static(population.sensors.box_frames(list(BOX_Y)))
    static = kb.batches[0]
    added = [u.item for u in static if u.update_type == UpdateType.ADD_KNOWLEDGE]
    assert Instance("shippingbox", "shipping_box_0") in added
    assert static[-1].update_type == UpdateType.ADD_METRIC
    assert list(population.registry.records) == ["disk_part_bin1_0"]
    population.fill_sensed(population.world_state(100.0))
    assert [u.item for u in kb.batches[-1]] == [Fact("checked", ("shipping_box_0",))]
    assert isinstance(events[-1], Note) and events[-1].message().startswith("ready, every kind of fact sensed")


def test_a_box_with_products_is_not_checked():
    kb, events = FakeKb(), []
    population = populator(kb, events, products_in_box=1)
    population.fill_static(population.sensors.box_frames(list(BOX_Y)))
    population.fill_sensed(population.world_state(100.0))
    assert kb.batches[-1] == []


def test_a_refusing_knowledge_base_stops_the_fill_naming_what_it_refused():
    kb, events = FakeKb(), []
    kb.refuse = True
    with pytest.raises(PopulationError, match="the cell's objects and static facts"):
        populator(kb, events).fill_static(fake_sensors().box_frames(list(BOX_Y)))


def test_an_order_adds_its_slots_then_its_goals_and_gives_up_what_no_part_is_left_for():
    kb, events = FakeKb(), []
    population = populator(kb, events)
    population.fill_static(population.sensors.box_frames(list(BOX_Y)))
    population.fill_sensed(population.world_state(100.0))
    products = tuple(ProductSpec("disk_part", (0.1 * i, 0.0, 0.0), UPRIGHT) for i in range(2))
    sent = len(kb.batches)
    population.take_orders([OrderSpec("order_0", (ShipmentSpec("order_0_shipment_0", products),))])
    slots, goals = kb.batches[sent], kb.batches[sent + 1]
    assert {u.item for u in slots if isinstance(u.item, Instance) and u.item.type == "slot"} == {
        Instance("slot", "order_0_shipment_0_p0"), Instance("slot", "order_0_shipment_0_p1")}
    assert any(u.update_type == UpdateType.ADD_GOAL for u in goals)
    given_up = [e for e in events if "insufficient products" in e.message()]
    assert len(given_up) == 1 and given_up[0].level is Level.WARNING
    assert len(population.active_slots()) == 1
    assert events[-1].message().startswith("2 slot(s) and ")
