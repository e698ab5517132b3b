"""Why a problem has no plan: delete-relaxed reachability of its goals.

When LPG-td answers "Goals of the planning problem can not be reached", the user needs to know
which goal and which missing fact. ``diagnose_unreachable`` grounds every action (type-consistent
arguments, actions whose static preconditions are false in the initial state pruned), computes the
atoms reachable when deletes, negative and numeric conditions are ignored (an over-approximation:
a goal unreachable here is unreachable in the problem), and for each unreachable goal atom walks
back through its achievers to the facts that are never true and that nothing can make true (or
only actions that need them already, such as ``(belt_idle)`` for a belt move).

Pure: PDDL model in, text out; no ROS.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, FrozenSet, List, Optional, Set, Tuple

from agile_cell.planning.action_literals import PlanActionError, action_literals
from agile_cell.planning.pddl.grounding import iter_groundings
from agile_cell.planning.pddl.model import Atom, Domain, Not, Problem
from agile_cell.planning.pddl.state import objects_by_type

#: Groundings examined at most (the diagnosis answers "too large" beyond it).
MAX_GROUNDINGS = 200_000
#: Unreachable goals and missing facts listed at most in the message.
MAX_LISTED = 3


@dataclass(frozen=True)
class _Relaxed:
    name: str
    pre: FrozenSet[Atom]
    adds: FrozenSet[Atom]


@dataclass(frozen=True)
class Diagnosis:
    """``unreachable``: goal atom -> the missing facts behind it; ``message`` for people."""
    unreachable: Dict[Atom, Tuple[Atom, ...]]
    complete: bool
    message: str


def _atom_text(atom: Atom) -> str:
    return "(" + " ".join((atom.predicate,) + tuple(atom.args)) + ")"


def _effect_predicate(effect) -> Optional[str]:
    if isinstance(effect, Atom):
        return effect.predicate
    if isinstance(effect, Not) and isinstance(effect.operand, Atom):
        return effect.operand.predicate
    return None  # a numeric effect


def _relaxed_actions(domain: Domain, problem: Problem, init: Set[Atom]) -> Optional[List[_Relaxed]]:
    changed = {_effect_predicate(e.effect) for action in domain.actions for e in action.effects}
    objects = list(domain.constants) + list(problem.objects)
    by_type = objects_by_type(domain, objects)
    actions: List[_Relaxed] = []
    examined = 0
    for schema in domain.actions:
        for args in iter_groundings(schema, by_type):
            examined += 1
            if examined > MAX_GROUNDINGS:
                return None
            try:
                lits = action_literals(domain, schema.name, args)
            except PlanActionError:
                continue
            pre = lits.pos["start"] | lits.pos["all"] | (lits.pos["end"] - lits.adds["start"])
            if any(atom.predicate not in changed and atom not in init for atom in pre):
                continue  # a static precondition is false: the action can never run
            actions.append(_Relaxed(f"({schema.name} {' '.join(args)})", frozenset(pre),
                                    lits.adds["start"] | lits.adds["end"]))
    return actions


def _reachable(init: Set[Atom], actions: List[_Relaxed]) -> Set[Atom]:
    reached = set(init)
    waiting: Dict[Atom, List[int]] = {}
    missing_count = []
    ready: List[int] = []
    for index, action in enumerate(actions):
        missing = [atom for atom in action.pre if atom not in reached]
        missing_count.append(len(missing))
        for atom in missing:
            waiting.setdefault(atom, []).append(index)
        if not missing:
            ready.append(index)
    while ready:
        for atom in actions[ready.pop()].adds:
            if atom in reached:
                continue
            reached.add(atom)
            for index in waiting.pop(atom, ()):
                missing_count[index] -= 1
                if missing_count[index] == 0:
                    ready.append(index)
    return reached


def _root_causes(goal: Atom, reached: Set[Atom], achievers: Dict[Atom, List[_Relaxed]]) -> Tuple[Atom, ...]:
    """The unreachable facts behind ``goal``: back-chaining through the achiever with fewest gaps."""
    causes: List[Atom] = []
    seen: Set[Atom] = set()
    frontier = [goal]
    while frontier and len(causes) < MAX_LISTED:
        atom = frontier.pop(0)
        if atom in seen:
            continue
        seen.add(atom)
        options = [[p for p in a.pre if p not in reached] for a in achievers.get(atom, ())]
        options = [[p for p in gaps if p not in seen] for gaps in options]
        if not options or not min(options, key=len):
            causes.append(atom)  # nothing achieves it, or only actions that need it already
            continue
        frontier.extend(min(options, key=len))
    return tuple(causes)


def diagnose_unreachable(domain: Domain, problem: Problem) -> Diagnosis:
    """Which goals cannot be reached and which missing facts are behind each."""
    init = set(problem.init_facts) | {t.literal for t in problem.timed_literals if isinstance(t.literal, Atom)}
    actions = _relaxed_actions(domain, problem, init)
    if actions is None:
        return Diagnosis({}, False, f"too large to diagnose (over {MAX_GROUNDINGS} groundings)")
    reached = _reachable(init, actions)
    achievers: Dict[Atom, List[_Relaxed]] = {}
    for action in actions:
        for atom in action.adds:
            achievers.setdefault(atom, []).append(action)
    unreachable = {goal: _root_causes(goal, reached, achievers)
                   for goal in problem.goal_atoms() if goal not in reached}
    if not unreachable:
        return Diagnosis({}, True, "every goal is reachable when deletes are ignored (the cause is "
                                   "an ordering, negative or numeric condition)")
    parts = [f"goal {_atom_text(goal)} needs {', '.join(_atom_text(c) for c in causes)}, "
             f"which nothing makes true" if causes and causes != (goal,) else
             f"goal {_atom_text(goal)}: no action makes it true"
             for goal, causes in list(unreachable.items())[:MAX_LISTED]]
    more = f" (and {len(unreachable) - MAX_LISTED} more goals)" if len(unreachable) > MAX_LISTED else ""
    return Diagnosis(unreachable, True, f"{len(unreachable)} unreachable goal(s): " + "; ".join(parts) + more)
