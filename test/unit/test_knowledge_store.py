"""KnowledgeStore: ROSPlan's knowledge-base update semantics, with ROSPlan's bugs fixed."""
from __future__ import annotations

from pathlib import Path
from typing import List, Tuple

import pytest

from agile_cell.planning.errors import KnowledgeError
from agile_cell.planning.knowledge import (
    Fact, FormulaGoal, FunctionValue, Inequality, Instance, KnowledgeStore, Metric, TimedKnowledge,
    Update, UpdateType)
from agile_cell.planning.pddl.model import BinOp, Comparison, FluentRef, Neg, Num, Special
from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_problem

DATA = Path(__file__).resolve().parents[1] / "data" / "kb_test"
ADD, REMOVE = UpdateType.ADD_KNOWLEDGE, UpdateType.REMOVE_KNOWLEDGE
ADD_GOAL, REMOVE_GOAL = UpdateType.ADD_GOAL, UpdateType.REMOVE_GOAL


class FakeClock:
    def __init__(self, now_s: float = 1000.0) -> None:
        self.now_s = now_s

    def __call__(self) -> float:
        return self.now_s


@pytest.fixture(scope="module")
def domain():
    return load_domain(DATA / "domain.pddl")


@pytest.fixture
def clock() -> FakeClock:
    return FakeClock()


@pytest.fixture
def store(domain, clock) -> KnowledgeStore:
    """A store holding ur10, bin1, bin2, box1, p1, p2 and a few facts and fluents."""
    s = KnowledgeStore(domain, clock)
    s.update_array([Update(ADD, Instance(t, n)) for n, t in [
        ("ur10", "robot"), ("bin1", "bin"), ("bin2", "bin"), ("box1", "box"), ("p1", "part"),
        ("p2", "part")]] + [
        Update(ADD, Fact("robot_at", ("ur10", "home"))),
        Update(ADD, Fact("part_at", ("p1", "bin1"))),
        Update(ADD, Fact("part_at", ("p2", "bin2"))),
        Update(ADD, FunctionValue("parts_in", ("box1",), 1.0)),
        Update(ADD, FunctionValue("distance", ("bin1", "box1"), 2.0)),
        Update(ADD, FunctionValue("total_moves", (), 0.0)),
    ])
    return s


def add(store: KnowledgeStore, item, **kw) -> bool:
    return store.update(Update(ADD, item, **kw))


def remove(store: KnowledgeStore, item, **kw) -> bool:
    return store.update(Update(REMOVE, item, **kw))


def snapshot(store: KnowledgeStore) -> Tuple:
    return (store.instances(), store.facts(), store.functions(), store.timed_knowledge(),
            store.goals(), store.metric, store.revision)


# ---- ADD instance ------------------------------------------------------------------------------


def test_add_instance_stores_lowercase_name_of_declared_type(store):
    assert add(store, Instance("BIN", "Bin3"))
    assert store.instance_type("bin3") == "bin"
    assert "bin3" in store.instances("bin")


def test_add_instance_ignored_if_it_exists(store):
    revision = store.revision
    assert not add(store, Instance("robot", "UR10"))
    assert store.revision == revision
    assert store.instances("robot") == ["ur10"]


def test_add_instance_ignored_if_it_is_a_constant(store):
    assert not add(store, Instance("location", "home"))
    assert "home" not in store.instances()
    assert "home" in store.instances("location", include_constants=True)


def test_add_instance_of_undeclared_type_is_rejected(store):
    with pytest.raises(KnowledgeError, match="unknown type 'gripper'"):
        add(store, Instance("gripper", "g1"))


def test_add_instance_with_the_name_of_another_type_is_rejected(store):
    with pytest.raises(KnowledgeError, match="already exists with type robot"):
        add(store, Instance("part", "ur10"))


def test_add_instance_with_a_non_pddl_name_is_rejected(store):
    with pytest.raises(KnowledgeError, match="not a PDDL name"):
        add(store, Instance("part", "part 7"))


def test_add_instance_untyped_means_object(store):
    assert add(store, Instance("", "thing"))
    assert store.instance_type("thing") == "object"


