"""Continuous sensing's logic: what differs between the sensors and the KB, when it is confirmed, and
whether the running plan relies on it (agile_cell.actions.population.divergence)."""
import pytest

from agile_cell.actions.population.divergence import (Divergence, DivergenceConfirmer, DivergenceKind,
                                                      bin_divergences, box_divergences, matters, plan_objects)
from agile_cell.actions.population.knowledge import in_bin_changes
from agile_cell.planning.knowledge.items import Fact, UpdateType

PLAN = """0.000: (ur_pick ur10 station_bin3 disk_part_bin3_1 disk_part bin3)  [2.718]
2.719: (ur_place ur10 station_bin3 disk_part order_0_shipment_0_p0 shipping_box_1 belt_offset_1)  [3.061]
"""


def kinds(found):
    return [(d.kind, d.subject) for d in found]


def test_a_part_the_kb_has_that_no_camera_sees_is_gone_and_one_seen_elsewhere_moved():
    kb = {"disk_part_bin3_1": "bin3", "disk_part_bin4_0": "bin4", "disk_part_bin5_0": "bin5"}
    sensed = {"disk_part_bin4_0": "bin1", "disk_part_bin5_0": "bin5", "gear_part_bin2_0": "bin2"}
    found = bin_divergences(kb, sensed, {"gear_part_bin2_0": "bin2"})
    assert kinds(found) == [(DivergenceKind.PART_GONE, "disk_part_bin3_1"),
                            (DivergenceKind.PART_MOVED, "disk_part_bin4_0"),
                            (DivergenceKind.PART_APPEARED, "gear_part_bin2_0")]


def test_a_part_sensed_in_a_bin_the_kb_no_longer_has_is_no_divergence():
    # a pick in progress: its at-start effect took in_bin away while the part is still in the bin
    assert bin_divergences({}, {"disk_part_bin3_1": "bin3"}, {}) == []


def test_box_contents_against_the_kb():
    found = box_divergences("shipping_box_0", kb_filled={"p0", "p1"}, kb_strays=0, sensed_filled={"p1", "p2"},
                            sensed_blocked={"p3"}, sensed_strays=1)
    assert kinds(found) == [(DivergenceKind.PRODUCT_GONE, "p0"), (DivergenceKind.PRODUCT_APPEARED, "p2"),
                            (DivergenceKind.PRODUCT_APPEARED, "p3"),
                            (DivergenceKind.PRODUCT_APPEARED, "shipping_box_0:strays")]
    assert all(d.box == "shipping_box_0" for d in found)
    assert box_divergences("b", {"p0"}, 1, {"p0"}, set(), 1) == []


def test_a_slot_a_known_stray_blocks_is_no_divergence():
    # a faulty product quality control reported lies on p0: the KB has it as a stray blocking p0
    assert box_divergences("b", set(), 1, set(), {"p0"}, 1, kb_blocked={"p0"}) == []
    assert kinds(box_divergences("b", set(), 1, set(), {"p0", "p1"}, 1, kb_blocked={"p0"})) == [
        (DivergenceKind.PRODUCT_APPEARED, "p1")]


def test_a_product_no_pick_can_lift_on_a_slot_is_a_divergence_until_the_slot_is_given_up():
    # a dropped disk landed upside down on p1 mid-plan: the plan's place into p1 would fail
    found = box_divergences("b", {"p0"}, 0, {"p0"}, set(), 0, sensed_lost={"p1"})
    assert kinds(found) == [(DivergenceKind.PRODUCT_APPEARED, "p1")]
    assert found[0].box == "b"
    assert matters(found[0], frozenset(), {"b"})
    # p0's product knocked over where it lay: it is gone from its pose (one divergence, not two)
    assert kinds(box_divergences("b", {"p0"}, 0, set(), set(), 0, sensed_lost={"p0"})) == [
        (DivergenceKind.PRODUCT_GONE, "p0")]
    assert box_divergences("b", {"p0"}, 0, {"p0"}, set(), 0) == []


def test_a_difference_is_confirmed_once_it_lasted_and_reported_once():
    confirmer = DivergenceConfirmer(confirm_s=2.0)
    gone = Divergence(DivergenceKind.PART_GONE, "disk_part_bin3_1")
    assert confirmer.observe(10.0, [gone]) == []
    assert confirmer.observe(11.0, [gone]) == []
    assert confirmer.observe(12.0, [gone]) == [gone]
    assert confirmer.observe(13.0, [gone]) == []          # reported once
    assert confirmer.observe(14.0, []) == []              # gone away ...
    assert confirmer.observe(15.0, [gone]) == []          # ... and back: a new event, confirmed anew
    assert confirmer.observe(17.0, [gone]) == [gone]


def test_a_transient_difference_is_never_confirmed():
    confirmer = DivergenceConfirmer(confirm_s=2.0)
    placed = Divergence(DivergenceKind.PRODUCT_APPEARED, "p0", box="b")
    for t in (0.0, 1.0):
        assert confirmer.observe(t, [placed]) == []
    assert confirmer.observe(1.5, []) == []                # the place's effect reached the KB
    assert confirmer.observe(2.5, [placed]) == []          # started over
    confirmer.forget()
    assert confirmer.observe(4.4, [placed]) == []
    with pytest.raises(ValueError):
        DivergenceConfirmer(-1.0)


def test_what_matters_is_what_the_running_plan_relies_on():
    names = plan_objects(PLAN)
    assert {"disk_part_bin3_1", "shipping_box_1", "order_0_shipment_0_p0"} <= names
    assert "ur_pick" not in names
    gone = Divergence(DivergenceKind.PART_GONE, "disk_part_bin3_1")
    assert matters(gone, names, set())
    assert not matters(Divergence(DivergenceKind.PART_GONE, "disk_part_bin1_0"), names, set())
    assert not matters(Divergence(DivergenceKind.PART_APPEARED, "gear_part_bin2_0"), names, set())
    in_box = Divergence(DivergenceKind.PRODUCT_APPEARED, "p0", box="shipping_box_0")
    assert matters(in_box, names, {"shipping_box_0"}) and not matters(in_box, names, set())


def test_in_bin_changes_follow_the_sensed_bins():
    facts = [Fact("in_bin", ("a", "bin1")), Fact("in_bin", ("b", "bin2")), Fact("in_bin", ("c", "bin3")),
             Fact("arm_at", ("ur10", "station_bin1"))]
    updates = in_bin_changes(facts, {"a": "bin1", "b": "bin4"})
    assert [(u.update_type, u.item) for u in updates] == [
        (UpdateType.REMOVE_KNOWLEDGE, Fact("in_bin", ("b", "bin2"))),
        (UpdateType.ADD_KNOWLEDGE, Fact("in_bin", ("b", "bin4"))),
        (UpdateType.REMOVE_KNOWLEDGE, Fact("in_bin", ("c", "bin3")))]
