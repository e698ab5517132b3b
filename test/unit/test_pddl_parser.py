"""Tests of the PDDL 2.1 parser: the model it builds and the errors it reports."""
from pathlib import Path

import pytest

from agile_cell.planning.errors import PddlError, PlanningError
from agile_cell.planning.pddl.model import (
    And, Assign, Atom, BinOp, Comparison, DurationConstraint, Equals, FluentRef, Imply, Metric, Neg, Not, Num, Or,
    Quantified, Special, TimedCondition, TimedEffect, TimedLiteral,
)
from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_domain, parse_problem

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "pddl" / "paper"
DATA = REPO / "test" / "data"

SMALL_DOMAIN = """
; a comment at the top
(define (domain Small)   ; trailing comment
  (:requirements :typing :durative-actions :fluents :equality :negative-preconditions)
  (:types vehicle place - object car - vehicle)
  (:constants home - place)
  (:predicates (At ?v - vehicle ?p - place) (road ?a ?b - place) (either_pred ?x - (either car place)))
  (:functions (dist ?a ?b - place) - number (fuel ?v - vehicle) (total))
  (:durative-action DRIVE
    :parameters (?v - car ?from ?to - place)
    :duration (and (>= ?duration (dist ?from ?to)) (<= ?duration (* 2 (dist ?from ?to))))
    :condition (and (at start (at ?v ?from)) (over all (road ?from ?to)) (at start (not (= ?from ?to)))
                    (at start (>= (fuel ?v) (dist ?from ?to))) (at end (road ?from ?to)))
    :effect (and (at start (not (at ?v ?from))) (at end (at ?v ?to))
                 (at end (decrease (fuel ?v) (* 0.5 ?duration))) (at end (increase total 1))))
  (:action teleport
    :parameters (?v - car ?to - place)
    :precondition (or (at ?v home) (imply (road home ?to) (exists (?p - place) (at ?v ?p))))
    :effect (and (at ?v ?to) (assign (fuel ?v) (- 3))))
)
"""

SMALL_PROBLEM = """
(define (problem P1) (:domain small)
  (:objects c1 - car a b - place)
  (:init (at c1 home) (road home a) (= (dist home a) 4) (= (fuel c1) -2.5) (= (total) 0)
         (at 5 (road a b)) (at 7.5 (not (road home a))) (at 9 (= (fuel c1) 10)))
  (:goal (and (at c1 a) (forall (?p - place) (imply (road ?p a) (at c1 ?p)))))
  (:metric minimize total-time))
"""


def test_paper_domain_has_the_four_actions_with_subtyped_locations():
    domain = load_domain(PAPER / "domain.pddl")
    assert [a.name for a in domain.actions] == ["ur_move", "ur_pick", "ur_place", "shippingbox_move"]
    assert domain.types == {"ur": "object", "location": "object", "piece": "object",
                            "shippingbox": "location", "yellowbox": "location"}
    assert domain.is_subtype("yellowbox", "location") and not domain.is_subtype("location", "yellowbox")
    pick = domain.action("UR_PICK")
    assert pick.durative and pick.params[3] == ("?piece", "piece")
    assert TimedCondition("all", Atom("is_reachable", ("?locationa", "?locationb"))) in pick.conditions
    assert TimedEffect("start", Not(Atom("is_ur_available", ("?ur",)))) in pick.effects


def test_names_are_lowercased_and_duration_is_an_expression_tree():
    domain = load_domain(PAPER / "domain_as_printed.pddl")
    assert domain.function("abs_x_position") is not None
    move = domain.action("ur_move")
    (constraint,) = move.duration
    assert constraint.op == "=" and constraint.time == "start"
    x_from = FluentRef("abs_x_position", ("?from",))
    x_to = FluentRef("abs_x_position", ("?to",))
    assert constraint.expr.rhs == Num(1.0)
    assert constraint.expr.lhs.lhs == BinOp("*", BinOp("-", x_from, x_to), BinOp("-", x_from, x_to))


def test_paper_problem_objects_init_goal_and_metric():
    domain = load_domain(PAPER / "domain.pddl")
    problem = load_problem(PAPER / "problem.pddl", domain)
    assert problem.domain_name == "ariac"
    assert ("left_nomansland", "yellowbox") in problem.objects
    assert sum(1 for _, t in problem.objects if t == "piece") == 15
    assert Atom("is_in", ("disk15", "yellowbox5")) in problem.init_facts
    assert problem.init_fluents[FluentRef("abs_x_position", ("shippingbox2",))] == 3.0
    assert isinstance(problem.goal, And) and len(problem.goal.operands) == 24
    assert problem.metric == Metric("minimize", Special("total-time"))


