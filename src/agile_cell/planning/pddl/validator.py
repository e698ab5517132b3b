"""Temporal plan validator with PDDL 2.1 semantics (VAL-like), for durative and plain actions.

Each durative step is a start happening at ``t`` and an end happening at ``t + d``; a plain action is one
happening at ``t``; timed initial literals are happenings too. Happenings whose times differ by at most
``simultaneity_s`` are simultaneous: their conditions are checked in the state before them, they must
not interfere (mutex), and their effects are applied together. Other happenings are applied one after
the other in time order, however close (LPG separates dependent happenings by ~0.0002).

* at start conditions and the duration constraints are evaluated in the state before the start happening;
* over all conditions must hold in every state strictly inside ``(t, t + d)``: after the start happening
  and after every happening before the end;
* at end conditions are checked in the state before the end happening;
* numeric effects are computed from the state before their happening (``?duration`` = the step's duration);
* the goal must hold in the final state.

``epsilon_s`` is the accepted error of duration constraints and of ``=``, ``<=``, ``>=`` comparisons (LPG
prints 4 decimals); strict ``<``, ``>`` stay strict.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence, Set, Tuple, Union

from agile_cell.planning.errors import ValidationError
from agile_cell.planning.pddl.grounding import GroundAction, argument_type_error, expr_reads, formula_reads, ground
from agile_cell.planning.pddl.model import (
    Assign, Atom, Comparison, Domain, FluentRef, Formula, Not, Problem, TimedLiteral,
)
from agile_cell.planning.pddl.operators import ADDITIVE_OPS, assign, compare
from agile_cell.planning.pddl.state import State, evaluate, initial_state, objects_by_type, unsatisfied_parts
from agile_cell.planning.pddl.writer import format_atom, format_duration, format_expr, format_formula, \
    format_number


@dataclass(frozen=True)
class PlanStep:
    """One plan action: ``start_time_s: (name args...) [duration_s]`` (plain actions: duration ignored)."""

    start_time_s: float
    name: str
    args: Tuple[str, ...] = ()
    duration_s: float = 0.0

    def __str__(self) -> str:
        return "(" + " ".join((self.name,) + tuple(self.args)) + ")"


@dataclass
class ValidationResult:
    """The verdict on a plan.

    Attributes:
        valid: True if every happening is applicable, no invariant is broken and the goal holds.
        reason: "valid" or what went wrong: the step, the time and the violated condition.
        makespan: the latest end time of the plan's steps (0 for an empty plan).
        failed_step: index (0-based, in the given plan order) of the offending step, ``None`` if the plan is
            valid or only the goal is unmet.
        metric_value: the problem's metric evaluated in the final state (``total-time`` = makespan), for
            valid plans only.
        final_state: the final state of a valid plan, otherwise the last state reached before the failure.
    """

    valid: bool
    reason: str
    makespan: float
    failed_step: Optional[int] = None
    metric_value: Optional[float] = None
    final_state: Optional[State] = None


PlanInput = Union[PlanStep, Tuple[float, str, Sequence[str], float], Tuple[float, str, Sequence[str]]]
ProblemInput = Union[Problem, Tuple[State, Optional[Formula]]]


@dataclass
class _Snap:
    """One happening of one step (or a timed literal)."""

    kind: str  # "start", "end", "instant" or "til"
    time: float
    step: Optional[int] = None
    action: Optional[GroundAction] = None
    duration: Optional[float] = None
    literal: Optional[TimedLiteral] = None

    @property
    def time_spec(self) -> str:
        """The time specifier of the conditions checked and effects applied here: "start" or "end"."""
        return "end" if self.kind == "end" else "start"


@dataclass
class _Access:
    """What a snap reads and writes, for the mutex test of simultaneous happenings."""

    read_atoms: Set[Atom] = field(default_factory=set)
    read_fluents: Set[FluentRef] = field(default_factory=set)
    adds: Set[Atom] = field(default_factory=set)
    deletes: Set[Atom] = field(default_factory=set)
    writes: Dict[FluentRef, Set[str]] = field(default_factory=dict)


class _Failure(Exception):
    def __init__(self, reason: str, step: Optional[int]) -> None:
        super().__init__(reason)
        self.reason = reason
        self.step = step
        self.state: Optional[State] = None


def to_plan_step(item: PlanInput) -> PlanStep:
    """A lowercased ``PlanStep`` from a ``PlanStep`` or a ``(start_time_s, name, args[, duration_s])`` tuple."""
    if isinstance(item, PlanStep):
        step = item
    else:
        start, name, args, *rest = item
        duration = rest[0] if rest and rest[0] is not None else 0.0
        step = PlanStep(float(start), str(name), tuple(args), float(duration))
    return PlanStep(step.start_time_s, step.name.lower(), tuple(a.lower() for a in step.args), step.duration_s)


def validate_plan(domain: Domain, problem_or_state_and_goal: ProblemInput, plan_actions: Iterable[PlanInput],
                  epsilon_s: float = 0.001, simultaneity_s: float = 1e-6) -> ValidationResult:
    """Checks a temporal plan against ``domain`` and a problem (or a start state and a goal).

    Args:
        domain: the planning domain.
        problem_or_state_and_goal: a ``Problem`` (initial state, timed literals, goal, metric), or a pair
            ``(state, goal)``; ``state.objects`` gives the object types (if empty, the objects are taken
            from the state's facts and fluents and argument types are not checked).
        plan_actions: ``PlanStep``s or ``(start_time_s, name, args, duration_s)`` tuples, in any order.
        epsilon_s: accepted error of duration constraints and non-strict numeric comparisons.
        simultaneity_s: happenings at most this far apart are simultaneous.

    Returns:
        A ``ValidationResult``; an invalid plan is reported there, never raised.
    """
    steps = [to_plan_step(item) for item in plan_actions]
    makespan = max((s.start_time_s + (s.duration_s if _is_durative(domain, s) else 0.0) for s in steps),
                   default=0.0)
    state, goal, problem, check_types = _start(domain, problem_or_state_and_goal)
    typed_objects = objects_by_type(domain, state.objects.items())
    try:
        snaps = _snaps(domain, steps, state.objects, check_types, simultaneity_s,
                       problem.timed_literals if problem is not None else [])
        state = _simulate(snaps, state, steps, typed_objects, epsilon_s, simultaneity_s)
    except _Failure as failure:
        return ValidationResult(False, failure.reason, makespan, failure.step, None, failure.state or state)
    if goal is not None:
        unmet = unsatisfied_parts(goal, {}, state, typed_objects, tolerance=epsilon_s)
        if unmet:
            text = ", ".join(format_formula(f) for f in unmet)
            return ValidationResult(False, f"goal not satisfied at the end of the plan: {text}", makespan, None,
                                    None, state)
    metric_value = None
    if problem is not None and problem.metric is not None:
        try:
            metric_value = evaluate(problem.metric.expr, {}, state, total_time=makespan)
        except ValidationError:
            metric_value = None
    return ValidationResult(True, "valid", makespan, None, metric_value, state)


def _is_durative(domain: Domain, step: PlanStep) -> bool:
    action = domain.action(step.name)
    return action is None or action.durative


def _start(domain: Domain, given: ProblemInput) -> Tuple[State, Optional[Formula], Optional[Problem], bool]:
    if isinstance(given, Problem):
        return initial_state(given, domain), given.goal, given, True
    state, goal = given
    state = state.copy()
    if state.objects:
        for name, type_name in domain.constants:
            state.objects.setdefault(name, type_name)
        return state, goal, None, True
    names = {n for n, _ in domain.constants}
    names.update(a for atom in state.facts for a in atom.args)
    names.update(a for fluent in state.fluents for a in fluent.args)
    state.objects = {n: domain.constant_type(n) or "object" for n in sorted(names)}
    return state, goal, None, False


def _step_text(index: int, step: PlanStep) -> str:
    return f"step {index} {step} at {format_number(round(step.start_time_s, 6))}"


def _snaps(domain: Domain, steps: List[PlanStep], object_types: Dict[str, str], check_types: bool,
           simultaneity_s: float, timed_literals: Sequence[TimedLiteral]) -> List[_Snap]:
    snaps: List[_Snap] = []
    for index, step in enumerate(steps):
        action = domain.action(step.name)
        if action is None:
            raise _Failure(f"{_step_text(index, step)}: unknown action '{step.name}'", index)
        if len(step.args) != len(action.params):
            raise _Failure(f"{_step_text(index, step)}: action '{action.name}' takes {len(action.params)} "
                           f"argument(s), got {len(step.args)}", index)
        if check_types:
            problem_text = argument_type_error(domain, action, step.args, object_types)
        else:
            unknown = [a for a in step.args if a not in object_types]
            problem_text = f"unknown object '{unknown[0]}'" if unknown else None
        if problem_text:
            raise _Failure(f"{_step_text(index, step)}: {problem_text}", index)
        if not step.start_time_s >= 0.0:
            raise _Failure(f"{_step_text(index, step)}: start time must be >= 0", index)
        grounded = ground(action, step.args)
        if action.durative:
            if not step.duration_s > simultaneity_s:
                raise _Failure(f"{_step_text(index, step)}: duration {step.duration_s} must be positive", index)
            snaps.append(_Snap("start", step.start_time_s, index, grounded, step.duration_s))
            snaps.append(_Snap("end", step.start_time_s + step.duration_s, index, grounded, step.duration_s))
        else:
            snaps.append(_Snap("instant", step.start_time_s, index, grounded, None))
    for literal in timed_literals:
        snaps.append(_Snap("til", literal.time, literal=literal))
    order = {"end": 0, "til": 1, "start": 2, "instant": 3}
    snaps.sort(key=lambda s: (s.time, order[s.kind], s.step if s.step is not None else -1))
    return snaps


def _groups(snaps: List[_Snap], simultaneity_s: float) -> List[List[_Snap]]:
    groups: List[List[_Snap]] = []
    for snap in snaps:
        if groups and snap.time - groups[-1][0].time <= simultaneity_s:
            groups[-1].append(snap)
        else:
            groups.append([snap])
    return groups


def _simulate(snaps: List[_Snap], state: State, steps: List[PlanStep], typed_objects: Dict[str, List[str]],
              epsilon_s: float, simultaneity_s: float) -> State:
    running: Dict[int, _Snap] = {}
    for group in _groups(snaps, simultaneity_s):
        try:
            if len(group) > 1:
                _check_mutex(group, steps, typed_objects)
            for snap in group:
                _check_conditions(snap, state, steps, typed_objects, epsilon_s)
            new_state = _apply(group, state, steps)
            for snap in group:
                if snap.kind == "start":
                    running[snap.step] = snap  # type: ignore[index]
                elif snap.kind == "end":
                    running.pop(snap.step, None)  # type: ignore[arg-type]
            _check_invariants(running, group, new_state, steps, typed_objects, epsilon_s)
        except _Failure as failure:
            failure.state = state
            raise
        state = new_state
    return state


def _describe(formula: Formula, state: State, duration: Optional[float]) -> str:
    text = format_formula(formula)
    if isinstance(formula, Comparison):
        try:
            lhs = evaluate(formula.lhs, {}, state, duration)
            rhs = evaluate(formula.rhs, {}, state, duration)
            text += f" [{format_expr(formula.lhs)} = {lhs:g}, {format_expr(formula.rhs)} = {rhs:g}]"
        except ValidationError as exc:
            text += f" [{exc}]"
    return text


def _happening_text(snap: _Snap, steps: List[PlanStep]) -> str:
    if snap.kind == "til":
        literal = snap.literal.literal  # type: ignore[union-attr]
        shown = format_atom(literal) if isinstance(literal, Atom) else (
            format_formula(literal) if isinstance(literal, Not) else f"(= {format_expr(literal.fluent)} ...)")
        return f"timed literal {shown} at {format_number(snap.time)}"
    where = {"start": "start of ", "end": "end of ", "instant": ""}[snap.kind]
    return f"{where}step {snap.step} {steps[snap.step]}"  # type: ignore[index]


def _check_conditions(snap: _Snap, state: State, steps: List[PlanStep], typed_objects: Dict[str, List[str]],
                      epsilon_s: float) -> None:
    if snap.kind == "til":
        return
    action = snap.action
    assert action is not None and snap.step is not None
    label = f"{_step_text(snap.step, steps[snap.step])}"
    at = f" (happening at {format_number(round(snap.time, 6))})" if snap.kind == "end" else ""
    time_word = {"start": "at start", "end": "at end", "instant": "precondition"}[snap.kind]
    for formula in action.conditions_at(snap.time_spec):
        unmet = unsatisfied_parts(formula, {}, state, typed_objects, snap.duration, epsilon_s)
        if unmet:
            text = ", ".join(_describe(f, state, snap.duration) for f in unmet)
            noun = "" if snap.kind == "instant" else " condition"
            raise _Failure(f"{label}: {time_word}{noun} not satisfied{at}: {text}", snap.step)
    if snap.kind in ("start", "end"):
        for constraint in action.duration:
            if constraint.time != snap.kind:
                continue
            try:
                bound = evaluate(constraint.expr, {}, state)
            except ValidationError as exc:
                raise _Failure(f"{label}: cannot evaluate the duration constraint {format_duration(constraint)}: "
                               f"{exc}", snap.step) from None
            if not compare(constraint.op, snap.duration, bound, epsilon_s):  # type: ignore[arg-type]
                raise _Failure(f"{label}: duration {snap.duration:g} does not satisfy "
                               f"{format_duration(constraint)} = {bound:g} evaluated at its {snap.kind}{at}",
                               snap.step)


def _access(snap: _Snap, typed_objects: Dict[str, List[str]]) -> _Access:
    access = _Access()
    if snap.kind == "til":
        effects = [snap.literal.literal]  # type: ignore[union-attr]
    else:
        action = snap.action
        assert action is not None
        for formula in action.conditions_at(snap.time_spec):
            atoms, fluents = formula_reads(formula, {}, typed_objects)
            access.read_atoms |= atoms
            access.read_fluents |= fluents
        for constraint in action.duration:
            if constraint.time == snap.kind:
                access.read_fluents |= expr_reads(constraint.expr, {})
        effects = action.effects_at(snap.time_spec)
    for effect in effects:
        if isinstance(effect, Atom):
            access.adds.add(effect)
        elif isinstance(effect, Not):
            access.deletes.add(effect.operand)  # type: ignore[arg-type]
        else:
            access.read_fluents |= expr_reads(effect.expr, {})
            access.writes.setdefault(effect.fluent, set()).add(effect.op)
    return access


def _interference(a: _Access, b: _Access) -> Optional[str]:
    for x, y in ((a, b), (b, a)):
        touched = (x.adds | x.deletes) & y.read_atoms
        if touched:
            return f"one changes {format_atom(sorted(touched, key=str)[0])} which the other reads"
        read = set(x.writes) & y.read_fluents
        if read:
            return f"one changes {format_expr(sorted(read, key=str)[0])} which the other reads"
    clash = (a.adds & b.deletes) | (a.deletes & b.adds)
    if clash:
        return f"one adds and the other deletes {format_atom(sorted(clash, key=str)[0])}"
    for fluent in set(a.writes) & set(b.writes):
        if not (a.writes[fluent] | b.writes[fluent]) <= set(ADDITIVE_OPS):
            return f"both change {format_expr(fluent)}"
    return None


def _check_mutex(group: List[_Snap], steps: List[PlanStep], typed_objects: Dict[str, List[str]]) -> None:
    accesses = [_access(snap, typed_objects) for snap in group]
    for i in range(len(group)):
        for j in range(i + 1, len(group)):
            why = _interference(accesses[i], accesses[j])
            if why:
                culprit = next((s for s in (group[j], group[i]) if s.step is not None), group[j])
                raise _Failure(f"simultaneous happenings interfere at {format_number(round(group[0].time, 6))}: "
                               f"{_happening_text(group[i], steps)} and {_happening_text(group[j], steps)} "
                               f"({why}); separate them in time", culprit.step)


def _apply(group: List[_Snap], state: State, steps: List[PlanStep]) -> State:
    adds: Set[Atom] = set()
    deletes: Set[Atom] = set()
    updates: Dict[FluentRef, List[Tuple[str, float, _Snap]]] = {}
    for snap in group:
        if snap.kind == "til":
            effects = [snap.literal.literal]  # type: ignore[union-attr]
        else:
            effects = snap.action.effects_at(snap.time_spec)  # type: ignore[union-attr]
        for effect in effects:
            if isinstance(effect, Atom):
                adds.add(effect)
            elif isinstance(effect, Not):
                deletes.add(effect.operand)  # type: ignore[arg-type]
            elif isinstance(effect, Assign):
                try:
                    value = evaluate(effect.expr, {}, state, snap.duration)
                except ValidationError as exc:
                    raise _Failure(f"{_happening_text(snap, steps)} at {format_number(round(snap.time, 6))}: "
                                   f"cannot compute the effect ({effect.op} {format_expr(effect.fluent)} ...): "
                                   f"{exc}", snap.step) from None
                updates.setdefault(effect.fluent, []).append((effect.op, value, snap))
    new_state = state.copy()
    new_state.facts -= deletes
    new_state.facts |= adds
    for fluent, changes in updates.items():
        new_state.fluents[fluent] = _updated_value(fluent, changes, state, steps)
    return new_state


def _updated_value(fluent: FluentRef, changes: List[Tuple[str, float, _Snap]], state: State,
                   steps: List[PlanStep]) -> float:
    snap = changes[0][2]
    where = f"{_happening_text(snap, steps)} at {format_number(round(snap.time, 6))}"
    ops = [op for op, _, _ in changes]
    if "assign" in ops:
        if len(changes) > 1:
            raise _Failure(f"{where}: conflicting effects on {format_expr(fluent)}", snap.step)
        return changes[0][1]
    current = state.fluents.get(fluent)
    if current is None:
        raise _Failure(f"{where}: {ops[0]} of the undefined fluent {format_expr(fluent)}", snap.step)
    if len(changes) > 1 and not set(ops) <= set(ADDITIVE_OPS):
        raise _Failure(f"{where}: conflicting effects on {format_expr(fluent)}", snap.step)
    for op, value, change_snap in changes:
        if op == "scale-down" and value == 0:
            raise _Failure(f"{where}: scale-down of {format_expr(fluent)} by zero", change_snap.step)
        current = assign(op, current, value)
    return current


def _check_invariants(running: Dict[int, _Snap], group: List[_Snap], state: State, steps: List[PlanStep],
                      typed_objects: Dict[str, List[str]], epsilon_s: float) -> None:
    for index, start in sorted(running.items()):
        action = start.action
        assert action is not None
        for formula in action.conditions_at("all"):
            unmet = unsatisfied_parts(formula, {}, state, typed_objects, start.duration, epsilon_s)
            if not unmet:
                continue
            text = ", ".join(_describe(f, state, start.duration) for f in unmet)
            if start in group:
                cause = "right after its start"
            else:
                cause = "after " + "; ".join(_happening_text(s, steps) for s in group)
            raise _Failure(f"{_step_text(index, steps[index])}: over all condition violated at "
                           f"{format_number(round(group[0].time, 6))} {cause}: {text}", index)
