"""Bad inputs against the pure core: every one is refused or answered, within a per-call
deadline, and a refused update leaves the knowledge exactly as it was (digest before/after)."""
from __future__ import annotations

import math
import threading
from pathlib import Path
from typing import Any, Callable

import pytest

from agile_cell.planning.dispatch import EsterelDispatcher, SimpleDispatcher, dispatch_deadline_s
from agile_cell.planning.errors import KnowledgeError, PlanParseError
from agile_cell.planning.esterel import (CONDITION_EDGE, EsterelEdge, build_esterel_graph, graph_defect)
from agile_cell.planning.knowledge import (
    Fact, FormulaGoal, FunctionValue, Inequality, Instance, KnowledgeStore, Metric, Update, UpdateType)
from agile_cell.planning.knowledge.bench import bench_domain, format_table, measure
from agile_cell.planning.knowledge.limits import MAX_MAGNITUDE, MAX_NAME_LENGTH
from agile_cell.planning.pddl.model import BinOp, Comparison, FluentRef, Num
from agile_cell.planning.pddl.parser import load_domain, parse_problem
from agile_cell.planning.plan import PlannedAction, make_plan, parse_plan_text_strict, plan_defect
from agile_cell.planning.planner.anytime import AnytimePlanner
from agile_cell.sim.errors import TrialError
from agile_cell.sim.trial import load_trial

DATA = Path(__file__).resolve().parents[1] / "data" / "kb_test"
CALL_TIMEOUT_S = 20.0
ADD, GOAL, REMOVE = UpdateType.ADD_KNOWLEDGE, UpdateType.ADD_GOAL, UpdateType.REMOVE_KNOWLEDGE


def bounded(fn: Callable[[], Any], timeout_s: float = CALL_TIMEOUT_S) -> Any:
    """``fn()``, failing the test if it does not return within ``timeout_s`` (a hang)."""
    outcome: dict = {}

    def target() -> None:
        try:
            outcome["value"] = fn()
        except BaseException as error:  # re-raised in the test's thread
            outcome["error"] = error
    worker = threading.Thread(target=target, daemon=True)
    worker.start()
    worker.join(timeout_s)
    assert not worker.is_alive(), f"the call did not return within {timeout_s} s"
    if "error" in outcome:
        raise outcome["error"]
    return outcome.get("value")


def digest(store: KnowledgeStore) -> tuple:
    return (tuple(store.instances()), tuple(store.facts()), tuple(store.functions()),
            tuple(store.timed_knowledge()), tuple(store.goals()), store.metric, store.revision)


@pytest.fixture
def store() -> KnowledgeStore:
    kb = KnowledgeStore(load_domain(DATA / "domain.pddl"), clock=lambda: 0.0)
    kb.update_array([Update(ADD, Instance("robot", "r1")), Update(ADD, Instance("box", "b1")),
                     Update(ADD, Fact("robot_at", ("r1", "home"))),
                     Update(ADD, FunctionValue("parts_in", ("b1",), 2.0)),
                     Update(GOAL, Fact("open", ("b1",)))])
    return kb


def _ratio(a: Any, b: Any) -> Any:
    return BinOp("/", a, b)


BAD_UPDATES = {
    "instance named and": Update(ADD, Instance("robot", "and")),
    "instance named not": Update(ADD, Instance("robot", "not")),
    "instance named either": Update(ADD, Instance("robot", "either")),
    "instance named at": Update(ADD, Instance("robot", "at")),
    "5000-character name": Update(ADD, Instance("robot", "r" * 5000)),
    "function value 1e300": Update(ADD, FunctionValue("parts_in", ("b1",), 1e300)),
    "function value nan": Update(ADD, FunctionValue("parts_in", ("b1",), math.nan)),
    "increase beyond the bound": Update(ADD, FunctionValue("parts_in", ("b1",), MAX_MAGNITUDE, "increase")),
    "goal (flying pigs)": Update(GOAL, FormulaGoal("(flying pigs)")),
    "formula goal with an unknown object": Update(GOAL, FormulaGoal("(or (open b1) (open nowhere))")),
    "formula goal nested 200 deep": Update(GOAL, FormulaGoal("(not " * 200 + "(open b1)" + ")" * 200)),
    "formula goal dividing by zero": Update(GOAL, FormulaGoal("(or (open b1) (> (/ 1 0) 0))")),
    "goal (> (/ 1 0) 0)": Update(GOAL, Inequality(Comparison(">", _ratio(Num(1), Num(0)), Num(0)))),
    "goal dividing by (- 2 2)": Update(GOAL, Inequality(Comparison(
        ">", _ratio(FluentRef("parts_in", ("b1",)), BinOp("-", Num(2), Num(2))), Num(0)))),
    "goal with 1e300": Update(GOAL, Inequality(Comparison(">", FluentRef("parts_in", ("b1",)), Num(1e300)))),
    "metric dividing by zero": Update(UpdateType.ADD_METRIC, Metric("minimize", _ratio(Num(1), Num(0)))),
    "fact of an unknown predicate": Update(ADD, Fact("flying", ("r1",))),
    "goal of an unknown predicate": Update(GOAL, Fact("flying", ("pigs",))),
}


