"""The repair part of the model (Agility): box contents as strays, the repair operators' effects and
durations, quality control before shipping, and LPG's plans for a repair (checked by the validator)."""
import math
import os
import subprocess

import pytest

from agile_cell.actions.box_contents import BLOCKING_DISTANCE_M, BoxWatch, Product, Stray, liftable, read_box
from agile_cell.actions.orders import Slot
from agile_cell.actions.population.box_reader import BoxReader
from agile_cell.actions.population.knowledge import (
    add_updates, backward_moves, needs_backward_moves, order_knowledge, part_knowledge, sensed_knowledge,
    sensed_updates, static_knowledge, stray_knowledge, total_time_metric)
from agile_cell.cell.naming import FAULTY_KIND
from agile_cell.cell.poses import IDENTITY, rpy_to_quat
from agile_cell.planning.knowledge.items import Fact, Update, UpdateType
from agile_cell.planning.knowledge.problem_writer import snapshot_from_store, write_problem_text
from agile_cell.planning.knowledge.store import KnowledgeStore
from agile_cell.planning.pddl.model import Atom
from agile_cell.planning.pddl.parser import load_domain, parse_problem
from agile_cell.planning.pddl.state import initial_state
from agile_cell.planning.pddl.validator import PlanStep, validate_plan

from test_population import DOMAIN_PATH, IDENTITY_QUAT, _paper_state, durations
from test_pddl_validator import _read_plan

BOX = "shipping_box_0"


def slot(name, xyz, kind="disk_part", yaw=0.0, box=BOX):
    return Slot(name, box, "order_0_shipment_0", kind, xyz, rpy_to_quat(0.0, 0.0, yaw))


SLOTS = [slot("s0", (-0.1, -0.2, 0.0)), slot("s1", (0.1, -0.2, 0.0)), slot("s2", (0.0, 0.2, 0.0), "gear_part")]


# ---- reading a box ------------------------------------------------------------------------------------------

def test_good_products_at_their_slots_fill_them_and_nothing_is_a_stray():
    products = [Product("disk_part", (-0.1, -0.195, 0.0), IDENTITY_QUAT),
                Product("gear_part", (0.005, 0.2, 0.0), IDENTITY_QUAT)]
    reading, _ = read_box(BOX, SLOTS, products)
    assert reading.filled == {"s0", "s2"} and not reading.strays and not reading.blocked


def test_a_faulty_product_at_its_slot_is_a_stray_that_blocks_the_slot():
    products = [Product("disk_part", (-0.1, -0.2, 0.0), IDENTITY_QUAT)]
    reading, next_index = read_box(BOX, SLOTS, products, faulty_xy=[(-0.101, -0.2, 0.0)])
    assert not reading.filled and reading.blocked == {"s0"}
    (stray,) = reading.strays
    assert stray.faulty and stray.kind == FAULTY_KIND and stray.blocks == "s0" and stray.name == "stray_1"
    assert next_index == 2


def test_a_product_at_a_wrong_pose_or_yaw_is_a_misplaced_stray():
    turned = Product("disk_part", (-0.1, -0.2, 0.0), rpy_to_quat(0.0, 0.0, 0.5))      # yaw off by 0.5 rad
    far = Product("disk_part", (0.1, 0.05, 0.0), IDENTITY_QUAT)                         # 0.25 m from s1
    reading, _ = read_box(BOX, SLOTS, [turned, far])
    assert not reading.filled
    by_position = {s.xyz[1]: s for s in reading.strays}
    assert by_position[-0.2].blocks == "s0" and by_position[-0.2].kind == "disk_part"
    assert by_position[0.05].blocks == "" and by_position[0.05].kind == "disk_part"


def test_an_unwanted_product_is_a_stray_and_blocks_the_slot_it_lies_on():
    reading, _ = read_box(BOX, SLOTS, [Product("pulley_part", (0.1, -0.2 + BLOCKING_DISTANCE_M / 2, 0.0),
                                               IDENTITY_QUAT)])
    (stray,) = reading.strays
    assert stray.type == "pulley_part" and stray.blocks == "s1"


