"""Lower bounds on the makespan (domains.bounds.arm_work) and the cell problem generator (domains.generate)."""
import os

import pytest

from agile_cell.domains.bounds.arm_work import PickOption, lower_bound, min_visit_cost
from agile_cell.domains.generate import cell_problem_text, main as generate_main
from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_problem
from agile_cell.planning.plan import parse_plan_text
from agile_cell.planning.planner.repair import make_validator

from planner_files import CELL_DOMAIN, CELL_PLAN, CELL_PROBLEM, DATA, PAPER, PICK_S, PLACE_S


@pytest.fixture(scope="module")
def cell():
    domain = load_domain(CELL_DOMAIN)
    return domain, load_problem(CELL_PROBLEM, domain)


def test_default_cell_bound_is_the_arms_work_four_stations_and_the_last_box(cell):
    bound = lower_bound(*cell)
    assert bound.model == "cell"
    assert bound.picks_s == pytest.approx(12 * PICK_S)
    assert bound.places_s == pytest.approx(12 * PLACE_S)
    # 15 parts, 3 a bin: 12 need four bins; from station 3 the cheapest walk is 3-2-4-5 (or 3-4-2-1)
    assert bound.moves_s == pytest.approx(1.27325 + 2.18999 + 1.27325)
    assert bound.tail_s == pytest.approx(0.3 + 4.263435 + 10.53648)  # check, one belt move, the drone
    assert bound.value_s == pytest.approx(89.19, abs=0.01)


def test_the_bound_is_below_a_valid_plan(cell):
    domain, problem = cell
    plan = parse_plan_text(open(CELL_PLAN).read())
    assert make_validator(domain, problem)(plan).valid
    assert lower_bound(domain, problem).value_s <= plan.makespan


def test_filled_slots_and_held_parts_need_no_pick(cell):
    domain, _ = cell
    text = open(CELL_PROBLEM).read()
    one_open = text.replace("(slot_empty order_0_shipment_0_p0)", "").replace("(gripper_free ur10)",
                                                                              "(holding ur10 disk_part)")
    problem = parse_problem(one_open, domain)
    bound = lower_bound(domain, problem)
    assert bound.picks_s == pytest.approx(10 * PICK_S)  # 11 open slots, one part already held
    assert bound.places_s == pytest.approx(11 * PLACE_S)


def test_paper_bound_is_below_the_proven_optimum():
    domain = load_domain(os.path.join(PAPER, "domain.pddl"))
    problem = load_problem(os.path.join(PAPER, "problem.pddl"), domain)
    bound = lower_bound(domain, problem)
    assert bound.model == "paper"
    # 12 picks at their yellow box (1.5), 12 places from beside the box (3.0), yellow boxes 3-4-3-2-1 (2 each)
    assert (bound.picks_s, bound.places_s, bound.moves_s) == pytest.approx((18.0, 36.0, 8.0))
    assert bound.value_s <= 62.5


def test_other_domains_have_no_bound():
    domain = load_domain(os.path.join(DATA, "depots_like", "domain.pddl"))
    problem = load_problem(os.path.join(DATA, "depots_like", "problem.pddl"), domain)
    assert lower_bound(domain, problem) is None


def test_min_visit_cost_takes_the_cheapest_set_of_stations():
    dist = {(a, b): abs(ord(a) - ord(b)) * 1.0 for a in "abc" for b in "abc"}
    options = [PickOption("a", "k", "p1", 1.0), PickOption("c", "k", "p2", 1.0), PickOption("c", "k", "p3", 1.0)]
    assert min_visit_cost("a", "abc", dist, options, {"k": 1}) == (1.0, 0.0)
    assert min_visit_cost("a", "abc", dist, options, {"k": 2}) == (2.0, 2.0)  # a then c
    assert min_visit_cost("b", "abc", dist, options, {"k": 2}) == (2.0, 1.0)  # c has two
    assert min_visit_cost("a", "abc", dist, options, {"k": 2}, fallback_s=1.5) == (2.5, 0.0)


def test_generated_twelve_parts_two_boxes_is_the_default_trial(cell):
    domain, default = cell
    problem = parse_problem(cell_problem_text(12, 2), domain)
    assert set(problem.init_facts) == set(default.init_facts)
    differ = {f.name for f in set(problem.init_fluents) | set(default.init_fluents)
              if problem.init_fluents.get(f) != pytest.approx(default.init_fluents.get(f))}
    assert differ <= {"discard_duration"}  # one calibrated value for every station


def test_generated_problems_parse_and_scale(cell, tmp_path, capsys):
    domain, _ = cell
    out = tmp_path / "cell24.pddl"
    assert generate_main(["--parts", "24", "--boxes", "4", "--types", "2", "-o", str(out)]) == 0
    problem = load_problem(str(out), domain)
    bound = lower_bound(domain, problem)
    assert bound.picks_s == pytest.approx(24 * PICK_S) and bound.places_s == pytest.approx(24 * PLACE_S)
    assert generate_main(["--parts", "25", "--boxes", "4"]) == 2
    assert "multiple" in capsys.readouterr().err
