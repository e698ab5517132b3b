"""The population's policy (pure): strays, moves of the belt back, slots given up, the held part,
parts no pick reaches, and orders booked; each answers KB updates and the events the node logs."""
from __future__ import annotations

from agile_cell.actions.box_contents import Stray
from agile_cell.actions.cell_model import BeltModel
from agile_cell.actions.model_source import layout_only
from agile_cell.actions.orders import OrderBook, OrderSpec, ProductSpec, ShipmentSpec, Slot
from agile_cell.actions.part_registry import PartRecord
from agile_cell.actions.population import orders_intake
from agile_cell.actions.population.knowledge import WorldState
from agile_cell.actions.population.policy import (STUCK_AFTER_PLACES, BeltBackward, GiveUpReason, HeldPartStuck,
                                                  HeldUnknown, Level, PartUnpickable, PopulationPolicy,
                                                  SlotGivenUp, StraySeen)
from agile_cell.cell import naming
from agile_cell.planning.knowledge.items import Fact, FunctionValue, Instance, UpdateType

UPRIGHT = (0.0, 0.0, 0.0, 1.0)


def stray(name="stray_0", box="box_0", blocks="", faulty=False, part_type="disk_part") -> Stray:
    return Stray(name, box, part_type, faulty, blocks, (0.1, -0.1, 0.0), UPRIGHT)


def slot(name, box="box_0", part_type="disk_part") -> Slot:
    return Slot(name, box, "order_0_shipment_0", part_type, (0.0, 0.0, 0.0), UPRIGHT)


def part(name, part_type="disk_part", in_bin=True) -> PartRecord:
    return PartRecord(name, part_type, "bin1", (0.0, 0.0, 0.0), UPRIGHT, in_bin)


def kinds(updates):
    return [(u.update_type, u.item) for u in updates]


# ---- strays ----------------------------------------------------------------------------------

def test_a_stray_first_seen_is_added_and_reported_once():
    policy = PopulationPolicy()
    step = policy.sync_strays({"stray_0": stray(blocks="slot_1")})
    assert (UpdateType.ADD_KNOWLEDGE, Instance("stray", "stray_0")) in kinds(step.updates)
    assert step.events == (StraySeen(stray(blocks="slot_1")),)
    assert "where slot_1 goes" in step.events[0].message() and step.events[0].level is Level.WARNING
    assert policy.sync_strays({"stray_0": stray(blocks="slot_1")}) is None


def test_a_stray_that_changed_is_removed_and_added_again_without_a_new_report():
    policy = PopulationPolicy()
    policy.sync_strays({"stray_0": stray()})
    step = policy.sync_strays({"stray_0": stray(faulty=True)})
    assert (UpdateType.REMOVE_KNOWLEDGE, Instance("stray", "stray_0")) in kinds(step.updates)
    assert (UpdateType.ADD_KNOWLEDGE, Instance("stray", "stray_0")) in kinds(step.updates)
    assert step.events == ()
    assert policy.strays["stray_0"].faulty


def test_a_stray_gone_is_removed():
    policy = PopulationPolicy()
    policy.sync_strays({"stray_0": stray()})
    step = policy.sync_strays({})
    assert kinds(step.updates)[0] == (UpdateType.REMOVE_KNOWLEDGE, Instance("stray", "stray_0"))
    assert policy.strays == {}


# ---- moves of the belt back ------------------------------------------------------------------

def test_the_belt_may_move_back_while_a_box_on_it_holds_a_stray_and_no_longer_after():
    layout = layout_only()
    belt = BeltModel(layout, {"box_0": 0})
    policy = PopulationPolicy()
    with_stray = WorldState(offset=0, boxes_on_belt=frozenset({"box_0"}), box_strays={"box_0": ("stray_0",)})
    step = policy.backward_moves(with_stray, belt, [], checked=["box_0"])
    assert step.events == (BeltBackward(True),) and step.events[0].level is Level.INFO
    assert step.updates and all(u.update_type == UpdateType.ADD_KNOWLEDGE for u in step.updates)
    assert policy.backward_moves(with_stray, belt, [], checked=["box_0"]).updates == ()
    clear = WorldState(offset=0, boxes_on_belt=frozenset({"box_0"}), box_strays={"box_0": ()})
    step = policy.backward_moves(clear, belt, [], checked=["box_0"])
    assert step.events == (BeltBackward(False),)
    assert all(u.update_type == UpdateType.REMOVE_KNOWLEDGE for u in step.updates)


def test_no_box_reading_changes_nothing():
    policy = PopulationPolicy()
    assert policy.backward_moves(WorldState(), BeltModel(layout_only(), {"box_0": 0}), [], []).updates == ()


# ---- slots given up --------------------------------------------------------------------------

