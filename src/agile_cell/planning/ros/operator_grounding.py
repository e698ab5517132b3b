"""Ground a ROSPlan DomainOperator with dispatched parameters: conditions to query, effects to apply.

Pure (no rospy, no master): DomainOperator messages and ActionDispatch parameters in, knowledge
items (``agile_cell.planning.knowledge``) out. The plan dispatcher uses ``dispatch_conditions`` to
check an action before dispatching it; action interfaces use ``effect_updates`` to write the
action's effects into the knowledge base, and ``restore_updates`` to undo at-start effects in a
simulation.

Parameters are bound **by key** (ROSPlan's rule): each operator parameter label (without ``?``) must
appear as a ``KeyValue.key`` of the dispatch; keys and values are compared case-insensitively.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Collection, Dict, Iterable, List, Mapping, Optional, Sequence, Set, Tuple

from rosplan_knowledge_msgs.msg import DomainOperator
from agile_cell.planning.errors import PddlError, PlanningError, ValidationError
from agile_cell.planning.knowledge import Fact, FunctionValue, Inequality, Knowledge, Update, UpdateType
from agile_cell.planning.knowledge.problem_writer import formula_to_pddl
from agile_cell.planning.pddl.grounding import GroundAction, expr_reads, ground
from agile_cell.planning.pddl.model import (Assign, Atom, BinOp, Comparison, Expr, FluentRef, Neg, Not,
                                            Special)
from agile_cell.planning.pddl.state import State, evaluate
from agile_cell.planning.ros import convert

__all__ = [
    "GroundingError", "GroundOperator", "bind_arguments", "describe_knowledge", "dispatch_conditions",
    "effect_updates", "fluents_read_by_effects", "ground_operator", "operator_labels",
    "restore_updates", "touched_facts", "touched_fluents",
]


class GroundingError(PlanningError):
    """An operator cannot be grounded with the dispatched parameters, or an effect not evaluated."""


def operator_labels(op: DomainOperator) -> Tuple[str, ...]:
    """The operator's parameter labels (lowercase, without ``?``), in parameter order."""
    return tuple(convert.label(p.key.strip()).lower() for p in op.formula.typed_parameters)


def bind_arguments(op: DomainOperator, parameters: Iterable) -> Tuple[str, ...]:
    """The objects of the operator's parameters, in order, taken from KeyValue ``parameters`` by key.

    Raises:
        GroundingError: a label has no KeyValue (ROSPlan silently drops such dispatches).
    """
    by_key: Dict[str, str] = {}
    for pair in parameters:
        by_key.setdefault(convert.label(pair.key.strip()).lower(), pair.value.strip().lower())
    labels = operator_labels(op)
    missing = [label for label in labels if label not in by_key]
    if missing:
        raise GroundingError(
            f"dispatch of {op.formula.name} lacks parameter(s) {', '.join(missing)} (got keys: "
            f"{', '.join(sorted(by_key)) or 'none'}) [hint: keys must be the operator's labels]")
    return tuple(by_key[label] for label in labels)


@dataclass(frozen=True)
class GroundOperator:
    """A DomainOperator with objects for its parameters (``ground``: the grounded PDDL action)."""
    name: str
    args: Tuple[str, ...]
    ground: GroundAction

    def conditions_at(self, time: str) -> List:
        return self.ground.conditions_at(time)

    def effects_at(self, time: str) -> List:
        return self.ground.effects_at(time)


def ground_operator(op: DomainOperator, args: Sequence[str]) -> GroundOperator:
    """Ground ``op`` (from ``domain/operator_details``) with ``args`` in parameter order.

    Raises:
        GroundingError: empty operator (unknown to the KB) or wrong number of arguments.
    """
    if not op.formula.name:
        raise GroundingError("empty operator [hint: the knowledge base does not know this action]")
    action = convert.operator_from_msg(op)
    try:
        grounded = ground(action, args)
    except PddlError as error:
        raise GroundingError(str(error)) from error
    return GroundOperator(action.name, grounded.args, grounded)


def _has_special(expr: Expr) -> bool:
    if isinstance(expr, Special):
        return True
    if isinstance(expr, BinOp):
        return _has_special(expr.lhs) or _has_special(expr.rhs)
    if isinstance(expr, Neg):
        return _has_special(expr.operand)
    return False


def _literal_items(formulas: Iterable, skip_pos: Collection[Atom] = (),
                   skip_neg: Collection[Atom] = ()) -> List[Knowledge]:
    items: List[Knowledge] = []
    for formula in formulas:
        if isinstance(formula, Atom):
            if formula not in skip_pos:
                items.append(Fact(formula.predicate, formula.args))
        elif isinstance(formula, Not) and isinstance(formula.operand, Atom):
            if formula.operand not in skip_neg:
                items.append(Fact(formula.operand.predicate, formula.operand.args, True))
        elif isinstance(formula, Comparison):
            if not (_has_special(formula.lhs) or _has_special(formula.rhs)):
                items.append(Inequality(formula))
    return items