def test_small_domain_covers_typing_constants_either_fluents_and_plain_actions():
    domain = parse_domain(SMALL_DOMAIN)
    assert domain.name == "small"
    assert domain.requirements[:2] == [":typing", ":durative-actions"]
    assert domain.constants == [("home", "place")]
    assert domain.predicate("either_pred").params == [("?x", "(either car place)")]
    assert domain.is_subtype("car", "(either car place)") and not domain.is_subtype("vehicle", "(either car place)")
    assert [f.name for f in domain.functions] == ["dist", "fuel", "total"]
    drive = domain.action("drive")
    assert drive.params == [("?v", "car"), ("?from", "place"), ("?to", "place")]
    assert drive.duration == [
        DurationConstraint(">=", FluentRef("dist", ("?from", "?to"))),
        DurationConstraint("<=", BinOp("*", Num(2.0), FluentRef("dist", ("?from", "?to"))))]
    assert drive.conditions_at("start")[1] == Not(Equals("?from", "?to"))
    assert drive.conditions_at("end") == [Atom("road", ("?from", "?to"))]
    assert TimedEffect("end", Assign("decrease", FluentRef("fuel", ("?v",)),
                                     BinOp("*", Num(0.5), Special("?duration")))) in drive.effects
    assert TimedEffect("end", Assign("increase", FluentRef("total"), Num(1.0))) in drive.effects
    teleport = domain.action("teleport")
    assert not teleport.durative and teleport.duration == []
    (precondition,) = teleport.conditions
    assert precondition.time == "start"
    assert precondition.formula == Or((
        Atom("at", ("?v", "home")),
        Imply(Atom("road", ("home", "?to")),
              Quantified("exists", (("?p", "place"),), Atom("at", ("?v", "?p"))))))
    assert teleport.effects[1] == TimedEffect("start", Assign("assign", FluentRef("fuel", ("?v",)), Neg(Num(3.0))))


def test_small_problem_timed_literals_negative_values_and_bare_total_time():
    domain = parse_domain(SMALL_DOMAIN)
    problem = parse_problem(SMALL_PROBLEM, domain)
    assert problem.init_fluents[FluentRef("fuel", ("c1",))] == -2.5
    assert problem.timed_literals == [
        TimedLiteral(5.0, Atom("road", ("a", "b"))),
        TimedLiteral(7.5, Not(Atom("road", ("home", "a")))),
        TimedLiteral(9.0, Assign("assign", FluentRef("fuel", ("c1",)), Num(10.0)))]
    assert problem.goal.operands[1] == Quantified(
        "forall", (("?p", "place"),), Imply(Atom("road", ("?p", "a")), Atom("at", ("c1", "?p"))))
    assert problem.metric == Metric("minimize", Special("total-time"))


def test_problem_without_domain_is_parsed_unchecked():
    problem = parse_problem(SMALL_PROBLEM)
    assert problem.objects == [("c1", "car"), ("a", "place"), ("b", "place")]
    assert Atom("at", ("c1", "home")) in problem.init_facts


def test_comparison_and_equality_are_told_apart():
    domain = parse_domain(SMALL_DOMAIN)
    problem = parse_problem(SMALL_PROBLEM.replace("(at c1 a) (forall", "(= (fuel c1) 3) (= c1 c1) (forall"), domain)
    assert problem.goal.operands[0] == Comparison("=", FluentRef("fuel", ("c1",)), Num(3.0))
    assert problem.goal.operands[1] == Equals("c1", "c1")


def test_own_test_domains_parse_with_their_problems():
    for name in ("satellite_like", "rovers_like", "depots_like"):
        domain = load_domain(DATA / name / "domain.pddl")
        problem = load_problem(DATA / name / "problem.pddl", domain)
        assert problem.domain_name == domain.name and problem.goal is not None


def _error(text: str, problem: str = "") -> str:
    with pytest.raises(PddlError) as info:
        domain = parse_domain(text)
        if problem:
            parse_problem(problem, domain)
    return str(info.value)