def test_strays_keep_their_names_and_a_quality_report_lasts_until_its_product_leaves():
    watch = BoxWatch()
    disk = Product("disk_part", (-0.1, -0.2, 0.0), IDENTITY_QUAT)
    assert watch.quality_control(BOX, [(-0.1, -0.2, 0.0)]) == [(-0.1, -0.2, 0.0)]
    assert watch.quality_control(BOX, [(-0.1, -0.2, 0.0)]) == []                    # reported once
    first = watch.read(BOX, SLOTS, [disk])
    again = watch.read(BOX, SLOTS, [Product("disk_part", (-0.099, -0.201, 0.0), IDENTITY_QUAT)])
    assert [s.name for s in first.strays] == [s.name for s in again.strays] == ["stray_1"]
    assert again.strays[0].faulty                        # the box moved on: the report is remembered
    assert not watch.read(BOX, SLOTS, []).strays          # taken out: forgotten
    good = watch.read(BOX, SLOTS, [disk])                 # a good one put in its place fills the slot
    assert good.filled == {"s0"} and not good.strays



def test_a_good_product_placed_where_a_faulty_one_was_taken_out_fills_the_slot_with_no_reading_between():
    watch = BoxWatch()
    disk = Product("disk_part", (-0.1, -0.2, 0.0), IDENTITY_QUAT)
    watch.quality_control(BOX, [(-0.1, -0.2, 0.0)])
    (faulty,) = watch.read(BOX, SLOTS, [disk]).strays
    assert faulty.faulty and faulty.blocks == "s0"
    watch.taken_out(faulty.name)              # a take-out of it succeeded; no camera saw the box since
    good = watch.read(BOX, SLOTS, [disk])     # the replacement lies where the faulty one lay
    assert good.filled == {"s0"} and not good.strays
    watch.taken_out("stray_9")                # unknown: nothing happens
    assert watch.read(BOX, SLOTS, [disk]).filled == {"s0"}

def test_a_product_lying_upside_down_is_stuck_not_a_stray_and_its_slot_is_lost():
    # a disk dropped into the box landed upside down on s0, another lies 40 deg over: no pick lifts them
    flipped = Product("disk_part", (-0.1, -0.2, 0.0), rpy_to_quat(math.pi, 0.0, 0.0))
    tilted = Product("disk_part", (0.1, 0.05, 0.0), rpy_to_quat(math.radians(40.0), 0.0, 0.0))
    pulley = Product("pulley_part", (0.0, 0.22, 0.0), rpy_to_quat(math.radians(20.0), 0.0, 0.0))   # liftable
    assert not liftable(flipped.quat) and not liftable(tilted.quat) and liftable(pulley.quat)
    watch = BoxWatch()
    reading = watch.read(BOX, SLOTS, [flipped, tilted, pulley])
    assert [s.xyz for s in reading.stuck] == [flipped.xyz, tilted.xyz]
    assert reading.lost == {"s0"} and reading.blocked == {"s2"}
    assert [s.type for s in reading.strays] == ["pulley_part"] and reading.strays[0].blocks == "s2"
    assert watch.lost_slots() == {"s0"} and set(watch.strays) == {reading.strays[0].name}
    names = [s.name for s in reading.stuck]
    again = watch.read(BOX, SLOTS, [flipped, tilted])          # the pulley taken out
    assert [s.name for s in again.stuck] == names and not again.strays and again.lost == {"s0"}
    assert not watch.read(BOX, SLOTS, []).stuck and watch.lost_slots() == set()


# ---- knowledge ----------------------------------------------------------------------------------------------

