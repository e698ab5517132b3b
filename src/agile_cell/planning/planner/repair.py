"""Validating planner output and repairing LPG's mis-scheduled plans.

LPG-td's "Recompute start times" often schedules an action before the change its duration assumed
(a duration that reads a fluent a concurrent action assigns; planner-baseline.md). ``reschedule``
keeps LPG's actions and recomputes every start time and duration from the domain. ``mode``:

* ``"keep_order"``: every pair of interfering happenings (starts/ends whose effects touch an atom or
  fluent the other reads or changes, over-all conditions counting at both ends) keeps LPG's order;
  durations are evaluated in that order and the earliest times meeting all orderings (plus
  ``separation_s``) are computed. Keeps LPG's intended concurrency (e.g. a pick during a belt move).
* list schedulers: each action, in the plan's order, gets its duration evaluated in the state at its
  start and starts as early as the earlier actions it depends on allow (after their end plus
  ``separation_s``), where "depends" is ``"interference"`` (as above, whole actions),
  ``"shared_objects"`` (that, or a shared argument object) or ``"sequential"`` (every earlier action).

Timed initial literals are ignored here (the validator still checks them).
"""
from __future__ import annotations

from typing import Callable, List, Optional, Tuple

from agile_cell.planning.action_literals import (ActionLiterals, PlanActionError, action_literals, apply_effects,
                                                 evaluate_duration)
from agile_cell.planning.pddl.model import Domain, Problem
from agile_cell.planning.pddl.state import State, initial_state
from agile_cell.planning.pddl.validator import ValidationResult, validate_plan
from agile_cell.planning.plan import Plan, retimed_plan

#: Gap between an action's end and the start of an action that depends on it.
DEFAULT_SEPARATION_S = 0.001

PlanValidator = Callable[[Plan], ValidationResult]
PlanRepairer = Callable[[Plan], List[Plan]]


def make_validator(domain: Domain, problem: Problem, epsilon_s: float = 0.001) -> PlanValidator:
    """``validate(plan)`` with the PDDL 2.1 validator of ``agile_cell.planning.pddl.validator``."""
    def validate(plan: Plan) -> ValidationResult:
        steps = [(a.start_s, a.name, a.args, a.duration_s) for a in plan.actions]
        return validate_plan(domain, problem, steps, epsilon_s=epsilon_s)
    return validate


MODES = ("keep_order", "interference", "shared_objects", "sequential")


def _depends(a: ActionLiterals, b: ActionLiterals, mode: str) -> bool:
    if mode == "sequential" or (mode == "shared_objects" and set(a.args) & set(b.args)):
        return True
    a_effects = frozenset().union(*a.adds.values(), *a.dels.values())
    b_effects = frozenset().union(*b.adds.values(), *b.dels.values())
    if a_effects & b.atoms_touched() or b_effects & a.atoms_touched():
        return True
    a_writes, b_writes = a.fluents_written(), b.fluents_written()
    return bool(a_writes & (b.fluents_read() | b_writes) or b_writes & a.fluents_read())


def _state_at(start: State, happenings: List[Tuple[float, int, ActionLiterals, str, float]], time_s: float) -> State:
    state = start.copy()
    for when, _, literals, point, duration in sorted(happenings, key=lambda h: (h[0], h[1])):
        if when > time_s:
            break
        apply_effects(state, literals, point, duration)
    return state


def reschedule(plan: Plan, domain: Domain, problem: Problem, mode: str = "interference",
               separation_s: float = DEFAULT_SEPARATION_S) -> Plan:
    """``plan``'s actions in the same order with start times and durations recomputed (see module doc).

    Raises PlanActionError if an action does not fit the domain or a duration cannot be evaluated,
    ValueError for an unknown mode.
    """
    if mode not in MODES:
        raise ValueError(f"unknown reschedule mode {mode!r}; one of {MODES}")
    if mode == "keep_order":
        timing = _keep_order_timing(plan, domain, problem, separation_s)
        return retimed_plan(plan, timing, source=f"{plan.source} rescheduled ({mode})".strip())
    start_state = initial_state(problem, domain)
    literals = [action_literals(domain, a.name, a.args) for a in plan.actions]
    happenings: List[Tuple[float, int, ActionLiterals, str, float]] = []
    ends: List[float] = []
    timing: List[Tuple[float, float]] = []
    for index, (action, lits) in enumerate(zip(plan.actions, literals)):
        earlier = [j for j in range(index) if _depends(lits, literals[j], mode)]
        start = max((ends[j] + separation_s for j in earlier), default=0.0)
        schema = domain.action(action.name)
        durative = schema is not None and schema.durative
        duration = evaluate_duration(lits, _state_at(start_state, happenings, start), action.duration_s) \
            if durative else action.duration_s
        happenings.append((start, 2 * index, lits, "start", duration))
        if durative:
            happenings.append((start + duration, 2 * index + 1, lits, "end", duration))
        ends.append(start + duration if durative else start)
        timing.append((start, duration))
    note = f"rescheduled ({mode})"
    return retimed_plan(plan, timing, source=f"{plan.source} {note}" if plan.source else note)