# ---- ADD fact ----------------------------------------------------------------------------------


def test_add_fact_duplicate_is_a_no_op(store):
    revision = store.revision
    assert not add(store, Fact("robot_at", ("ur10", "home")))
    assert store.revision == revision
    assert store.facts("robot_at") == [Fact("robot_at", ("ur10", "home"))]


def test_add_fact_with_opposite_is_negative_flips_polarity(store):
    assert add(store, Fact("robot_at", ("ur10", "home"), is_negative=True))
    assert store.facts("robot_at") == [Fact("robot_at", ("ur10", "home"), True)]
    assert add(store, Fact("robot_at", ("ur10", "home")))
    assert store.facts("robot_at") == [Fact("robot_at", ("ur10", "home"))]


def test_add_fact_argument_may_be_a_subtype_or_a_constant(store):
    assert add(store, Fact("robot_at", ("ur10", "box1")))  # box is a location
    assert store.holds(Fact("robot_at", ("ur10", "home")))


# ---- ADD function ------------------------------------------------------------------------------


def test_add_function_assign_sets_or_creates(store):
    assert add(store, FunctionValue("parts_in", ("box1",), 3.0))
    assert add(store, FunctionValue("distance", ("home", "box1"), 4.5))
    assert store.function_value("parts_in", ["box1"]) == 3.0
    assert store.function_value("distance", ["HOME", "box1"]) == 4.5


def test_add_function_increase_and_decrease(store):
    add(store, FunctionValue("parts_in", ("box1",), 2.0, "increase"))
    assert store.function_value("parts_in", ["box1"]) == 3.0
    add(store, FunctionValue("parts_in", ("box1",), 0.5, "decrease"))
    assert store.function_value("parts_in", ["box1"]) == 2.5


def test_add_function_scale_up_multiplies(store):
    add(store, FunctionValue("distance", ("bin1", "box1"), 3.0, "scale-up"))
    assert store.function_value("distance", ["bin1", "box1"]) == 6.0


def test_add_function_scale_down_divides(store):
    add(store, FunctionValue("distance", ("bin1", "box1"), 4.0, "scale-down"))
    assert store.function_value("distance", ["bin1", "box1"]) == 0.5
    with pytest.raises(KnowledgeError, match="by zero"):
        add(store, FunctionValue("distance", ("bin1", "box1"), 0.0, "scale-down"))


@pytest.mark.parametrize("op", ["increase", "decrease", "scale-up", "scale-down"])
def test_add_function_non_assign_on_missing_function_is_rejected(store, op):
    with pytest.raises(KnowledgeError, match="no value yet"):
        add(store, FunctionValue("distance", ("home", "bin2"), 1.0, op))
    assert store.function_value("distance", ["home", "bin2"]) is None


def test_add_function_unknown_assign_op_is_rejected(store):
    with pytest.raises(KnowledgeError, match="assign_op"):
        add(store, FunctionValue("total_moves", (), 1.0, "assign-cts"))


# ---- REMOVE instance ---------------------------------------------------------------------------


def test_remove_instance_cascades_to_facts_functions_timed_literals_and_goals(store, clock):
    add(store, Fact("open", ("box1",)), initial_time_s=clock.now_s + 10)
    store.update(Update(ADD_GOAL, Fact("part_at", ("p1", "box1"))))
    store.update(Update(ADD_GOAL, Inequality(Comparison(">=", FluentRef("parts_in", ("box1",)),
                                                       Num(2)))))
    store.update(Update(ADD_GOAL, Fact("part_at", ("p2", "bin1"))))
    assert remove(store, Instance("box", "box1"))
    assert "box1" not in store.instances()
    assert store.functions("parts_in") == []
    assert store.functions("distance") == []
    assert store.timed_knowledge() == []
    assert store.goals() == [Fact("part_at", ("p2", "bin1"))]
    assert store.facts("part_at") == [Fact("part_at", ("p1", "bin1")), Fact("part_at", ("p2", "bin2"))]


def test_remove_instance_with_empty_name_removes_every_instance_of_that_type(store):
    assert remove(store, Instance("bin", ""))
    assert store.instances("bin") == []
    assert store.instances("box") == ["box1"]  # exact type only
    assert store.facts("part_at") == []