def test_static_knowledge_has_the_repair_facts_and_durations():
    layout, belt, registry, book, _ = _paper_state()
    knowledge = static_knowledge(layout, belt, durations(layout), registry.types())
    facts = set(knowledge.facts)
    functions = {(f.function, f.args): f.value for f in knowledge.functions}
    assert ("ptype", FAULTY_KIND) in {(i.type, i.name) for i in knowledge.instances}
    # box 0 starts at bin1 (index 1): under the sensors at bin3 and bin5 at offsets 2 and 4
    assert {f.args for f in facts if f.predicate == "can_check" and f.args[0] == BOX} == {
        (BOX, "belt_offset_2"), (BOX, "belt_offset_4")}
    assert all(Fact("can_discard", (s,)) in facts for s in layout.stations)
    assert functions[("take_duration", ("station_bin1", BOX, "belt_offset_0"))] == 3.8
    assert functions[("discard_duration", ("station_bin2",))] == 2.0
    assert functions[("check_duration", ())] == 0.6


def test_stray_knowledge_names_kind_and_the_blocked_slot():
    strays = [Stray("stray_1", BOX, "disk_part", True, "s0", (0, 0, 0), IDENTITY_QUAT),
              Stray("stray_2", BOX, "pulley_part", False, "", (0, 0, 0), IDENTITY_QUAT)]
    knowledge = stray_knowledge(strays)
    assert {(i.type, i.name) for i in knowledge.instances} >= {
        ("stray", "stray_1"), ("stray", "stray_2"), ("ptype", FAULTY_KIND), ("ptype", "pulley_part")}
    assert set(knowledge.facts) == {Fact("stray_kind", ("stray_1", FAULTY_KIND)), Fact("stray_blocks", ("stray_1", "s0")),
                                    Fact("stray_kind", ("stray_2", "pulley_part")), Fact("stray_loose", ("stray_2",))}


def test_a_blocked_slot_is_neither_filled_nor_empty_and_counts_as_unfilled():
    layout, belt, registry, book, _ = _paper_state()
    slots = book.slots_of_box(BOX)
    filled = {s.name: s.name != slots[0].name for s in slots}
    _, _, _, _, state = _paper_state(filled_slots=filled, blocked_slots=frozenset({slots[0].name}),
                                     box_strays={BOX: ("stray_1",)})
    sensed = sensed_knowledge(state, belt, book.slots(), sorted(belt.box_start_index))
    assert Fact("slot_empty", (slots[0].name,)) not in sensed.facts
    assert Fact("filled", (slots[0].name,)) not in sensed.facts
    assert sensed.covers(Fact("slot_empty", (slots[0].name,)))
    assert Fact("stray_in", ("stray_1", BOX)) in sensed.facts
    assert sensed.covers(Fact("stray_in", ("stray_9", BOX)))                         # gone strays are removed
    assert not sensed.covers(Fact("stray_in", ("stray_9", "shipping_box_1")))        # box 1 was not read
    values = {(f.function, f.args): f.value for f in sensed.functions}
    assert values[("unfilled", (BOX,))] == 1 and values[("strays", (BOX,))] == 1


def test_the_belt_moves_back_only_while_a_repair_needs_it():
    layout, belt, *_ = _paper_state()
    boxes = sorted(belt.box_start_index)
    assert not needs_backward_moves(belt, 0, boxes, {}, {BOX: 6})
    assert needs_backward_moves(belt, 0, boxes, {BOX: 1}, {})
    # box 0 at the drone (offset 5, index 6): station_bin5 still reaches it in the paper layout
    assert not needs_backward_moves(belt, 5, [BOX], {}, {BOX: 1})
    # ... but it has passed the last quality-control sensor (bin5 at offset 4): unchecked, it goes back
    assert not needs_backward_moves(belt, 4, [BOX], {}, {}, unchecked=[BOX])
    assert needs_backward_moves(belt, 5, [BOX], {}, {}, unchecked=[BOX])
    moves = backward_moves(belt)
    assert Fact("belt_can_move", ("belt_offset_5", "belt_offset_m1")) in moves
    assert all(f.args[0] != f.args[1] for f in moves) and len(moves) == 21


