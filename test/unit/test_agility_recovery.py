"""Agility: giving up slots no good part is left for (insufficient products), pure logic."""
from agile_cell.actions.orders import Slot
from agile_cell.actions.box_contents import Stray
from agile_cell.actions.part_registry import PartRecord
from agile_cell.actions.population.knowledge import bridging_slots, good_supply, loosen_strays, short_slots
from agile_cell.planning.knowledge.items import Fact, UpdateType

Q = (0.0, 0.0, 0.0, 1.0)


def slot(name, box, part_type="disk_part"):
    return Slot(name, box, f"{box}_shipment", part_type, (0.0, 0.0, 0.0), Q)


SLOTS = [slot("a0", "box_a"), slot("a1", "box_a"), slot("a2", "box_a"),
         slot("b0", "box_b"), slot("b1", "box_b"), slot("b2", "box_b"), slot("g0", "box_b", "gear_part")]


def names(slots):
    return [s.name for s in slots]


def test_enough_parts_gives_up_nothing():
    assert short_slots(SLOTS, [], {"disk_part": 6, "gear_part": 1}, ["box_a", "box_b"]) == []


def test_the_surplus_comes_from_the_box_the_drone_takes_last_last_slot_first():
    assert names(short_slots(SLOTS, [], {"disk_part": 4, "gear_part": 1}, ["box_a", "box_b"])) == ["b1", "b2"]
    assert names(short_slots(SLOTS, [], {"disk_part": 4, "gear_part": 1}, ["box_b", "box_a"])) == ["a1", "a2"]


def test_filled_slots_and_shipped_boxes_need_no_part():
    # two disks already in box_a, box_b shipped: one disk left is enough for a2
    assert short_slots(SLOTS, ["a0", "a1"], {"disk_part": 1}, ["box_a", "box_b"], shipped=["box_b"]) == []
    assert names(short_slots(SLOTS, ["a0"], {"disk_part": 1}, ["box_a", "box_b"], shipped=["box_b"])) == ["a2"]


def test_a_type_with_no_part_at_all_gives_up_every_open_slot_of_it():
    assert names(short_slots(SLOTS, [], {"disk_part": 6}, ["box_a", "box_b"])) == ["g0"]


def rod(name, box, x_m):
    return Slot(name, box, f"{box}_shipment", "piston_rod_part", (x_m, -0.2, 0.0), Q)


# GEAR's sample_not_enough_products: three 11 cm rods 10 cm apart in each of two shipments
RODS = [rod("a0", "box_a", 0.1), rod("a1", "box_a", -0.1), rod("a5", "box_a", 0.0),
        rod("b0", "box_b", 0.1), rod("b1", "box_b", -0.1), rod("b5", "box_b", 0.0)]


def test_a_slot_whose_product_would_bridge_two_others_is_given_up_first():
    assert bridging_slots(RODS) == {"a5", "b5"}
    # four rods for six slots: each box gets the two that lie on its floor
    assert sorted(names(short_slots(RODS, [], {"piston_rod_part": 4}, ["box_a", "box_b"]))) == ["a5", "b5"]
    # one short: the later box's bridging slot
    assert names(short_slots(RODS, [], {"piston_rod_part": 5}, ["box_a", "box_b"])) == ["b5"]
    # three short: then the later box, last slot first
    assert sorted(names(short_slots(RODS, [], {"piston_rod_part": 3}, ["box_a", "box_b"]))) == ["a5", "b1", "b5"]


def test_slots_apart_or_touching_one_other_do_not_bridge():
    pair = [rod("a0", "box_a", 0.1), rod("a1", "box_a", 0.0), rod("a2", "box_a", -0.2)]
    assert bridging_slots(pair) == set()
    # the same poses in two boxes overlap nothing across the boxes
    assert bridging_slots([rod("a0", "box_a", 0.0), rod("b0", "box_b", 0.0), rod("c0", "box_c", 0.0)]) == set()


def test_the_supply_is_the_parts_in_bins_not_excluded_the_held_one_and_the_good_strays():
    def record(name, part_type, in_bin=True):
        return name, PartRecord(name, part_type, "bin1", (0.0, 0.0, 0.0), Q, in_bin)

    records = [record("d1", "disk_part"), record("d2", "disk_part"), record("d3", "disk_part", in_bin=False),
               record("g1", "gear_part")]
    strays = [Stray("stray_1", "box_a", "disk_part", False, "", (0.0, 0.0, 0.0), Q),
              Stray("stray_2", "box_a", "gear_part", True, "a0", (0.1, 0.0, 0.0), Q)]
    facts = [Fact("holding", ("ur10", "pulley_part")), Fact("arm_at", ("ur10", "station_bin1"))]
    assert good_supply(records, ["d2"], facts, strays) == {"disk_part": 2, "gear_part": 1, "pulley_part": 1}


def test_a_stray_on_a_slot_given_up_lies_on_no_slot_from_then_on():
    strays = {"stray_1": Stray("stray_1", "box_a", "disk_part", True, "a2", (0.1, 0.0, 0.0), Q),
              "stray_2": Stray("stray_2", "box_a", "disk_part", False, "a0", (-0.1, 0.0, 0.0), Q),
              "stray_3": Stray("stray_3", "box_b", "gear_part", False, "", (0.0, 0.1, 0.0), Q)}
    loose, updates = loosen_strays(strays, ["a2", "b1"])
    assert set(loose) == {"stray_1"} and loose["stray_1"].blocks == "" and loose["stray_1"].faulty
    assert [u.item for u in updates] == [Fact("stray_loose", ("stray_1",))]
    assert all(u.update_type == UpdateType.ADD_KNOWLEDGE for u in updates)
    assert loosen_strays(strays, []) == ({}, [])