def test_remove_instance_that_does_not_exist_is_a_no_op(store):
    assert not remove(store, Instance("part", "p9"))


def test_remove_constant_is_rejected(store):
    with pytest.raises(KnowledgeError, match="constant"):
        remove(store, Instance("location", "home"))


# ---- REMOVE fact / function with wildcards -----------------------------------------------------


def test_remove_fact_empty_argument_is_a_wildcard(store):
    assert remove(store, Fact("part_at", ("", "bin1")))
    assert store.facts("part_at") == [Fact("part_at", ("p2", "bin2"))]


def test_remove_fact_empty_argument_list_matches_all_arguments(store):
    assert remove(store, Fact("part_at"))
    assert store.facts("part_at") == []
    assert store.facts("robot_at") != []


def test_remove_fact_empty_predicate_matches_any_predicate(store):
    add(store, Fact("holding", ("ur10", "p1")))
    assert remove(store, Fact("", ("ur10", "")))
    assert store.facts("robot_at") == [] and store.facts("holding") == []
    assert len(store.facts("part_at")) == 2


def test_remove_fact_is_negative_must_match(store):
    assert not remove(store, Fact("robot_at", ("ur10", "home"), is_negative=True))
    assert store.facts("robot_at") == [Fact("robot_at", ("ur10", "home"))]
    add(store, Fact("free", ("ur10",), is_negative=True))
    assert remove(store, Fact("free", ("ur10",), is_negative=True))
    assert store.facts("free") == []


def test_remove_function_wildcards_ignore_the_value(store):
    assert remove(store, FunctionValue("distance", ("", "box1"), value=123.0))
    assert store.functions("distance") == []
    assert remove(store, FunctionValue(""))
    assert store.functions() == []


# ---- goals and metric --------------------------------------------------------------------------


def test_goals_add_and_remove_facts_including_negative_goals(store):
    store.update(Update(ADD_GOAL, Fact("part_at", ("p1", "box1"))))
    store.update(Update(ADD_GOAL, Fact("holding", ("ur10", "p1"), is_negative=True)))
    assert not store.update(Update(ADD_GOAL, Fact("PART_AT", ("P1", "BOX1"))))
    assert store.goals() == [Fact("part_at", ("p1", "box1")), Fact("holding", ("ur10", "p1"), True)]
    assert not store.update(Update(REMOVE_GOAL, Fact("holding", ("ur10", "p1"))))  # polarity
    assert store.update(Update(REMOVE_GOAL, Fact("holding", ("", ""), is_negative=True)))
    assert store.goals() == [Fact("part_at", ("p1", "box1"))]


def test_goal_contradicting_an_existing_goal_is_rejected(store):
    store.update(Update(ADD_GOAL, Fact("free", ("ur10",))))
    with pytest.raises(KnowledgeError, match="contradicts"):
        store.update(Update(ADD_GOAL, Fact("free", ("ur10",), is_negative=True)))


def test_inequality_goals_add_and_remove(store):
    goal = Inequality(Comparison(">=", FluentRef("PARTS_IN", ("box1",)), Num(2)))
    assert store.update(Update(ADD_GOAL, goal))
    assert store.goals() == [Inequality(Comparison(">=", FluentRef("parts_in", ("box1",)), Num(2)))]
    assert store.update(Update(REMOVE_GOAL, goal))
    assert store.goals() == []


def test_inequality_goal_with_unknown_function_is_rejected(store):
    with pytest.raises(KnowledgeError, match="unknown function 'weight'"):
        store.update(Update(ADD_GOAL, Inequality(Comparison("<", FluentRef("weight", ()), Num(1)))))


def test_add_metric_replaces_and_remove_metric_clears(store):
    store.update(Update(UpdateType.ADD_METRIC, Metric("minimize", Special("total-time"))))
    store.update(Update(UpdateType.ADD_METRIC, Metric("MAXIMIZE", FluentRef("total_moves", ()))))
    assert store.metric == Metric("maximize", FluentRef("total_moves", ()))
    assert store.update(Update(UpdateType.REMOVE_METRIC, None))
    assert store.metric is None


