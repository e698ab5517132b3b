"""Problem writer: KB state -> ROSPlan-format PDDL problem that our parser and LPG-td read back."""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from agile_cell.planning.knowledge import (
    Fact, FormulaGoal, FunctionValue, Inequality, Instance, KnowledgeStore, Metric, ProblemSnapshot,
    TimedKnowledge, Update, UpdateType, snapshot_from_store, to_problem, write_problem_text)
from agile_cell.planning.knowledge.problem_writer import expr_to_pddl, format_number
from agile_cell.planning.pddl.model import (
    And, Atom, BinOp, Comparison, FluentRef, Neg, Not, Num, Special)
from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_problem

DATA = Path(__file__).resolve().parents[1] / "data" / "kb_test"
NOW_S = 500.0


@pytest.fixture(scope="module")
def domain():
    return load_domain(DATA / "domain.pddl")


@pytest.fixture
def store(domain) -> KnowledgeStore:
    s = KnowledgeStore(domain, clock=lambda: NOW_S)
    s.load_problem(load_problem(DATA / "problem.pddl", domain))
    return s


def test_header_objects_grouped_by_exact_type_and_constants_not_repeated(store):
    text = write_problem_text(snapshot_from_store(store))
    assert text.startswith("(define (problem task)\n(:domain kb_test)\n(:objects\n")
    assert "    ur10 - robot\n    p1 p2 - part\n    bin1 bin2 - bin\n    box1 - box\n)" in text
    assert "home - " not in text


def test_init_has_facts_timed_literals_relative_to_now_and_fluents(store):
    store.update(Update(UpdateType.ADD_KNOWLEDGE, Fact("holding", ("ur10", "p2"), True)))
    text = write_problem_text(snapshot_from_store(store, now_s=NOW_S + 1.5))
    init = text[text.index("(:init"):text.index("(:goal")]
    assert "    (robot_at ur10 home)\n" in init
    assert "    (not (holding ur10 p2))\n" in init
    assert "    (at 0.5 (open box1))\n" in init
    assert "    (at 99998.5 (not (free ur10)))\n" in init
    assert "    (= (distance bin2 box1) 2.5)\n" in init
    assert init.index("(at 0.5") < init.index("(= (distance")


def test_goal_conjunction_and_metric(store):
    text = write_problem_text(snapshot_from_store(store))
    assert text.endswith("(:goal (and\n    (part_at p1 box1)\n    (part_at p2 box1)\n"
                         "    (not (holding ur10 p1))\n    (>= (parts_in box1) 2)\n))\n"
                         "(:metric minimize (total-time))\n)\n")


def test_formula_goals_are_written_verbatim(store):
    store.update(Update(UpdateType.ADD_GOAL, FormulaGoal("(or (free ur10) (holding ur10 p2))")))
    assert "    (or (free ur10) (holding ur10 p2))\n))" in write_problem_text(snapshot_from_store(store))


def test_empty_goal_is_an_empty_conjunction_and_no_metric_section():
    text = write_problem_text(ProblemSnapshot("d", ["t"], [Instance("t", "a")], [Fact("p", ("a",))]))
    assert "(:goal (and\n))" in text and ":metric" not in text


def test_due_but_unapplied_timed_literal_is_written_just_after_zero():
    snap = ProblemSnapshot("d", [], timed=[TimedKnowledge(9.0, Fact("p"))], now_s=10.0)
    assert "(at 0.001 (p))" in write_problem_text(snap)


def test_timed_fluents_are_left_out_unless_asked_for():
    snap = ProblemSnapshot("d", [], timed=[TimedKnowledge(12.0, FunctionValue("f", (), 2.0))],
                           now_s=10.0)
    assert "(at 2" not in write_problem_text(snap)
    assert "    (at 2 (= (f) 2))\n" in write_problem_text(snap, include_timed_fluents=True)


def test_untyped_domain_writes_plain_object_names():
    snap = ProblemSnapshot("d", [], [Instance("object", "a"), Instance("object", "b")])
    assert "(:objects\n    a b\n)" in write_problem_text(snap)


