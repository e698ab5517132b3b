"""Knowledge population (pure): names, belt offsets, part registry, orders, sensed state -> KB items."""
import math
import os
import shutil
import subprocess

import pytest

from agile_cell.cell import naming
from agile_cell.actions.cell_model import BeltModel, CellLayout, Durations
from agile_cell.actions.errors import PopulationError
from agile_cell.cell.poses import compose, invert, relative, rotate_vector, rpy_to_quat, yaw_of_quat
from agile_cell.actions.orders import OrderBook, OrderSpec, ProductSpec, ShipmentSpec
from agile_cell.actions.part_registry import PartRegistry, PartSighting, nearest_sighting
from agile_cell.actions.population.knowledge import (
    WorldState, add_updates, fact_updates, order_knowledge, part_knowledge, sensed_knowledge,
    sensed_updates, static_knowledge, total_time_metric)
from agile_cell.actions.sensing import CameraView, bin_sightings, box_products, filled_slots
from agile_cell.planning.knowledge.items import Fact, Update, UpdateType
from agile_cell.planning.knowledge.problem_writer import snapshot_from_store, write_problem_text
from agile_cell.planning.knowledge.store import KnowledgeStore
from agile_cell.planning.pddl.parser import load_domain
from agile_cell.cell import layout as cell_layout

DOMAIN_PATH = os.path.join(os.path.dirname(__file__), "..", "..", "pddl", "domain.pddl")
IDENTITY_QUAT = (0.0, 0.0, 0.0, 1.0)
BINS = cell_layout.BIN_NAMES
POSITIONS = cell_layout.BELT_POSITIONS


def paper_layout():
    """Stations beside each bin; each reaches its bin and the box positions beside and next to it."""
    stations = {naming.station_name(b): cell_layout.BIN_Y_M[b] - cell_layout.RAIL_Y_CENTER_M for b in BINS}
    can_pick = frozenset((naming.station_name(b), b) for b in BINS)
    can_place = frozenset((naming.station_name(b), POSITIONS[j])
                          for i, b in enumerate(BINS, start=1) for j in (i - 1, i, i + 1))
    return CellLayout(BINS, stations, POSITIONS, cell_layout.BELT_POSITION_Y_M, can_pick, can_place)


def durations(layout):
    move = {(a, b): 0.5 + abs(layout.stations[a] - layout.stations[b])
            for a in layout.stations for b in layout.stations if a != b}
    return Durations(move, {k: 3.0 for k in layout.can_pick}, {k: 3.5 for k in layout.can_place},
                     {n: 4.05 * n + 0.2 for n in range(1, 8)}, 10.5,
                     {k: 3.8 for k in layout.can_place}, {s: 2.0 for s in layout.stations}, 0.6)


def disk_sightings(bins=BINS):
    return [PartSighting("disk_part", b, (-0.775, cell_layout.BIN_Y_M[b] + dy, 0.75), IDENTITY_QUAT)
            for b in bins for dy in (0.18, -0.18, 0.0)]