def test_metric_with_bad_optimization_is_rejected(store):
    with pytest.raises(KnowledgeError, match="minimize or maximize"):
        store.update(Update(UpdateType.ADD_METRIC, Metric("cheapest", Special("total-time"))))


# ---- timed initial literals --------------------------------------------------------------------


def test_timed_initial_literals_wait_in_a_pending_list_until_advance(store, clock):
    t = clock.now_s
    add(store, Fact("open", ("box1",)), initial_time_s=t + 5)
    add(store, Fact("robot_at", ("ur10", "home"), is_negative=True), initial_time_s=t + 10)
    add(store, FunctionValue("total_moves", (), 7.0), initial_time_s=t + 10)
    assert not store.holds(Fact("open", ("box1",)))
    assert [k.time_s for k in store.timed_knowledge()] == [t + 5, t + 10, t + 10]
    assert store.advance(t + 4) == 0
    revision = store.revision
    assert store.advance(t + 5) == 1
    assert store.revision == revision + 1
    assert store.holds(Fact("open", ("box1",)))
    clock.now_s = t + 11
    assert store.advance() == 2
    assert store.facts("robot_at") == []  # a negative literal is applied as a removal
    assert store.function_value("total_moves") == 7.0
    assert store.timed_knowledge() == []


def test_timed_literal_in_the_past_is_applied_at_once(store, clock):
    assert add(store, Fact("open", ("box1",)), initial_time_s=clock.now_s - 1)
    assert store.holds(Fact("open", ("box1",)))
    assert store.timed_knowledge() == []


def test_remove_with_future_time_removes_the_pending_literal(store, clock):
    add(store, Fact("open", ("box1",)), initial_time_s=clock.now_s + 5)
    assert not remove(store, Fact("open", ("box1",)), initial_time_s=clock.now_s + 6)
    assert remove(store, Fact("open", ("box1",)), initial_time_s=clock.now_s + 5)
    assert store.timed_knowledge() == []


def test_due_timed_literal_made_invalid_is_dropped(store, clock):
    add(store, Fact("open", ("box1",)), initial_time_s=clock.now_s + 5)
    add(store, Fact("free", ("ur10",)), initial_time_s=clock.now_s + 5)
    store._state.instances.pop("box1")  # simulate a literal that became invalid while pending
    assert store.advance(clock.now_s + 5) == 2
    assert store.holds(Fact("free", ("ur10",)))
    assert store.timed_knowledge() == []


# ---- names, queries ----------------------------------------------------------------------------


def test_names_are_case_insensitive_throughout(store):
    add(store, Instance("Robot", "UR5"))
    add(store, Fact("ROBOT_AT", ("Ur5", "Bin1")))
    assert store.facts("robot_at")[-1] == Fact("robot_at", ("ur5", "bin1"))
    assert store.holds(Fact("Robot_At", ("UR5", "BIN1")))
    assert remove(store, Fact("robot_at", ("UR5", "bin1")))


def test_query_instance_is_case_insensitive_and_knows_constants_and_subtypes(store):
    assert store.query([Instance("", "UR10"), Instance("robot", "Ur10"), Instance("", "HOME"),
                        Instance("location", "bin1"), Instance("box", "bin1"),
                        Instance("", "jonas")]) == [True, True, True, True, False, False]


def test_query_fact_uses_the_comparator(store):
    assert store.holds(Fact("part_at", ("p1", "")))
    assert store.holds(Fact("part_at"))
    assert not store.holds(Fact("part_at", ("p1", "bin2")))


def test_query_negative_fact_is_closed_world(store):
    assert store.holds(Fact("part_at", ("p1", "bin2"), is_negative=True))
    assert not store.holds(Fact("part_at", ("p1", "bin1"), is_negative=True))
    add(store, Fact("free", ("ur10",), is_negative=True))  # explicitly false
    assert store.holds(Fact("free", ("ur10",), is_negative=True))
    assert not store.holds(Fact("free", ("ur10",)))


