"""Knowledge-base state -> PDDL problem (ROSPlan's PDDLProblemGenerator format), plus PDDL renderers.

The writer works on a ``ProblemSnapshot`` (plain data), so the problem interface node can fill one
from the KB's services and tests can fill one from a ``KnowledgeStore`` (``snapshot_from_store``).
Output format (as ROSPlan's)::

    (define (problem task)
    (:domain <name>)
    (:objects
        a b - type          ; one line per exact type, constants are not repeated
    )
    (:init
        (p a) (not (q b))   ; facts, explicitly-false ones as (not ...)
        (at 4.5 (p b))      ; pending timed literals, time relative to the snapshot's now
        (= (f a) 3)         ; fluents
    )
    (:goal (and
        (p b) (not (q a)) (>= (f a) 2) (or ...)
    ))
    (:metric minimize (total-time))
    )

LPG-td 1.4 notes (probed): it accepts ``(not ...)`` in :init, ``(:goal (and))`` and ``(at t ...)``
literals; it rejects an empty ``(:init)``, numbers in exponent notation and timed fluents
``(at t (= (f) v))`` (syntax error), so timed fluents are left out unless asked for.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Protocol, Tuple

from agile_cell.planning.knowledge.items import (
    Fact, FormulaGoal, FunctionValue, Goal, Inequality, Instance, Metric, TimedKnowledge)
from agile_cell.planning.pddl import writer as pddl_writer
from agile_cell.planning.pddl.model import (
    And, Assign, Atom, Domain, FluentRef, Formula, Not, Num, Problem, TimedLiteral)

#: timed literals that are already due (but not yet applied) are written at this relative time
MIN_TIL_TIME_S = 0.001


@dataclass
class ProblemSnapshot:
    """Everything the writer needs, in plain data. ``types`` empty means an untyped domain."""
    domain_name: str
    types: List[str] = field(default_factory=list)
    objects: List[Instance] = field(default_factory=list)
    facts: List[Fact] = field(default_factory=list)
    functions: List[FunctionValue] = field(default_factory=list)
    timed: List[TimedKnowledge] = field(default_factory=list)
    goals: List[Goal] = field(default_factory=list)
    metric: Optional[Metric] = None
    now_s: float = 0.0
    problem_name: str = "task"


class StoreView(Protocol):
    """What ``snapshot_from_store`` reads of a knowledge store (``KnowledgeStore`` has it); the
    writer works on plain data and so does not import the store."""

    @property
    def domain(self) -> Domain: ...

    @property
    def metric(self) -> Optional[Metric]: ...

    def now(self) -> float: ...

    def instances(self) -> List[str]: ...

    def instance_type(self, name: str) -> Optional[str]: ...

    def facts(self) -> List[Fact]: ...

    def functions(self) -> List[FunctionValue]: ...

    def timed_knowledge(self) -> List[TimedKnowledge]: ...

    def goals(self) -> List[Goal]: ...


def snapshot_from_store(store: StoreView, now_s: Optional[float] = None) -> ProblemSnapshot:
    """Copy a store's state into a snapshot (``now_s`` defaults to the store's clock)."""
    domain = store.domain
    return ProblemSnapshot(
        domain_name=domain.name,
        types=[t for t in domain.types if t != "object"],
        objects=[Instance(store.instance_type(n) or "object", n) for n in store.instances()],
        facts=store.facts(),
        functions=store.functions(),
        timed=store.timed_knowledge(),
        goals=store.goals(),
        metric=store.metric,
        now_s=store.now() if now_s is None else now_s,
    )


# ---- renderers -----------------------------------------------------------------------------


# One PDDL spelling for the whole package: the problem text uses the PDDL writer's formatters.
format_number = pddl_writer.format_number
expr_to_pddl = pddl_writer.format_expr
formula_to_pddl = pddl_writer.format_formula


def fact_to_pddl(fact: Fact) -> str:
    """``(p a b)`` or ``(not (p a b))``."""
    text = pddl_writer.format_atom(Atom(fact.predicate, tuple(fact.args)))
    return f"(not {text})" if fact.is_negative else text


def function_to_pddl(value: FunctionValue) -> str:
    """``(= (f a) 3)``."""
    return f"(= {expr_to_pddl(FluentRef(value.function, tuple(value.args)))} {format_number(value.value)})"


def goal_to_pddl(goal: Goal) -> str:
    """One goal conjunct."""
    if isinstance(goal, Fact):
        return fact_to_pddl(goal)
    if isinstance(goal, Inequality):
        return formula_to_pddl(goal.comparison)
    if isinstance(goal, FormulaGoal):
        return goal.text
    raise TypeError(f"not a goal: {goal!r}")


# ---- problem text --------------------------------------------------------------------------


def _objects_by_type(snapshot: ProblemSnapshot) -> List[Tuple[str, List[str]]]:
    groups: Dict[str, List[str]] = {}
    for instance in snapshot.objects:
        groups.setdefault(instance.type, []).append(instance.name)
    order = list(snapshot.types) + [t for t in groups if t not in snapshot.types]
    return [(t, groups[t]) for t in order if t in groups]


def write_problem_text(snapshot: ProblemSnapshot, include_timed_fluents: bool = False,
                       include_negative_facts: bool = True,
                       min_til_time_s: float = MIN_TIL_TIME_S) -> str:
    """The problem text of a snapshot (see the module docstring for the format).

    Args:
        snapshot: the state to write.
        include_timed_fluents: write pending timed fluents as ``(at t (= (f) v))`` (LPG rejects them).
        include_negative_facts: write explicitly-false facts as ``(not (p ...))`` in ``:init``, as
            ROSPlan does (LPG accepts it; under the closed world they are redundant, and our own
            PDDL parser rejects them, so pass False for text that must be re-parsed).
        min_til_time_s: the relative time written for a due but not yet applied timed literal.
    """
    lines = [f"(define (problem {snapshot.problem_name})", f"(:domain {snapshot.domain_name})"]
    groups = _objects_by_type(snapshot)
    if groups:
        lines.append("(:objects")
        for type_name, names in groups:
            suffix = f" - {type_name}" if snapshot.types else ""
            lines.append("    " + " ".join(names) + suffix)
        lines.append(")")
    lines.append("(:init")
    lines.extend("    " + fact_to_pddl(f) for f in snapshot.facts
                 if include_negative_facts or not f.is_negative)
    for timed in sorted(snapshot.timed, key=lambda t: t.time_s):
        at = format_number(max(timed.time_s - snapshot.now_s, min_til_time_s))
        if isinstance(timed.item, Fact):
            lines.append(f"    (at {at} {fact_to_pddl(timed.item)})")
        elif include_timed_fluents:
            lines.append(f"    (at {at} {function_to_pddl(timed.item)})")
    lines.extend("    " + function_to_pddl(v) for v in snapshot.functions)
    lines.append(")")
    lines.append("(:goal (and")
    lines.extend("    " + goal_to_pddl(g) for g in snapshot.goals)
    lines.append("))")
    if snapshot.metric is not None:
        lines.append(f"(:metric {snapshot.metric.optimization} {expr_to_pddl(snapshot.metric.expr)})")
    lines.append(")")
    return "\n".join(lines) + "\n"


def to_problem(snapshot: ProblemSnapshot) -> Problem:
    """The snapshot as a pddl ``Problem``.

    Closed world: explicitly-false facts are left out. FormulaGoal texts are left out too (the
    model holds parsed formulas only; use ``write_problem_text`` to keep them). TIL times are
    relative to ``snapshot.now_s``.
    """
    timed: List[TimedLiteral] = []
    for item in snapshot.timed:
        at = max(item.time_s - snapshot.now_s, MIN_TIL_TIME_S)
        if isinstance(item.item, Fact):
            atom = Atom(item.item.predicate, tuple(item.item.args))
            timed.append(TimedLiteral(at, Not(atom) if item.item.is_negative else atom))
        else:
            fluent = FluentRef(item.item.function, tuple(item.item.args))
            timed.append(TimedLiteral(at, Assign("assign", fluent, Num(item.item.value))))
    conjuncts: List[Formula] = []
    for goal in snapshot.goals:
        if isinstance(goal, Fact):
            atom = Atom(goal.predicate, tuple(goal.args))
            conjuncts.append(Not(atom) if goal.is_negative else atom)
        elif isinstance(goal, Inequality):
            conjuncts.append(goal.comparison)
    return Problem(
        name=snapshot.problem_name,
        domain_name=snapshot.domain_name,
        objects=[(o.name, o.type) for o in snapshot.objects],
        init_facts=[Atom(f.predicate, tuple(f.args)) for f in snapshot.facts if not f.is_negative],
        init_fluents={FluentRef(v.function, tuple(v.args)): v.value for v in snapshot.functions},
        timed_literals=timed,
        goal=And(tuple(conjuncts)),
        metric=snapshot.metric,
    )
