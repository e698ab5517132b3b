"""World states and the evaluation of expressions and conditions in them (closed world)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Mapping, Optional, Protocol, Sequence, Set, Tuple

from agile_cell.planning.errors import ValidationError
from agile_cell.planning.pddl.grounding import quantifier_bindings, substitute_formula
from agile_cell.planning.pddl.model import (
    And, Atom, BinOp, Comparison, Domain, Equals, Expr, FluentRef, Formula, Imply, Neg, Not, Num, Or,
    Problem, Quantified, Special,
)
from agile_cell.planning.pddl.operators import arithmetic, compare
from agile_cell.planning.pddl.writer import format_expr

Bindings = Mapping[str, str]
ObjectsByType = Mapping[str, Sequence[str]]


@dataclass
class State:
    """A world state: the true ground atoms, the values of the defined ground fluents and the objects.

    ``objects`` maps every object (and domain constant) to its declared type; it is needed for type
    checks and quantifiers and is filled by ``initial_state``.
    """

    facts: Set[Atom] = field(default_factory=set)
    fluents: Dict[FluentRef, float] = field(default_factory=dict)
    objects: Dict[str, str] = field(default_factory=dict)

    def copy(self) -> "State":
        return State(set(self.facts), dict(self.fluents), dict(self.objects))

    def value(self, fluent: FluentRef) -> Optional[float]:
        """The value of a ground fluent, ``None`` when it is undefined."""
        return self.fluents.get(fluent)


def initial_state(problem: Problem, domain: Optional[Domain] = None) -> State:
    """The state at time 0 of ``problem`` (timed initial literals are not applied)."""
    objects: Dict[str, str] = dict(domain.constants) if domain is not None else {}
    objects.update(problem.objects)
    return State(set(problem.init_facts), dict(problem.init_fluents), objects)


def objects_by_type(domain: Domain, objects: Iterable[Tuple[str, str]]) -> Dict[str, List[str]]:
    """Every type of ``domain`` (and "object") mapped to the objects of that type or of a subtype."""
    result: Dict[str, List[str]] = {type_name: [] for type_name in domain.type_names()}
    for name, type_name in objects:
        for ancestor in domain.type_ancestors(type_name):
            members = result.setdefault(ancestor, [])
            if name not in members:
                members.append(name)
    return result


def _resolve(term: str, bindings: Bindings) -> str:
    if term.startswith("?"):
        try:
            return bindings[term]
        except KeyError:
            raise ValidationError(f"unbound variable {term}") from None
    return term


def ground_fluent(fluent: FluentRef, bindings: Bindings) -> FluentRef:
    """``fluent`` with its variables replaced by the objects in ``bindings``."""
    return FluentRef(fluent.name, tuple(_resolve(a, bindings) for a in fluent.args))


def ground_atom(atom: Atom, bindings: Bindings) -> Atom:
    """``atom`` with its variables replaced by the objects in ``bindings``."""
    return Atom(atom.predicate, tuple(_resolve(a, bindings) for a in atom.args))


class FluentValues(Protocol):
    """Where ``evaluate`` reads ground fluents: a ``State``, or a knowledge store's view of its own."""

    def value(self, fluent: FluentRef) -> Optional[float]:
        """The value of a ground fluent, ``None`` when it is undefined."""


