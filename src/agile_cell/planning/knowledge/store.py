"""The knowledge store: ROSPlan's knowledge-base update/query semantics over a parsed PDDL domain.

Semantics (ROSPlan's KnowledgeBase.cpp, with its bugs fixed; the fixes are marked FIX):

* Names are case-insensitive: everything is stored lowercase and every lookup lowercases
  (FIX ROSPlan#199: INSTANCE queries were case-sensitive).
* ADD instance: ignored if it already exists or is a domain constant; its type must be declared
  (or ``object``) and its name a PDDL name; the same name with another type is rejected.
* ADD fact: an identical fact is a no-op; the same fact with the opposite ``is_negative`` flips the
  stored polarity (so explicitly-false facts exist, written as ``(not ...)`` in ``:init``).
* ADD function: assign sets or creates; increase/decrease add/subtract; scale-up multiplies and
  scale-down divides (FIX: ROSPlan adds/subtracts); a non-assign update of a missing fluent is
  rejected (ROSPlan ignores it silently).
* ``initial_time_s > now`` in an ADD: the fact/fluent is a pending timed initial literal, applied by
  ``advance()`` when due (negative facts as removals). In a REMOVE it removes the pending literal
  with that time.
* REMOVE instance: ``name == ""`` removes every instance of that exact type. The removal cascades to
  the facts, fluents, pending timed literals **and goals** that mention a removed instance
  (ROSPlan keeps such goals, which makes the next problem unparsable).
* REMOVE fact/function and REMOVE_GOAL use ROSPlan's comparator (``matching``): an empty name or
  argument is a wildcard, an empty argument tuple matches any arguments, keys do not exist here,
  and ``is_negative`` must match.
* Goals: see ``goals``. ADD_METRIC replaces the metric, REMOVE_METRIC clears it.
* Queries: INSTANCE by name (constants too, type if given, subtypes allowed); FACT via the comparator
  (a negative fact holds when no matching positive fact is stored: closed world); FUNCTION compares
  the value too (FIX: ROSPlan checks existence only); INEQUALITY is evaluated on the current fluents
  with the PDDL evaluator (FIX: ROSPlan's prefix evaluator only handles one operator).
* A bad update (see ``checks``, and ``limits`` for what the planner cannot take) raises
  KnowledgeError and changes nothing; ``update_array`` is atomic.
* Every call that changes something bumps ``revision`` once and calls the listeners
  ``listener(revision, client)`` (FIX: ROSPlan notifies only after update_array).

Costs: adding or removing n instances, facts or goals in one ``update_array`` is O(n log n)
overall, not O(n) per item (``scripts/bench_kb`` measures it): goals and timed literals are kept
in dicts, ground REMOVEs of facts and fluents are dict lookups, and the cascade of consecutive
instance removals runs once for the whole run of removals (before the next update of another
kind, so the semantics are those of one removal at a time).

The store is not thread-safe: the ROS node serialises calls with a lock.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Dict, List, Optional, Sequence, Set

from agile_cell.planning.errors import KnowledgeError, ValidationError
from agile_cell.planning.knowledge.checks import DomainChecks
from agile_cell.planning.knowledge.facts import (
    add_fact, add_function, remove_fact, remove_function, remove_timed)
from agile_cell.planning.knowledge.goals import add_goal, problem_updates, remove_goal
from agile_cell.planning.knowledge.items import (
    Fact, FunctionValue, Goal, Inequality, Instance, Knowledge, Metric, TimedKnowledge,
    Update, UpdateType)
from agile_cell.planning.knowledge.limits import check_instance_name
from agile_cell.planning.knowledge.matching import (
    REL_TOL, Key, close, goal_mentions, key_matches, low, low_args, normalize)
from agile_cell.planning.pddl.model import Comparison, Domain, Expr, FluentRef, Problem
from agile_cell.planning.pddl.operators import compare_close
from agile_cell.planning.pddl.state import evaluate

__all__ = ["KnowledgeStore", "Listener"]

_log = logging.getLogger(__name__)

Listener = Callable[[int, str], None]


@dataclass
class _State:
    """The mutable part of the store; copied before every update so a failure can roll back."""
    instances: Dict[str, str] = field(default_factory=dict)  # name -> type, insertion order
    facts: Dict[Key, bool] = field(default_factory=dict)  # (predicate, args) -> is_negative
    functions: Dict[Key, float] = field(default_factory=dict)
    timed: Dict[TimedKnowledge, None] = field(default_factory=dict)  # insertion-ordered set
    goals: Dict[Goal, None] = field(default_factory=dict)  # insertion-ordered set
    metric: Optional[Metric] = None

    def copy(self) -> "_State":
        return _State(dict(self.instances), dict(self.facts), dict(self.functions),
                      dict(self.timed), dict(self.goals), self.metric)

    def is_empty(self) -> bool:
        return not (self.instances or self.facts or self.functions or self.timed or self.goals
                    or self.metric)


def _is_instance_removal(update: Update) -> bool:
    return update.update_type == UpdateType.REMOVE_KNOWLEDGE and isinstance(update.item, Instance)


class KnowledgeStore:
    """Instances, facts, fluents, timed literals, goals and metric of one PDDL domain."""

    def __init__(self, domain: Domain, clock: Callable[[], float] = time.time) -> None:
        """Args:
            domain: the parsed domain; its names must be lowercase (the parser lowercases).
            clock: the time source in seconds (ROS time in the node, a fake in tests); used to
                decide whether an update is a timed initial literal and by ``advance()``.
        """
        self._domain = domain
        self._clock = clock
        self._types: Set[str] = {low(t) for t in domain.types} | {"object"}
        self._constants: Dict[str, str] = {low(n): low(t) for n, t in domain.constants}
        self._state = _State()
        self._revision = 0
        self._listeners: List[Listener] = []
        self._sensed: Set[str] = set()
        self._doomed: Set[str] = set()  # removed instances whose cascade is pending
        self._checks = DomainChecks(domain, self._object_type)

    # ---- properties and listeners ----------------------------------------------------------

    @property
    def domain(self) -> Domain:
        return self._domain

    @property
    def revision(self) -> int:
        """Incremented once by every call that changed the state."""
        return self._revision

    @property
    def metric(self) -> Optional[Metric]:
        return self._state.metric

    def now(self) -> float:
        """The store's clock, in seconds."""
        return self._clock()

    def add_listener(self, listener: Listener) -> None:
        """Call ``listener(revision, client)`` after every change."""
        self._listeners.append(listener)

    def _changed(self, client: str) -> None:
        self._revision += 1
        for listener in list(self._listeners):
            listener(self._revision, client)

    # ---- updates ---------------------------------------------------------------------------

    def update(self, update: Update, client: str = "") -> bool:
        """Apply one update; True if the state changed. Raises KnowledgeError (nothing changed)."""
        return self.update_array([update], client)

    def update_array(self, updates: Sequence[Update], client: str = "") -> bool:
        """Apply updates in order, all or nothing; True if the state changed.

        Raises:
            KnowledgeError: naming the first bad update; the state is left as it was.
        """
        now = self._clock()
        saved = self._state.copy()
        changed = False
        try:
            for index, update in enumerate(updates):
                try:
                    if not _is_instance_removal(update):
                        self._cascade()
                    changed = self._apply(update, now) or changed
                except KnowledgeError as error:
                    if len(updates) > 1:
                        raise KnowledgeError(f"update {index + 1} of {len(updates)}: {error}") from None
                    raise
            self._cascade()
        except Exception:
            self._doomed = set()
            self._state = saved
            raise
        if changed:
            self._changed(client)
        return changed

    def clear(self, client: str = "") -> None:
        """Remove instances, facts, fluents, timed literals, goals and metric (not constants)."""
        if not self._state.is_empty():
            self._state = _State()
            self._changed(client)

    def load_problem(self, problem: Problem, client: str = "") -> None:
        """Add a problem's objects, init facts, fluents, timed literals (at now + t), goal and
        metric, atomically. The goal is split by ``flatten_goal``.

        Raises:
            KnowledgeError: if anything in the problem is inconsistent with the domain.
        """
        if problem.domain_name and low(problem.domain_name) != low(self._domain.name):
            _log.warning("problem %s is for domain %s, not %s", problem.name, problem.domain_name,
                         self._domain.name)
        self.update_array(problem_updates(problem, self._clock()), client)

    def advance(self, now_s: Optional[float] = None) -> int:
        """Apply the timed literals due at ``now_s`` (default: the clock), oldest first.

        Returns the number applied. A due literal that has become invalid (e.g. its instance was
        removed) is dropped with a warning.
        """
        now = self._clock() if now_s is None else now_s
        due = sorted((t for t in self._state.timed if t.time_s <= now), key=lambda t: t.time_s)
        if not due:
            return 0
        self._state.timed = {t: None for t in self._state.timed if t.time_s > now}
        for timed in due:
            saved = self._state.copy()
            try:
                item = timed.item
                if isinstance(item, Fact) and item.is_negative:
                    remove_fact(self._state.facts, replace(item, is_negative=False), self._checks,
                                self._domain)
                elif isinstance(item, Fact):
                    add_fact(self._state.facts, item, self._checks)
                else:
                    add_function(self._state.functions, replace(item, assign_op="assign"), self._checks)
            except KnowledgeError as error:
                self._state = saved
                _log.warning("dropped timed literal %s at %.3f: %s", timed.item, timed.time_s, error)
        self._changed("timed_initial_literal")
        return len(due)

    def _apply(self, update: Update, now: float) -> bool:
        try:
            kind = UpdateType(update.update_type)
        except ValueError:
            raise KnowledgeError(f"unknown update_type {update.update_type}") from None
        if kind == UpdateType.REMOVE_METRIC:
            changed = self._state.metric is not None
            self._state.metric = None
            return changed
        if update.item is None:
            raise KnowledgeError(f"{kind.name} needs a knowledge item")
        item = normalize(update.item)
        if kind == UpdateType.ADD_KNOWLEDGE:
            return self._add_knowledge(item, update.initial_time_s, now)
        if kind == UpdateType.REMOVE_KNOWLEDGE:
            return self._remove_knowledge(item, update.initial_time_s, now)
        if kind == UpdateType.ADD_GOAL:
            return add_goal(self._state.goals, item, self._checks, self._objects)
        if kind == UpdateType.REMOVE_GOAL:
            return remove_goal(self._state.goals, item, self._checks, self._domain)
        if not isinstance(item, Metric):
            raise KnowledgeError(f"ADD_METRIC needs a metric, not {type(item).__name__}")
        if item.optimization not in ("minimize", "maximize"):
            raise KnowledgeError(f"metric optimization must be minimize or maximize, not "
                                 f"'{item.optimization}'")
        self._checks.expr(item.expr, "the metric", allow_total_time=True)
        changed = self._state.metric != item
        self._state.metric = item
        return changed

    def _add_knowledge(self, item: Knowledge, initial_time_s: float, now: float) -> bool:
        if isinstance(item, Instance):
            return self._add_instance(item)
        if not isinstance(item, (Fact, FunctionValue)):
            raise KnowledgeError(f"ADD_KNOWLEDGE takes an instance, fact or function, not "
                                 f"{type(item).__name__} [hint: use ADD_GOAL or ADD_METRIC]")
        if initial_time_s > now:
            self._checks.timed(item)
            timed = TimedKnowledge(float(initial_time_s), item)
            if timed in self._state.timed:
                return False
            self._state.timed[timed] = None
            return True
        if isinstance(item, Fact):
            return add_fact(self._state.facts, item, self._checks)
        return add_function(self._state.functions, item, self._checks)

    def _remove_knowledge(self, item: Knowledge, initial_time_s: float, now: float) -> bool:
        if isinstance(item, Instance):
            return self._remove_instance(item)
        if not isinstance(item, (Fact, FunctionValue)):
            raise KnowledgeError(f"REMOVE_KNOWLEDGE takes an instance, fact or function, not "
                                 f"{type(item).__name__} [hint: use REMOVE_GOAL or REMOVE_METRIC]")
        if initial_time_s > now:
            return remove_timed(self._state.timed, item, initial_time_s)
        if isinstance(item, Fact):
            return remove_fact(self._state.facts, item, self._checks, self._domain)
        return remove_function(self._state.functions, item, self._checks, self._domain)

    def _object_type(self, name: str) -> Optional[str]:
        return self._state.instances.get(name) or self._constants.get(name)

    # ---- instances -------------------------------------------------------------------------

    def _add_instance(self, instance: Instance) -> bool:
        type_name = instance.type or "object"
        check_instance_name(instance.name)
        if type_name not in self._types:
            raise KnowledgeError(f"unknown type '{type_name}' for instance '{instance.name}' "
                                 f"[hint: the domain declares {sorted(self._types)}]")
        if instance.name in self._constants:
            _log.debug("instance %s is a domain constant; ignored", instance.name)
            return False
        existing = self._state.instances.get(instance.name)
        if existing == type_name:
            return False
        if existing is not None:
            raise KnowledgeError(f"instance '{instance.name}' already exists with type {existing}")
        if instance.name in self._doomed:
            self._cascade()
        self._state.instances[instance.name] = type_name
        return True

    def _remove_instance(self, instance: Instance) -> bool:
        if instance.name:
            if instance.name in self._constants:
                raise KnowledgeError(f"'{instance.name}' is a domain constant; it cannot be removed")
            existing = self._state.instances.get(instance.name)
            if existing is None:
                return False
            if instance.type and not self._domain.is_subtype(existing, instance.type):
                raise KnowledgeError(f"instance '{instance.name}' is a {existing}, not a "
                                     f"{instance.type}")
            names = {instance.name}
        else:
            if not instance.type:
                raise KnowledgeError("REMOVE instance needs instance_type or instance_name")
            if instance.type not in self._types:
                raise KnowledgeError(f"unknown type '{instance.type}'")
            names = {n for n, t in self._state.instances.items() if t == instance.type}
            if not names:
                return False
        for name in names:
            del self._state.instances[name]
        self._doomed |= names
        return True

    def _cascade(self) -> None:
        """Remove the facts, fluents, timed literals and goals that mention a removed instance
        (one pass for a whole run of removals)."""
        if not self._doomed:
            return
        names, self._doomed = self._doomed, set()
        state = self._state
        state.facts = {k: v for k, v in state.facts.items() if names.isdisjoint(k[1])}
        state.functions = {k: v for k, v in state.functions.items() if names.isdisjoint(k[1])}
        state.timed = {t: None for t in state.timed if names.isdisjoint(t.item.args)}
        state.goals = {g: None for g in state.goals if not goal_mentions(g, names)}

    # ---- goals -----------------------------------------------------------------------------

    def _objects(self) -> Dict[str, str]:
        objects = dict(self._constants)
        objects.update(self._state.instances)
        return objects

    # ---- sensed predicates -----------------------------------------------------------------

    def set_sensed(self, predicate: str, sensed: bool) -> None:
        """Mark a predicate as sensed (action interfaces then skip its effects)."""
        name = low(predicate)
        if self._domain.predicate(name) is None:
            raise KnowledgeError(f"unknown predicate '{predicate}'")
        if sensed:
            self._sensed.add(name)
        else:
            self._sensed.discard(name)

    def is_sensed(self, predicate: str) -> bool:
        return low(predicate) in self._sensed

    # ---- reading ---------------------------------------------------------------------------

    def instances(self, type_name: str = "", include_constants: bool = False,
                  include_subtypes: bool = False) -> List[str]:
        """Instance names of ``type_name`` ("" = all), as ROSPlan's state/instances."""
        wanted = low(type_name)

        def match(t: str) -> bool:
            if not wanted:
                return True
            return self._domain.is_subtype(t, wanted) if include_subtypes else t == wanted
        names = [n for n, t in self._state.instances.items() if match(t)]
        if include_constants:
            names += [n for n, t in self._constants.items() if match(t)]
        return names

    def instance_type(self, name: str) -> Optional[str]:
        """The type of an instance or constant, None if unknown."""
        return self._object_type(low(name))

    def facts(self, predicate: str = "") -> List[Fact]:
        """Stored facts (explicitly-false ones included) of ``predicate`` ("" = all)."""
        name = low(predicate)
        return [Fact(p, a, neg) for (p, a), neg in self._state.facts.items() if name in ("", p)]

    def functions(self, name: str = "") -> List[FunctionValue]:
        """Stored fluent values of function ``name`` ("" = all)."""
        wanted = low(name)
        return [FunctionValue(f, a, v) for (f, a), v in self._state.functions.items()
                if wanted in ("", f)]

    def function_value(self, name: str, args: Sequence[str] = ()) -> Optional[float]:
        """The value of one ground fluent, None if it has none."""
        return self._state.functions.get((low(name), low_args(args)))

    def timed_knowledge(self, name: str = "") -> List[TimedKnowledge]:
        """Pending timed literals/fluents whose predicate/function is ``name`` ("" = all)."""
        wanted = low(name)

        def item_name(t: TimedKnowledge) -> str:
            return t.item.predicate if isinstance(t.item, Fact) else t.item.function
        return [t for t in self._state.timed if wanted in ("", item_name(t))]

    def goals(self) -> List[Goal]:
        return list(self._state.goals)

    # ---- queries ---------------------------------------------------------------------------

    def query(self, items: Sequence[Knowledge]) -> List[bool]:
        """``holds`` of each item."""
        return [self.holds(item) for item in items]

    def holds(self, item: Knowledge) -> bool:
        """True if the item is true in the current state (see the module docstring).

        Raises:
            KnowledgeError: for an item that names an unknown predicate/function/instance, or a
                kind that cannot be queried (metric, formula goal).
        """
        item = normalize(item)
        if isinstance(item, Instance):
            found = [t for n, t in list(self._state.instances.items()) + list(self._constants.items())
                     if item.name in ("", n)]
            return any(not item.type or self._domain.is_subtype(t, item.type) for t in found)
        if isinstance(item, Fact):
            self._checks.fact(item, wildcards=True)
            present = any(not negative and key_matches(item.predicate, item.args, key)
                          for key, negative in self._state.facts.items())
            return present != item.is_negative
        if isinstance(item, FunctionValue):
            self._checks.function(item, wildcards=True)
            return any(key_matches(item.function, item.args, key) and close(value, item.value)
                       for key, value in self._state.functions.items())
        if isinstance(item, Inequality):
            self._checks.comparison(item.comparison)
            return self.comparison_holds(item.comparison)
        raise KnowledgeError(f"cannot query a {type(item).__name__}")

    def evaluate(self, expr: Expr) -> Optional[float]:
        """The value of a ground expression in the current state; None if a fluent has no value,
        on division by zero, or for ``total-time``/``?duration``/``#t``."""
        try:
            return evaluate(expr, {}, _StoredFluents(self._state.functions))
        except ValidationError:
            return None

    def comparison_holds(self, comparison: Comparison) -> bool:
        """True if both sides have values and the comparison is satisfied (``=`` with tolerance)."""
        lhs, rhs = self.evaluate(comparison.lhs), self.evaluate(comparison.rhs)
        if lhs is None or rhs is None:
            return False
        return compare_close(comparison.op, lhs, rhs, REL_TOL, REL_TOL)


class _StoredFluents:
    """The store's fluents as ``evaluate`` reads them (names lowercased, as stored)."""

    def __init__(self, functions: Dict[Key, float]) -> None:
        self._functions = functions

    def value(self, fluent: FluentRef) -> Optional[float]:
        return self._functions.get((low(fluent.name), low_args(fluent.args)))
