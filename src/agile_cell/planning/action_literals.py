"""Plan actions as condition/effect literals per time point, for plan analysis.

Built on ``agile_cell.planning.pddl.grounding.ground``. Used by the esterel graph builder (causal
and interference edges) and by the plan rescheduler (durations evaluated in the state at an
action's start, effects applied to a ``State``). Conditions are split into positive and negative
literals per time specifier; anything else (numeric comparisons, or/imply/quantifiers, equalities)
is kept in ``other_conditions`` and only contributes the fluents it reads.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, FrozenSet, List, Mapping, Optional, Sequence, Set, Tuple

from agile_cell.planning.errors import PddlError, PlanningError, ValidationError
from agile_cell.planning.pddl.grounding import expr_reads, ground
from agile_cell.planning.pddl.model import (And, Assign, Atom, Comparison, Domain, DurationConstraint, FluentRef,
                                            Formula, Imply, Not, Or, Quantified)
from agile_cell.planning.pddl.operators import assign as updated_value
from agile_cell.planning.pddl.state import State, evaluate

TIMES = ("start", "all", "end")


class PlanActionError(PlanningError):
    """A plan action does not fit the domain (unknown action, wrong arity) or cannot be evaluated."""


@dataclass(frozen=True)
class ActionLiterals:
    """A plan action instantiated with its objects.

    ``pos``/``neg``: condition literals per time ("start", "all", "end"); ``adds``/``dels``/``assigns``:
    effects per time ("start", "end"); ``duration``: grounded duration constraints.
    """
    name: str
    args: Tuple[str, ...]
    pos: Mapping[str, FrozenSet[Atom]]
    neg: Mapping[str, FrozenSet[Atom]]
    other_conditions: Mapping[str, Tuple[Formula, ...]]
    adds: Mapping[str, FrozenSet[Atom]]
    dels: Mapping[str, FrozenSet[Atom]]
    assigns: Mapping[str, Tuple[Assign, ...]]
    duration: Tuple[DurationConstraint, ...] = ()

    def fluents_written(self, time: Optional[str] = None) -> FrozenSet[FluentRef]:
        """Fluents changed by the numeric effects at ``time`` (both times if None)."""
        times = (time,) if time else ("start", "end")
        return frozenset(a.fluent for t in times for a in self.assigns.get(t, ()))

    def fluents_read(self, time: Optional[str] = None) -> FrozenSet[FluentRef]:
        """Fluents read at ``time`` by conditions, effect values and (at "start") the duration."""
        found: Set[FluentRef] = set()
        for t in ((time,) if time else TIMES):
            for formula in self.other_conditions.get(t, ()):
                _formula_fluents(formula, found)
            for assign in self.assigns.get(t, ()):
                found |= expr_reads(assign.expr, {})
                if assign.op != "assign":
                    found.add(assign.fluent)
            if t == "start":
                for constraint in self.duration:
                    found |= expr_reads(constraint.expr, {})
        return frozenset(found)

    def atoms_touched(self) -> FrozenSet[Atom]:
        """Every atom in a condition literal or effect, at any time."""
        touched: Set[Atom] = set()
        for mapping in (self.pos, self.neg, self.adds, self.dels):
            for atoms in mapping.values():
                touched |= atoms
        return frozenset(touched)


def _split_literals(formula: Formula, pos: Set[Atom], neg: Set[Atom], other: List[Formula]) -> None:
    if isinstance(formula, And):
        for operand in formula.operands:
            _split_literals(operand, pos, neg, other)
    elif isinstance(formula, Atom):
        pos.add(formula)
    elif isinstance(formula, Not) and isinstance(formula.operand, Atom):
        neg.add(formula.operand)
    else:
        other.append(formula)


def _formula_fluents(formula: Formula, found: Set[FluentRef]) -> None:
    if isinstance(formula, Comparison):
        found |= expr_reads(formula.lhs, {}) | expr_reads(formula.rhs, {})
    elif isinstance(formula, (And, Or)):
        for operand in formula.operands:
            _formula_fluents(operand, found)
    elif isinstance(formula, Not):
        _formula_fluents(formula.operand, found)
    elif isinstance(formula, Imply):
        _formula_fluents(formula.antecedent, found)
        _formula_fluents(formula.consequent, found)
    elif isinstance(formula, Quantified):
        _formula_fluents(formula.body, found)


def action_literals(domain: Domain, name: str, args: Sequence[str]) -> ActionLiterals:
    """Instantiate ``domain``'s action ``name`` with ``args``; raises PlanActionError if it does not fit."""
    schema = domain.action(name)
    if schema is None:
        raise PlanActionError(f"the domain has no action {name!r}")
    try:
        grounded = ground(schema, args)
    except PddlError as error:
        raise PlanActionError(str(error)) from error
    pos: Dict[str, Set[Atom]] = {t: set() for t in TIMES}
    neg: Dict[str, Set[Atom]] = {t: set() for t in TIMES}
    other: Dict[str, List[Formula]] = {t: [] for t in TIMES}
    for condition in grounded.conditions:
        _split_literals(condition.formula, pos[condition.time], neg[condition.time], other[condition.time])
    adds: Dict[str, Set[Atom]] = {"start": set(), "end": set()}
    dels: Dict[str, Set[Atom]] = {"start": set(), "end": set()}
    assigns: Dict[str, List[Assign]] = {"start": [], "end": []}
    for effect in grounded.effects:
        item = effect.effect
        if isinstance(item, Atom):
            adds[effect.time].add(item)
        elif isinstance(item, Not) and isinstance(item.operand, Atom):
            dels[effect.time].add(item.operand)
        elif isinstance(item, Assign):
            assigns[effect.time].append(item)
        else:
            raise PlanActionError(f"action {name}: unsupported effect {item!r}")
    return ActionLiterals(
        name=schema.name, args=grounded.args,
        pos={t: frozenset(v) for t, v in pos.items()}, neg={t: frozenset(v) for t, v in neg.items()},
        other_conditions={t: tuple(v) for t, v in other.items()},
        adds={t: frozenset(v) for t, v in adds.items()}, dels={t: frozenset(v) for t, v in dels.items()},
        assigns={t: tuple(v) for t, v in assigns.items()}, duration=grounded.duration)