@pytest.mark.parametrize("broken, expected", [
    (SMALL_DOMAIN.replace("(at end (at ?v ?to))", "(at end (at ?v ?to)"), "unbalanced parentheses"),
    (SMALL_DOMAIN + ")", "')' without a matching '('"),
    (SMALL_DOMAIN.replace("?v - car ?from", "?v - truck ?from"), "unknown type 'truck'"),
    (SMALL_DOMAIN.replace("car - vehicle", "car - machine"), "unknown type 'machine'"),
    (SMALL_DOMAIN.replace("(over all (road ?from ?to))", "(over all (street ?from ?to))"),
     "unknown predicate 'street'"),
    (SMALL_DOMAIN.replace("(over all (road ?from ?to))", "(over all (road ?from))"),
     "predicate 'road' takes 2 argument(s), got 1"),
    (SMALL_DOMAIN.replace("(at end (at ?v ?to))", "(at end (at ?v ?elsewhere))"), "undeclared variable ?elsewhere"),
    (SMALL_DOMAIN.replace("(fuel ?v) (dist ?from ?to)))", "(fuel ?v) (distance ?from ?to)))"),
     "unknown function 'distance'"),
    (SMALL_DOMAIN.replace("(at ?v home)", "(at ?v garage)"), "unknown object or constant 'garage'"),
    (SMALL_DOMAIN.replace("(at start (at ?v ?from))", "(at ?v ?from)"), "(at start ...)"),
    (SMALL_DOMAIN.replace("(at end (increase total 1))", "(at end (when (road home home) (at ?v home)))"),
     "not supported"),
    (SMALL_DOMAIN.replace("(:action teleport", "(:derived (road ?a ?b) (road ?b ?a)) (:action teleport"),
     "unsupported domain section :derived"),
])
def test_domain_errors_name_the_problem_and_the_line(broken, expected):
    message = _error(broken)
    assert expected in message
    assert message.startswith("line ")


def test_missing_parenthesis_points_at_the_next_section():
    lines = SMALL_DOMAIN.splitlines()
    number = next(i for i, line in enumerate(lines, start=1) if "(:action teleport" in line)
    message = _error(SMALL_DOMAIN.replace("(at end (at ?v ?to))", "(at end (at ?v ?to)"))
    assert f"missing before line {number}" in message


def test_error_line_number_points_at_the_offending_text():
    lines = SMALL_DOMAIN.splitlines()
    number = next(i for i, line in enumerate(lines, start=1) if "(over all (road ?from ?to))" in line)
    message = _error(SMALL_DOMAIN.replace("(over all (road ?from ?to))", "(over all (street ?from ?to))"))
    assert message.startswith(f"line {number}:")


@pytest.mark.parametrize("broken, expected", [
    (SMALL_PROBLEM.replace("(:domain small)", "(:domain other)"), "problem is for domain 'other'"),
    (SMALL_PROBLEM.replace("c1 - car", "c1 - plane"), "unknown type 'plane'"),
    (SMALL_PROBLEM.replace("(at c1 home) (road", "(at c2 home) (road"), "unknown object or constant 'c2'"),
    (SMALL_PROBLEM.replace("(road home a) (=", "(road home c1) (="), "object 'c1' of type car does not fit"),
    (SMALL_PROBLEM.replace("(= (fuel c1) -2.5)", "(= (fuel c1 a) -2.5)"), "function 'fuel' takes 1 argument(s)"),
    (SMALL_PROBLEM.replace("(= (fuel c1) -2.5)", "(= (fuel c1) lots)"), "expected a number"),
    (SMALL_PROBLEM.replace("(:goal (and (at c1 a)", "(:goal (and (at c1 ?x)"), "undeclared variable ?x"),
])
def test_problem_errors(broken, expected):
    assert expected in _error(SMALL_DOMAIN, broken)


def test_errors_are_planning_errors_and_files_must_exist(tmp_path):
    assert issubclass(PddlError, PlanningError)
    with pytest.raises(PddlError, match="cannot read"):
        load_domain(tmp_path / "missing.pddl")
    with pytest.raises(PddlError, match="empty domain"):
        parse_domain("; only a comment\n")


def test_explicitly_false_initial_facts_are_checked_and_dropped():
    """ROSPlan's problem generator writes ``(not (p ...))`` in :init; it is the closed world."""
    domain = parse_domain(SMALL_DOMAIN)
    with_negative = SMALL_PROBLEM.replace("(road home a) (=", "(not (road a home)) (road home a) (=")
    problem = parse_problem(with_negative, domain)
    assert Atom("road", ("a", "home")) not in problem.init_facts
    assert Atom("road", ("home", "a")) in problem.init_facts
    assert "unknown object or constant 'c9'" in _error(
        SMALL_DOMAIN, SMALL_PROBLEM.replace("(road home a) (=", "(not (road c9 home)) (road home a) (="))