def evaluate(expr: Expr, bindings: Bindings, state: FluentValues, duration: Optional[float] = None,
             total_time: Optional[float] = None) -> float:
    """The value of a numeric expression in ``state``: the one evaluator of the package.

    Args:
        expr: the expression; its variables are looked up in ``bindings``.
        bindings: variable (``?x``) to object.
        state: where the fluent values are read (``value(fluent)``).
        duration: the value of ``?duration`` (the action's duration), if any.
        total_time: the value of ``total-time`` (the makespan), if any.

    Raises:
        ValidationError: on an undefined fluent, an unbound variable, an unknown ``?duration`` /
            ``total-time``, ``#t`` (continuous effects are not supported) or a division by zero.
    """
    if isinstance(expr, Num):
        return expr.value
    if isinstance(expr, FluentRef):
        fluent = ground_fluent(expr, bindings)
        value = state.value(fluent)
        if value is None:
            raise ValidationError(f"fluent {format_expr(fluent)} is undefined")
        return value
    if isinstance(expr, BinOp):
        lhs = evaluate(expr.lhs, bindings, state, duration, total_time)
        rhs = evaluate(expr.rhs, bindings, state, duration, total_time)
        return arithmetic(expr.op, lhs, rhs)
    if isinstance(expr, Neg):
        return -evaluate(expr.operand, bindings, state, duration, total_time)
    if isinstance(expr, Special):
        if expr.name == "?duration":
            if duration is None:
                raise ValidationError("?duration has no value here")
            return duration
        if expr.name == "total-time":
            if total_time is None:
                raise ValidationError("total-time has no value here")
            return total_time
        raise ValidationError(f"{expr.name} (continuous change) is not supported")
    raise ValidationError(f"not a numeric expression: {expr!r}")


def holds(formula: Formula, bindings: Bindings, state: State, objects_by_type: ObjectsByType,
          duration: Optional[float] = None, tolerance: float = 0.0) -> bool:
    """True if ``formula`` holds in ``state`` (closed world: absent atoms are false).

    Args:
        formula: the condition; its free variables are looked up in ``bindings``.
        bindings: variable (``?x``) to object.
        state: the state.
        objects_by_type: the domain of every quantifier (see ``objects_by_type``).
        duration: the value of ``?duration`` inside numeric comparisons, if any.
        tolerance: accepted numeric error of ``=``, ``<=`` and ``>=`` comparisons.

    Raises:
        ValidationError: when a numeric comparison reads an undefined fluent (see ``evaluate``).
    """
    if isinstance(formula, Atom):
        return ground_atom(formula, bindings) in state.facts
    if isinstance(formula, Not):
        return not holds(formula.operand, bindings, state, objects_by_type, duration, tolerance)
    if isinstance(formula, And):
        return all(holds(f, bindings, state, objects_by_type, duration, tolerance) for f in formula.operands)
    if isinstance(formula, Or):
        return any(holds(f, bindings, state, objects_by_type, duration, tolerance) for f in formula.operands)
    if isinstance(formula, Imply):
        return (not holds(formula.antecedent, bindings, state, objects_by_type, duration, tolerance)
                or holds(formula.consequent, bindings, state, objects_by_type, duration, tolerance))
    if isinstance(formula, Equals):
        return _resolve(formula.lhs, bindings) == _resolve(formula.rhs, bindings)
    if isinstance(formula, Comparison):
        lhs = evaluate(formula.lhs, bindings, state, duration)
        rhs = evaluate(formula.rhs, bindings, state, duration)
        return compare(formula.op, lhs, rhs, tolerance)
    if isinstance(formula, Quantified):
        results = (holds(formula.body, extended, state, objects_by_type, duration, tolerance)
                   for extended in quantifier_bindings(formula, bindings, objects_by_type))
        return all(results) if formula.quantifier == "forall" else any(results)
    raise ValidationError(f"not a formula: {formula!r}")


def unsatisfied_parts(formula: Formula, bindings: Bindings, state: State, objects_by_type: ObjectsByType,
                      duration: Optional[float] = None, tolerance: float = 0.0) -> List[Formula]:
    """The conjuncts of ``formula`` (And flattened) that do not hold, each grounded by ``bindings``."""
    if isinstance(formula, And):
        parts: List[Formula] = []
        for operand in formula.operands:
            parts.extend(unsatisfied_parts(operand, bindings, state, objects_by_type, duration, tolerance))
        return parts
    try:
        satisfied = holds(formula, bindings, state, objects_by_type, duration, tolerance)
    except ValidationError:
        satisfied = False
    return [] if satisfied else [substitute_formula(formula, bindings)]