@pytest.mark.parametrize("name", sorted(BAD_UPDATES))
def test_the_kb_refuses_what_a_planner_cannot_take(store, name):
    before = digest(store)
    with pytest.raises(KnowledgeError) as refused:
        bounded(lambda: store.update(BAD_UPDATES[name], "test"))
    assert str(refused.value)
    assert digest(store) == before


def test_a_refusal_inside_an_array_names_the_update_and_rolls_back(store):
    before = digest(store)
    updates = [Update(REMOVE, Instance("box", "b1")), Update(ADD, Instance("robot", "or"))]
    with pytest.raises(KnowledgeError, match="update 2 of 2.*'or'"):
        store.update_array(updates)
    assert digest(store) == before


def test_the_limits_still_accept_what_the_cell_uses(store):
    assert store.update(Update(ADD, Instance("robot", "r" * MAX_NAME_LENGTH)))
    assert store.update(Update(ADD, Instance("robot", "at_home")))
    assert store.update(Update(ADD, FunctionValue("parts_in", ("b1",), -MAX_MAGNITUDE)))
    assert store.update(Update(GOAL, FormulaGoal("(or (open b1) (robot_at r1 home))")))
    assert store.update(Update(GOAL, FormulaGoal("(exists (?r - robot) (robot_at ?r home))")))
    assert store.update(Update(GOAL, Inequality(Comparison(">", _ratio(Num(1), Num(2)), Num(0)))))


def test_a_batch_removal_cascades_like_single_removals(store):
    """One cascade per run of removals: a re-added instance keeps its new facts."""
    store.update_array([Update(ADD, Instance("robot", "r2")), Update(ADD, Fact("free", ("r2",))),
                        Update(ADD, Fact("free", ("r1",)))])
    store.update_array([Update(REMOVE, Instance("robot", "r1")), Update(REMOVE, Instance("robot", "r2")),
                        Update(ADD, Instance("robot", "r2")), Update(ADD, Fact("free", ("r2",)))])
    assert store.facts("free") == [Fact("free", ("r2",))]
    assert store.facts("robot_at") == []
    assert store.instances("robot") == ["r2"]


def test_ground_removes_and_goal_removes_are_exact(store):
    assert not store.update(Update(REMOVE, Fact("robot_at", ("r1", "home"), True)))
    assert store.update(Update(REMOVE, Fact("robot_at", ("r1", "home"))))
    assert store.update(Update(UpdateType.REMOVE_GOAL, Fact("open", ("b1",))))
    assert store.goals() == [] and store.facts() == []


# ---- growth (ratios of times, not timings) -------------------------------------------------

def test_no_user_triggerable_operation_grows_quadratically():
    sizes = (2000, 8000)  # 4x the size: linear ~4x, n log n ~5x, quadratic ~16x
    # CPU times (bench._timed), the best of three runs per size: a busy machine only ever adds time
    runs = [bounded(lambda: measure(sizes), 120.0) for _ in range(3)]
    times = {name: tuple(min(run[name][i] for run in runs) for i in range(len(sizes))) for name in runs[0]}
    print("\n" + format_table(sizes, times))
    for name, (small, large) in times.items():
        if large < 0.02:  # too short to time reliably: nothing can be quadratic at that cost
            continue
        assert large / max(small, 1e-6) < 11, f"{name}: {small:.3f} s -> {large:.3f} s"


def test_problem_parsing_still_drops_duplicate_objects_and_facts():
    domain = bench_domain()
    problem = parse_problem("(define (problem p) (:domain roads) (:objects a b a - location)"
                            "(:init (road a b) (road a b)) (:goal (and)))", domain)
    assert problem.objects == [("a", "location"), ("b", "location")]
    assert len(problem.init_facts) == 1


# ---- plans and dispatch ----------------------------------------------------------------------

@pytest.mark.parametrize("text", ["hello world\n", "Plan computed:\nnothing here\n", "(define (problem p))"])
def test_garbage_plan_text_is_not_a_plan(text):
    with pytest.raises(PlanParseError, match="no plan"):
        parse_plan_text_strict(text)


