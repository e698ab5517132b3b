"""Conditions, numeric expressions and effects of PDDL 2.1 text, checked against what is in scope
(the domain's predicates and functions, variables, objects)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple, Union

from agile_cell.planning.pddl.model import (
    And, Assign, Atom, BinOp, Comparison, Domain, Equals, Expr, FluentRef, Formula, Imply, Neg, Not, Num, Or,
    Quantified, Special, TypedList,
)
from agile_cell.planning.pddl.operators import ARITHMETIC_OPS, ASSIGN_OPS, COMPARISON_OPS
from agile_cell.planning.pddl.sexpr import SExpr, SList, Symbol, error, is_number
from agile_cell.planning.pddl.syntax import as_list, as_symbol, check_variables, head_of, show, typed_list

#: the time specifiers of durative conditions and effects
TIME_WORDS = {("at", "start"): "start", ("at", "end"): "end", ("over", "all"): "all"}
_UNSUPPORTED_EFFECTS = ("when", "forall")


@dataclass
class Scope:
    """What a formula may refer to: the domain's predicates/functions, variables and objects in scope."""

    domain: Optional[Domain]
    variables: Dict[str, str] = field(default_factory=dict)
    objects: Optional[Dict[str, str]] = None  # None: object names are not checked
    duration_allowed: bool = False
    where: str = ""

    def with_variables(self, typed: List[Tuple[Symbol, str]]) -> "Scope":
        variables = dict(self.variables)
        variables.update((str(name), type_name) for name, type_name in typed)
        return Scope(self.domain, variables, self.objects, self.duration_allowed, self.where)

    def context(self) -> str:
        return f" in {self.where}" if self.where else ""


def _term(expr: SExpr, scope: Scope) -> str:
    token = as_symbol(expr, "a variable or object name")
    if token.startswith("?"):
        if token == "?duration":
            raise error(f"?duration is not an object term{scope.context()}", token)
        if token not in scope.variables:
            raise error(f"undeclared variable {token}{scope.context()}", token)
    elif scope.objects is not None and token not in scope.objects:
        raise error(f"unknown object or constant '{token}'{scope.context()}", token)
    return str(token)


def _check_arguments(kind: str, name: str, params: TypedList, args: Tuple[str, ...], scope: Scope, at: SExpr,
                     check_types: bool) -> None:
    if len(args) != len(params):
        raise error(f"{kind} '{name}' takes {len(params)} argument(s), got {len(args)}{scope.context()}", at)
    if not check_types or scope.domain is None or scope.objects is None:
        return
    for arg, (_, param_type) in zip(args, params):
        if arg.startswith("?"):
            continue
        arg_type = scope.objects.get(arg, "object")
        if not scope.domain.is_subtype(arg_type, param_type):
            raise error(f"object '{arg}' of type {arg_type} does not fit parameter type {param_type} of "
                        f"{kind} '{name}'{scope.context()}", at)


def parse_atom(expr: SList, scope: Scope, check_types: bool = False) -> Atom:
    name = as_symbol(expr[0], "a predicate name")
    args = tuple(_term(arg, scope) for arg in expr[1:])
    if scope.domain is not None:
        predicate = scope.domain.predicate(name)
        if predicate is None:
            raise error(f"unknown predicate '{name}'{scope.context()}", expr)
        _check_arguments("predicate", name, predicate.params, args, scope, expr, check_types)
    return Atom(str(name), args)


def _is_nullary_function(token: Symbol, scope: Scope) -> bool:
    if scope.domain is None:
        return False
    function = scope.domain.function(token)
    return function is not None and not function.params


def _is_numeric_operand(expr: SExpr, scope: Scope) -> bool:
    if isinstance(expr, SList):
        return True
    return is_number(expr) or expr in ("?duration", "total-time", "#t") or _is_nullary_function(expr, scope)


def parse_formula(expr: SExpr, scope: Scope) -> Formula:
    lst = as_list(expr, "a condition")
    if not lst:
        return And(())
    head = head_of(lst)
    if not head:
        raise error(f"a condition must start with a name, found '{show(lst)[:40]}'", lst)
    if head == "and":
        return And(tuple(parse_formula(e, scope) for e in lst[1:]))
    if head == "or":
        return Or(tuple(parse_formula(e, scope) for e in lst[1:]))
    if head == "not":
        if len(lst) != 2:
            raise error("'not' takes exactly one condition", lst)
        return Not(parse_formula(lst[1], scope))
    if head == "imply":
        if len(lst) != 3:
            raise error("'imply' takes two conditions", lst)
        return Imply(parse_formula(lst[1], scope), parse_formula(lst[2], scope))
    if head in ("forall", "exists"):
        if len(lst) != 3:
            raise error(f"'{head}' takes a variable list and one condition", lst)
        variables = typed_list(as_list(lst[1], "a variable list"), f"{head} variable")
        check_variables(variables, scope.domain)
        body = parse_formula(lst[2], scope.with_variables(variables))
        return Quantified(head, tuple((str(n), t) for n, t in variables), body)
    if head in COMPARISON_OPS:
        if len(lst) != 3:
            raise error(f"'{head}' takes two arguments", lst)
        if head == "=" and not (_is_numeric_operand(lst[1], scope) or _is_numeric_operand(lst[2], scope)):
            return Equals(_term(lst[1], scope), _term(lst[2], scope))
        return Comparison(head, parse_expr(lst[1], scope), parse_expr(lst[2], scope))
    if head in ("at", "over") and len(lst) == 3 and isinstance(lst[2], SList) and lst[1] in ("start", "end", "all"):
        raise error(f"time specifier '({head} {lst[1]} ...)' is not allowed here{scope.context()}", lst)
    return parse_atom(lst, scope)


