"""Names as the store keeps them (lowercase) and ROSPlan's comparator that matches them.

PDDL is case-insensitive, so every name is lowercased on the way in and every lookup lowercases
(ROSPlan#199: its INSTANCE queries were case-sensitive). The comparator of REMOVE and queries:
an empty name or argument is a wildcard, and an empty argument tuple matches any arguments.
"""
from __future__ import annotations

import math
import re
from typing import Iterable, Optional, Sequence, Set, Tuple

from agile_cell.planning.errors import KnowledgeError
from agile_cell.planning.knowledge.items import (
    Fact, FormulaGoal, FunctionValue, Goal, Inequality, Instance, Knowledge, Metric)
from agile_cell.planning.pddl.model import BinOp, Comparison, Expr, FluentRef, Neg, Special

#: (predicate or function, arguments): how facts and fluents are keyed
Key = Tuple[str, Tuple[str, ...]]

#: relative and absolute tolerance under which two stored numbers are equal
REL_TOL = 1e-9


def low(name: str) -> str:
    return name.strip().lower()


def low_args(args: Iterable[str]) -> Tuple[str, ...]:
    return tuple(low(a) for a in args)


def low_expr(expr: Expr) -> Expr:
    if isinstance(expr, FluentRef):
        return FluentRef(low(expr.name), low_args(expr.args))
    if isinstance(expr, BinOp):
        return BinOp(expr.op, low_expr(expr.lhs), low_expr(expr.rhs))
    if isinstance(expr, Neg):
        return Neg(low_expr(expr.operand))
    if isinstance(expr, Special):
        return Special(low(expr.name))
    return expr


def _normalize_text(text: str) -> str:
    text = " ".join(text.lower().split())
    return re.sub(r"\s+\)", ")", re.sub(r"\(\s+", "(", text))


def normalize(item: Knowledge) -> Knowledge:
    """The item with every name lowercased (and formula text whitespace-normalised)."""
    if isinstance(item, Instance):
        return Instance(low(item.type), low(item.name))
    if isinstance(item, Fact):
        return Fact(low(item.predicate), low_args(item.args), bool(item.is_negative))
    if isinstance(item, FunctionValue):
        return FunctionValue(low(item.function), low_args(item.args), float(item.value),
                             low(item.assign_op))
    if isinstance(item, Inequality):
        c = item.comparison
        return Inequality(Comparison(c.op, low_expr(c.lhs), low_expr(c.rhs)))
    if isinstance(item, Metric):
        return Metric(low(item.optimization), low_expr(item.expr))
    if isinstance(item, FormulaGoal):
        return FormulaGoal(_normalize_text(item.text))
    raise KnowledgeError(f"not a knowledge item: {item!r}")


def args_match(pattern: Sequence[str], args: Sequence[str]) -> bool:
    if not pattern:
        return True
    return len(pattern) == len(args) and all(p in ("", a) for p, a in zip(pattern, args))


def key_matches(name: str, pattern_args: Sequence[str], key: Key) -> bool:
    return name in ("", key[0]) and args_match(pattern_args, key[1])


def is_ground(name: str, args: Sequence[str], schema: Optional[object]) -> bool:
    """True if a REMOVE pattern names exactly one key (no wildcard); ``schema``: the domain's
    predicate or function of that name."""
    if not name or schema is None or "" in args:
        return False
    return bool(args) or not schema.params  # type: ignore[attr-defined]


def close(a: float, b: float) -> bool:
    """True if two stored numbers are equal within ``REL_TOL``."""
    return math.isclose(a, b, rel_tol=REL_TOL, abs_tol=REL_TOL)


def _expr_mentions(expr: Expr, names: Set[str]) -> bool:
    if isinstance(expr, FluentRef):
        return any(a in names for a in expr.args)
    if isinstance(expr, BinOp):
        return _expr_mentions(expr.lhs, names) or _expr_mentions(expr.rhs, names)
    if isinstance(expr, Neg):
        return _expr_mentions(expr.operand, names)
    return False


def goal_mentions(goal: Goal, names: Set[str]) -> bool:
    """True if a goal names one of ``names`` (removed instances)."""
    if isinstance(goal, Fact):
        return any(a in names for a in goal.args)
    if isinstance(goal, Inequality):
        return _expr_mentions(goal.comparison.lhs, names) or _expr_mentions(goal.comparison.rhs, names)
    tokens = set(re.split(r"[\s()]+", goal.text))
    return bool(tokens & names)