def six_disk_order(order_id):
    products = tuple(ProductSpec("disk_part", (0.09 * (1 - 2 * (i % 2)), -0.2 + 0.2 * (i // 2), 0.0),
                                 IDENTITY_QUAT) for i in range(6))
    return OrderSpec(order_id, (ShipmentSpec(f"{order_id}_shipment_0", products),))


# ---- names -------------------------------------------------------------------------------------

def test_offset_names_round_trip_and_match_the_fixed_scheme():
    assert [naming.offset_name(k) for k in (-2, -1, 0, 1)] == [
        "belt_offset_m2", "belt_offset_m1", "belt_offset_0", "belt_offset_1"]
    for k in range(-6, 7):
        assert naming.offset_value(naming.offset_name(k)) == k
    with pytest.raises(ValueError):
        naming.offset_value("bin1")


def test_object_names():
    assert naming.station_name("bin3") == "station_bin3"
    assert naming.station_bin("station_bin3") == "bin3"
    assert naming.part_name("disk_part", "bin1", 0) == "disk_part_bin1_0"
    assert naming.part_type_of("piston_rod_part_bin4_2") == "piston_rod_part"
    assert naming.slot_name("Order_0_Shipment_0", 1) == "order_0_shipment_0_p1"


# ---- belt model ------------------------------------------------------------------------------------

def test_offsets_keep_the_leftmost_box_on_the_positions():
    belt = BeltModel(paper_layout(), {"shipping_box_0": 1, "shipping_box_1": 2})
    assert belt.offsets == (-1, 0, 1, 2, 3, 4, 5)
    assert belt.ship_offset("shipping_box_1") == 4
    assert belt.ship_offset("shipping_box_0") == 5
    assert belt.boxes_right_to_left() == ["shipping_box_1", "shipping_box_0"]


def test_offset_limit_rises_as_boxes_are_shipped():
    belt = BeltModel(paper_layout(), {"a": 0, "b": 3, "c": 4})
    assert belt.max_offset(["a", "b", "c"]) == 2
    assert belt.max_offset(["a", "b"]) == 3
    assert belt.max_offset(["a"]) == 6
    assert belt.max_offset(["a", "b", "c"]) + belt.ship_gain("c") == belt.max_offset(["a", "b"])
    assert belt.max_offset(["a", "b"]) + belt.ship_gain("b") == belt.max_offset(["a"])
    assert belt.ship_gain("a") == 0


def test_sensed_offset_from_box_positions():
    layout = paper_layout()
    belt = BeltModel(layout, {"shipping_box_0": 1, "shipping_box_1": 2})
    y = cell_layout.BELT_POSITION_Y_M
    assert belt.sensed_offset({"shipping_box_0": y["bin3"] - 0.01, "shipping_box_1": y["bin4"]}) == 2
    assert belt.sensed_offset({"shipping_box_0": y["bin5"] + 0.3}) == 4   # only one box left, between
    assert belt.sensed_offset({}) is None


def test_two_boxes_at_one_position_are_refused():
    with pytest.raises(PopulationError):
        BeltModel(paper_layout(), {"a": 1, "b": 1})


# ---- static knowledge ----------------------------------------------------------------------------------

def test_static_knowledge_of_the_paper_cell():
    layout = paper_layout()
    belt = BeltModel(layout, {"shipping_box_0": 1, "shipping_box_1": 2})
    knowledge = static_knowledge(layout, belt, durations(layout), ["disk_part"])
    names = {(i.type, i.name) for i in knowledge.instances}
    assert ("arm", "ur10") in names and ("offset", "belt_offset_m1") in names
    assert ("offset", "belt_offset_5") in names and ("offset", "belt_offset_6") not in names
    facts = set(knowledge.facts)
    assert Fact("can_ship", ("shipping_box_1", "belt_offset_4")) in facts
    assert Fact("can_ship", ("shipping_box_0", "belt_offset_5")) in facts
    assert len([f for f in facts if f.predicate == "can_ship"]) == 2
    # box 0 starts beside bin1: at offset 0 station_bin1 reaches it, station_bin3 does not
    assert Fact("can_place", ("station_bin1", "shipping_box_0", "belt_offset_0")) in facts
    assert Fact("can_place", ("station_bin3", "shipping_box_0", "belt_offset_0")) not in facts
    assert Fact("can_place", ("station_bin3", "shipping_box_0", "belt_offset_2")) in facts
    assert Fact("belt_can_move", ("belt_offset_m1", "belt_offset_5")) in facts
    assert Fact("belt_can_move", ("belt_offset_2", "belt_offset_1")) not in facts   # only for repairs
    functions = {(f.function, f.args): f.value for f in knowledge.functions}
    assert functions[("belt_duration", ("belt_offset_0", "belt_offset_2"))] == pytest.approx(8.3)
    assert functions[("belt_duration", ("belt_offset_2", "belt_offset_0"))] == pytest.approx(8.3)
    assert functions[("offset_value", ("belt_offset_m1",))] == -1
    assert functions[("ship_gain", ("shipping_box_1",))] == 1
    assert functions[("ship_duration", ())] == 10.5
    assert ("place_duration", ("station_bin1", "shipping_box_0", "belt_offset_0")) in functions


def test_a_missing_duration_is_reported():
    layout = paper_layout()
    belt = BeltModel(layout, {"shipping_box_0": 1})
    incomplete = Durations({}, {}, {}, {1: 4.0}, 10.0)
    with pytest.raises(PopulationError, match="no place duration"):
        static_knowledge(layout, belt, incomplete, ["disk_part"])


# ---- parts ------------------------------------------------------------------------------------------------

def test_parts_are_named_per_bin_in_a_stable_order():
    registry = PartRegistry()
    names = registry.update(disk_sightings(["bin1", "bin2"]))
    assert names == ["disk_part_bin1_0", "disk_part_bin1_1", "disk_part_bin1_2",
                     "disk_part_bin2_0", "disk_part_bin2_1", "disk_part_bin2_2"]
    y = cell_layout.BIN_Y_M["bin1"]
    assert registry.get("disk_part_bin1_0").xyz[1] == pytest.approx(y - 0.18)   # -y first
    again = PartRegistry()
    again.update(list(reversed(disk_sightings(["bin1", "bin2"]))))
    assert again.records == registry.records


def test_a_part_that_fell_back_keeps_its_name_and_takes_the_sensed_pose():
    registry = PartRegistry()
    registry.update(disk_sightings(["bin2"]))
    registry.mark_removed("disk_part_bin2_1")
    moved = [s if abs(s.xyz[1] - cell_layout.BIN_Y_M["bin2"]) > 0.01 else
             PartSighting(s.type, s.bin, (s.xyz[0] + 0.03, s.xyz[1] - 0.04, s.xyz[2]), s.quat)
             for s in disk_sightings(["bin2"])]
    assert registry.update(moved) == []
    record = registry.get("disk_part_bin2_1")
    assert record.in_bin and record.xyz[0] == pytest.approx(-0.745)


def test_a_picked_part_leaves_its_bin_and_an_unknown_part_gets_a_new_name():
    registry = PartRegistry()
    registry.update(disk_sightings(["bin1"]))
    remaining = disk_sightings(["bin1"])[:2]
    registry.update(remaining, bins_seen=["bin1"])
    assert sorted(registry.in_bin()) == ["disk_part_bin1_0", "disk_part_bin1_2"]
    extra = PartSighting("gear_part", "bin1", (-0.7, -0.49, 0.75), IDENTITY_QUAT)
    assert registry.update(remaining + [extra], bins_seen=["bin1"]) == ["gear_part_bin1_0"]


def test_the_sensed_part_nearest_the_registered_pose_is_chosen():
    registry = PartRegistry()
    registry.update(disk_sightings(["bin3"]))
    record = registry.get("disk_part_bin3_1")
    shifted = PartSighting("disk_part", "bin3", (record.xyz[0] + 0.03, record.xyz[1] - 0.04, 0.75),
                           IDENTITY_QUAT)
    others = [s for s in disk_sightings(["bin3"]) if abs(s.xyz[1] - record.xyz[1]) > 0.01]
    assert nearest_sighting(record, others + [shifted]) == shifted
    assert nearest_sighting(record, others + [shifted], max_distance_m=0.01) is None


# ---- orders -------------------------------------------------------------------------------------------------

def test_the_first_shipment_goes_to_the_box_nearest_the_drone():
    book = OrderBook(["shipping_box_1", "shipping_box_0"])
    added, removed = book.add_order(six_disk_order("order_0"))
    assert removed == [] and len(added) == 6
    assert {s.box for s in added} == {"shipping_box_1"}
    book.add_order(six_disk_order("order_1"))
    assert book.box_of_shipment == {"order_0_shipment_0": "shipping_box_1",
                                    "order_1_shipment_0": "shipping_box_0"}
    assert book.slots()[0].name == "order_0_shipment_0_p0"
    assert book.slots()[0].box == "shipping_box_1"


def test_an_update_replaces_the_products_of_an_unshipped_shipment():
    book = OrderBook(["shipping_box_1", "shipping_box_0"])
    book.add_order(six_disk_order("order_0"))
    update = OrderSpec("order_0_update_0", (ShipmentSpec("order_0_shipment_0", (
        ProductSpec("gear_part", (0.0, 0.0, 0.0), IDENTITY_QUAT),)),))
    added, removed = book.add_order(update)
    assert len(removed) == 6 and [s.type for s in added] == ["gear_part"]
    assert [s.box for s in book.slots()] == ["shipping_box_1"]
    assert book.add_order(update, shipped=["shipping_box_1"]) == ([], [])


def test_a_shipment_without_a_free_box_is_kept_unassigned():
    book = OrderBook(["shipping_box_0"])
    book.add_order(six_disk_order("order_0"))
    added, _ = book.add_order(six_disk_order("order_1"))
    assert added == [] and book.unassigned == ["order_1_shipment_0"]


def test_order_knowledge_has_slot_facts_and_goals():
    book = OrderBook(["shipping_box_1", "shipping_box_0"])
    book.add_order(six_disk_order("order_0"))
    knowledge = order_knowledge(book.slots())
    assert Fact("slot_of", ("order_0_shipment_0_p3", "shipping_box_1")) in knowledge.facts
    assert Fact("slot_type", ("order_0_shipment_0_p3", "disk_part")) in knowledge.facts
    assert knowledge.goals[-1] == Fact("shipped", ("shipping_box_1",))
    assert len(knowledge.goals) == 7


# ---- sensing ------------------------------------------------------------------------------------------------------

def test_geometry_inverse_and_relative():
    frame = ((1.0, 2.0, 0.5), (0.0, 0.0, math.sin(0.3), math.cos(0.3)))
    pose = ((0.2, -0.1, 0.05), (0.0, 0.0, 0.0, 1.0))
    world = compose(frame, pose)
    back = relative(frame, world)
    assert back[0] == pytest.approx(pose[0], abs=1e-9)
    identity = compose(frame, invert(frame))
    assert identity[0] == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)


def test_bin_camera_reports_only_parts_lying_in_the_bin():
    bin_frame = ((-0.775, 0.32, 0.75), IDENTITY_QUAT)
    camera = ((-0.775, 0.32, 1.5), IDENTITY_QUAT)
    on_side = (math.sin(0.7), 0.0, 0.0, math.cos(0.7))                                 # 80 deg tilt
    view = CameraView(camera, (("disk_part", ((0.0, 0.1, -0.75), IDENTITY_QUAT)),     # on the floor
                               ("disk_part", ((0.0, -0.1, -0.75), on_side)),          # not pickable
                               ("disk_part", ((0.0, 0.0, -0.40), IDENTITY_QUAT)),     # held above
                               ("shipping_box", ((0.0, 0.0, -0.75), IDENTITY_QUAT))))
    sightings = bin_sightings("bin2", view, bin_frame)
    assert len(sightings) == 1 and sightings[0].xyz == pytest.approx((-0.775, 0.42, 0.75))


def test_slots_are_filled_by_products_of_their_type_near_their_pose():
    book = OrderBook(["shipping_box_1"])
    slots, _ = book.add_order(six_disk_order("order_0"))
    box = ((0.8, 0.32, 0.59), IDENTITY_QUAT)
    world = [("disk_part", compose(box, ((0.09, -0.2, 0.0), IDENTITY_QUAT))),
             ("disk_part", compose(box, ((-0.09, 0.0 + 0.05, 0.0), IDENTITY_QUAT))),   # 5 cm off
             ("gear_part", compose(box, ((-0.09, 0.2, 0.0), IDENTITY_QUAT))),
             ("disk_part", ((3.0, 3.0, 0.6), IDENTITY_QUAT))]                          # elsewhere
    products = box_products(world, box)
    assert len(products) == 3
    assert filled_slots(slots, products) == {"order_0_shipment_0_p0"}


# ---- sensed state -> updates ---------------------------------------------------------------------------------------

def _paper_state(**changes):
    layout = paper_layout()
    belt = BeltModel(layout, {"shipping_box_0": 1, "shipping_box_1": 2})
    registry = PartRegistry()
    registry.update(disk_sightings())
    book = OrderBook(belt.boxes_right_to_left())
    book.add_order(six_disk_order("order_0"))
    book.add_order(six_disk_order("order_1"))
    values = dict(station="station_bin3", gripper_attached=False, parts_in_bin=registry.in_bin(),
                  sensed_bins=frozenset(BINS),
                  registered_parts={n: r.bin for n, r in registry.records.items()}, offset=0,
                  belt_moving=False, boxes_on_belt=frozenset(belt.box_start_index),
                  filled_slots={s.name: False for s in book.slots()}, drone_ready=True)
    values.update(changes)
    return layout, belt, registry, book, WorldState(**values)


def test_sensed_knowledge_of_the_start():
    layout, belt, registry, book, state = _paper_state()
    sensed = sensed_knowledge(state, belt, book.slots(), sorted(belt.box_start_index))
    assert Fact("arm_at", ("ur10", "station_bin3")) in sensed.facts
    assert Fact("gripper_free", ("ur10",)) in sensed.facts
    assert Fact("belt_at", ("belt_offset_0",)) in sensed.facts
    assert Fact("in_bin", ("disk_part_bin4_2", "bin4")) in sensed.facts
    assert Fact("slot_empty", ("order_1_shipment_0_p5",)) in sensed.facts
    values = {(f.function, f.args): f.value for f in sensed.functions}
    assert values[("unfilled", ("shipping_box_0",))] == 6
    assert values[("belt_max_offset", ())] == 4


def test_after_a_failed_pick_the_sensed_world_replaces_the_at_start_effects():
    """ur_pick deleted gripper_free and in_bin at start; the part fell back, the gripper is free."""
    layout, belt, registry, book, state = _paper_state()
    sensed = sensed_knowledge(state, belt, book.slots(), sorted(belt.box_start_index))
    kb = set(sensed.facts) - {Fact("gripper_free", ("ur10",)), Fact("in_bin", ("disk_part_bin3_1", "bin3"))}
    kb |= {Fact("can_pick", ("station_bin3", "bin3"))}        # static: not covered, kept
    remove, add = fact_updates(kb, sensed)
    assert remove == []
    assert add == [Fact("gripper_free", ("ur10",)), Fact("in_bin", ("disk_part_bin3_1", "bin3"))]


def test_what_was_not_sensed_is_left_alone():
    layout, belt, registry, book, _ = _paper_state()
    state = WorldState(gripper_attached=True, held_type="disk_part")
    sensed = sensed_knowledge(state, belt, book.slots(), sorted(belt.box_start_index))
    kb = {Fact("gripper_free", ("ur10",)), Fact("arm_at", ("ur10", "station_bin2")),
          Fact("belt_at", ("belt_offset_0",)), Fact("in_bin", ("disk_part_bin1_0", "bin1"))}
    remove, add = fact_updates(kb, sensed)
    assert remove == [Fact("gripper_free", ("ur10",))]
    assert add == [Fact("holding", ("ur10", "disk_part"))]


def test_a_moving_belt_has_no_offset_and_is_not_idle():
    layout, belt, registry, book, state = _paper_state(belt_moving=True, offset=None)
    sensed = sensed_knowledge(state, belt, book.slots(), sorted(belt.box_start_index))
    remove, add = fact_updates({Fact("belt_at", ("belt_offset_0",)), Fact("belt_idle")}, sensed)
    assert sorted(map(str, remove)) == ["(belt_at belt_offset_0)", "(belt_idle)"]


def test_a_box_gone_from_the_belt_is_shipped_and_raises_the_offset_limit():
    layout, belt, registry, book, state = _paper_state(boxes_on_belt=frozenset({"shipping_box_0"}),
                                                      filled_slots={})
    sensed = sensed_knowledge(state, belt, book.slots(), sorted(belt.box_start_index))
    assert Fact("shipped", ("shipping_box_1",)) in sensed.facts
    assert Fact("box_on_belt", ("shipping_box_0",)) in sensed.facts
    assert Fact("filled", ("order_0_shipment_0_p0",)) in sensed.facts
    values = {(f.function, f.args): f.value for f in sensed.functions}
    assert values[("belt_max_offset", ())] == 5
    assert ("unfilled", ("shipping_box_0",)) not in values      # box 0's slots were not seen


def test_holding_an_unknown_type_is_an_error():
    layout, belt, registry, book, _ = _paper_state()
    with pytest.raises(PopulationError):
        sensed_knowledge(WorldState(gripper_attached=True), belt, book.slots(), [])


# ---- the whole problem ---------------------------------------------------------------------------------------------------

def _paper_store():
    layout, belt, registry, book, state = _paper_state()
    boxes = sorted(belt.box_start_index)
    knowledge = (static_knowledge(layout, belt, durations(layout), registry.types())
                 + part_knowledge(registry.records.values()) + order_knowledge(book.slots()))
    store = KnowledgeStore(load_domain(DOMAIN_PATH))
    updates = add_updates(knowledge)
    updates += sensed_updates([], sensed_knowledge(state, belt, book.slots(), boxes))
    updates.append(Update(UpdateType.ADD_METRIC, total_time_metric()))
    store.update_array(updates)
    return store


def test_the_knowledge_fits_the_domain_and_makes_a_problem():
    store = _paper_store()
    assert len(store.instances("part")) == 15 and len(store.instances("slot")) == 12
    assert len(store.goals()) == 14
    text = write_problem_text(snapshot_from_store(store))
    assert "(belt_at belt_offset_0)" in text and "(:metric minimize (total-time))" in text


@pytest.mark.requires("lpg")
def test_lpg_solves_the_populated_paper_problem(tmp_path):
    problem = tmp_path / "problem.pddl"
    problem.write_text(write_problem_text(snapshot_from_store(_paper_store())))
    result = subprocess.run(["lpg", "-o", os.path.abspath(DOMAIN_PATH), "-f", str(problem), "-n", "1",
                             "-seed", "1", "-cputime", "20"], cwd=tmp_path, capture_output=True,
                            text=True, timeout=60)
    assert "Solution number: 1" in result.stdout
    plan = next(tmp_path.glob("plan_*.SOL")).read_text().upper()
    assert plan.count("(UR_PLACE ") == 12 and plan.count("(SHIP_BOX ") == 2


# ---- halting and re-sensing before a replan ------------------------------------------------------------------------------

def test_a_failure_halts_the_others_and_the_last_to_stop_resenses_once():
    import threading
    from agile_cell.actions.interfaces.coordination import HaltCoordinator
    resensed = []
    coordinator = HaltCoordinator(lambda: resensed.append(len(resensed)) or True)
    coordinator.begin("pick", "(ur_pick ...)")
    coordinator.begin("belt", "(shippingbox_move ...)")
    outcome = {}

    def failing_pick():
        coordinator.request_halt("pick failed")
        outcome["pick"] = coordinator.end("pick", False)

    thread = threading.Thread(target=failing_pick)
    thread.start()
    assert coordinator.halted()                    # the belt sees it and stops at a safe point
    assert resensed == []                          # nobody reports before everything is still
    outcome["belt"] = coordinator.end("belt", True)
    thread.join(timeout=5.0)
    assert resensed == [0] and outcome == {"pick": False, "belt": False}
    assert not coordinator.halted()
    coordinator.begin("next", "(ur_move ...)")
    assert coordinator.end("next", True) is True   # the next plan runs normally


def test_a_success_without_a_halt_needs_no_resensing():
    from agile_cell.actions.interfaces.coordination import HaltCoordinator
    coordinator = HaltCoordinator(lambda: pytest.fail("no re-sense expected"))
    coordinator.begin(1, "(ur_move ...)")
    assert coordinator.end(1, True) is True


def test_a_lone_failure_resenses_at_once():
    from agile_cell.actions.interfaces.coordination import HaltCoordinator
    resensed = []
    coordinator = HaltCoordinator(lambda: resensed.append(1) or True)
    coordinator.begin(1, "(ur_pick ...)")
    assert coordinator.end(1, False) is False and resensed == [1]


def test_a_prefetched_motion_is_used_only_where_the_arm_is_and_for_the_sensed_target():
    import numpy as np
    from agile_cell.actions.interfaces.prefetch import Prefetched
    q = np.zeros(7)
    target = ((0.5, 0.1, 0.7), IDENTITY_QUAT)
    ready = Prefetched(q, target, motion="motion")
    assert ready.usable(q + 0.005, ((0.501, 0.1, 0.7), IDENTITY_QUAT))
    assert not ready.usable(q + 0.05, target)                              # the arm is elsewhere
    assert not ready.usable(q, ((0.51, 0.1, 0.7), IDENTITY_QUAT))           # the part moved 1 cm


# ---- start-up: the first fill waits for every kind of fact ----------------------------------------------------------

def test_an_incomplete_sensed_state_names_each_missing_kind():
    from agile_cell.actions.population.knowledge import WorldState, unsensed_kinds
    bins = ("bin1", "bin2")
    missing = unsensed_kinds(WorldState(sensed_bins=frozenset({"bin1"})), bins)
    assert any("joint_states" in m for m in missing) and any("gripper" in m for m in missing)
    assert any("bin2" in m for m in missing) and not any("bin1," in m for m in missing)
    assert any("belt offset" in m for m in missing) and any("conveyor/state" in m for m in missing)
    assert any("boxes" in m for m in missing)
    complete = WorldState(station="station_bin1", gripper_attached=False, sensed_bins=frozenset(bins), offset=0,
                          belt_moving=False, boxes_on_belt=frozenset({"box_0"}))
    assert unsensed_kinds(complete, bins) == []


def test_a_product_wanted_upside_down_gets_its_slot_right_side_up_with_its_yaw():
    """No grasp turns a part over (the vacuum holds its top face): a flipped pulley, as GEAR's
    qual2b orders it, is placed right side up instead of failing every place."""
    book = OrderBook(["shipping_box_1"])
    flipped, turned = rpy_to_quat(math.pi, 0.0, 0.3), rpy_to_quat(0.0, 0.0, 0.5)
    order = OrderSpec("order_1", (ShipmentSpec("order_1_shipment_0", (
        ProductSpec("pulley_part", (0.1, 0.15, 0.0), flipped), ProductSpec("gear_part", (0.0, 0.0, 0.0), turned))),))
    added, _ = book.add_order(order)
    assert rotate_vector(added[0].quat, (0.0, 0.0, 1.0))[2] == pytest.approx(1.0)
    assert yaw_of_quat(added[0].quat) == pytest.approx(yaw_of_quat(flipped))
    assert added[1].quat == turned
    assert book.turned_upright == [added[0]]
