"""ARIAC 2018 scorer: ARIAC's own scoring test vectors, the Scorer over a run, the printout."""
from __future__ import annotations

import math
import os
from typing import Sequence, Tuple

import pytest

from agile_cell.cell.poses import quat_multiply, rpy_to_quat, yaw_of_quat
from agile_cell.sim.scorer import (
    BoxProduct, GameScore, OrderScore, Scorer, ShipmentScore, format_report, model_type,
    score_shipment, yaw_difference_ok)
from agile_cell.sim.trial import load_trial
from agile_cell.sim.trial_model import OrderSpec, ProductSpec

PI = math.pi
TRIALS_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "config", "trials")


def target(name: str, product_type: str, x: float, y: float, rpy=(0.0, 0.0, 0.0)) -> ProductSpec:
    return ProductSpec(name, product_type, (x, y, 0.0), tuple(float(a) for a in rpy))


def put(product_type: str, x: float, y: float, rpy=(0.0, 0.0, 0.0), z: float = 0.0,
        faulty: bool = False) -> BoxProduct:
    return BoxProduct(product_type, (x, y, z), rpy_to_quat(*rpy), faulty)


# ARIAC test_scoring/scoring_base_order.yaml: 2 piston_rod_part + 3 gear_part.
BASE_ORDER: Tuple[ProductSpec, ...] = (
    target("part_0", "piston_rod_part", 0.1, -0.2),
    target("part_1", "piston_rod_part", -0.1, -0.2),
    target("part_2", "gear_part", 0.15, 0.15),
    target("part_3", "gear_part", -0.15, 0.15),
    target("part_4", "gear_part", 0.0, 0.15),
)
# scoring_perfect_shipment.yaml (spawned 5 cm above the base: z is not scored).
PERFECT = [put("piston_rod_part", 0.1, -0.2, z=0.05), put("piston_rod_part", -0.1, -0.2, z=0.05),
           put("gear_part", 0.15, 0.15, z=0.05), put("gear_part", -0.15, 0.15, z=0.05),
           put("gear_part", 0.0, 0.15, z=0.05)]
# scoring_base_order_flipped.yaml (order_part1 = gear_part, order_part2 = piston_rod_part).
FLIPPED_ORDER = (
    target("part_0", "gear_part", 0.1, -0.2, (PI, 0, 0)),
    target("part_1", "gear_part", -0.1, -0.2, (0, PI, 0)),
    target("part_2", "piston_rod_part", 0.15, 0.15, (0, 0, PI)),
    target("part_3", "piston_rod_part", -0.15, 0.15, (0, -PI, PI)),
    target("part_4", "piston_rod_part", 0.0, 0.15, (PI, 0, 0.3)),
)


def total(targets: Sequence[ProductSpec], contents: Sequence[BoxProduct]) -> float:
    return score_shipment(targets, contents).total


# ---- ARIAC's test vectors ----------------------------------------------------------------

def test_perfect_shipment_scores_15():
    score = score_shipment(BASE_ORDER, PERFECT, "order_0_shipment_0")
    assert (score.product_presence, score.all_products_bonus, score.product_pose) == (5, 5, 5)
    assert score.total == 15 and score.is_complete and score.shipment_type == "order_0_shipment_0"


def test_perfect_flipped_shipment_scores_15():
    # scoring_perfect_shipment_flipped.yaml: same orientations written differently, one 0.04 rad off.
    contents = [put("gear_part", 0.1, -0.2, (PI, 0, 0), z=0.1), put("gear_part", -0.1, -0.2, (0, PI, 0), z=0.1),
                put("piston_rod_part", 0.15, 0.15, (0, 0, PI), z=0.1),
                put("piston_rod_part", -0.15, 0.15, (0, -PI, PI), z=0.1),
                put("piston_rod_part", 0.0, 0.15, (3.1, 0, 0.3), z=0.1)]
    assert total(FLIPPED_ORDER, contents) == 15