def dispatch_conditions(operator: GroundOperator, include_over_all: bool = True) -> List[Knowledge]:
    """What must hold in the KB when the action is dispatched, as queryable knowledge items.

    At-start conditions and (``include_over_all``) over-all conditions: positive facts, negative
    facts (``is_negative``: true when absent) and numeric comparisons (Inequality). An over-all
    literal that the action's own at-start effects establish is left out (it need not hold before
    the start), and so is a comparison using ``?duration``.
    """
    items = _literal_items(operator.conditions_at("start"))
    if include_over_all:
        start_effects = operator.effects_at("start")
        adds = {e for e in start_effects if isinstance(e, Atom)}
        dels = {e.operand for e in start_effects if isinstance(e, Not) and isinstance(e.operand, Atom)}
        for item in _literal_items(operator.conditions_at("all"), skip_pos=adds, skip_neg=dels):
            if item not in items:
                items.append(item)
    return items


def fluents_read_by_effects(operator: GroundOperator, time: str) -> Set[FluentRef]:
    """The ground fluents the numeric effects at ``time`` read (right-hand sides)."""
    found: Set[FluentRef] = set()
    for effect in operator.effects_at(time):
        if isinstance(effect, Assign):
            found |= expr_reads(effect.expr, {})
    return found


def effect_updates(operator: GroundOperator, time: str, fluent_values: Mapping[FluentRef, float],
                   duration_s: float, sensed_predicates: Collection[str] = ()) -> List[Update]:
    """The KB updates of the effects at ``time`` ("start" or "end"), in ROSPlan's order.

    Deletes (REMOVE_KNOWLEDGE) first, then adds (ADD_KNOWLEDGE), then numeric effects as
    ADD_KNOWLEDGE FunctionValues whose ``assign_op`` is the effect's operator (assign, increase,
    decrease, scale-up, scale-down) and whose value is the right-hand side evaluated on
    ``fluent_values`` (the KB's current values) with ``?duration = duration_s``. Effects on
    ``sensed_predicates`` are skipped (their owner senses them).

    Raises:
        GroundingError: a right-hand side reads an undefined fluent or divides by zero.
    """
    sensed = {p.lower() for p in sensed_predicates}
    dels: List[Update] = []
    adds: List[Update] = []
    numeric: List[Update] = []
    state = State(fluents=dict(fluent_values))
    for effect in operator.effects_at(time):
        if isinstance(effect, Not) and isinstance(effect.operand, Atom):
            if effect.operand.predicate not in sensed:
                dels.append(Update(UpdateType.REMOVE_KNOWLEDGE,
                                   Fact(effect.operand.predicate, effect.operand.args)))
        elif isinstance(effect, Atom):
            if effect.predicate not in sensed:
                adds.append(Update(UpdateType.ADD_KNOWLEDGE, Fact(effect.predicate, effect.args)))
        elif isinstance(effect, Assign):
            try:
                value = evaluate(effect.expr, {}, state, duration=duration_s)
            except ValidationError as error:
                raise GroundingError(f"{time} effect ({effect.op} ({effect.fluent.name} "
                                     f"{' '.join(effect.fluent.args)}) ...) of ({operator.name} "
                                     f"{' '.join(operator.args)}): {error}") from error
            numeric.append(Update(UpdateType.ADD_KNOWLEDGE, FunctionValue(
                effect.fluent.name, effect.fluent.args, value, effect.op)))
    return dels + adds + numeric


def touched_facts(updates: Sequence[Update]) -> List[Fact]:
    """The (positive) facts that ``updates`` add or remove, without duplicates."""
    facts: List[Fact] = []
    for update in updates:
        if isinstance(update.item, Fact):
            fact = Fact(update.item.predicate, update.item.args)
            if fact not in facts:
                facts.append(fact)
    return facts


def touched_fluents(updates: Sequence[Update]) -> List[FluentRef]:
    """The fluents that ``updates`` change."""
    fluents: List[FluentRef] = []
    for update in updates:
        if isinstance(update.item, FunctionValue):
            fluent = FluentRef(update.item.function, update.item.args)
            if fluent not in fluents:
                fluents.append(fluent)
    return fluents


def restore_updates(applied: Sequence[Update], facts_before: Mapping[Fact, bool],
                    fluents_before: Mapping[FluentRef, Optional[float]]) -> List[Update]:
    """Updates that give the facts and fluents touched by ``applied`` their values from before.

    ``facts_before`` maps each positive fact of ``touched_facts(applied)`` to whether it held;
    ``fluents_before`` each fluent of ``touched_fluents(applied)`` to its value (None: undefined,
    left as it is now).
    """
    restore: List[Update] = []
    for fact in touched_facts(applied):
        held = facts_before.get(fact)
        if held is None:
            continue
        kind = UpdateType.ADD_KNOWLEDGE if held else UpdateType.REMOVE_KNOWLEDGE
        restore.append(Update(kind, fact))
    for fluent in touched_fluents(applied):
        value = fluents_before.get(fluent)
        if value is not None:
            restore.append(Update(UpdateType.ADD_KNOWLEDGE, FunctionValue(fluent.name, fluent.args, value)))
    return restore


def describe_knowledge(item: Knowledge) -> str:
    """A short PDDL-like text of a knowledge item, for log and feedback messages."""
    if isinstance(item, Inequality):
        return formula_to_pddl(item.comparison)
    return str(item)