# ---- the operators, through the validator ----------------------------------------------------------------

def _repair_store():
    """Box 1 shipped; box 0 at the bin5 sensor (offset 4) with five good disks and a faulty one on
    its last slot; the arm at station_bin5, the gripper free."""
    layout, belt, registry, book, _ = _paper_state()
    slots = book.slots_of_box(BOX)
    blocked = slots[-1].name
    faulty = Stray("stray_1", BOX, "disk_part", True, blocked, (0.09, 0.2, 0.0), IDENTITY_QUAT)
    shipped = [s for s in book.slots() if s.box != BOX]
    filled = {s.name: s.name != blocked for s in book.slots()}
    in_bin = {p: b for p, b in registry.in_bin().items() if b != "bin1"}        # bin1's disks are used
    _, _, _, _, state = _paper_state(station="station_bin5", offset=4, boxes_on_belt=frozenset({BOX}),
                                     filled_slots=filled, blocked_slots=frozenset({blocked}),
                                     box_strays={BOX: ("stray_1",)}, parts_in_bin=in_bin)
    knowledge = (static_knowledge(layout, belt, durations(layout), registry.types())
                 + part_knowledge(registry.records.values()) + order_knowledge(book.slots())
                 + stray_knowledge([faulty]))
    store = KnowledgeStore(load_domain(DOMAIN_PATH))
    updates = add_updates(knowledge)
    updates += sensed_updates([], sensed_knowledge(state, belt, book.slots(), sorted(belt.box_start_index)))
    updates.append(Update(UpdateType.ADD_METRIC, total_time_metric()))
    assert store.update_array(updates)
    assert shipped and all(s.name != blocked for s in shipped)
    return store, blocked


def _problem(store):
    domain = load_domain(DOMAIN_PATH)
    return domain, parse_problem(write_problem_text(snapshot_from_store(store)), domain)


def test_clear_slot_takes_the_faulty_product_out_and_frees_its_slot():
    store, blocked = _repair_store()
    domain, problem = _problem(store)
    step = PlanStep(0.0, "ur_clear_slot", ("ur10", "station_bin5", "stray_1", FAULTY_KIND, blocked, BOX,
                                           "belt_offset_4"), 3.8)
    result = validate_plan(domain, (initial_state(problem, domain), None), [step])
    assert result.valid, result.reason
    facts = result.final_state.facts
    assert Atom("slot_empty", (blocked,)) in facts and Atom("holding", ("ur10", FAULTY_KIND)) in facts
    assert Atom("stray_in", ("stray_1", BOX)) not in facts and Atom("gripper_free", ("ur10",)) not in facts
    assert result.final_state.fluents[next(f for f in result.final_state.fluents if f.name == "strays")] == 0
    wrong = PlanStep(0.0, step.name, step.args, 2.0)
    assert not validate_plan(domain, (initial_state(problem, domain), None), [wrong]).valid


def test_a_faulty_product_can_only_be_discarded_and_a_box_ships_only_once_checked():
    store, blocked = _repair_store()
    domain, problem = _problem(store)
    start = initial_state(problem, domain)
    clear = PlanStep(0.0, "ur_clear_slot", ("ur10", "station_bin5", "stray_1", FAULTY_KIND, blocked, BOX,
                                            "belt_offset_4"), 3.8)
    place = PlanStep(3.9, "ur_place", ("ur10", "station_bin5", FAULTY_KIND, blocked, BOX, "belt_offset_4"), 3.5)
    assert not validate_plan(domain, (start, None), [clear, place]).valid          # no slot takes "faulty"
    discard = PlanStep(3.9, "ur_discard", ("ur10", "station_bin5", FAULTY_KIND), 2.0)
    result = validate_plan(domain, (start, None), [clear, discard])
    assert result.valid, result.reason
    assert Atom("gripper_free", ("ur10",)) in result.final_state.facts
    move = PlanStep(6.0, "shippingbox_move", ("belt_offset_4", "belt_offset_5"), 4.05 + 0.2)
    ship = PlanStep(10.5, "ship_box", (BOX, "belt_offset_5"), 10.5)
    assert not validate_plan(domain, (start, None), [clear, discard, move, ship]).valid   # unfilled, unchecked


