"""Local search over a cell plan's action order (domains.order_search with the cell_order decoder)."""
import os
from types import SimpleNamespace

import pytest

from agile_cell.domains.bounds.arm_work import lower_bound
from agile_cell.domains.cell_order import CellDecoder, is_cell_domain
from agile_cell.domains.generate import cell_problem_text
from agile_cell.domains.order_search import constructive_plan, improve_from_both, improve_order
from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_problem
from agile_cell.planning.plan import parse_plan_text, retimed_plan
from agile_cell.planning.planner.repair import make_validator

from planner_files import CELL_DOMAIN, CELL_PLAN, CELL_PROBLEM, DATA


@pytest.fixture(scope="module")
def cell():
    domain = load_domain(CELL_DOMAIN)
    problem = load_problem(CELL_PROBLEM, domain)
    return domain, problem, make_validator(domain, problem), parse_plan_text(open(CELL_PLAN).read())


def test_a_plans_tokens_decode_to_a_valid_plan_as_long(cell):
    domain, problem, validate, plan = cell
    decoder = CellDecoder(domain, problem)
    tokens = decoder.tokens(plan)
    assert [name for name, _ in tokens].count("ur_pick") == 12 and all(n != "ur_move" for n, _ in tokens)
    makespan, grounds, timing = decoder.evaluate(tokens)
    decoded = decoder.to_plan(grounds, timing, "decoded")
    assert validate(decoded).valid
    def work(actions):
        return sorted(a.signature() for a in actions if a.name != "ur_move")
    assert work(decoded.actions) == work(plan.actions)  # the arm's moves are derived (LPG's detours merged)
    assert makespan <= plan.makespan + 0.05


def test_search_returns_a_valid_plan_no_longer_and_above_the_bound(cell):
    domain, problem, validate, plan = cell
    result = improve_order(plan, domain, problem, validate, time_budget_s=600.0, seed=0, max_evaluations=400)
    assert result.evaluations == 400
    assert validate(result.plan).valid
    assert lower_bound(domain, problem).value_s <= result.plan.makespan <= plan.makespan
    assert result.plan.makespan < plan.makespan - 1.0  # LPG's plan has idle time and detours


def test_an_infeasible_order_is_never_returned(cell):
    domain, problem, validate, plan = cell
    decoder = CellDecoder(domain, problem)
    tokens = decoder.tokens(plan)
    last_place = max(i for i, t in enumerate(tokens) if t[0] == "ur_place")
    assert decoder.evaluate(tokens[:last_place] + tokens[last_place + 1:]) is None  # a box never complete
    assert decoder.evaluate([t for t in tokens if t[0] != "shippingbox_move"]) is not None  # boxes moved at the end
    assert decoder.decode([("ur_place", tokens[1][1])] + tokens) is not None  # the validator checks the gripper
    never = lambda candidate: SimpleNamespace(valid=False)
    result = improve_order(plan, domain, problem, never, time_budget_s=600.0, max_evaluations=100)
    assert result.plan is plan


def test_other_domains_are_left_alone():
    domain = load_domain(os.path.join(DATA, "planner", "minicell_domain.pddl"))
    problem = load_problem(os.path.join(DATA, "planner", "minicell_problem.pddl"), domain)
    plan = parse_plan_text(open(os.path.join(DATA, "lpg_outputs", "minicell_n5_seed1", "plan")).read())
    assert not is_cell_domain(domain)
    result = improve_order(plan, domain, problem, make_validator(domain, problem), time_budget_s=600.0)
    assert result.plan is plan and result.evaluations == 0
    assert constructive_plan(domain, problem) is None


def test_constructive_plan_by_order_is_valid_for_a_generated_problem():
    domain = load_domain(CELL_DOMAIN)
    problem = parse_problem(cell_problem_text(24, 4), domain)
    plan = constructive_plan(domain, problem)
    validate = make_validator(domain, problem)
    assert plan is not None and validate(plan).valid
    better = improve_order(plan, domain, problem, validate, time_budget_s=600.0, max_evaluations=200)
    assert validate(better.plan).valid and better.plan.makespan <= plan.makespan



def _ticking_clock(step_s: float = 0.001):
    """A clock that advances ``step_s`` per reading: searches of a fixed number of steps, whatever the CPU."""
    ticks = iter(range(10 ** 9))
    return lambda: next(ticks) * step_s


def test_the_search_from_both_starts_returns_a_valid_plan_no_longer_than_either(cell):
    domain, problem, validate, plan = cell
    both = improve_from_both(plan, domain, problem, validate, time_budget_s=0.6, clock=_ticking_clock())
    assert validate(both).valid
    assert lower_bound(domain, problem).value_s <= both.makespan <= plan.makespan
    start = constructive_plan(domain, problem)
    assert start is not None and both.makespan <= start.makespan

def _dispatch_with_planned_durations(plan, domain):
    """Run ``plan``'s esterel graph with a fake clock, every action taking its planned duration."""
    from agile_cell.planning.dispatch import ACTION_ENABLED, ACTION_SUCCEEDED_TO_GOAL_STATE, EsterelDispatcher
    from agile_cell.planning.esterel import build_esterel_graph, graph_defect
    graph = build_esterel_graph(plan, domain)
    assert graph_defect(graph) is None
    clock = SimpleNamespace(now_s=0.0)
    dispatched = []
    dispatcher = EsterelDispatcher(graph, lambda: clock.now_s, dispatched.append, lambda action: True,
                                   wait_for_planned_start=False)  # the graph alone orders the actions
    running, seen, result = {}, 0, dispatcher.tick()
    for _ in range(10 * len(plan.actions) + 10):
        if result is not None:
            break
        for action in dispatched[seen:]:
            running[action.action_id] = clock.now_s + action.duration_s
        seen = len(dispatched)
        assert running, "the dispatch waits for nothing"
        action_id = min(running, key=running.get)
        clock.now_s = running.pop(action_id)
        assert dispatcher.on_feedback(action_id, ACTION_ENABLED)
        assert dispatcher.on_feedback(action_id, ACTION_SUCCEEDED_TO_GOAL_STATE)
        result = dispatcher.tick()
    return result


def test_the_searched_plan_dispatches_in_an_order_the_validator_accepts(cell):
    """The esterel graph of a searched plan (belt moves beside picks, checks right after the last
    place) orders what it must: executed with the planned durations, the dispatch's own start times
    make a valid plan of about the planned makespan."""
    domain, problem, validate, plan = cell
    searched = improve_order(plan, domain, problem, validate, time_budget_s=600.0, seed=1, max_evaluations=400).plan
    result = _dispatch_with_planned_durations(searched, domain)
    assert result is not None and result.success
    # the dispatcher starts an action the instant its predecessors end: 2 ms more per later dispatch
    # separate them as the validator wants, keeping the dispatch order
    rank = {e.action_id: i for i, e in enumerate(sorted(result.executed, key=lambda e: e.start_s))}
    start = {e.action_id: e.start_s + 0.002 * rank[e.action_id] for e in result.executed}
    executed = retimed_plan(searched, [(start[a.action_id], a.duration_s) for a in searched.actions])
    assert validate(executed).valid, validate(executed).reason
    assert len(result.executed) == len(searched.actions)
    assert executed.makespan <= searched.makespan + 0.002 * len(searched.actions)
