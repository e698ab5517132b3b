"""The PDDL 2.1 operators and what they compute: the one table the parser, the evaluator, the
validator and the knowledge store share.

Arithmetic ``+ - * /`` in numeric expressions, comparisons ``< <= = >= >`` in conditions, and the
numeric update operators ``assign increase decrease scale-up scale-down`` of effects (ROSPlan's
``AP_*`` constants are indexes into ``ASSIGN_OPS``, so its order is part of the message format).
"""
from __future__ import annotations

import math
import operator
from typing import Callable, Dict, Optional, Tuple

from agile_cell.planning.errors import ValidationError

_BinaryFn = Callable[[float, float], float]

#: arithmetic operator -> its function (``/`` by zero is refused by ``arithmetic``)
_ARITHMETIC: Dict[str, _BinaryFn] = {
    "+": operator.add, "-": operator.sub, "*": operator.mul, "/": operator.truediv}
ARITHMETIC_OPS: Tuple[str, ...] = tuple(_ARITHMETIC)

#: comparison -> (its exact test, whether values equal within a tolerance satisfy it)
_COMPARISONS: Dict[str, Tuple[Callable[[float, float], bool], bool]] = {
    "<": (operator.lt, False), "<=": (operator.le, True), "=": (operator.eq, True),
    ">=": (operator.ge, True), ">": (operator.gt, False)}
COMPARISON_OPS: Tuple[str, ...] = tuple(_COMPARISONS)
#: comparisons a duration constraint ``(op ?duration expr)`` may use
DURATION_OPS: Tuple[str, ...] = ("=", "<=", ">=")
#: ``(not (op a b))`` is ``(NEGATED[op] a b)`` (``=`` has no single-comparison negation)
NEGATED_COMPARISONS: Dict[str, str] = {"<": ">=", "<=": ">", ">": "<=", ">=": "<"}

#: numeric update operators, in ROSPlan's AP_* order
ASSIGN_OPS: Tuple[str, ...] = ("assign", "increase", "decrease", "scale-up", "scale-down")
#: updates that commute, so simultaneous ones on one fluent do not interfere
ADDITIVE_OPS: Tuple[str, ...] = ("increase", "decrease")


def arithmetic(op: str, lhs: float, rhs: float) -> float:
    """``lhs op rhs``.

    Raises:
        ValidationError: for a division by zero or an unknown operator.
    """
    function = _ARITHMETIC.get(op)
    if function is None:
        raise ValidationError(f"unknown operator {op}")
    if op == "/" and rhs == 0:
        raise ValidationError("division by zero")
    return function(lhs, rhs)


def compare(op: str, lhs: float, rhs: float, tolerance: float = 0.0) -> bool:
    """``lhs op rhs`` as a plan validator reads it: ``=``, ``<=`` and ``>=`` accept an absolute
    error of ``tolerance`` (plans print few decimals), ``<`` and ``>`` are strict.

    Raises:
        ValidationError: for an unknown comparison.
    """
    if op == "=":
        return math.isclose(lhs, rhs, rel_tol=0.0, abs_tol=tolerance)
    if op == "<=":
        return lhs <= rhs + tolerance
    if op == ">=":
        return lhs >= rhs - tolerance
    if op in _COMPARISONS:
        return _COMPARISONS[op][0](lhs, rhs)
    raise ValidationError(f"unknown comparison {op}")


def compare_close(op: str, lhs: float, rhs: float, rel_tol: float, abs_tol: float) -> bool:
    """``lhs op rhs`` where values within the tolerances count as equal: they satisfy ``=``,
    ``<=`` and ``>=`` and fail ``<`` and ``>`` (a stored ``0.1 + 0.2`` is not below ``0.3``).
    False for an unknown comparison."""
    entry = _COMPARISONS.get(op)
    if entry is None:
        return False
    test, holds_when_equal = entry
    if math.isclose(lhs, rhs, rel_tol=rel_tol, abs_tol=abs_tol):
        return holds_when_equal
    return test(lhs, rhs)


def assign(op: str, current: Optional[float], value: float) -> float:
    """The new value of a fluent whose value is ``current`` (None: undefined) after ``(op f value)``.

    Raises:
        ValidationError: for an update other than ``assign`` of an undefined fluent, a
            ``scale-down`` by zero or an unknown operator.
    """
    if op == "assign":
        return value
    if op not in ASSIGN_OPS:
        raise ValidationError(f"unknown update operator {op}")
    if current is None:
        raise ValidationError(f"{op} of an undefined fluent")
    if op == "increase":
        return current + value
    if op == "decrease":
        return current - value
    if op == "scale-up":
        return current * value
    if value == 0:
        raise ValidationError("scale-down by zero")
    return current / value