def evaluate_duration(action: ActionLiterals, state: State, planned_duration_s: float) -> float:
    """The duration the domain gives ``action`` when it starts in ``state``.

    An ``=`` constraint decides; ``<=``/``>=`` clamp ``planned_duration_s``; no constraint (a plain
    action) keeps it. Raises PlanActionError when a fluent it reads is undefined.
    """
    duration = planned_duration_s
    for constraint in action.duration:
        try:
            value = evaluate(constraint.expr, {}, state)
        except ValidationError as error:
            raise PlanActionError(f"duration of ({action.name} {' '.join(action.args)}): {error}") from error
        if constraint.op == "=":
            return value
        if constraint.op == "<=":
            duration = min(duration, value)
        elif constraint.op == ">=":
            duration = max(duration, value)
    return duration


def apply_effects(state: State, action: ActionLiterals, time: str, duration_s: float) -> None:
    """Apply the effects of ``action`` at ``time`` ("start"/"end") to ``state`` in place.

    Values are computed in the state before the happening; deletes, then adds, then numeric changes.
    Raises PlanActionError for an undefined fluent or a division by zero.
    """
    try:
        values = [(a, evaluate(a.expr, {}, state, duration_s)) for a in action.assigns.get(time, ())]
    except ValidationError as error:
        raise PlanActionError(f"effect of ({action.name} {' '.join(action.args)}): {error}") from error
    state.facts.difference_update(action.dels.get(time, ()))
    state.facts.update(action.adds.get(time, ()))
    for assign, value in values:
        try:
            state.fluents[assign.fluent] = updated_value(assign.op, state.fluents.get(assign.fluent), value)
        except ValidationError as error:
            raise PlanActionError(f"effect on ({assign.fluent.name} ...) of ({action.name} "
                                  f"{' '.join(action.args)}): {error}") from error
