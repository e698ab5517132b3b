"""Checks of knowledge items against the domain and the known objects.

A bad item (unknown predicate, function, type or instance, wrong arity, argument of the wrong
type, number out of range...) raises KnowledgeError naming it; the store then changes nothing.
"""
from __future__ import annotations

import math
from typing import Callable, Dict, Optional, Sequence

from agile_cell.planning.errors import KnowledgeError, PddlError
from agile_cell.planning.knowledge.items import Fact, FunctionValue, Knowledge
from agile_cell.planning.knowledge.limits import (
    MAX_MAGNITUDE, check_formula_numbers, check_formula_shape, check_number, constant_value)
from agile_cell.planning.knowledge.matching import low
from agile_cell.planning.pddl.model import (
    BinOp, Comparison, Domain, Expr, FluentRef, Neg, Num, Special, TypedList)
from agile_cell.planning.pddl.operators import ARITHMETIC_OPS, COMPARISON_OPS
from agile_cell.planning.pddl.parser import parse_formula_text

ObjectType = Callable[[str], Optional[str]]


class DomainChecks:
    """Raise KnowledgeError for items that do not fit ``domain`` and the objects of ``object_type``."""

    def __init__(self, domain: Domain, object_type: ObjectType) -> None:
        """Args:
            domain: the parsed domain (lowercase names).
            object_type: the type of a known instance or constant, None if unknown.
        """
        self._domain = domain
        self._object_type = object_type

    def args(self, what: str, args: Sequence[str], params: TypedList, wildcards: bool) -> None:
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
            if not self._domain.is_subtype(arg_type, low(param_type or "object")):
                raise KnowledgeError(f"{what}: '{arg}' is a {arg_type}, {param} must be a "
                                     f"{param_type}")

    def fact(self, fact: Fact, wildcards: bool = False) -> None:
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
        self.args(what, fact.args, predicate.params, wildcards)

    def function(self, value: FunctionValue, wildcards: bool = False) -> None:
        what = "(" + " ".join((value.function,) + value.args) + ")"
        if value.function == "":
            if not wildcards:
                raise KnowledgeError(f"{what}: empty function name")
            return
        function = self._domain.function(value.function)
        if function is None:
            raise KnowledgeError(f"unknown function '{value.function}' in {what}")
        self.args(what, value.args, function.params, wildcards)
        if not math.isfinite(value.value):
            raise KnowledgeError(f"{what}: value {value.value} is not finite")
        if abs(value.value) > MAX_MAGNITUDE:
            raise KnowledgeError(f"{what}: value {value.value:g} is beyond the accepted magnitude "
                                 f"{MAX_MAGNITUDE:g} [hint: the planner holds numbers as C floats]")

    def expr(self, expr: Expr, where: str, allow_total_time: bool = False) -> None:
        if isinstance(expr, Num):
            check_number(expr.value, where)
        elif isinstance(expr, FluentRef):
            if any(a.startswith("?") for a in expr.args):
                raise KnowledgeError(f"{where}: ({expr.name} {' '.join(expr.args)}) is not ground")
            self.function(FunctionValue(expr.name, expr.args), wildcards=False)
        elif isinstance(expr, BinOp):
            if expr.op not in ARITHMETIC_OPS:
                raise KnowledgeError(f"{where}: unknown operator '{expr.op}'")
            if expr.op == "/" and constant_value(expr.rhs) == 0:
                raise KnowledgeError(f"{where}: division by a constant zero")
            self.expr(expr.lhs, where, allow_total_time)
            self.expr(expr.rhs, where, allow_total_time)
        elif isinstance(expr, Neg):
            self.expr(expr.operand, where, allow_total_time)
        elif isinstance(expr, Special):
            if not (allow_total_time and expr.name == "total-time"):
                raise KnowledgeError(f"{where}: '{expr.name}' is not allowed here")
        else:
            raise KnowledgeError(f"{where}: not an expression: {expr!r}")

    def comparison(self, comparison: Comparison) -> None:
        if comparison.op not in COMPARISON_OPS:
            raise KnowledgeError(f"unknown comparison '{comparison.op}'")
        where = f"inequality ({comparison.op} ...)"
        self.expr(comparison.lhs, where)
        self.expr(comparison.rhs, where)

    def timed(self, item: Knowledge) -> None:
        if isinstance(item, Fact):
            self.fact(item)
        elif isinstance(item, FunctionValue):
            self.function(item)
            if item.assign_op != "assign":
                raise KnowledgeError(f"a timed fluent must be an assign, not {item.assign_op}")

    def formula_text(self, text: str, objects: Dict[str, str]) -> None:
        """A formula goal must parse as a problem's goal over the domain and ``objects``
        (name -> type), with numbers the planner can take."""
        shown = check_formula_shape(text)
        try:
            formula = parse_formula_text(text, self._domain, objects)
        except PddlError as error:
            raise KnowledgeError(f"goal formula '{shown}': {error}") from None
        check_formula_numbers(formula, f"goal formula '{shown}'")
