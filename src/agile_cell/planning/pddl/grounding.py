"""Grounding: substituting objects for variables in formulas, expressions, effects and actions."""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

from agile_cell.planning.errors import PddlError
from agile_cell.planning.pddl.model import (
    Action, And, Assign, Atom, BinOp, Comparison, Domain, DurationConstraint, Equals, Expr, FluentRef,
    Formula, Imply, Neg, Not, Or, Quantified, TimedCondition, TimedEffect, either_members,
)

Bindings = Mapping[str, str]
Effect = Union[Atom, Not, Assign]


def substitute_term(term: str, bindings: Bindings) -> str:
    """The object bound to a variable, or the term itself (objects and unbound variables)."""
    return bindings.get(term, term) if term.startswith("?") else term


def substitute_expr(expr: Expr, bindings: Bindings) -> Expr:
    """``expr`` with the variables in ``bindings`` replaced (``?duration`` stays symbolic)."""
    if isinstance(expr, FluentRef):
        return FluentRef(expr.name, tuple(substitute_term(a, bindings) for a in expr.args))
    if isinstance(expr, BinOp):
        return BinOp(expr.op, substitute_expr(expr.lhs, bindings), substitute_expr(expr.rhs, bindings))
    if isinstance(expr, Neg):
        return Neg(substitute_expr(expr.operand, bindings))
    return expr  # Num, Special


def substitute_formula(formula: Formula, bindings: Bindings) -> Formula:
    """``formula`` with its free variables in ``bindings`` replaced (quantified variables are kept)."""
    if isinstance(formula, Atom):
        return Atom(formula.predicate, tuple(substitute_term(a, bindings) for a in formula.args))
    if isinstance(formula, Not):
        return Not(substitute_formula(formula.operand, bindings))
    if isinstance(formula, And):
        return And(tuple(substitute_formula(f, bindings) for f in formula.operands))
    if isinstance(formula, Or):
        return Or(tuple(substitute_formula(f, bindings) for f in formula.operands))
    if isinstance(formula, Imply):
        return Imply(substitute_formula(formula.antecedent, bindings), substitute_formula(formula.consequent, bindings))
    if isinstance(formula, Equals):
        return Equals(substitute_term(formula.lhs, bindings), substitute_term(formula.rhs, bindings))
    if isinstance(formula, Comparison):
        return Comparison(formula.op, substitute_expr(formula.lhs, bindings), substitute_expr(formula.rhs, bindings))
    if isinstance(formula, Quantified):
        bound = {name for name, _ in formula.variables}
        inner = {k: v for k, v in bindings.items() if k not in bound}
        return Quantified(formula.quantifier, formula.variables, substitute_formula(formula.body, inner))
    raise TypeError(f"not a formula: {formula!r}")


def substitute_effect(effect: Effect, bindings: Bindings) -> Effect:
    """An effect literal or numeric effect with the variables in ``bindings`` replaced."""
    if isinstance(effect, Assign):
        fluent = FluentRef(effect.fluent.name, tuple(substitute_term(a, bindings) for a in effect.fluent.args))
        return Assign(effect.op, fluent, substitute_expr(effect.expr, bindings))
    return substitute_formula(effect, bindings)  # type: ignore[return-value]


@dataclass(frozen=True)
class GroundAction:
    """An action with objects for its parameters; conditions, effects and durations are grounded.

    ``?duration`` stays symbolic in expressions: pass the duration to ``state.evaluate``/``holds``.
    """

    action: Action
    args: Tuple[str, ...]
    bindings: Dict[str, str] = field(hash=False, compare=False)
    duration: Tuple[DurationConstraint, ...]
    conditions: Tuple[TimedCondition, ...]
    effects: Tuple[TimedEffect, ...]

    @property
    def name(self) -> str:
        return self.action.name

    @property
    def durative(self) -> bool:
        return self.action.durative

    def conditions_at(self, time: str) -> List[Formula]:
        """The grounded condition formulas with time specifier ``time`` ("start", "end" or "all")."""
        return [c.formula for c in self.conditions if c.time == time]

    def effects_at(self, time: str) -> List[Effect]:
        """The grounded effects with time specifier ``time`` ("start" or "end")."""
        return [e.effect for e in self.effects if e.time == time]

    def __str__(self) -> str:
        return "(" + " ".join((self.name,) + self.args) + ")"


