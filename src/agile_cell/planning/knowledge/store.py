# Over 600 lines: one class, ROSPlan's update semantics and the n log n indexes they keep consistent.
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
* REMOVE fact/function and REMOVE_GOAL use ROSPlan's comparator: an empty name or argument is a
  wildcard, an empty argument tuple matches any arguments, keys do not exist here, and
  ``is_negative`` must match.
* Goals: facts (also negative), numeric comparisons (Inequality) and other formula forms kept as
  PDDL text (FormulaGoal). A goal contradicting an existing one (``p`` and ``not p``) is rejected.
* ADD_METRIC replaces the metric, REMOVE_METRIC clears it.
* Queries: INSTANCE by name (constants too, type if given, subtypes allowed); FACT via the comparator
  (a negative fact holds when no matching positive fact is stored: closed world); FUNCTION compares
  the value too (FIX: ROSPlan checks existence only); INEQUALITY is evaluated on the current fluents
  with a correct evaluator (FIX: ROSPlan's prefix evaluator only handles one operator).
* A bad update (unknown predicate/function/type/instance, wrong arity, argument of the wrong type,
  non-finite value...) raises KnowledgeError and changes nothing; ``update_array`` is atomic.
* Every call that changes something bumps ``revision`` once and calls the listeners
  ``listener(revision, client)`` (FIX: ROSPlan notifies only after update_array).

Refusals added for issue 12 (what LPG-td 1.4 cannot take; each is a KnowledgeError naming the
item, so ``success: false`` in the node, and the state is unchanged):

* An instance named by a PDDL keyword (``and``, ``not``, ``either``, ``at``, ``over``, ``forall``...,
  see ``PDDL_KEYWORDS``) or longer than ``MAX_NAME_LENGTH`` (100) characters: LPG-td's parser
  reads such a name as syntax, or aborts on it, and every later plan fails.
* A number (fluent value, update operand, number in a goal or metric) whose magnitude exceeds
  ``MAX_MAGNITUDE`` (1e15), and a fluent an update would take beyond it. Why 1e15: the problem writer
  writes numbers in plain decimals (LPG-td rejects exponents) and exactly as integers only below
  1e15, and LPG-td holds numbers as C ``float`` (FLT_MAX 3.4e38, 1e300 becomes inf and LPG-td exits
  1) and multiplies them (durations x rates): 1e15 keeps products of two values finite as well.
* A goal or metric that divides by a constant zero (``(> (/ 1 0) 0)``): LPG-td aborts (SIGABRT).
* A formula goal (FormulaGoal) that is not a PDDL condition over the domain's predicates and
  functions and the known instances/constants (``(flying pigs)``), or nested deeper than
  ``MAX_FORMULA_DEPTH`` (64): it is parsed with the domain like a problem's goal.

Costs (issue 12; measured by ``agile_cell.planning.knowledge.bench``): adding or removing n
instances, facts or goals in one ``update_array`` is O(n log n) overall, not O(n) per item: goals
and timed literals are kept in dicts, ground REMOVEs of facts and fluents are dict lookups, and the
cascade of consecutive instance removals runs once for the whole run of removals (before the next
update of another kind, so the semantics are those of one removal at a time).

The store is not thread-safe: the ROS node serialises calls with a lock.
"""
from __future__ import annotations

import logging
import math
import re
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Set, Tuple

from agile_cell.planning.errors import KnowledgeError
from agile_cell.planning.knowledge.items import (
    ASSIGN_OPS, Fact, FormulaGoal, FunctionValue, Goal, Inequality, Instance, Knowledge, Metric,
    TimedKnowledge, Update, UpdateType)
from agile_cell.planning.errors import PddlError
from agile_cell.planning.knowledge.problem_writer import formula_to_pddl
from agile_cell.planning.pddl.model import (
    And, Assign, Atom, BinOp, Comparison, Domain, Expr, FluentRef, Formula, Imply, Neg, Not, Num, Or,
    Problem, Quantified, Special, TypedList)
from agile_cell.planning.pddl.parser import parse_formula_text

_log = logging.getLogger(__name__)

Listener = Callable[[int, str], None]
_Key = Tuple[str, Tuple[str, ...]]

_PDDL_NAME = re.compile(r"^[a-z][a-z0-9_\-]*$")
_COMPARISON_OPS = ("<", "<=", "=", ">=", ">")
_FLIPPED = {"<": ">=", "<=": ">", ">": "<=", ">=": "<"}
_REL_TOL = 1e-9

#: Words LPG-td's parser reads as syntax: refused as instance names.
PDDL_KEYWORDS = frozenset((
    "and", "or", "not", "imply", "either", "forall", "exists", "when", "at", "over", "start", "end",
    "all", "define", "domain", "problem", "object", "number", "assign", "increase", "decrease",
    "scale-up", "scale-down", "minimize", "maximize", "total-time", "preference", "always",
    "sometime", "within", "at-most-once", "sometime-after", "sometime-before", "always-within",
    "hold-during", "hold-after", "is-violated"))
#: Longest accepted instance name (characters); LPG-td aborts on very long names.
MAX_NAME_LENGTH = 100
#: Largest accepted magnitude of a number (see the module doc for why).
MAX_MAGNITUDE = 1e15
#: Deepest accepted parenthesis nesting of a formula goal.
MAX_FORMULA_DEPTH = 64


@dataclass
class _State:
    """The mutable part of the store; copied before every update so a failure can roll back."""
    instances: Dict[str, str] = field(default_factory=dict)  # name -> type, insertion order
    facts: Dict[_Key, bool] = field(default_factory=dict)  # (predicate, args) -> is_negative
    functions: Dict[_Key, float] = field(default_factory=dict)
    timed: Dict[TimedKnowledge, None] = field(default_factory=dict)  # insertion-ordered set
    goals: Dict[Goal, None] = field(default_factory=dict)  # insertion-ordered set
    metric: Optional[Metric] = None

    def copy(self) -> "_State":
        return _State(dict(self.instances), dict(self.facts), dict(self.functions),
                      dict(self.timed), dict(self.goals), self.metric)

    def is_empty(self) -> bool:
        return not (self.instances or self.facts or self.functions or self.timed or self.goals
                    or self.metric)


# ---- normalisation (lowercase everything) --------------------------------------------------


def _low(name: str) -> str:
    return name.strip().lower()


def _low_args(args: Iterable[str]) -> Tuple[str, ...]:
    return tuple(_low(a) for a in args)


def _low_expr(expr: Expr) -> Expr:
    if isinstance(expr, FluentRef):
        return FluentRef(_low(expr.name), _low_args(expr.args))
    if isinstance(expr, BinOp):
        return BinOp(expr.op, _low_expr(expr.lhs), _low_expr(expr.rhs))
    if isinstance(expr, Neg):
        return Neg(_low_expr(expr.operand))
    if isinstance(expr, Special):
        return Special(_low(expr.name))
    return expr


def _normalize_text(text: str) -> str:
    text = " ".join(text.lower().split())
    return re.sub(r"\s+\)", ")", re.sub(r"\(\s+", "(", text))


def normalize(item: Knowledge) -> Knowledge:
    """The item with every name lowercased (and formula text whitespace-normalised)."""
    if isinstance(item, Instance):
        return Instance(_low(item.type), _low(item.name))
    if isinstance(item, Fact):
        return Fact(_low(item.predicate), _low_args(item.args), bool(item.is_negative))
    if isinstance(item, FunctionValue):
        return FunctionValue(_low(item.function), _low_args(item.args), float(item.value),
                             _low(item.assign_op))
    if isinstance(item, Inequality):
        c = item.comparison
        return Inequality(Comparison(c.op, _low_expr(c.lhs), _low_expr(c.rhs)))
    if isinstance(item, Metric):
        return Metric(_low(item.optimization), _low_expr(item.expr))
    if isinstance(item, FormulaGoal):
        return FormulaGoal(_normalize_text(item.text))
    raise KnowledgeError(f"not a knowledge item: {item!r}")


def _args_match(pattern: Sequence[str], args: Sequence[str]) -> bool:
    if not pattern:
        return True
    return len(pattern) == len(args) and all(p in ("", a) for p, a in zip(pattern, args))


def _key_matches(name: str, pattern_args: Sequence[str], key: _Key) -> bool:
    return name in ("", key[0]) and _args_match(pattern_args, key[1])


def _expr_mentions(expr: Expr, names: Set[str]) -> bool:
    if isinstance(expr, FluentRef):
        return any(a in names for a in expr.args)
    if isinstance(expr, BinOp):
        return _expr_mentions(expr.lhs, names) or _expr_mentions(expr.rhs, names)
    if isinstance(expr, Neg):
        return _expr_mentions(expr.operand, names)
    return False


def _goal_mentions(goal: Goal, names: Set[str]) -> bool:
    if isinstance(goal, Fact):
        return any(a in names for a in goal.args)
    if isinstance(goal, Inequality):
        return _expr_mentions(goal.comparison.lhs, names) or _expr_mentions(goal.comparison.rhs, names)
    tokens = set(re.split(r"[\s()]+", goal.text))
    return bool(tokens & names)


def _is_instance_removal(update: Update) -> bool:
    return update.update_type == UpdateType.REMOVE_KNOWLEDGE and isinstance(update.item, Instance)


def _constant_value(expr: Expr) -> Optional[float]:
    """The value of an expression without fluents (None if it has one, or divides by zero)."""
    if isinstance(expr, Num):
        return expr.value
    if isinstance(expr, Neg):
        value = _constant_value(expr.operand)
        return None if value is None else -value
    if isinstance(expr, BinOp):
        lhs, rhs = _constant_value(expr.lhs), _constant_value(expr.rhs)
        if lhs is None or rhs is None or (expr.op == "/" and rhs == 0):
            return None
        return {"+": lhs + rhs, "-": lhs - rhs, "*": lhs * rhs, "/": lhs / rhs if rhs else 0.0}.get(expr.op)
    return None


def _check_numbers(expr: Expr, where: str) -> None:
    """Raise KnowledgeError for a number beyond MAX_MAGNITUDE or a division by a constant zero."""
    if isinstance(expr, Num):
        if not (math.isfinite(expr.value) and abs(expr.value) <= MAX_MAGNITUDE):
            raise KnowledgeError(f"{where}: {expr.value:g} is beyond the accepted magnitude "
                                 f"{MAX_MAGNITUDE:g}")
    elif isinstance(expr, Neg):
        _check_numbers(expr.operand, where)
    elif isinstance(expr, BinOp):
        _check_numbers(expr.lhs, where)
        _check_numbers(expr.rhs, where)
        if expr.op == "/" and _constant_value(expr.rhs) == 0:
            raise KnowledgeError(f"{where}: division by a constant zero")


def _close(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=_REL_TOL, abs_tol=_REL_TOL)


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
            and formula.operand.op in _FLIPPED:
        c = formula.operand
        return [Inequality(Comparison(_FLIPPED[c.op], c.lhs, c.rhs))]
    return [FormulaGoal(formula_to_pddl(formula))]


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
        self._types: Set[str] = {_low(t) for t in domain.types} | {"object"}
        self._constants: Dict[str, str] = {_low(n): _low(t) for n, t in domain.constants}
        self._state = _State()
        self._revision = 0
        self._listeners: List[Listener] = []
        self._sensed: Set[str] = set()
        self._doomed: Set[str] = set()  # removed instances whose cascade is pending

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
        if problem.domain_name and _low(problem.domain_name) != _low(self._domain.name):
            _log.warning("problem %s is for domain %s, not %s", problem.name, problem.domain_name,
                         self._domain.name)
        now = self._clock()
        add = UpdateType.ADD_KNOWLEDGE
        updates: List[Update] = [Update(add, Instance(t, n)) for n, t in problem.objects]
        updates += [Update(add, Fact(a.predicate, tuple(a.args))) for a in problem.init_facts]
        updates += [Update(add, FunctionValue(f.name, tuple(f.args), v))
                    for f, v in problem.init_fluents.items()]
        for til in problem.timed_literals:
            item = self._til_item(til.literal)
            updates.append(Update(add, item, initial_time_s=now + max(til.time, 0.0)))
        updates += [Update(UpdateType.ADD_GOAL, g) for g in flatten_goal(problem.goal)]
        if problem.metric is not None:
            updates.append(Update(UpdateType.ADD_METRIC, problem.metric))
        self.update_array(updates, client)

    @staticmethod
    def _til_item(literal: object) -> Knowledge:
        if isinstance(literal, Atom):
            return Fact(literal.predicate, tuple(literal.args))
        if isinstance(literal, Not) and isinstance(literal.operand, Atom):
            return Fact(literal.operand.predicate, tuple(literal.operand.args), True)
        if isinstance(literal, Assign) and literal.op == "assign" and isinstance(literal.expr, Num):
            return FunctionValue(literal.fluent.name, tuple(literal.fluent.args), literal.expr.value)
        raise KnowledgeError(f"unsupported timed initial literal {literal!r}")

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
                    self._remove_fact(replace(item, is_negative=False))
                elif isinstance(item, Fact):
                    self._add_fact(item)
                else:
                    self._add_function(replace(item, assign_op="assign"))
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
            return self._add_goal(item)
        if kind == UpdateType.REMOVE_GOAL:
            return self._remove_goal(item)
        if not isinstance(item, Metric):
            raise KnowledgeError(f"ADD_METRIC needs a metric, not {type(item).__name__}")
        if item.optimization not in ("minimize", "maximize"):
            raise KnowledgeError(f"metric optimization must be minimize or maximize, not "
                                 f"'{item.optimization}'")
        self._check_expr(item.expr, "the metric", allow_total_time=True)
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
            self._check_timed(item)
            timed = TimedKnowledge(float(initial_time_s), item)
            if timed in self._state.timed:
                return False
            self._state.timed[timed] = None
            return True
        if isinstance(item, Fact):
            return self._add_fact(item)
        return self._add_function(item)

    def _remove_knowledge(self, item: Knowledge, initial_time_s: float, now: float) -> bool:
        if isinstance(item, Instance):
            return self._remove_instance(item)
        if not isinstance(item, (Fact, FunctionValue)):
            raise KnowledgeError(f"REMOVE_KNOWLEDGE takes an instance, fact or function, not "
                                 f"{type(item).__name__} [hint: use REMOVE_GOAL or REMOVE_METRIC]")
        if initial_time_s > now:
            return self._remove_timed(item, initial_time_s)
        if isinstance(item, Fact):
            return self._remove_fact(item)
        return self._remove_function(item)

    # ---- validation ------------------------------------------------------------------------

    def _object_type(self, name: str) -> Optional[str]:
        return self._state.instances.get(name) or self._constants.get(name)

    def _check_args(self, what: str, args: Sequence[str], params: TypedList,
                    wildcards: bool) -> None:
        if wildcards and not args:
            return
        if len(args) != len(params):
            raise KnowledgeError(f"{what} takes {len(params)} arguments "
                                 f"({' '.join(f'{n} - {t}' for n, t in params)}), got {len(args)}")
        for arg, (param, param_type) in zip(args, params):
            if arg == "":
                if wildcards:
                    continue
                raise KnowledgeError(f"{what}: empty argument for {param}")
            arg_type = self._object_type(arg)
            if arg_type is None:
                raise KnowledgeError(f"{what}: unknown instance '{arg}' [hint: add the instance "
                                     f"first]")
            if not self._domain.is_subtype(arg_type, _low(param_type or "object")):
                raise KnowledgeError(f"{what}: '{arg}' is a {arg_type}, {param} must be a "
                                     f"{param_type}")

    def _check_fact(self, fact: Fact, wildcards: bool = False) -> None:
        what = str(fact)
        if fact.predicate == "":
            if not wildcards:
                raise KnowledgeError(f"{what}: empty predicate name")
            for arg in fact.args:
                if arg and self._object_type(arg) is None:
                    raise KnowledgeError(f"{what}: unknown instance '{arg}'")
            return
        predicate = self._domain.predicate(fact.predicate)
        if predicate is None:
            raise KnowledgeError(f"unknown predicate '{fact.predicate}' in {what}")
        self._check_args(what, fact.args, predicate.params, wildcards)

    def _check_function(self, value: FunctionValue, wildcards: bool = False) -> None:
        what = "(" + " ".join((value.function,) + value.args) + ")"
        if value.function == "":
            if not wildcards:
                raise KnowledgeError(f"{what}: empty function name")
            return
        function = self._domain.function(value.function)
        if function is None:
            raise KnowledgeError(f"unknown function '{value.function}' in {what}")
        self._check_args(what, value.args, function.params, wildcards)
        if not math.isfinite(value.value):
            raise KnowledgeError(f"{what}: value {value.value} is not finite")
        if abs(value.value) > MAX_MAGNITUDE:
            raise KnowledgeError(f"{what}: value {value.value:g} is beyond the accepted magnitude "
                                 f"{MAX_MAGNITUDE:g} [hint: the planner holds numbers as C floats]")

    def _check_expr(self, expr: Expr, where: str, allow_total_time: bool = False) -> None:
        if isinstance(expr, Num):
            if not math.isfinite(expr.value):
                raise KnowledgeError(f"{where}: {expr.value} is not finite")
            if abs(expr.value) > MAX_MAGNITUDE:
                raise KnowledgeError(f"{where}: {expr.value:g} is beyond the accepted magnitude "
                                     f"{MAX_MAGNITUDE:g}")
        elif isinstance(expr, FluentRef):
            if any(a.startswith("?") for a in expr.args):
                raise KnowledgeError(f"{where}: ({expr.name} {' '.join(expr.args)}) is not ground")
            self._check_function(FunctionValue(expr.name, expr.args), wildcards=False)
        elif isinstance(expr, BinOp):
            if expr.op not in ("+", "-", "*", "/"):
                raise KnowledgeError(f"{where}: unknown operator '{expr.op}'")
            if expr.op == "/" and _constant_value(expr.rhs) == 0:
                raise KnowledgeError(f"{where}: division by a constant zero")
            self._check_expr(expr.lhs, where, allow_total_time)
            self._check_expr(expr.rhs, where, allow_total_time)
        elif isinstance(expr, Neg):
            self._check_expr(expr.operand, where, allow_total_time)
        elif isinstance(expr, Special):
            if not (allow_total_time and expr.name == "total-time"):
                raise KnowledgeError(f"{where}: '{expr.name}' is not allowed here")
        else:
            raise KnowledgeError(f"{where}: not an expression: {expr!r}")

    def _check_comparison(self, comparison: Comparison) -> None:
        if comparison.op not in _COMPARISON_OPS:
            raise KnowledgeError(f"unknown comparison '{comparison.op}'")
        where = f"inequality ({comparison.op} ...)"
        self._check_expr(comparison.lhs, where)
        self._check_expr(comparison.rhs, where)

    def _check_timed(self, item: Knowledge) -> None:
        if isinstance(item, Fact):
            self._check_fact(item)
        elif isinstance(item, FunctionValue):
            self._check_function(item)
            if item.assign_op != "assign":
                raise KnowledgeError(f"a timed fluent must be an assign, not {item.assign_op}")

    # ---- instances -------------------------------------------------------------------------

    def _add_instance(self, instance: Instance) -> bool:
        type_name = instance.type or "object"
        if len(instance.name) > MAX_NAME_LENGTH:
            raise KnowledgeError(f"instance name '{instance.name[:40]}...' has {len(instance.name)} "
                                 f"characters; at most {MAX_NAME_LENGTH} are accepted")
        if not _PDDL_NAME.match(instance.name):
            raise KnowledgeError(f"'{instance.name}' is not a PDDL name (a letter, then letters, "
                                 f"digits, '_' or '-')")
        if instance.name in PDDL_KEYWORDS:
            raise KnowledgeError(f"instance name '{instance.name}' is a PDDL keyword; the planner "
                                 f"would read it as syntax")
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
        state.goals = {g: None for g in state.goals if not _goal_mentions(g, names)}

    # ---- facts and functions ---------------------------------------------------------------

    def _add_fact(self, fact: Fact) -> bool:
        self._check_fact(fact)
        key = (fact.predicate, fact.args)
        if self._state.facts.get(key) == fact.is_negative:
            return False
        self._state.facts[key] = fact.is_negative  # new, or a polarity flip in place
        return True

    def _remove_fact(self, pattern: Fact) -> bool:
        self._check_fact(pattern, wildcards=True)
        if self._is_ground(pattern.predicate, pattern.args, self._domain.predicate(pattern.predicate)):
            key = (pattern.predicate, pattern.args)
            if self._state.facts.get(key) != pattern.is_negative:
                return False
            del self._state.facts[key]
            return True
        doomed = [k for k, negative in self._state.facts.items()
                  if negative == pattern.is_negative
                  and _key_matches(pattern.predicate, pattern.args, k)]
        for key in doomed:
            del self._state.facts[key]
        return bool(doomed)

    def _add_function(self, value: FunctionValue) -> bool:
        self._check_function(value)
        if value.assign_op not in ASSIGN_OPS:
            raise KnowledgeError(f"unsupported assign_op '{value.assign_op}' "
                                 f"(one of {', '.join(ASSIGN_OPS)})")
        key = (value.function, value.args)
        old = self._state.functions.get(key)
        if value.assign_op == "assign":
            new = value.value
        elif old is None:
            raise KnowledgeError(f"cannot {value.assign_op} ({' '.join(key[:1] + key[1])}): it "
                                 f"has no value yet [hint: assign it first]")
        elif value.assign_op == "increase":
            new = old + value.value
        elif value.assign_op == "decrease":
            new = old - value.value
        elif value.assign_op == "scale-up":
            new = old * value.value
        else:
            if value.value == 0:
                raise KnowledgeError(f"scale-down of ({' '.join(key[:1] + key[1])}) by zero")
            new = old / value.value
        if not (math.isfinite(new) and abs(new) <= MAX_MAGNITUDE):
            raise KnowledgeError(f"({' '.join(key[:1] + key[1])}) would become {new}, beyond the "
                                 f"accepted magnitude {MAX_MAGNITUDE:g}")
        self._state.functions[key] = new
        return old != new

    def _remove_function(self, pattern: FunctionValue) -> bool:
        self._check_function(replace(pattern, value=0.0), wildcards=True)
        if self._is_ground(pattern.function, pattern.args, self._domain.function(pattern.function)):
            return self._state.functions.pop((pattern.function, pattern.args), None) is not None
        doomed = [k for k in self._state.functions
                  if _key_matches(pattern.function, pattern.args, k)]
        for key in doomed:
            del self._state.functions[key]
        return bool(doomed)

    @staticmethod
    def _is_ground(name: str, args: Sequence[str], schema: object) -> bool:
        """True if a REMOVE pattern names exactly one key (no wildcard)."""
        if not name or schema is None or "" in args:
            return False
        return bool(args) or not schema.params

    def _remove_timed(self, pattern: Knowledge, time_s: float) -> bool:
        kept = {t: None for t in self._state.timed
                if not (_close(t.time_s, time_s) and self._timed_matches(pattern, t.item))}
        changed = len(kept) != len(self._state.timed)
        self._state.timed = kept
        return changed

    @staticmethod
    def _timed_matches(pattern: Knowledge, item: Knowledge) -> bool:
        if isinstance(pattern, Fact) and isinstance(item, Fact):
            return pattern.is_negative == item.is_negative and _key_matches(
                pattern.predicate, pattern.args, (item.predicate, item.args))
        if isinstance(pattern, FunctionValue) and isinstance(item, FunctionValue):
            return _key_matches(pattern.function, pattern.args, (item.function, item.args))
        return False

    # ---- goals -----------------------------------------------------------------------------

    def _add_goal(self, goal: Knowledge) -> bool:
        if isinstance(goal, Fact):
            self._check_fact(goal)
            if replace(goal, is_negative=not goal.is_negative) in self._state.goals:
                raise KnowledgeError(f"goal {goal} contradicts an existing goal")
        elif isinstance(goal, Inequality):
            self._check_comparison(goal.comparison)
        elif isinstance(goal, FormulaGoal):
            self._check_formula_text(goal.text)
        else:
            raise KnowledgeError(f"ADD_GOAL takes a fact, an inequality or a formula, not "
                                 f"{type(goal).__name__}")
        if goal in self._state.goals:
            return False
        self._state.goals[goal] = None
        return True

    def _check_formula_text(self, text: str) -> None:
        depth = deepest = 0
        for char in text:
            depth += {"(": 1, ")": -1}.get(char, 0)
            deepest = max(deepest, depth)
            if depth < 0:
                break
        shown = text if len(text) <= 80 else text[:80] + "..."
        if not text.startswith("(") or depth != 0:
            raise KnowledgeError(f"goal formula '{shown}' is not a parenthesised PDDL formula")
        if deepest > MAX_FORMULA_DEPTH:
            raise KnowledgeError(f"goal formula '{shown}' is nested {deepest} deep; at most "
                                 f"{MAX_FORMULA_DEPTH} levels are accepted")
        objects = dict(self._constants)
        objects.update(self._state.instances)
        try:
            formula = parse_formula_text(text, self._domain, objects)
        except PddlError as error:
            raise KnowledgeError(f"goal formula '{shown}': {error}") from None
        self._check_formula_numbers(formula, f"goal formula '{shown}'")

    def _check_formula_numbers(self, formula: Formula, where: str) -> None:
        """Numbers in range and no constant division by zero in a formula's comparisons."""
        if isinstance(formula, (And, Or)):
            for operand in formula.operands:
                self._check_formula_numbers(operand, where)
        elif isinstance(formula, Not):
            self._check_formula_numbers(formula.operand, where)
        elif isinstance(formula, Imply):
            self._check_formula_numbers(formula.antecedent, where)
            self._check_formula_numbers(formula.consequent, where)
        elif isinstance(formula, Quantified):
            self._check_formula_numbers(formula.body, where)
        elif isinstance(formula, Comparison):
            for side in (formula.lhs, formula.rhs):
                _check_numbers(side, where)

    def _remove_goal(self, pattern: Knowledge) -> bool:
        if isinstance(pattern, Fact):
            self._check_fact(pattern, wildcards=True)
            if self._is_ground(pattern.predicate, pattern.args, self._domain.predicate(pattern.predicate)):
                if pattern not in self._state.goals:
                    return False
                del self._state.goals[pattern]
                return True

            def matches(goal: Goal) -> bool:
                return isinstance(goal, Fact) and goal.is_negative == pattern.is_negative and \
                    _key_matches(pattern.predicate, pattern.args, (goal.predicate, goal.args))
        elif isinstance(pattern, Inequality):
            def matches(goal: Goal) -> bool:
                return goal == pattern
        elif isinstance(pattern, FormulaGoal):
            def matches(goal: Goal) -> bool:
                return isinstance(goal, FormulaGoal) and pattern.text in ("", goal.text)
        else:
            raise KnowledgeError(f"REMOVE_GOAL takes a fact, an inequality or a formula, not "
                                 f"{type(pattern).__name__}")
        if isinstance(pattern, (Inequality, FormulaGoal)) and pattern in self._state.goals:
            del self._state.goals[pattern]
            return True
        kept = {g: None for g in self._state.goals if not matches(g)}
        changed = len(kept) != len(self._state.goals)
        self._state.goals = kept
        return changed

    # ---- sensed predicates -----------------------------------------------------------------

    def set_sensed(self, predicate: str, sensed: bool) -> None:
        """Mark a predicate as sensed (action interfaces then skip its effects)."""
        name = _low(predicate)
        if self._domain.predicate(name) is None:
            raise KnowledgeError(f"unknown predicate '{predicate}'")
        if sensed:
            self._sensed.add(name)
        else:
            self._sensed.discard(name)

    def is_sensed(self, predicate: str) -> bool:
        return _low(predicate) in self._sensed

    # ---- reading ---------------------------------------------------------------------------

    def instances(self, type_name: str = "", include_constants: bool = False,
                  include_subtypes: bool = False) -> List[str]:
        """Instance names of ``type_name`` ("" = all), as ROSPlan's state/instances."""
        wanted = _low(type_name)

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
        return self._object_type(_low(name))

    def facts(self, predicate: str = "") -> List[Fact]:
        """Stored facts (explicitly-false ones included) of ``predicate`` ("" = all)."""
        name = _low(predicate)
        return [Fact(p, a, neg) for (p, a), neg in self._state.facts.items() if name in ("", p)]

    def functions(self, name: str = "") -> List[FunctionValue]:
        """Stored fluent values of function ``name`` ("" = all)."""
        wanted = _low(name)
        return [FunctionValue(f, a, v) for (f, a), v in self._state.functions.items()
                if wanted in ("", f)]

    def function_value(self, name: str, args: Sequence[str] = ()) -> Optional[float]:
        """The value of one ground fluent, None if it has none."""
        return self._state.functions.get((_low(name), _low_args(args)))

    def timed_knowledge(self, name: str = "") -> List[TimedKnowledge]:
        """Pending timed literals/fluents whose predicate/function is ``name`` ("" = all)."""
        wanted = _low(name)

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
            self._check_fact(item, wildcards=True)
            present = any(not negative and _key_matches(item.predicate, item.args, key)
                          for key, negative in self._state.facts.items())
            return present != item.is_negative
        if isinstance(item, FunctionValue):
            self._check_function(item, wildcards=True)
            return any(_key_matches(item.function, item.args, key) and _close(value, item.value)
                       for key, value in self._state.functions.items())
        if isinstance(item, Inequality):
            self._check_comparison(item.comparison)
            return self.comparison_holds(item.comparison)
        raise KnowledgeError(f"cannot query a {type(item).__name__}")

    def evaluate(self, expr: Expr) -> Optional[float]:
        """The value of a ground expression in the current state; None if a fluent has no value,
        on division by zero, or for ``total-time``/``?duration``/``#t``."""
        if isinstance(expr, Num):
            return expr.value
        if isinstance(expr, FluentRef):
            return self._state.functions.get((_low(expr.name), _low_args(expr.args)))
        if isinstance(expr, Neg):
            value = self.evaluate(expr.operand)
            return None if value is None else -value
        if isinstance(expr, BinOp):
            lhs, rhs = self.evaluate(expr.lhs), self.evaluate(expr.rhs)
            if lhs is None or rhs is None:
                return None
            if expr.op == "+":
                return lhs + rhs
            if expr.op == "-":
                return lhs - rhs
            if expr.op == "*":
                return lhs * rhs
            if expr.op == "/":
                return None if rhs == 0 else lhs / rhs
        return None

    def comparison_holds(self, comparison: Comparison) -> bool:
        """True if both sides have values and the comparison is satisfied (``=`` with tolerance)."""
        lhs, rhs = self.evaluate(comparison.lhs), self.evaluate(comparison.rhs)
        if lhs is None or rhs is None:
            return False
        equal = _close(lhs, rhs)
        return {"<": lhs < rhs and not equal, "<=": lhs <= rhs or equal, "=": equal,
                ">=": lhs >= rhs or equal, ">": lhs > rhs and not equal}.get(comparison.op, False)