@pytest.mark.requires("lpg")
def test_lpg_repairs_the_box_and_the_validator_accepts_the_plan(tmp_path):
    store, blocked = _repair_store()
    text = write_problem_text(snapshot_from_store(store))
    (tmp_path / "problem.pddl").write_text(text)
    result = subprocess.run(["lpg", "-o", os.path.abspath(DOMAIN_PATH), "-f", "problem.pddl", "-n", "1",
                             "-seed", "1", "-cputime", "20"], cwd=tmp_path, capture_output=True, text=True,
                            timeout=60)
    assert "Solution number: 1" in result.stdout, result.stdout[-2000:]
    steps = _read_plan(next(tmp_path.glob("plan_*.SOL")).read_text())
    names = [s.name for s in sorted(steps, key=lambda s: s.start_time_s)]
    assert names.count("ur_clear_slot") == 1 and names.count("ur_discard") == 1
    assert names.index("ur_clear_slot") < names.index("ur_discard")
    place = next(s for s in steps if s.name == "ur_place")
    assert place.args[3] == blocked and place.args[2] == "disk_part"
    check = max(s.start_time_s for s in steps if s.name == "qc_check")
    assert place.start_time_s < check < next(s.start_time_s for s in steps if s.name == "ship_box")
    domain, problem = _problem(store)
    verdict = validate_plan(domain, problem, steps)
    assert verdict.valid, verdict.reason


# ---- learning from failed motions ---------------------------------------------------------------------------

def test_a_place_exclusion_holds_until_the_held_part_changes_and_a_take_out_one_while_its_stray_lies_there():
    from agile_cell.actions.population.exclusions import PlaceExclusions, parse_lines
    exclusions = PlaceExclusions()
    place = ("station_bin5", BOX, "belt_offset_2")
    assert exclusions.set_places(parse_lines("station_bin5 shipping_box_0 belt_offset_2\nbad line", 3)) == [place]
    can_place = Fact("can_place", place)
    assert exclusions.changes([]) == ([can_place], [])
    assert exclusions.changes([]) == ([], [])                                # nothing new: no update
    take_out = ("stray_1", "station_bin1", BOX, "belt_offset_0")
    assert exclusions.add_take_outs([take_out]) == [take_out]
    assert exclusions.add_take_outs([take_out]) == []                        # said once
    take_out_place = Fact("can_place", take_out[1:])
    assert exclusions.changes(["stray_1"]) == ([take_out_place], [])
    assert exclusions.set_places([], ["station_bin3"]) == [("station_bin3",)]   # another part, no discard
    assert exclusions.changes(["stray_1"]) == ([Fact("can_discard", ("station_bin3",))], [can_place])
    exclusions.set_places([])
    assert exclusions.changes([]) == ([], [Fact("can_discard", ("station_bin3",)), take_out_place])


def test_continuous_sensing_reads_the_slot_a_product_no_pick_can_lift_lies_on_as_lost():
    """BoxReader's reading of the belt cameras (what continuous sensing compares with the KB)
    carries the lost slots: before, a disk landing upside down on a slot mid-plan went unseen until
    the place into that slot failed."""
    flipped = ("disk_part", ((-0.1, -0.2, 0.0), rpy_to_quat(math.pi, 0.0, 0.0)))
    good = ("disk_part", ((0.1, -0.2, 0.0), IDENTITY[1]))
    read = BoxReader._read_boxes(BoxWatch(), [flipped, good], {BOX: IDENTITY}, lambda box: SLOTS, {})
    assert read.lost == {"s0"} and read.filled == {"s0": False, "s1": True, "s2": False}
    assert read.blocked == frozenset() and read.strays == {BOX: ()}