def test_query_function_compares_the_value(store):
    assert store.holds(FunctionValue("parts_in", ("box1",), 1.0))
    assert not store.holds(FunctionValue("parts_in", ("box1",), 2.0))
    assert not store.holds(FunctionValue("distance", ("home", "bin1"), 0.0))


def test_query_inequality_evaluates_nested_prefix_expressions(store):
    # (> (- (* (parts_in box1) (distance bin1 box1)) (- 1)) 2.5): (1 * 2) - (-1) = 3 > 2.5
    lhs = BinOp("-", BinOp("*", FluentRef("parts_in", ("box1",)),
                           FluentRef("distance", ("bin1", "box1"))), Neg(Num(1)))
    assert store.holds(Inequality(Comparison(">", lhs, Num(2.5))))
    assert not store.holds(Inequality(Comparison(">", lhs, Num(3))))
    assert store.holds(Inequality(Comparison("=", lhs, Num(3))))
    assert store.holds(Inequality(Comparison("<=", BinOp("/", Num(6), Num(4)), Num(1.5))))
    # a fluent without a value makes the inequality false, not an error
    assert not store.holds(Inequality(Comparison("<", FluentRef("distance", ("home", "box1")),
                                                 Num(100))))


def test_query_of_unknown_predicate_raises(store):
    with pytest.raises(KnowledgeError, match="unknown predicate"):
        store.holds(Fact("flying", ("ur10",)))


def test_instances_filters_types_subtypes_and_constants(store):
    assert store.instances("location") == []
    assert store.instances("location", include_subtypes=True) == ["bin1", "bin2", "box1"]
    assert store.instances("location", include_constants=True, include_subtypes=True) == [
        "bin1", "bin2", "box1", "home"]
    assert len(store.instances()) == 6


def test_clear_removes_everything_but_constants(store, clock):
    add(store, Fact("open", ("box1",)), initial_time_s=clock.now_s + 5)
    store.update(Update(ADD_GOAL, Fact("free", ("ur10",))))
    store.update(Update(UpdateType.ADD_METRIC, Metric("minimize", Special("total-time"))))
    store.clear()
    assert (store.instances(), store.facts(), store.functions(), store.timed_knowledge(),
            store.goals(), store.metric) == ([], [], [], [], [], None)
    assert store.instances(include_constants=True) == ["home"]


# ---- bad updates change nothing ---------------------------------------------------------------


@pytest.mark.parametrize("update, message", [
    (Update(ADD, Fact("flying", ("ur10",))), "unknown predicate 'flying'"),
    (Update(ADD, Fact("free", ("ur10", "p1"))), "takes 1 arguments"),
    (Update(ADD, Fact("free", ("p1",))), "'p1' is a part, \\?r must be a robot"),
    (Update(ADD, Fact("free", ("ur5",))), "unknown instance 'ur5'"),
    (Update(ADD, Fact("free", ("",))), "empty argument"),
    (Update(ADD, FunctionValue("weight", ("p1",), 1.0)), "unknown function 'weight'"),
    (Update(ADD, FunctionValue("parts_in", ("bin1",), 1.0)), "'bin1' is a bin"),
    (Update(ADD, FunctionValue("total_moves", (), float("nan"))), "not finite"),
    (Update(ADD, Instance("gripper", "g1")), "unknown type"),
    (Update(REMOVE, Fact("flying")), "unknown predicate"),
    (Update(ADD_GOAL, Fact("part_at", ("p1", "nowhere"))), "unknown instance 'nowhere'"),
    (Update(ADD, Metric("minimize", Special("total-time"))), "ADD_METRIC"),
    (Update(ADD_GOAL, Instance("robot", "ur10")), "ADD_GOAL takes"),
    (Update(ADD_GOAL, FormulaGoal("(or (free ur10)")), "parenthesised"),
    (Update(7, Fact("free", ("ur10",))), "unknown update_type 7"),
])
def test_bad_update_raises_knowledge_error_and_changes_nothing(store, update, message):
    before = snapshot(store)
    with pytest.raises(KnowledgeError, match=message):
        store.update(update)
    assert snapshot(store) == before