def test_perfect_flipped_pulleys_score_15():
    order = (target("a", "pulley_part", -0.1, -0.15, (PI, 0, 0)), target("b", "pulley_part", 0.1, 0.15),
             target("c", "gear_part", 0.12, -0.2), target("d", "gear_part", -0.12, 0.2),
             target("e", "gear_part", 0.0, 0.0, (0, 0, PI / 2)))
    flipped_about_y = rpy_to_quat(0, PI, PI)      # roll pi == pitch pi then yaw pi
    contents = [BoxProduct("pulley_part", (-0.1, -0.15, 0.07), flipped_about_y),
                put("pulley_part", 0.1, 0.15), put("gear_part", 0.12, -0.2), put("gear_part", -0.12, 0.2),
                put("gear_part", 0.0, 0.0, (0, 0, PI / 2 + 0.05))]
    assert total(order, contents) == 15
    not_flipped = [put("pulley_part", -0.1, -0.15)] + contents[1:]
    score = score_shipment(order, not_flipped)
    assert (score.product_pose, score.total, score.is_complete) == (4, 14, False)


def test_correct_parts_wrong_poses_score_10():
    contents = [put("piston_rod_part", 0.15, -0.2), put("piston_rod_part", -0.1, -0.25),
                put("gear_part", 0.15, 0.1), put("gear_part", -0.1, 0.15), put("gear_part", 0.0, 0.15, (0, 0, 0.5))]
    score = score_shipment(BASE_ORDER, contents)
    assert (score.product_presence, score.all_products_bonus, score.product_pose) == (5, 5, 0)
    assert not score.is_complete


def test_correct_parts_not_flipped_score_10():
    contents = [put("gear_part", 0.1, -0.2), put("gear_part", -0.1, -0.2, (PI, 0, 0)),
                put("piston_rod_part", 0.15, 0.15, (0, 0, 0.2)), put("piston_rod_part", -0.15, 0.15, (0, PI, 3.0)),
                put("piston_rod_part", 0.0, 0.15, (PI, 0, 0.5))]
    assert total(FLIPPED_ORDER, contents) == 10


def test_correct_parts_plus_a_faulty_one_score_10():
    contents = PERFECT + [put("gear_part", -0.2, 0.15, faulty=True), put("gear_part", 0.2, 0.2, faulty=True)]
    score = score_shipment(BASE_ORDER, contents)
    assert (score.product_presence, score.all_products_bonus, score.product_pose) == (5, 0, 5)


def test_correct_parts_plus_an_unwanted_one_score_10():
    score = score_shipment(BASE_ORDER, PERFECT + [put("gear_part", -0.2, 0.15)])
    assert (score.product_presence, score.all_products_bonus, score.product_pose) == (5, 0, 5)
    assert score.is_complete          # every target matched; the extra only costs the bonus


def test_one_missing_product_scores_8():
    score = score_shipment(BASE_ORDER, PERFECT[:4])
    assert (score.product_presence, score.all_products_bonus, score.product_pose) == (4, 0, 4)
    assert not score.is_complete


def test_two_of_five_faulty_score_6():
    contents = list(PERFECT)
    contents[0] = put("piston_rod_part", 0.1, -0.2, faulty=True)
    contents[3] = put("gear_part", -0.15, 0.15, faulty=True)
    score = score_shipment(BASE_ORDER, contents)
    assert (score.product_presence, score.all_products_bonus, score.product_pose) == (3, 0, 3)


def test_order_updated_after_filling_scores_13():
    # scoring_base_order_updated.yaml: the update swaps part_1 and part_2's types.
    update = OrderSpec("order_0_update_0", "wanted_products", 5, 1, (
        target("part_0", "piston_rod_part", 0.1, -0.2), target("part_1", "gear_part", -0.1, -0.2),
        target("part_2", "piston_rod_part", 0.15, 0.15), target("part_3", "gear_part", -0.15, 0.15),
        target("part_4", "gear_part", 0.0, 0.15)))
    scorer = Scorer()
    scorer.announce_order(OrderSpec("order_0", "time", 0.0, 1, BASE_ORDER), 0.0)
    scorer.announce_order(update, 12.0)
    assert scorer.known_shipment_types() == ["order_0_shipment_0"]
    assert scorer.submit_shipment("order_0_shipment_0", PERFECT, 20.0)
    score = scorer.shipment_score("order_0_shipment_0")
    assert (score.product_presence, score.all_products_bonus, score.product_pose) == (5, 5, 3)
    assert score.total == 13


