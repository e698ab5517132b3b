"""Agility: giving up slots no good part is left for (insufficient products), pure logic."""
from agile_cell.actions.orders import Slot
from agile_cell.actions.population.knowledge import short_slots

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
