"""Goals of the knowledge base, and a parsed problem as the updates that load it.

Goals are facts (also negative), numeric comparisons (Inequality) and other formula forms kept
as PDDL text (FormulaGoal). A goal contradicting an existing one (``p`` and ``not p``) is rejected.
REMOVE_GOAL uses ROSPlan's comparator (see ``matching``).
"""
from __future__ import annotations

from typing import Callable, Dict, List, Optional

from agile_cell.planning.errors import KnowledgeError
from agile_cell.planning.knowledge.checks import DomainChecks
from agile_cell.planning.knowledge.items import (
    Fact, FormulaGoal, FunctionValue, Goal, Inequality, Instance, Knowledge, Update, UpdateType)
from agile_cell.planning.knowledge.matching import is_ground, key_matches
from agile_cell.planning.pddl.model import (
    And, Assign, Atom, Comparison, Domain, Formula, Not, Num, Problem)
from agile_cell.planning.pddl.operators import NEGATED_COMPARISONS
from agile_cell.planning.pddl.writer import format_formula

Goals = Dict[Goal, None]  # an insertion-ordered set


def flatten_goal(formula: Optional[Formula]) -> List[Goal]:
    """Split a goal formula into store goals.

    A conjunction is split; atoms and negated atoms become Facts; comparisons (and negated
    ``<``/``<=``/``>``/``>=``, flipped) become Inequalities; anything else (or, imply, forall,
    exists, object equality, negated ``=``) becomes a FormulaGoal holding its PDDL text.
    """
    if formula is None:
        return []
    if isinstance(formula, And):
        return [g for operand in formula.operands for g in flatten_goal(operand)]
    if isinstance(formula, Atom):
        return [Fact(formula.predicate, tuple(formula.args))]
    if isinstance(formula, Not) and isinstance(formula.operand, Atom):
        return [Fact(formula.operand.predicate, tuple(formula.operand.args), True)]
    if isinstance(formula, Comparison):
        return [Inequality(formula)]
    if isinstance(formula, Not) and isinstance(formula.operand, Comparison) \
            and formula.operand.op in NEGATED_COMPARISONS:
        c = formula.operand
        return [Inequality(Comparison(NEGATED_COMPARISONS[c.op], c.lhs, c.rhs))]
    return [FormulaGoal(format_formula(formula))]


def problem_updates(problem: Problem, now_s: float) -> List[Update]:
    """The updates that add a problem's objects, init facts, fluents, timed literals (at
    ``now_s + t``), goal (split by ``flatten_goal``) and metric."""
    add = UpdateType.ADD_KNOWLEDGE
    updates: List[Update] = [Update(add, Instance(t, n)) for n, t in problem.objects]
    updates += [Update(add, Fact(a.predicate, tuple(a.args))) for a in problem.init_facts]
    updates += [Update(add, FunctionValue(f.name, tuple(f.args), v))
                for f, v in problem.init_fluents.items()]
    for til in problem.timed_literals:
        updates.append(Update(add, _til_item(til.literal), initial_time_s=now_s + max(til.time, 0.0)))
    updates += [Update(UpdateType.ADD_GOAL, g) for g in flatten_goal(problem.goal)]
    if problem.metric is not None:
        updates.append(Update(UpdateType.ADD_METRIC, problem.metric))
    return updates


def _til_item(literal: object) -> Knowledge:
    if isinstance(literal, Atom):
        return Fact(literal.predicate, tuple(literal.args))
    if isinstance(literal, Not) and isinstance(literal.operand, Atom):
        return Fact(literal.operand.predicate, tuple(literal.operand.args), True)
    if isinstance(literal, Assign) and literal.op == "assign" and isinstance(literal.expr, Num):
        return FunctionValue(literal.fluent.name, tuple(literal.fluent.args), literal.expr.value)
    raise KnowledgeError(f"unsupported timed initial literal {literal!r}")


def add_goal(goals: Goals, goal: Knowledge, checks: DomainChecks,
             objects: Callable[[], Dict[str, str]]) -> bool:
    """Add a checked goal; True if it is new. ``objects()``: every known object -> its type."""
    if isinstance(goal, Fact):
        checks.fact(goal)
        if Fact(goal.predicate, goal.args, not goal.is_negative) in goals:
            raise KnowledgeError(f"goal {goal} contradicts an existing goal")
    elif isinstance(goal, Inequality):
        checks.comparison(goal.comparison)
    elif isinstance(goal, FormulaGoal):
        checks.formula_text(goal.text, objects())
    else:
        raise KnowledgeError(f"ADD_GOAL takes a fact, an inequality or a formula, not "
                             f"{type(goal).__name__}")
    if goal in goals:
        return False
    goals[goal] = None
    return True


def remove_goal(goals: Goals, pattern: Knowledge, checks: DomainChecks, domain: Domain) -> bool:
    """Remove the goals matching ``pattern`` (ROSPlan's comparator); True if one was removed."""
    if isinstance(pattern, Fact):
        checks.fact(pattern, wildcards=True)
        if is_ground(pattern.predicate, pattern.args, domain.predicate(pattern.predicate)):
            return goals.pop(pattern, False) is None

        def matches(goal: Goal) -> bool:
            return isinstance(goal, Fact) and goal.is_negative == pattern.is_negative and \
                key_matches(pattern.predicate, pattern.args, (goal.predicate, goal.args))
    elif isinstance(pattern, Inequality):
        def matches(goal: Goal) -> bool:
            return goal == pattern
    elif isinstance(pattern, FormulaGoal):
        def matches(goal: Goal) -> bool:
            return isinstance(goal, FormulaGoal) and pattern.text in ("", goal.text)
    else:
        raise KnowledgeError(f"REMOVE_GOAL takes a fact, an inequality or a formula, not "
                             f"{type(pattern).__name__}")
    if isinstance(pattern, (Inequality, FormulaGoal)) and pattern in goals:
        del goals[pattern]
        return True
    doomed = [g for g in goals if matches(g)]
    for goal in doomed:
        del goals[goal]
    return bool(doomed)
