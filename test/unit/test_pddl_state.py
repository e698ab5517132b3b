"""Tests of states, expression/condition evaluation and grounding."""
import re
from pathlib import Path

import pytest

from agile_cell.planning.errors import PddlError, ValidationError
from agile_cell.planning.pddl.grounding import argument_type_error, ground, iter_groundings, substitute_formula
from agile_cell.planning.pddl.model import (
    And, Atom, BinOp, Comparison, Equals, FluentRef, Imply, Neg, Not, Num, Or, Quantified, Special,
)
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.pddl.state import State, evaluate, holds, initial_state, objects_by_type

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "pddl" / "paper"


@pytest.fixture(scope="module")
def paper():
    domain = load_domain(PAPER / "domain.pddl")
    return domain, load_problem(PAPER / "problem.pddl", domain)


def test_initial_state_holds_facts_fluents_and_typed_objects(paper):
    domain, problem = paper
    state = initial_state(problem, domain)
    assert Atom("ur_at", ("ur", "yellowbox3")) in state.facts
    assert state.value(FluentRef("abs_y_position", ("shippingbox1",))) == 2.0
    assert state.value(FluentRef("abs_y_position", ("nowhere",))) is None
    assert state.objects["disk1"] == "piece" and state.objects["right_nomansland"] == "yellowbox"
    copy = state.copy()
    copy.facts.clear()
    assert state.facts, "copy() must not share the fact set"


def test_objects_by_type_includes_subtypes(paper):
    domain, problem = paper
    typed = objects_by_type(domain, problem.objects)
    assert "shippingbox1" in typed["location"] and "yellowbox3" in typed["location"]
    assert typed["shippingbox"] == ["shippingbox1", "shippingbox2"]
    assert len(typed["object"]) == len(problem.objects)


def test_evaluate_arithmetic_duration_and_total_time():
    state = State(fluents={FluentRef("f", ("a",)): 4.0, FluentRef("g"): 2.0})
    f_x = FluentRef("f", ("?x",))
    assert evaluate(BinOp("/", BinOp("-", f_x, FluentRef("g")), Num(4.0)), {"?x": "a"}, state) == 0.5
    assert evaluate(Neg(BinOp("*", Special("?duration"), f_x)), {"?x": "a"}, state, duration=1.5) == -6.0
    assert evaluate(BinOp("+", Special("total-time"), Num(1.0)), {}, state, total_time=9.0) == 10.0


@pytest.mark.parametrize("expr, message", [
    (FluentRef("f", ("b",)), "fluent (f b) is undefined"),
    (FluentRef("f", ("?y",)), "unbound variable ?y"),
    (BinOp("/", Num(1.0), Num(0.0)), "division by zero"),
    (Special("?duration"), "?duration has no value"),
    (Special("#t"), "not supported"),
])
def test_evaluate_raises_on_what_cannot_be_evaluated(expr, message):
    state = State(fluents={FluentRef("f", ("a",)): 4.0})
    with pytest.raises(ValidationError, match=re.escape(message)):
        evaluate(expr, {}, state)


def test_holds_closed_world_connectives_equality_and_quantifiers(paper):
    domain, problem = paper
    state = initial_state(problem, domain)
    typed = objects_by_type(domain, problem.objects)
    at = Atom("ur_at", ("?u", "?l"))
    bindings = {"?u": "ur", "?l": "yellowbox3"}
    assert holds(at, bindings, state, typed)
    assert not holds(Not(at), bindings, state, typed)
    assert holds(Or((Atom("is_in", ("disk1", "shippingbox1")), at)), bindings, state, typed)
    assert holds(Imply(Atom("is_in", ("disk1", "shippingbox1")), Atom("nonsense")), {}, state, typed)
    assert holds(Not(Equals("?l", "yellowbox1")), bindings, state, typed)
    every_disk_somewhere = Quantified("forall", (("?p", "piece"),), Quantified(
        "exists", (("?y", "yellowbox"),), Atom("is_in", ("?p", "?y"))))
    assert holds(every_disk_somewhere, {}, state, typed)
    some_box_has_a_disk = Quantified("exists", (("?s", "shippingbox"), ("?p", "piece")), Atom("is_in", ("?p", "?s")))
    assert not holds(some_box_has_a_disk, {}, state, typed)


def test_holds_numeric_comparisons_with_tolerance():
    state = State(fluents={FluentRef("e"): 7.9996})
    low = Comparison(">=", FluentRef("e"), Num(8.0))
    assert not holds(low, {}, state, {})
    assert holds(low, {}, state, {}, tolerance=0.001)
    assert not holds(Comparison(">", FluentRef("e"), Num(7.9996)), {}, state, {}, tolerance=0.001)
    assert holds(Comparison("<", FluentRef("e"), Special("?duration")), {}, state, {}, duration=8.0)
    with pytest.raises(ValidationError):
        holds(Comparison("=", FluentRef("missing"), Num(0.0)), {}, state, {})


def test_ground_substitutes_parameters_everywhere(paper):
    domain, _ = paper
    pick = ground(domain.action("ur_pick"), ("UR", "yellowbox3", "yellowbox3", "disk7"))
    assert pick.args == ("ur", "yellowbox3", "yellowbox3", "disk7") and str(pick) == \
        "(ur_pick ur yellowbox3 yellowbox3 disk7)"
    assert Atom("is_in", ("disk7", "yellowbox3")) in pick.conditions_at("start")
    assert Atom("is_reachable", ("yellowbox3", "yellowbox3")) in pick.conditions_at("all")
    assert Not(Atom("is_ur_available", ("ur",))) in pick.effects_at("start")
    assert "?" not in repr(pick.duration[0].expr)
    with pytest.raises(PddlError, match="takes 4 argument"):
        ground(domain.action("ur_pick"), ("ur",))


def test_substitution_keeps_quantified_variables():
    formula = And((Atom("p", ("?x",)), Quantified("forall", (("?x", "t"),), Atom("q", ("?x", "?y")))))
    assert substitute_formula(formula, {"?x": "a", "?y": "b"}) == And(
        (Atom("p", ("a",)), Quantified("forall", (("?x", "t"),), Atom("q", ("?x", "b")))))


def test_argument_types_and_groundings(paper):
    domain, problem = paper
    move = domain.action("ur_move")
    types = dict(problem.objects)
    assert argument_type_error(domain, move, ("ur", "yellowbox1", "shippingbox1"), types) is None
    assert "needs location" in argument_type_error(domain, move, ("ur", "disk1", "yellowbox1"), types)
    assert "unknown object 'mars'" in argument_type_error(domain, move, ("ur", "mars", "yellowbox1"), types)
    typed = objects_by_type(domain, problem.objects)
    assert len(list(iter_groundings(move, typed))) == 1 * 9 * 9