def parse_expr(expr: SExpr, scope: Scope) -> Expr:
    if isinstance(expr, Symbol):
        if is_number(expr):
            return Num(float(expr))
        if expr == "?duration":
            if not scope.duration_allowed:
                raise error(f"?duration used outside a durative action{scope.context()}", expr)
            return Special("?duration")
        if expr in ("total-time", "#t"):
            return Special(str(expr))
        if expr.startswith("?"):
            raise error(f"variable {expr} used as a number (object variables are not numeric){scope.context()}",
                        expr)
        if scope.domain is None or _is_nullary_function(expr, scope):
            return FluentRef(str(expr))
        raise error(f"unknown function or constant '{expr}' in a numeric expression{scope.context()}", expr)
    if not expr:
        raise error("empty numeric expression", expr)
    head = as_symbol(expr[0], "an operator or function name")
    if head in ARITHMETIC_OPS:
        operands = [parse_expr(e, scope) for e in expr[1:]]
        if head == "-" and len(operands) == 1:
            return Neg(operands[0])
        if len(operands) < 2 or (head in ("-", "/") and len(operands) != 2):
            raise error(f"'{head}' takes two arguments, got {len(operands)}", expr)
        result = operands[0]
        for operand in operands[1:]:
            result = BinOp(str(head), result, operand)
        return result
    if head == "total-time" and len(expr) == 1:
        return Special("total-time")
    return parse_fluent(expr, scope)


def parse_fluent(expr: SExpr, scope: Scope, check_types: bool = False) -> FluentRef:
    if isinstance(expr, Symbol):
        if scope.domain is not None and not _is_nullary_function(expr, scope):
            raise error(f"unknown function '{expr}'{scope.context()}", expr)
        return FluentRef(str(expr))
    if not expr:
        raise error("empty function term", expr)
    name = as_symbol(expr[0], "a function name")
    args = tuple(_term(arg, scope) for arg in expr[1:])
    if scope.domain is not None:
        function = scope.domain.function(name)
        if function is None:
            raise error(f"unknown function '{name}'{scope.context()}", expr)
        _check_arguments("function", name, function.params, args, scope, expr, check_types)
    return FluentRef(str(name), args)


def parse_effect_literal(expr: SExpr, scope: Scope) -> Union[Atom, Not, Assign]:
    lst = as_list(expr, "an effect")
    head = head_of(lst)
    if head == "not":
        if len(lst) != 2:
            raise error("'not' takes exactly one atom", lst)
        inner = as_list(lst[1], "an atom")
        if head_of(inner) in ("and", "not", "or") or head_of(inner) in COMPARISON_OPS:
            raise error("only an atom may be negated in an effect", inner)
        return Not(parse_atom(inner, scope))
    if head in ASSIGN_OPS:
        if len(lst) != 3:
            raise error(f"'{head}' takes a function term and an expression", lst)
        return Assign(head, parse_fluent(lst[1], scope), parse_expr(lst[2], scope))
    if head in _UNSUPPORTED_EFFECTS:
        raise error(f"'{head}' effects (conditional/universal effects) are not supported", lst)
    if head in ("and", "or") or head in COMPARISON_OPS:
        raise error(f"'{head}' is not an effect literal", lst)
    return parse_atom(lst, scope)


def flatten_and(expr: SExpr) -> List[SExpr]:
    if isinstance(expr, SList) and head_of(expr) == "and":
        items: List[SExpr] = []
        for item in expr[1:]:
            items.extend(flatten_and(item))
        return items
    if isinstance(expr, SList) and not expr:
        return []
    return [expr]


def parse_timed(expr: SExpr, what: str, allowed: Tuple[str, ...]) -> Tuple[str, SExpr]:
    lst = as_list(expr, f"a timed {what}")
    if len(lst) == 3 and (lst[0], lst[1]) in TIME_WORDS:
        time = TIME_WORDS[(lst[0], lst[1])]
        if time in allowed:
            return time, lst[2]
    spelled = {"start": "(at start ...)", "end": "(at end ...)", "all": "(over all ...)"}
    raise error(f"a durative {what} must be one of {', '.join(spelled[t] for t in allowed)}; "
                f"found '{show(lst)[:50]}'", lst)
