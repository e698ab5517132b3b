"""The order search on the seed paper's model (domains.paper_order, through domains.order_search)."""
import os
from types import SimpleNamespace

import pytest

from agile_cell.domains.bench_suite import PAPER_OPTIMUM_S
from agile_cell.domains.order_search import (ORDER_SEARCHES, PAPER_ORDER_SEARCH, constructive_plan,
                                                      improve_from_both, improve_order, make_decoder)
from agile_cell.domains.paper_order import PaperDecoder, is_paper_domain
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.plan import parse_plan_text
from agile_cell.planning.planner.repair import make_validator, reschedule

from planner_files import DATA, PAPER
#: 28 actions after the first, each 1 ms later than the exact schedule (DEFAULT_SEPARATION_S)
SEPARATIONS_S = 0.03


@pytest.fixture(scope="module")
def paper():
    domain = load_domain(os.path.join(PAPER, "domain.pddl"))
    problem = load_problem(os.path.join(PAPER, "problem.pddl"), domain)
    lpg = parse_plan_text(open(os.path.join(DATA, "lpg_outputs", "paper_fixed_n2_seed1", "plan")).read())
    return domain, problem, make_validator(domain, problem), lpg


def test_the_paper_domains_have_a_decoder_and_other_domains_none(paper):
    domain, problem, _, _ = paper
    assert is_paper_domain(domain) and PAPER_ORDER_SEARCH.recognises(domain)
    assert isinstance(make_decoder(domain, problem), PaperDecoder)
    printed = load_domain(os.path.join(PAPER, "domain_as_printed.pddl"))
    assert is_paper_domain(printed)
    mini = load_domain(os.path.join(DATA, "planner", "minicell_domain.pddl"))
    assert not any(search.recognises(mini) for search in ORDER_SEARCHES) and make_decoder(mini, problem) is None


def test_the_optimal_plans_tokens_decode_to_the_optimum(paper):
    domain, problem, validate, _ = paper
    optimal = parse_plan_text(open(os.path.join(DATA, "paper", "optimal_plan.txt")).read())
    decoder = PaperDecoder(domain, problem, 0.001)
    tokens = decoder.tokens(optimal)
    assert all(name != "ur_move" for name, _, _ in tokens)
    makespan, grounds, timing = decoder.evaluate(tokens)
    assert PAPER_OPTIMUM_S <= makespan <= PAPER_OPTIMUM_S + SEPARATIONS_S
    assert validate(decoder.to_plan(grounds, timing, "decoded")).valid


def test_an_lpg_plan_decodes_to_a_valid_plan_no_longer_than_its_rescheduled_copy(paper):
    """The arm walks between stations in short moves (durations grow with the squared distance)."""
    domain, problem, validate, lpg = paper
    decoder = PaperDecoder(domain, problem, 0.001)
    makespan, grounds, timing = decoder.evaluate(decoder.tokens(lpg))
    decoded = decoder.to_plan(grounds, timing, "decoded")
    assert validate(decoded).valid
    assert makespan <= reschedule(lpg, domain, problem, "interference").makespan + 1e-6
    long_moves = [a for a in lpg.actions if a.name == "ur_move" and a.duration_s > 5.0]
    assert long_moves and all(a.duration_s <= 3.0 for a in decoded.actions if a.name == "ur_move")


def test_sequences_that_cannot_be_played_or_miss_the_goal_decode_to_none(paper):
    domain, problem, _, lpg = paper
    decoder = PaperDecoder(domain, problem, 0.001)
    tokens = decoder.tokens(lpg)
    first_place = next(i for i, t in enumerate(tokens) if t[0] == "ur_place")
    assert decoder.decode(tokens[:first_place] + tokens[first_place + 1:]) is None  # two picks, one gripper
    assert decoder.decode(tokens[:-1]) is None  # the last disk never placed
    assert decoder.decode([("ur_place", ("disk1", "shippingbox1"), None)] + tokens) is None  # nothing held


def test_a_belt_move_while_the_arm_is_at_a_box_steps_off_first(paper):
    domain, problem, validate, _ = paper
    decoder = PaperDecoder(domain, problem, 0.001)
    tokens = [("ur_pick", (f"disk{i}",), None) if k == 0 else ("ur_place", (f"disk{i}", box), station)
              for i, box in [(d, "shippingbox1") for d in range(1, 7)] + [(d, "shippingbox2") for d in range(7, 13)]
              for k, station in ((0, None), (1, box))]
    tokens.insert(2, ("shippingbox_move", ("yellowbox2",), None))  # the arm is at shippingbox1 then
    makespan, grounds, timing = decoder.evaluate(tokens)
    belt = grounds.index(next(g for g in grounds if g[0] == "shippingbox_move"))
    assert grounds[belt - 1][0] == "ur_move" and grounds[belt - 1][1][2].startswith("yellowbox")
    assert validate(decoder.to_plan(grounds, timing, "decoded")).valid


def test_the_decomposition_by_order_reaches_the_proven_optimum(paper):
    domain, problem, validate, _ = paper
    plan = constructive_plan(domain, problem)
    assert plan is not None and validate(plan).valid
    assert PAPER_OPTIMUM_S <= plan.makespan <= PAPER_OPTIMUM_S + SEPARATIONS_S


def test_the_search_from_an_lpg_plan_returns_a_valid_plan_no_longer(paper):
    domain, problem, validate, lpg = paper
    result = improve_order(lpg, domain, problem, validate, time_budget_s=600.0, seed=1, max_evaluations=300)
    assert validate(result.plan).valid and result.evaluations == 300
    assert PAPER_OPTIMUM_S <= result.plan.makespan < lpg.makespan
    never = lambda candidate: SimpleNamespace(valid=False)
    assert improve_order(lpg, domain, problem, never, time_budget_s=600.0, max_evaluations=50).plan is lpg


def test_the_search_from_both_starts_keeps_the_optimum(paper):
    domain, problem, validate, lpg = paper
    ticks = iter(range(10 ** 6))
    both = improve_from_both(lpg, domain, problem, validate, time_budget_s=40.0, clock=lambda: next(ticks) * 0.1)
    assert validate(both).valid and both.makespan <= PAPER_OPTIMUM_S + SEPARATIONS_S