# ---- pose checks -------------------------------------------------------------------------

def test_yaw_wraps_around_2_pi():
    assert yaw_difference_ok(PI - 0.02, -PI + 0.03)
    assert not yaw_difference_ok(0.0, 0.15)
    order = (target("g", "gear_part", 0.0, 0.0, (0, 0, PI)),)
    assert score_shipment(order, [put("gear_part", 0.0, 0.0, (0, 0, -PI + 0.05))]).product_pose == 1
    assert score_shipment(order, [put("gear_part", 0.0, 0.0, (0, 0, PI - 0.2))]).product_pose == 0


def test_z_is_ignored_and_xy_tolerance_is_3_cm():
    order = (target("g", "gear_part", 0.0, 0.0),)
    assert score_shipment(order, [put("gear_part", 0.0, 0.0, z=0.5)]).product_pose == 1
    assert score_shipment(order, [put("gear_part", 0.02, 0.02)]).product_pose == 1      # 2.8 cm
    assert score_shipment(order, [put("gear_part", 0.03, 0.01)]).product_pose == 0      # 3.2 cm


def test_one_target_is_matched_only_once():
    order = (target("g", "gear_part", 0.0, 0.0), target("h", "gear_part", 0.15, 0.0))
    score = score_shipment(order, [put("gear_part", 0.0, 0.0), put("gear_part", 0.01, 0.0)])
    assert (score.product_presence, score.all_products_bonus, score.product_pose) == (2, 2, 1)


def test_contents_may_carry_model_names_and_unnormalised_quaternions():
    assert model_type("shipping_box_0|gear_part_12") == "gear_part"
    assert model_type("gear_part") == "gear_part"
    contents = [BoxProduct("gear_part_3", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 2.0))]
    assert score_shipment((target("g", "gear_part", 0.0, 0.0),), contents).total == 3


def test_pose_helpers_agree_with_ros_conventions():
    q = rpy_to_quat(0.0, 0.0, 0.7)
    assert yaw_of_quat(q) == pytest.approx(0.7)
    assert yaw_of_quat(quat_multiply(rpy_to_quat(0, 0, 0.2), rpy_to_quat(PI, 0, 0.3))) == pytest.approx(0.5)


# ---- the Scorer over a run ---------------------------------------------------------------

def test_scorer_scores_a_shipment_once_and_ignores_unknown_types():
    scorer = Scorer()
    scorer.announce_order(OrderSpec("order_0", "time", 0.0, 1, BASE_ORDER), 0.0)
    assert not scorer.submit_shipment("order_9_shipment_0", PERFECT, 5.0)
    assert scorer.submit_shipment("order_0_shipment_0", PERFECT[:4], 0.5)
    assert scorer.shipment_score("order_0_shipment_0").total == 8
    assert not scorer.submit_shipment("order_0_shipment_0", PERFECT, 9.0)    # not re-scored
    assert scorer.shipment_score("order_0_shipment_0").total == 8
    assert scorer.shipment_score("order_9_shipment_0") is None
    assert [(s.shipment_type, s.scored, s.reason) for s in scorer.submissions] == [
        ("order_9_shipment_0", False, "unknown shipment type"),
        ("order_0_shipment_0", True, "scored"),
        ("order_0_shipment_0", False, "already submitted")]
    assert scorer.current_total() == 8


