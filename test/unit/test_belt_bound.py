"""The belt-aware lower bound of the cell model (domains.bounds.belt_aware)."""
import os

import pytest

from agile_cell.domains.bounds.arm_work import lower_bound
from agile_cell.domains.bounds.belt_aware import belt_aware_bound
from agile_cell.domains.generate import cell_problem_text
from agile_cell.domains.order_search import constructive_plan, improve_order
from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_problem
from agile_cell.planning.plan import parse_plan_text
from agile_cell.planning.planner.repair import make_validator

from planner_files import CELL_DOMAIN, CELL_PLAN, CELL_PROBLEM, PAPER, PICK_S

BELT_S = 4.263435  # one belt offset


@pytest.fixture(scope="module")
def domain():
    return load_domain(CELL_DOMAIN)


def test_default_problem_adds_the_belt_the_picks_cannot_hide(domain):
    problem = load_problem(CELL_PROBLEM, domain)
    base, belt = lower_bound(domain, problem), belt_aware_bound(problem)
    # four one-offset belt moves before the last place, each sharing a gap with at most one pick
    assert belt.belt_wait_s == pytest.approx(8 * PICK_S + 4 * BELT_S - base.picks_s - base.moves_s)
    assert belt.tail_s == pytest.approx(base.tail_s)  # the last box: check, one belt move, the drone
    assert belt.value_s == pytest.approx(90.64, abs=0.01) and belt.value_s > base.value_s
    assert "belt waits" in belt.describe()
    plan = parse_plan_text(open(CELL_PLAN).read())
    assert make_validator(domain, problem)(plan).valid and belt.value_s <= plan.makespan


@pytest.mark.parametrize("parts,boxes,bins,types", [(6, 1, 5, 1), (12, 2, 5, 2), (18, 3, 4, 3), (24, 4, 5, 1)])
def test_the_bound_is_below_searched_plans_of_generated_problems(domain, parts, boxes, bins, types):
    problem = parse_problem(cell_problem_text(parts, boxes, bins=bins, types=types), domain)
    validate = make_validator(domain, problem)
    plan = improve_order(constructive_plan(domain, problem), domain, problem, validate, time_budget_s=600.0,
                         seed=1, max_evaluations=300).plan
    bound = belt_aware_bound(problem)
    assert validate(plan).valid
    assert lower_bound(domain, problem).value_s <= bound.value_s <= plan.makespan


def test_a_later_box_ships_after_the_last_place_so_its_flight_counts(domain):
    """With four boxes the last place goes into the box that ships farthest: the others ship at or
    behind its offset, before it. The tail is one check, one belt move and one flight."""
    problem = parse_problem(cell_problem_text(24, 4), domain)
    bound = belt_aware_bound(problem)
    assert bound.tail_s == pytest.approx(0.3 + BELT_S + 10.53648, abs=1e-3)


def test_problems_it_does_not_cover_get_none(domain):
    text = open(CELL_PROBLEM).read()
    held = parse_problem(text.replace("(gripper_free ur10)", "(holding ur10 disk_part)"), domain)
    assert belt_aware_bound(held) is None
    backwards = parse_problem(text.replace("(belt_can_move belt_offset_0 belt_offset_1)",
                                           "(belt_can_move belt_offset_1 belt_offset_0)"), domain)
    assert belt_aware_bound(backwards) is None
    paper_domain = load_domain(os.path.join(PAPER, "domain.pddl"))
    paper = load_problem(os.path.join(PAPER, "problem.pddl"), paper_domain)
    assert belt_aware_bound(paper) is None