@pytest.mark.parametrize("text", ["", "\n\n", "; no actions needed\n"])
def test_empty_or_comment_only_text_is_the_empty_plan(text):
    assert parse_plan_text_strict(text).actions == ()


def test_a_nan_or_negative_duration_is_a_plan_defect():
    good = PlannedAction(0, "drive", ("t0", "a", "b"), 0.0, 1.0)
    assert plan_defect([good]) is None
    for start, duration in ((0.0, math.nan), (0.0, -1.0), (math.inf, 1.0)):
        assert "finite" in plan_defect([PlannedAction(0, "drive", (), start, duration)])
    assert plan_defect([good, good]) is not None


def _chain_graph():
    plan = make_plan([("drive", ("t0", "l0", "l1"), 0.0, 1.0), ("drive", ("t0", "l1", "l2"), 1.0, 1.0)])
    return build_esterel_graph(plan, bench_domain())


def test_a_cyclic_graph_is_refused():
    graph = _chain_graph()
    assert graph_defect(graph) is None
    back = EsterelEdge(len(graph.edges), CONDITION_EDGE, "back", [4], [1])
    graph.edges.append(back)
    graph.nodes[4].edges_out.append(back.edge_id)
    graph.nodes[1].edges_in.append(back.edge_id)
    assert "cycle" in bounded(lambda: graph_defect(graph))


@pytest.mark.parametrize("lower, upper", [(math.nan, math.inf), (-1.0, math.inf), (0.001, math.nan)])
def test_nan_or_negative_bounds_are_refused(lower, upper):
    graph = _chain_graph()
    graph.edges[0].lower_s, graph.edges[0].upper_s = lower, upper
    assert graph_defect(graph) is not None


def test_a_graph_past_max_edges_is_refused_early():
    text = "".join(f"{2.001 * i:.3f}: (arm_move ur bin{1 + i % 2} bin{2 - i % 2}) [2.0]\n" for i in range(3000))
    domain = load_domain(Path(__file__).resolve().parents[1] / "data" / "planner" / "minicell_domain.pddl")
    with pytest.raises(PlanParseError, match="more than 20000 edges"):
        bounded(lambda: build_esterel_graph(parse_plan_text_strict(text), domain, max_edges=20000))


def test_an_edge_to_a_missing_node_is_refused():
    graph = _chain_graph()
    graph.edges[0].sink_ids = [99]
    assert "node 99" in graph_defect(graph)


@pytest.mark.parametrize("kind", ["esterel", "simple"])
def test_a_dispatch_whose_actions_never_report_ends_at_its_deadline(kind):
    now = [0.0]
    graph = _chain_graph()
    deadline = dispatch_deadline_s(graph.plan.actions, 2.0, 5.0, 0.0, [e.lower_s for e in graph.edges])
    common = dict(clock=lambda: now[0], dispatch_fn=lambda a: None, check_conditions_fn=lambda a: True,
                  timeouts_enabled=False, deadline_s=deadline)
    dispatcher = EsterelDispatcher(graph, **common) if kind == "esterel" else SimpleDispatcher(graph.plan, **common)
    result = None
    for _ in range(10000):
        result = dispatcher.tick()
        if result is not None:
            break
        now[0] += 0.5
    assert result is not None and not result.success and "deadline" in result.reason
    assert now[0] <= deadline + 1.0


def test_a_nan_dispatch_parameter_is_refused():
    with pytest.raises(ValueError):
        SimpleDispatcher(make_plan([]), clock=lambda: 0.0, dispatch_fn=lambda a: None,
                         check_conditions_fn=lambda a: True, per_action_timeout_factor=math.nan)


def test_a_nan_planning_budget_is_refused():
    with pytest.raises(ValueError):
        AnytimePlanner("true DOMAIN PROBLEM", max_planning_time_s=math.nan)


# ---- trial files ------------------------------------------------------------------------------

@pytest.mark.parametrize("content", [b"", b"\n# only a comment\n", b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe",
                                     b"time_limit: 1\x00\n",
                                     b"orders: " + b"[" * 5000 + b"]" * 5000 + b"\n",
                                     b"orders:\n  - {shipments: [{products: [{pose: {xyz: ['"
                                     + b"(" * 3000 + b"1" + b")" * 3000 + b"', 0, 0]}}]}]}\n"])
def test_bad_trial_files_give_one_line_naming_the_file(tmp_path, content):
    path = tmp_path / "bad_trial.yaml"
    path.write_bytes(content)
    with pytest.raises(TrialError) as refused:
        bounded(lambda: load_trial(str(path)))
    message = str(refused.value)
    assert "bad_trial.yaml" in message and "\n" not in message