class _Happening:
    """A start or end of an action with what it reads and writes (atoms and fluents)."""

    def __init__(self, index: int, point: str, time_s: float, literals: ActionLiterals):
        self.index, self.point, self.time_s = index, point, time_s
        self.reads = literals.pos[point] | literals.neg[point] | literals.pos["all"] | literals.neg["all"]
        self.writes = literals.adds[point] | literals.dels[point]
        self.fluent_reads = literals.fluents_read(point) | literals.fluents_read("all")
        self.fluent_writes = literals.fluents_written(point)

    def interferes(self, other: "_Happening") -> bool:
        return bool(self.writes & (other.reads | other.writes) or other.writes & self.reads
                    or self.fluent_writes & (other.fluent_reads | other.fluent_writes)
                    or other.fluent_writes & self.fluent_reads)


def _happenings_in_order(plan: Plan, domain: Domain, problem: Problem):
    """The plan's happenings, their order in time and each action's duration as the domain gives it
    when the happenings occur in that order."""
    literals = [action_literals(domain, a.name, a.args) for a in plan.actions]
    durative = [bool(domain.action(a.name) and domain.action(a.name).durative) for a in plan.actions]
    happenings: List[_Happening] = []
    for index, (action, lits) in enumerate(zip(plan.actions, literals)):
        happenings.append(_Happening(index, "start", action.start_s, lits))
        if durative[index]:
            happenings.append(_Happening(index, "end", action.end_s, lits))
    order = sorted(range(len(happenings)), key=lambda h: (happenings[h].time_s, h))
    durations = [a.duration_s for a in plan.actions]
    state = initial_state(problem, domain)
    for h in order:
        happening = happenings[h]
        lits = literals[happening.index]
        if happening.point == "start" and durative[happening.index]:
            durations[happening.index] = evaluate_duration(lits, state, durations[happening.index])
        apply_effects(state, lits, happening.point, durations[happening.index])
    return happenings, order, durations


def with_model_durations(plan: Plan, domain: Domain, problem: Problem) -> Plan:
    """``plan`` with its start times kept and every duration as the domain evaluates it (LPG-td
    prints durations with 4 decimals; a strict validator compares them exactly). Raises
    PlanActionError if an action does not fit the domain."""
    _, _, durations = _happenings_in_order(plan, domain, problem)
    return retimed_plan(plan, [(a.start_s, d) for a, d in zip(plan.actions, durations)])


def make_duration_evaluator(domain: Domain, problem: Problem) -> Callable[[Plan], Optional[Plan]]:
    """``exact(plan)``: :func:`with_model_durations`, or None when the plan does not fit the domain."""
    def exact(plan: Plan) -> Optional[Plan]:
        try:
            return with_model_durations(plan, domain, problem)
        except PlanActionError:
            return None
    return exact


def _keep_order_timing(plan: Plan, domain: Domain, problem: Problem, separation_s: float) -> List[Tuple[float, float]]:
    happenings, order, durations = _happenings_in_order(plan, domain, problem)
    predecessors: List[List[int]] = [[] for _ in happenings]
    for position, q in enumerate(order):
        for p in order[:position]:
            if happenings[p].index != happenings[q].index and happenings[p].interferes(happenings[q]):
                predecessors[q].append(p)
    start_of = {happenings[h].index: h for h in range(len(happenings)) if happenings[h].point == "start"}
    end_of = {happenings[h].index: h for h in range(len(happenings)) if happenings[h].point == "end"}
    times = [0.0] * len(happenings)
    for _ in range(2 * len(happenings) + 5):
        changed = False
        for q in order:
            bound = max((times[p] + separation_s for p in predecessors[q]), default=0.0)
            if bound > times[q] + 1e-12:
                times[q], changed = bound, True
        for index, end in end_of.items():
            start, duration = start_of[index], durations[index]
            if times[end] < times[start] + duration - 1e-12:
                times[end], changed = times[start] + duration, True
            elif times[start] < times[end] - duration - 1e-12:
                times[start], changed = times[end] - duration, True
        if not changed:
            return [(times[start_of[i]], durations[i]) for i in range(len(plan.actions))]
    raise PlanActionError("LPG's order of interfering happenings cannot be kept with the domain's durations")


def make_repairer(domain: Domain, problem: Problem, separation_s: float = DEFAULT_SEPARATION_S) -> PlanRepairer:
    """``repair(plan)`` -> distinct candidate plans, one per MODES entry that works; [] if none does."""
    def repair(plan: Plan) -> List[Plan]:
        candidates: List[Plan] = []
        for mode in MODES:
            try:
                candidate = reschedule(plan, domain, problem, mode, separation_s)
            except PlanActionError:
                continue
            if all(candidate.actions != c.actions for c in candidates):
                candidates.append(candidate)
        return candidates
    return repair