def test_slots_no_good_part_is_left_for_are_given_up_and_the_box_unfilled_lowered():
    policy = PopulationPolicy()
    slots = [slot("slot_0"), slot("slot_1"), slot("slot_2")]
    facts = [Fact("slot_empty", (s.name,)) for s in slots]
    result = policy.give_up(slots, facts, {"disk_part_bin1_0": part("disk_part_bin1_0")}, (), ["box_0"], {})
    given_up = [e.slot.name for e in result.events]
    assert len(given_up) == 2 and all(e.reason is GiveUpReason.SHORT for e in result.events)
    assert "insufficient products" in result.events[0].message()
    assert (UpdateType.ADD_KNOWLEDGE, FunctionValue("unfilled", ("box_0",), 1.0)) in kinds(result.updates)
    assert [s.name for s in policy.active(slots)] == [n for n in ("slot_0", "slot_1", "slot_2") if n not in given_up]
    assert policy.give_up(slots, facts, {"disk_part_bin1_0": part("disk_part_bin1_0")}, (), ["box_0"], {}) is None


def test_a_slot_a_product_no_pick_lifts_lies_in_is_given_up_and_its_stray_lies_on_no_slot():
    policy = PopulationPolicy()
    policy.sync_strays({"stray_0": stray(blocks="slot_0")})
    slots = [slot("slot_0")]
    result = policy.give_up(slots, [], {"p": part("p")}, ["slot_0"], ["box_0"],
                            {"stray_0": stray(blocks="slot_0")})
    assert result.events == (SlotGivenUp(slots[0], GiveUpReason.LOST),)
    assert "lying over" in result.events[0].message()
    assert policy.strays["stray_0"].blocks == "" and result.watch_strays["stray_0"].blocks == ""
    assert (UpdateType.ADD_KNOWLEDGE, Fact("stray_loose", ("stray_0",))) in kinds(result.updates)


def test_a_lost_slot_of_a_shipped_box_is_kept():
    policy = PopulationPolicy()
    assert policy.give_up([slot("slot_0")], [Fact("shipped", ("box_0",))], {}, ["slot_0"], ["box_0"], {}) is None


# ---- the held part ---------------------------------------------------------------------------

def test_a_held_part_no_place_takes_is_called_faulty_once_until_another_is_held():
    policy = PopulationPolicy()
    policy.on_held_type("gear_part")
    policy.places.set_places([("station_bin1", "box_0", f"offset_{i}") for i in range(STUCK_AFTER_PLACES)], [])
    assert policy.check_held() == HeldPartStuck("gear_part", STUCK_AFTER_PLACES)
    assert policy.check_held() is None
    assert policy.sensed_holding(True) == (True, naming.FAULTY_KIND, ())
    policy.on_held_type("gear_part ")
    assert policy.held_stuck
    policy.on_held_type("disk_part")
    assert not policy.held_stuck and policy.sensed_holding(True) == (True, "disk_part", ())


def test_something_held_of_no_known_type_is_left_as_the_kb_has_it():
    assert PopulationPolicy().sensed_holding(True) == (None, None, (HeldUnknown(),))
    assert PopulationPolicy().sensed_holding(False) == (False, None, ())


# ---- parts no pick reaches --------------------------------------------------------------------

def test_unreachable_parts_are_excluded_and_reported_once():
    policy = PopulationPolicy()
    events = policy.check_pickable([part("a"), part("b"), None], lambda r: "no grasp" if r.name == "a" else None)
    assert events == [PartUnpickable("a", "no grasp")]
    assert "cannot be picked by any grasp" in events[0].message()
    assert policy.check_pickable([part("a")], lambda r: "no grasp") == []
    assert policy.exclude(["a", "c"]) == [PartUnpickable("c")]
    assert policy.exclude(["c"]) == []
    assert policy.in_bin({"a": "bin1", "b": "bin1", "c": "bin2"}) == {"b": "bin1"}


# ---- orders ----------------------------------------------------------------------------------

def order(order_id, count=2):
    products = tuple(ProductSpec("disk_part", (0.1 * i, 0.0, 0.0), UPRIGHT) for i in range(count))
    return OrderSpec(order_id, (ShipmentSpec(f"{order_id}_shipment_0", products),))


def test_an_order_is_batched_once():
    batch = orders_intake.OrderBatch()
    assert batch.add(order("order_0")) and not batch.add(order("order_0")) and batch.add(order("order_1"))
    assert [o.order_id for o in batch.take()] == ["order_0", "order_1"]
    assert batch.take() == [] and not batch.add(order("order_1"))


def test_booked_orders_give_slots_then_goals():
    book = OrderBook(["box_0", "box_1"])
    taken = orders_intake.take_orders(book, [order("order_0")], shipped=[])
    assert len(taken.added) == 2 and taken.removed == () and taken.events == ()
    assert taken.boxes == {taken.added[0].box}
    slot_updates = orders_intake.slot_updates(taken)
    assert all(u.update_type == UpdateType.ADD_KNOWLEDGE for u in slot_updates)
    goals = orders_intake.goal_updates(taken, [])
    assert goals and all(u.update_type == UpdateType.ADD_GOAL for u in goals)
    assert "2 slot(s)" in orders_intake.taken_line(taken, [order("order_0")], book)


def test_a_shipment_without_a_free_box_is_reported():
    book = OrderBook(["box_0"])
    taken = orders_intake.take_orders(book, [order("order_0"), order("order_1")], shipped=[])
    assert [type(e).__name__ for e in taken.events] == ["NoFreeBox"]
    assert "order_1_shipment_0" in taken.events[0].message()