def test_a_shipment_submitted_before_an_update_keeps_its_score():
    scorer = Scorer()
    scorer.announce_order(OrderSpec("order_0", "time", 0.0, 2, BASE_ORDER), 0.0)
    assert scorer.submit_shipment("order_0_shipment_0", PERFECT, 10.0)
    moved = tuple(ProductSpec(t.name, t.type, (t.xyz[0], t.xyz[1] + 0.05, 0.0), t.rpy) for t in BASE_ORDER)
    scorer.announce_order(OrderSpec("order_0_update_0", "time", 20.0, 2, moved), 20.0)
    assert scorer.shipment_targets("order_0_shipment_1") == moved
    assert scorer.submit_shipment("order_0_shipment_1", PERFECT, 30.0)
    game = scorer.game_score(40.0, 3.0)
    order = game.order("order_0")
    assert [s.total for s in order.shipment_scores] == [15, 10]
    assert order.is_complete and order.time_taken_s == 30.0


def test_game_score_sums_orders_and_times_orders_from_announcement():
    scorer = Scorer()
    scorer.announce_order(OrderSpec("order_0", "time", 0.0, 1, BASE_ORDER), 0.0)
    scorer.announce_order(OrderSpec("order_1", "time", 5.0, 1, BASE_ORDER[:2]), 5.0)
    scorer.submit_shipment("order_1_shipment_0", PERFECT[:2], 45.0)
    assert scorer.is_order_complete("order_1") and not scorer.is_order_complete("order_0")
    game = scorer.game_score(total_process_time_s=100.0, product_travel_time_s=12.5)
    assert game.total == 6
    assert [(o.order_id, o.time_taken_s, o.is_complete) for o in game.order_scores] == [
        ("order_0", 100.0, False), ("order_1", 40.0, True)]


def test_max_score_of_the_default_trial():
    trial = load_trial(os.path.join(TRIALS_DIR, "default.yaml"))
    assert Scorer(trial.orders).max_score() == 2 * 6 * 3
    scorer = Scorer()
    scorer.announce_order(OrderSpec("order_0", "time", 0.0, 2, BASE_ORDER), 0.0)
    assert scorer.max_score() == 30


# ---- the end-of-trial printout -----------------------------------------------------------

def test_report_has_ariac_2018_format():
    scorer = Scorer()
    scorer.announce_order(OrderSpec("order_1", "time", 10.0, 1, BASE_ORDER), 10.0)
    scorer.announce_order(OrderSpec("order_0", "time", 0.0, 2, BASE_ORDER), 0.0)
    scorer.submit_shipment("order_0_shipment_1", PERFECT[:4], 61.25)
    scorer.submit_shipment("order_1_shipment_0", PERFECT, 70.0)
    report = scorer.format_report(scorer.game_score(123.4567891, 42.0))
    assert report == """\
End of trial. Final score: 23
Score breakdown:
<game_score>
Total game score: [23]
Total process time: [123.457]
Product travel time: [42]
<order_score order_0>
Total order score: [8]
Time taken: [123.457]
Complete: [false]
<shipment_score order_0_shipment_0>
Completion score: [0]
Complete: [false]
Submitted: [false]
Product presence score: [0]
All products bonus: [0]
Product pose score: [0]
</shipment_score>

<shipment_score order_0_shipment_1>
Completion score: [8]
Complete: [false]
Submitted: [true]
Product presence score: [4]
All products bonus: [0]
Product pose score: [4]
</shipment_score>

</order_score>

<order_score order_1>
Total order score: [15]
Time taken: [60]
Complete: [true]
<shipment_score order_1_shipment_0>
Completion score: [15]
Complete: [true]
Submitted: [true]
Product presence score: [5]
All products bonus: [5]
Product pose score: [5]
</shipment_score>

</order_score>

</game_score>
"""


def test_report_of_a_run_without_orders():
    assert format_report(GameScore((), 5.0, 0.0)) == (
        "End of trial. Final score: 0\nScore breakdown:\n<game_score>\nTotal game score: [0]\n"
        "Total process time: [5]\nProduct travel time: [0]\n</game_score>\n")


def test_score_dataclasses_totals():
    shipment = ShipmentScore("t", 1.0, 2.0, 3.0)
    order = OrderScore("order_0", (shipment, ShipmentScore("u", 1.0)))
    assert shipment.total == 6 and order.total == 7 and not order.is_complete
    assert not OrderScore("order_1", ()).is_complete