@pytest.mark.parametrize("value, text", [(3.0, "3"), (-2.5, "-2.5"), (1e-05, "0.00001"),
                                         (123456789.125, "123456789.125"), (0.1 + 0.2, "0.3")])
def test_numbers_never_use_exponent_notation(value, text):
    assert format_number(value) == text


def test_expressions_render_in_prefix_form():
    expr = BinOp("+", FluentRef("f", ("a",)), Neg(BinOp("*", Num(2), Special("total-time"))))
    assert expr_to_pddl(expr) == "(+ (f a) (- (* 2 (total-time))))"


def test_written_problem_reparses_to_the_same_objects_facts_fluents_and_goals(store, domain):
    original = load_problem(DATA / "problem.pddl", domain)
    reparsed = parse_problem(write_problem_text(snapshot_from_store(store)), domain)
    assert sorted(reparsed.objects) == sorted(original.objects)
    assert sorted(reparsed.init_facts, key=str) == sorted(original.init_facts, key=str)
    assert reparsed.init_fluents == original.init_fluents
    assert [t.literal for t in reparsed.timed_literals] == [t.literal for t in original.timed_literals]
    assert [t.time for t in reparsed.timed_literals] == [2.0, 100000.0]
    assert reparsed.goal == original.goal
    assert reparsed.metric == original.metric


def test_to_problem_builds_the_pddl_model(store):
    problem = to_problem(snapshot_from_store(store))
    assert problem.name == "task" and problem.domain_name == "kb_test"
    assert ("box1", "box") in problem.objects
    assert Atom("free", ("ur10",)) in problem.init_facts
    assert problem.init_fluents[FluentRef("parts_in", ("box1",))] == 0
    assert problem.timed_literals[1].literal == Not(Atom("free", ("ur10",)))
    assert isinstance(problem.goal, And) and len(problem.goal.operands) == 4
    assert problem.metric == Metric("minimize", Special("total-time"))


def test_inequality_goal_round_trip(domain):
    store = KnowledgeStore(domain, clock=lambda: 0.0)
    store.update_array([Update(UpdateType.ADD_KNOWLEDGE, Instance("box", "b")),
                        Update(UpdateType.ADD_GOAL, Inequality(Comparison(
                            "<", BinOp("-", FluentRef("parts_in", ("b",)), Num(0.5)), Num(3))))])
    reparsed = parse_problem(write_problem_text(snapshot_from_store(store)), domain)
    assert reparsed.goal == And((Comparison("<", BinOp("-", FluentRef("parts_in", ("b",)), Num(0.5)),
                                            Num(3)),))


@pytest.mark.requires("lpg")
def test_lpg_parses_and_solves_the_written_problem(store, tmp_path):
    store.update(Update(UpdateType.ADD_KNOWLEDGE, Fact("holding", ("ur10", "p2"), True)))
    (tmp_path / "problem.pddl").write_text(write_problem_text(snapshot_from_store(store)))
    shutil.copy(DATA / "domain.pddl", tmp_path / "domain.pddl")
    result = subprocess.run(
        ["lpg", "-o", "domain.pddl", "-f", "problem.pddl", "-n", "1", "-cputime", "5", "-out",
         str(tmp_path / "plan")], cwd=tmp_path, capture_output=True, text=True, timeout=30)
    assert "syntax error" not in result.stdout
    assert result.returncode == 0, result.stdout[-2000:]
    plan = (tmp_path / "plan_1.SOL").read_text().lower()
    assert "(place ur10 p1 box1)" in plan and "(place ur10 p2 box1)" in plan


def test_negative_facts_can_be_left_out_for_a_reparsable_problem(store, domain):
    store.update(Update(UpdateType.ADD_KNOWLEDGE, Fact("holding", ("ur10", "p2"), True)))
    text = write_problem_text(snapshot_from_store(store), include_negative_facts=False)
    assert "(not (holding ur10 p2))" not in text
    assert Atom("free", ("ur10",)) in parse_problem(text, domain).init_facts
