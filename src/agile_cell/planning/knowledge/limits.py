"""What the planner (LPG-td 1.4) cannot take, refused when it enters the knowledge base.

A refused item is a KnowledgeError naming it (``success: false`` in the node) and leaves the state
unchanged, because once such an item is in the problem every later plan fails:

* An instance named by a PDDL keyword (``and``, ``not``, ``either``, ``at``, ``over``, ``forall``...,
  see ``PDDL_KEYWORDS``) or longer than ``MAX_NAME_LENGTH`` characters: LPG-td's parser reads such
  a name as syntax, or aborts on it.
* A number (fluent value, update operand, number in a goal or metric) whose magnitude exceeds
  ``MAX_MAGNITUDE``, and a fluent an update would take beyond it. Why 1e15: the problem writer
  writes numbers in plain decimals (LPG-td rejects exponents) and exactly as integers only below
  1e15, and LPG-td holds numbers as C ``float`` (FLT_MAX 3.4e38; 1e300 becomes inf and LPG-td
  exits 1) and multiplies them (durations x rates): 1e15 keeps products of two values finite too.
* A goal or metric that divides by a constant zero (``(> (/ 1 0) 0)``): LPG-td aborts (SIGABRT).
* A formula goal nested deeper than ``MAX_FORMULA_DEPTH``.
"""
from __future__ import annotations

import math
import re
from typing import Optional

from agile_cell.planning.errors import KnowledgeError, ValidationError
from agile_cell.planning.pddl.model import (
    And, BinOp, Comparison, Expr, FluentRef, Formula, Imply, Neg, Not, Num, Or, Quantified)
from agile_cell.planning.pddl.state import evaluate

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

_PDDL_NAME = re.compile(r"^[a-z][a-z0-9_\-]*$")


class _NoFluents:
    """Fluent values of an expression read without a state: none is defined."""

    @staticmethod
    def value(fluent: FluentRef) -> Optional[float]:
        return None


def constant_value(expr: Expr) -> Optional[float]:
    """The value of an expression without fluents (None if it reads one, or divides by zero)."""
    try:
        return evaluate(expr, {}, _NoFluents())
    except ValidationError:
        return None


def check_instance_name(name: str) -> None:
    """Raise KnowledgeError for a name the planner cannot read as an object."""
    if len(name) > MAX_NAME_LENGTH:
        raise KnowledgeError(f"instance name '{name[:40]}...' has {len(name)} characters; at most "
                             f"{MAX_NAME_LENGTH} are accepted")
    if not _PDDL_NAME.match(name):
        raise KnowledgeError(f"'{name}' is not a PDDL name (a letter, then letters, digits, '_' "
                             f"or '-')")
    if name in PDDL_KEYWORDS:
        raise KnowledgeError(f"instance name '{name}' is a PDDL keyword; the planner would read "
                             f"it as syntax")


def check_number(value: float, where: str) -> None:
    """Raise KnowledgeError for a non-finite number or one beyond MAX_MAGNITUDE."""
    if not math.isfinite(value):
        raise KnowledgeError(f"{where}: {value} is not finite")
    if abs(value) > MAX_MAGNITUDE:
        raise KnowledgeError(f"{where}: {value:g} is beyond the accepted magnitude "
                             f"{MAX_MAGNITUDE:g}")


def check_numbers(expr: Expr, where: str) -> None:
    """Raise KnowledgeError for a number beyond MAX_MAGNITUDE or a division by a constant zero."""
    if isinstance(expr, Num):
        if not (math.isfinite(expr.value) and abs(expr.value) <= MAX_MAGNITUDE):
            raise KnowledgeError(f"{where}: {expr.value:g} is beyond the accepted magnitude "
                                 f"{MAX_MAGNITUDE:g}")
    elif isinstance(expr, Neg):
        check_numbers(expr.operand, where)
    elif isinstance(expr, BinOp):
        check_numbers(expr.lhs, where)
        check_numbers(expr.rhs, where)
        if expr.op == "/" and constant_value(expr.rhs) == 0:
            raise KnowledgeError(f"{where}: division by a constant zero")


def check_formula_numbers(formula: Formula, where: str) -> None:
    """Numbers in range and no constant division by zero in a formula's comparisons."""
    if isinstance(formula, (And, Or)):
        for operand in formula.operands:
            check_formula_numbers(operand, where)
    elif isinstance(formula, Not):
        check_formula_numbers(formula.operand, where)
    elif isinstance(formula, Imply):
        check_formula_numbers(formula.antecedent, where)
        check_formula_numbers(formula.consequent, where)
    elif isinstance(formula, Quantified):
        check_formula_numbers(formula.body, where)
    elif isinstance(formula, Comparison):
        for side in (formula.lhs, formula.rhs):
            check_numbers(side, where)


def check_formula_shape(text: str) -> str:
    """Raise KnowledgeError unless ``text`` is one parenthesised formula at most
    MAX_FORMULA_DEPTH deep; returns the text shortened for messages."""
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
    return shown