def test_update_array_is_all_or_nothing(store):
    before = snapshot(store)
    with pytest.raises(KnowledgeError, match="update 3 of 3: .*unknown instance 'p9'"):
        store.update_array([Update(ADD, Instance("part", "p3")),
                            Update(REMOVE, Fact("robot_at", ("ur10", "home"))),
                            Update(ADD, Fact("part_at", ("p9", "bin1")))])
    assert snapshot(store) == before


def test_update_array_later_items_see_earlier_ones(store):
    assert store.update_array([Update(ADD, Instance("part", "p3")),
                               Update(ADD, Fact("part_at", ("p3", "bin1")))])
    assert store.holds(Fact("part_at", ("p3", "bin1")))


# ---- revision and listeners --------------------------------------------------------------------


def test_every_change_bumps_the_revision_and_notifies_once(store):
    calls: List[Tuple[int, str]] = []
    store.add_listener(lambda revision, client: calls.append((revision, client)))
    start = store.revision
    add(store, Fact("free", ("ur10",)))
    store.update_array([Update(ADD, Fact("open", ("box1",))),
                        Update(REMOVE, Fact("free", ("ur10",)))], client="/tester")
    add(store, Fact("open", ("box1",)))  # no-op: no notification
    assert calls == [(start + 1, ""), (start + 2, "/tester")]
    assert store.revision == start + 2


# ---- loading a problem -------------------------------------------------------------------------


def test_load_problem_adds_objects_facts_fluents_timed_literals_goals_and_metric(domain, clock):
    store = KnowledgeStore(domain, clock)
    store.load_problem(load_problem(DATA / "problem.pddl", domain))
    assert store.instances("bin") == ["bin1", "bin2"]
    assert Fact("robot_at", ("ur10", "home")) in store.facts()
    assert store.function_value("distance", ["bin2", "box1"]) == 2.5
    assert store.timed_knowledge() == [
        TimedKnowledge(clock.now_s + 2, Fact("open", ("box1",))),
        TimedKnowledge(clock.now_s + 100000, Fact("free", ("ur10",), True))]
    assert store.goals() == [
        Fact("part_at", ("p1", "box1")), Fact("part_at", ("p2", "box1")),
        Fact("holding", ("ur10", "p1"), True),
        Inequality(Comparison(">=", FluentRef("parts_in", ("box1",)), Num(2)))]
    assert store.metric == Metric("minimize", Special("total-time"))
    assert store.revision == 1


def test_load_problem_keeps_non_literal_goals_as_formula_text(domain, clock):
    text = """(define (problem p) (:domain kb_test)
      (:objects ur10 - robot p1 - part b - box)
      (:init (free ur10))
      (:goal (and (free ur10) (not (< (parts_in b) 1))
                  (or (holding ur10 p1) (part_at p1 b))
                  (forall (?p - part) (part_at ?p b)))))"""
    store = KnowledgeStore(domain, clock)
    store.load_problem(parse_problem(text, domain))
    assert store.goals() == [
        Fact("free", ("ur10",)),
        Inequality(Comparison(">=", FluentRef("parts_in", ("b",)), Num(1))),
        FormulaGoal("(or (holding ur10 p1) (part_at p1 b))"),
        FormulaGoal("(forall (?p - part) (part_at ?p b))")]
    assert store.update(Update(REMOVE_GOAL, FormulaGoal("(or  (holding UR10 p1) (part_at p1 b) )")))
    assert len(store.goals()) == 3


def test_load_problem_is_atomic(domain, clock):
    store = KnowledgeStore(domain, clock)
    problem = load_problem(DATA / "problem.pddl", domain)
    problem.objects.append(("gripper1", "gripper"))  # undeclared type
    with pytest.raises(KnowledgeError, match="gripper"):
        store.load_problem(problem)
    assert store.instances() == [] and store.facts() == [] and store.revision == 0


def test_sensed_predicates(store):
    store.set_sensed("Part_At", True)
    assert store.is_sensed("part_at") and not store.is_sensed("free")
    store.set_sensed("part_at", False)
    assert not store.is_sensed("part_at")
    with pytest.raises(KnowledgeError):
        store.set_sensed("flying", True)
