"""The walk-aware lower bound of the cell model (domains.bounds.walk_aware)."""
import os

import pytest

from agile_cell.domains.bounds.arm_work import lower_bound
from agile_cell.domains.bounds.belt_aware import belt_aware_bound
from agile_cell.domains.bounds.walk_aware import walk_aware_bound, walk_aware_path
from agile_cell.domains.generate import cell_problem_text
from agile_cell.domains.order_search import constructive_plan, improve_from_both, improve_order, walk_plan
from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_problem
from agile_cell.planning.plan import parse_plan_text
from agile_cell.planning.planner.repair import make_validator

from planner_files import CELL_DOMAIN, CELL_PLAN, CELL_PROBLEM, PAPER, PICK_S, PLACE_S

MOVE_S = 1.27325  # one station along the rail


@pytest.fixture(scope="module")
def domain():
    return load_domain(CELL_DOMAIN)


def searched_plan(domain, problem, evaluations=300):
    validate = make_validator(domain, problem)
    plan = improve_order(constructive_plan(domain, problem), domain, problem, validate, time_budget_s=600.0,
                         seed=1, max_evaluations=evaluations).plan
    assert validate(plan).valid
    return plan


def test_default_problem_counts_the_move_no_belt_move_hides(domain):
    """The default trial: four belt moves before the last place, each beside one pick, and four moves
    of the arm, one of which (to the first place) no belt move can hide."""
    problem = load_problem(CELL_PROBLEM, domain)
    walk, belt = walk_aware_bound(problem), belt_aware_bound(problem)
    assert walk.value_s == pytest.approx(91.91, abs=0.01) and walk.value_s > belt.value_s + MOVE_S - 0.01
    assert walk.picks_s == pytest.approx(12 * PICK_S) and walk.places_s == pytest.approx(12 * PLACE_S)
    assert walk.moves_s == pytest.approx(4 * MOVE_S) and walk.tail_s == pytest.approx(belt.tail_s)
    assert walk.value_s == pytest.approx(walk.picks_s + walk.places_s + walk.moves_s + walk.belt_wait_s + walk.tail_s)
    assert "walk-aware" in walk.describe()
    plan = parse_plan_text(open(CELL_PLAN).read())
    assert make_validator(domain, problem)(plan).valid and walk.value_s <= plan.makespan
    assert walk.value_s <= searched_plan(domain, problem).makespan
    # so no plan of it comes within 3 % of the reference bound (arm_work)
    assert walk.value_s > 1.03 * lower_bound(domain, problem).value_s


@pytest.mark.parametrize("parts,boxes,bins,types", [(2, 1, 3, 1), (4, 2, 3, 1), (6, 1, 5, 1), (6, 2, 3, 2),
                                                    (8, 2, 4, 2)])
def test_the_bound_lies_between_the_belt_bound_and_searched_plans(domain, parts, boxes, bins, types):
    problem = parse_problem(cell_problem_text(parts, boxes, bins=bins, types=types), domain)
    walk = walk_aware_bound(problem)
    assert walk is not None
    assert belt_aware_bound(problem).value_s - 1e-9 <= walk.value_s <= searched_plan(domain, problem).makespan


@pytest.mark.parametrize("parts", [2, 3])
def test_on_one_box_the_bound_is_the_best_plan_but_the_dispatch_separations(domain, parts):
    problem = parse_problem(cell_problem_text(parts, 1, bins=3), domain)
    plan = searched_plan(domain, problem)
    assert 0.0 <= plan.makespan - walk_aware_bound(problem).value_s < 0.05


def test_problems_it_does_not_cover_get_none(domain):
    text = open(CELL_PROBLEM).read()
    held = parse_problem(text.replace("(gripper_free ur10)", "(holding ur10 disk_part)"), domain)
    assert walk_aware_bound(held) is None
    backwards = parse_problem(text.replace("(belt_can_move belt_offset_0 belt_offset_1)",
                                           "(belt_can_move belt_offset_1 belt_offset_0)"), domain)
    assert walk_aware_bound(backwards) is None
    paper_domain = load_domain(os.path.join(PAPER, "domain.pddl"))
    assert walk_aware_bound(load_problem(os.path.join(PAPER, "problem.pddl"), paper_domain)) is None
    assert walk_aware_bound(parse_problem(cell_problem_text(24, 4), domain)) is None  # too many states
    assert walk_aware_bound(load_problem(CELL_PROBLEM, domain), max_states=100) is None


def test_its_path_is_a_plan_of_the_default_problem_at_the_bound_but_the_separations(domain):
    problem = load_problem(CELL_PROBLEM, domain)
    plan = walk_plan(domain, problem)
    assert make_validator(domain, problem)(plan).valid and plan.source == "walk-aware path"
    assert 0.0 <= plan.makespan - walk_aware_bound(problem).value_s < 0.05


def test_an_upper_bound_prunes_but_keeps_the_value_a_deadline_gives_up(domain):
    problem = load_problem(CELL_PROBLEM, domain)
    exact = walk_aware_bound(problem).value_s
    assert walk_aware_path(problem, upper_s=100.3)[0].value_s == pytest.approx(exact)
    assert walk_aware_path(problem, deadline_s=0.0, clock=lambda: 1.0) is None


def test_the_order_search_can_start_from_the_path_when_it_is_found_in_time(domain):
    """LPG-td's 100.3 s plan of the default problem, 1.5 s of the demo's search (a clock that moves
    1 ms a reading, so the path is found within its share whatever the machine's load)."""
    problem = load_problem(CELL_PROBLEM, domain)
    validate = make_validator(domain, problem)
    ticks = iter(range(10 ** 9))
    plan = improve_from_both(parse_plan_text(open(CELL_PLAN).read()), domain, problem, validate, 1.5,
                             clock=lambda: next(ticks) * 1e-3, walk_share=0.5)
    assert validate(plan).valid and plan.makespan < walk_aware_bound(problem).value_s + 0.05


def test_a_beam_of_500_states_finds_the_same_plan_of_the_default_problem(domain):
    problem = load_problem(CELL_PROBLEM, domain)
    beamed, exact = walk_plan(domain, problem, beam=500), walk_plan(domain, problem)
    assert make_validator(domain, problem)(beamed).valid
    assert beamed.makespan == pytest.approx(exact.makespan, abs=1e-6)
