"""GEAR 2.1.7's 15 scoring tests (``test_ariac/test_scoring``), scored by this cell.

Each case (:mod:`gear_scoring_cases`) is scored twice: by the loader, order queue and scorer
alone, the boxes holding the spawned products exactly at their spawn poses; and by the simulated
cell, where they fall into the boxes and settle before the start, as GEAR's tests run it. Both
must give the score GEAR's ``.test`` file expects.
"""
from __future__ import annotations

from typing import List, Sequence, Tuple

import pytest

from agile_cell.cell.poses import rpy_to_quat
from agile_cell.sim.cell import Cell, OrderAnnouncer
from agile_cell.sim.scorer import BoxProduct, Scorer
from agile_cell.sim.trial import parse_trial
from agile_cell.sim.trial_model import Trial
from agile_cell.sim.world import ContentItem
from gear_scoring_cases import CASES, EXTRA_GEARS, BASE, FAULTY_RANDOM, PLUS_FAULTY, concatenate

CASE_IDS = [case[0] for case in CASES]


def box_products(trial: Trial, box: str) -> List[BoxProduct]:
    return [BoxProduct(part.type, part.xyz_in_box, rpy_to_quat(*part.rpy), trial.is_faulty(part.name))
            for part in trial.box_parts if part.box == box]


def score_case(documents: Sequence[dict], submissions: Sequence[Tuple[str, str]]) -> float:
    """The score on /ariac/current_score after the GEAR test's start and submissions."""
    trial = parse_trial(concatenate(tuple(documents)))
    scorer = Scorer(trial.orders)
    announcer = OrderAnnouncer(trial.orders, scorer)
    boxes = {box.name: box_products(trial, box.name) for box in trial.shipping_boxes}
    contents = [[_item(product) for product in items] for items in boxes.values()]
    time_s = 0.0
    for _ in range(15):                 # the test waits 1.5 s after the start: conditions fire
        announcer.update(time_s, contents)
        time_s += 0.1
    for box, shipment_type in submissions:
        scorer.submit_shipment(shipment_type, boxes[box], time_s)
        for _ in range(50):             # 5 s between submissions
            announcer.update(time_s, contents)
            time_s += 0.1
    return scorer.current_total()


def _item(product: BoxProduct):
    """A box content item as the order queue counts it (type and QC verdict matter)."""
    return ContentItem("", product.type, product.xyz, product.quat_xyzw, product.is_faulty)


@pytest.mark.parametrize("name, documents, submissions, expected", CASES, ids=CASE_IDS)
def test_gear_scoring_case_scores_what_gear_expects(name, documents, submissions, expected):
    assert score_case(documents, submissions) == expected


@pytest.mark.parametrize("name, documents, submissions, expected", CASES, ids=CASE_IDS)
def test_gear_scoring_case_scores_what_gear_expects_in_the_simulated_cell(name, documents, submissions, expected):
    with Cell(parse_trial(concatenate(tuple(documents)))) as cell:
        assert cell.start_competition()[0]
        cell.step(1500)                               # GEAR's test waits 1.5 s after the start
        for box, shipment_type in submissions:
            status, _ = cell.submit_shipment(box, shipment_type)
            assert status.box_taken, f"{box} as {shipment_type}: {status.value}"
            cell.step(500)
        assert cell.current_score() == expected


def test_the_faulty_names_are_the_extra_gears_as_gear_names_them():
    trial = parse_trial(concatenate((BASE, PLUS_FAULTY)))
    faulty = sorted(part.xyz_in_box[:2] for part in trial.box_parts if trial.is_faulty(part.name))
    assert faulty == sorted(EXTRA_GEARS)


def test_the_randomized_faulty_names_are_a_rod_and_a_gear_in_the_box():
    trial = parse_trial(concatenate((BASE, FAULTY_RANDOM)))
    assert sorted(part.type for part in trial.box_parts if trial.is_faulty(part.name)) == [
        "gear_part", "piston_rod_part"]