def ground(action: Action, args: Sequence[str]) -> GroundAction:
    """``action`` with ``args`` (objects, in parameter order) substituted for its parameters.

    Raises:
        PddlError: if the number of arguments differs from the number of parameters.
    """
    args = tuple(a.lower() for a in args)
    if len(args) != len(action.params):
        raise PddlError(f"action '{action.name}' takes {len(action.params)} argument(s), got {len(args)}")
    bindings = {name: arg for (name, _), arg in zip(action.params, args)}
    return GroundAction(
        action=action,
        args=args,
        bindings=bindings,
        duration=tuple(DurationConstraint(d.op, substitute_expr(d.expr, bindings), d.time) for d in action.duration),
        conditions=tuple(TimedCondition(c.time, substitute_formula(c.formula, bindings)) for c in action.conditions),
        effects=tuple(TimedEffect(e.time, substitute_effect(e.effect, bindings)) for e in action.effects),
    )


def quantifier_bindings(formula: Quantified, bindings: Bindings,
                        objects_by_type: Mapping[str, Sequence[str]]) -> Iterator[Dict[str, str]]:
    """Every extension of ``bindings`` to the variables of a quantifier (typed objects only)."""
    names = [name for name, _ in formula.variables]
    choices = [_typed_objects(type_name, objects_by_type) for _, type_name in formula.variables]
    for combination in itertools.product(*choices):
        extended = dict(bindings)
        extended.update(zip(names, combination))
        yield extended


def _typed_objects(type_name: str, objects_by_type: Mapping[str, Sequence[str]]) -> List[str]:
    members: List[str] = []
    for member_type in either_members(type_name):
        members.extend(o for o in objects_by_type.get(member_type, ()) if o not in members)
    return members


def argument_type_error(domain: Domain, action: Action, args: Sequence[str],
                        object_types: Mapping[str, str]) -> Optional[str]:
    """Why ``args`` cannot be the arguments of ``action`` (arity, unknown object, type), or ``None``."""
    if len(args) != len(action.params):
        return f"action '{action.name}' takes {len(action.params)} argument(s), got {len(args)}"
    for arg, (param, param_type) in zip(args, action.params):
        arg_type = object_types.get(arg.lower())
        if arg_type is None:
            return f"unknown object '{arg}' for parameter {param}"
        if not domain.is_subtype(arg_type, param_type):
            return f"object '{arg}' has type {arg_type}, but parameter {param} needs {param_type}"
    return None


def iter_groundings(action: Action, objects_by_type: Mapping[str, Sequence[str]]) -> Iterator[Tuple[str, ...]]:
    """Every type-consistent argument tuple of ``action`` (cartesian product over the typed objects)."""
    return itertools.product(*(_typed_objects(t, objects_by_type) for _, t in action.params))


def formula_reads(formula: Formula, bindings: Bindings, objects_by_type: Mapping[str, Sequence[str]]
                  ) -> Tuple[set, set]:
    """The ground atoms and ground fluents a condition reads (quantifiers expanded)."""
    atoms: set = set()
    fluents: set = set()
    _collect(formula, dict(bindings), objects_by_type, atoms, fluents)
    return atoms, fluents


def expr_reads(expr: Expr, bindings: Bindings) -> set:
    """The ground fluents an expression reads."""
    fluents: set = set()
    _collect_expr(expr, bindings, fluents)
    return fluents


def _collect(formula: Formula, bindings: Dict[str, str], objects_by_type: Mapping[str, Sequence[str]],
             atoms: set, fluents: set) -> None:
    if isinstance(formula, Atom):
        atoms.add(Atom(formula.predicate, tuple(substitute_term(a, bindings) for a in formula.args)))
    elif isinstance(formula, Not):
        _collect(formula.operand, bindings, objects_by_type, atoms, fluents)
    elif isinstance(formula, (And, Or)):
        for operand in formula.operands:
            _collect(operand, bindings, objects_by_type, atoms, fluents)
    elif isinstance(formula, Imply):
        _collect(formula.antecedent, bindings, objects_by_type, atoms, fluents)
        _collect(formula.consequent, bindings, objects_by_type, atoms, fluents)
    elif isinstance(formula, Comparison):
        _collect_expr(formula.lhs, bindings, fluents)
        _collect_expr(formula.rhs, bindings, fluents)
    elif isinstance(formula, Quantified):
        for extended in quantifier_bindings(formula, bindings, objects_by_type):
            _collect(formula.body, extended, objects_by_type, atoms, fluents)


def _collect_expr(expr: Expr, bindings: Bindings, fluents: set) -> None:
    if isinstance(expr, FluentRef):
        fluents.add(FluentRef(expr.name, tuple(substitute_term(a, bindings) for a in expr.args)))
    elif isinstance(expr, BinOp):
        _collect_expr(expr.lhs, bindings, fluents)
        _collect_expr(expr.rhs, bindings, fluents)
    elif isinstance(expr, Neg):
        _collect_expr(expr.operand, bindings, fluents)


__all__ = [
    "GroundAction", "argument_type_error", "expr_reads", "formula_reads", "ground", "iter_groundings",
    "quantifier_bindings", "substitute_effect", "substitute_expr", "substitute_formula", "substitute_term",
]
