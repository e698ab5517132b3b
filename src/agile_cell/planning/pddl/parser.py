# Over 600 lines: one reader of the PDDL 2.1 grammar; domain and problem share its formula rules.
"""PDDL 2.1 reader: domain and problem text to the model of ``model.py``, with reference checks."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Set, Tuple, Union

from agile_cell.planning.errors import PddlError
from agile_cell.planning.pddl.model import (
    Action, And, Assign, Atom, BinOp, Comparison, Domain, DurationConstraint, Equals, Expr, FluentRef,
    Formula, Function, Imply, Metric, Neg, Not, Num, Or, Predicate, Problem, Quantified, Special,
    TimedCondition, TimedEffect, TimedLiteral, TypedList, either_members, either_type,
)
from agile_cell.planning.pddl.operators import ARITHMETIC_OPS, ASSIGN_OPS, COMPARISON_OPS, DURATION_OPS
from agile_cell.planning.pddl.sexpr import SExpr, SList, Symbol, error, is_number, line_of, parse_sexprs, parse_single

_TIME_WORDS = {("at", "start"): "start", ("at", "end"): "end", ("over", "all"): "all"}
_UNSUPPORTED_EFFECTS = ("when", "forall")


def load_domain(path: Union[str, Path]) -> Domain:
    """Reads and parses a domain file (see ``parse_domain``)."""
    return parse_domain(_read(path))


def load_problem(path: Union[str, Path], domain: Optional[Domain] = None) -> Problem:
    """Reads and parses a problem file (see ``parse_problem``)."""
    return parse_problem(_read(path), domain)


def _read(path: Union[str, Path]) -> str:
    try:
        return Path(path).read_text()
    except OSError as exc:
        raise PddlError(f"cannot read PDDL file {path}: {exc}") from exc


# ---- small helpers ---------------------------------------------------------------------------


def _symbol(expr: SExpr, what: str) -> Symbol:
    if not isinstance(expr, Symbol):
        raise error(f"expected {what}, found a list", expr)
    return expr


def _list(expr: SExpr, what: str) -> SList:
    if not isinstance(expr, SList):
        raise error(f"expected {what} in parentheses, found '{expr}'", expr)
    return expr


def _head(expr: SExpr) -> str:
    return expr[0] if isinstance(expr, SList) and expr and isinstance(expr[0], Symbol) else ""


def _typed_list(items: Sequence[SExpr], what: str, allow_either: bool = True) -> List[Tuple[Symbol, str]]:
    """``a b - t c - (either u v) d`` -> [(a, t), (b, t), (c, "(either u v)"), (d, "object")]."""
    result: List[Tuple[Symbol, str]] = []
    pending: List[Symbol] = []
    index = 0
    while index < len(items):
        item = items[index]
        if isinstance(item, Symbol) and item == "-":
            if index + 1 >= len(items):
                raise error(f"'-' without a type in the {what} list", item)
            if not pending:
                raise error(f"type without names before it in the {what} list", item)
            type_name = _type_spec(items[index + 1], what, allow_either)
            result.extend((name, type_name) for name in pending)
            pending = []
            index += 2
            continue
        pending.append(_symbol(item, f"a name in the {what} list"))
        index += 1
    result.extend((name, "object") for name in pending)
    return result


def _type_spec(expr: SExpr, what: str, allow_either: bool) -> str:
    if isinstance(expr, Symbol):
        return str(expr)
    if not allow_either or _head(expr) != "either" or len(expr) < 2:
        raise error(f"bad type in the {what} list (only a name{' or (either ...)' if allow_either else ''})", expr)
    return either_type(tuple(str(_symbol(m, "a type name")) for m in expr[1:]))


def _number(expr: SExpr, what: str) -> float:
    if not is_number(expr):
        raise error(f"expected a number for {what}, found '{_show(expr)}'", expr)
    return float(expr)


def _show(expr: SExpr) -> str:
    if isinstance(expr, Symbol):
        return str(expr)
    return "(" + " ".join(_show(e) for e in expr) + ")"


def _sections(root: SList, kind: str) -> Tuple[Symbol, Dict[str, SList]]:
    """Checks ``(define (kind name) (:section ...)...)`` and returns the name and the sections by keyword."""
    if _head(root) != "define" or len(root) < 2:
        raise error(f"a {kind} must start with '(define ({kind} <name>)'", root)
    header = _list(root[1], f"({kind} <name>)")
    if len(header) != 2 or header[0] != kind:
        raise error(f"expected '({kind} <name>)' after define, found '{_show(header)}'", header)
    name = _symbol(header[1], f"the {kind} name")
    sections: Dict[str, SList] = {}
    for item in root[2:]:
        section = _list(item, "a section like (:keyword ...)")
        keyword = _head(section)
        if not keyword.startswith(":"):
            raise error(f"expected a section keyword like ':predicates', found '{_show(section)[:40]}'", section)
        if keyword in (":action", ":durative-action"):
            sections.setdefault(keyword, SList([], section.line)).append(section)
            continue
        if keyword in sections:
            raise error(f"section {keyword} appears twice", section)
        sections[keyword] = section
    return name, sections


# ---- formulas and expressions ----------------------------------------------------------------


@dataclass
class _Scope:
    """What a formula may refer to: the domain's predicates/functions, variables and objects in scope."""

    domain: Optional[Domain]
    variables: Dict[str, str] = field(default_factory=dict)
    objects: Optional[Dict[str, str]] = None  # None: object names are not checked
    duration_allowed: bool = False
    where: str = ""

    def with_variables(self, typed: List[Tuple[Symbol, str]]) -> "_Scope":
        variables = dict(self.variables)
        variables.update((str(name), type_name) for name, type_name in typed)
        return _Scope(self.domain, variables, self.objects, self.duration_allowed, self.where)

    def context(self) -> str:
        return f" in {self.where}" if self.where else ""


def _term(expr: SExpr, scope: _Scope) -> str:
    token = _symbol(expr, "a variable or object name")
    if token.startswith("?"):
        if token == "?duration":
            raise error(f"?duration is not an object term{scope.context()}", token)
        if token not in scope.variables:
            raise error(f"undeclared variable {token}{scope.context()}", token)
    elif scope.objects is not None and token not in scope.objects:
        raise error(f"unknown object or constant '{token}'{scope.context()}", token)
    return str(token)


def _check_arguments(kind: str, name: str, params: TypedList, args: Tuple[str, ...], scope: _Scope, at: SExpr,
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


def _atom(expr: SList, scope: _Scope, check_types: bool = False) -> Atom:
    name = _symbol(expr[0], "a predicate name")
    args = tuple(_term(arg, scope) for arg in expr[1:])
    if scope.domain is not None:
        predicate = scope.domain.predicate(name)
        if predicate is None:
            raise error(f"unknown predicate '{name}'{scope.context()}", expr)
        _check_arguments("predicate", name, predicate.params, args, scope, expr, check_types)
    return Atom(str(name), args)


def _is_nullary_function(token: Symbol, scope: _Scope) -> bool:
    if scope.domain is None:
        return False
    function = scope.domain.function(token)
    return function is not None and not function.params


def _is_numeric_operand(expr: SExpr, scope: _Scope) -> bool:
    if isinstance(expr, SList):
        return True
    return is_number(expr) or expr in ("?duration", "total-time", "#t") or _is_nullary_function(expr, scope)


def _formula(expr: SExpr, scope: _Scope) -> Formula:
    lst = _list(expr, "a condition")
    if not lst:
        return And(())
    head = _head(lst)
    if not head:
        raise error(f"a condition must start with a name, found '{_show(lst)[:40]}'", lst)
    if head == "and":
        return And(tuple(_formula(e, scope) for e in lst[1:]))
    if head == "or":
        return Or(tuple(_formula(e, scope) for e in lst[1:]))
    if head == "not":
        if len(lst) != 2:
            raise error("'not' takes exactly one condition", lst)
        return Not(_formula(lst[1], scope))
    if head == "imply":
        if len(lst) != 3:
            raise error("'imply' takes two conditions", lst)
        return Imply(_formula(lst[1], scope), _formula(lst[2], scope))
    if head in ("forall", "exists"):
        if len(lst) != 3:
            raise error(f"'{head}' takes a variable list and one condition", lst)
        variables = _typed_list(_list(lst[1], "a variable list"), f"{head} variable")
        _check_variables(variables, scope.domain)
        body = _formula(lst[2], scope.with_variables(variables))
        return Quantified(head, tuple((str(n), t) for n, t in variables), body)
    if head in COMPARISON_OPS:
        if len(lst) != 3:
            raise error(f"'{head}' takes two arguments", lst)
        if head == "=" and not (_is_numeric_operand(lst[1], scope) or _is_numeric_operand(lst[2], scope)):
            return Equals(_term(lst[1], scope), _term(lst[2], scope))
        return Comparison(head, _expr(lst[1], scope), _expr(lst[2], scope))
    if head in ("at", "over") and len(lst) == 3 and isinstance(lst[2], SList) and lst[1] in ("start", "end", "all"):
        raise error(f"time specifier '({head} {lst[1]} ...)' is not allowed here{scope.context()}", lst)
    return _atom(lst, scope)


def _expr(expr: SExpr, scope: _Scope) -> Expr:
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
    head = _symbol(expr[0], "an operator or function name")
    if head in ARITHMETIC_OPS:
        operands = [_expr(e, scope) for e in expr[1:]]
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
    return _fluent(expr, scope)


def _fluent(expr: SExpr, scope: _Scope, check_types: bool = False) -> FluentRef:
    if isinstance(expr, Symbol):
        if scope.domain is not None and not _is_nullary_function(expr, scope):
            raise error(f"unknown function '{expr}'{scope.context()}", expr)
        return FluentRef(str(expr))
    if not expr:
        raise error("empty function term", expr)
    name = _symbol(expr[0], "a function name")
    args = tuple(_term(arg, scope) for arg in expr[1:])
    if scope.domain is not None:
        function = scope.domain.function(name)
        if function is None:
            raise error(f"unknown function '{name}'{scope.context()}", expr)
        _check_arguments("function", name, function.params, args, scope, expr, check_types)
    return FluentRef(str(name), args)


def _effect_literal(expr: SExpr, scope: _Scope) -> Union[Atom, Not, Assign]:
    lst = _list(expr, "an effect")
    head = _head(lst)
    if head == "not":
        if len(lst) != 2:
            raise error("'not' takes exactly one atom", lst)
        inner = _list(lst[1], "an atom")
        if _head(inner) in ("and", "not", "or") or _head(inner) in COMPARISON_OPS:
            raise error("only an atom may be negated in an effect", inner)
        return Not(_atom(inner, scope))
    if head in ASSIGN_OPS:
        if len(lst) != 3:
            raise error(f"'{head}' takes a function term and an expression", lst)
        return Assign(head, _fluent(lst[1], scope), _expr(lst[2], scope))
    if head in _UNSUPPORTED_EFFECTS:
        raise error(f"'{head}' effects (conditional/universal effects) are not supported", lst)
    if head in ("and", "or") or head in COMPARISON_OPS:
        raise error(f"'{head}' is not an effect literal", lst)
    return _atom(lst, scope)


def _flatten_and(expr: SExpr) -> List[SExpr]:
    if isinstance(expr, SList) and _head(expr) == "and":
        items: List[SExpr] = []
        for item in expr[1:]:
            items.extend(_flatten_and(item))
        return items
    if isinstance(expr, SList) and not expr:
        return []
    return [expr]


def _timed(expr: SExpr, what: str, allowed: Tuple[str, ...]) -> Tuple[str, SExpr]:
    lst = _list(expr, f"a timed {what}")
    if len(lst) == 3 and (lst[0], lst[1]) in _TIME_WORDS:
        time = _TIME_WORDS[(lst[0], lst[1])]
        if time in allowed:
            return time, lst[2]
    spelled = {"start": "(at start ...)", "end": "(at end ...)", "all": "(over all ...)"}
    raise error(f"a durative {what} must be one of {', '.join(spelled[t] for t in allowed)}; "
                f"found '{_show(lst)[:50]}'", lst)


# ---- domain ----------------------------------------------------------------------------------


def parse_domain(text: str) -> Domain:
    """Parses a PDDL 2.1 domain and checks its internal references.

    Raises:
        PddlError: on a syntax error or an unknown type, predicate, function, variable or arity mismatch
            (the message starts with the line number where it is known).
    """
    root = parse_single(text, "domain")
    name, sections = _sections(root, "domain")
    known = {":requirements", ":types", ":constants", ":predicates", ":functions", ":action",
             ":durative-action"}
    for keyword, section in sections.items():
        if keyword not in known:
            raise error(f"unsupported domain section {keyword}", section)
    domain = Domain(name=str(name))
    if ":requirements" in sections:
        domain.requirements = [str(_symbol(r, "a requirement")) for r in sections[":requirements"][1:]]
    if ":types" in sections:
        _parse_types(domain, sections[":types"])
    if ":constants" in sections:
        constants = _typed_list(sections[":constants"][1:], "constants")
        _check_types_declared(domain, constants)
        domain.constants = [(str(n), t) for n, t in constants]
    if ":predicates" in sections:
        domain.predicates = _parse_predicates(domain, sections[":predicates"])
    if ":functions" in sections:
        domain.functions = _parse_functions(domain, sections[":functions"])
    action_sections = [a for key in (":action", ":durative-action") for a in sections.get(key, [])]
    for section in sorted(action_sections, key=line_of):
        action = _parse_action(domain, section)
        if domain.action(action.name) is not None:
            raise error(f"action '{action.name}' is defined twice", section)
        domain.actions.append(action)
    return domain


def _parse_types(domain: Domain, section: SList) -> None:
    for type_name, parent in _typed_list(section[1:], "types", allow_either=False):
        if type_name == "object":
            continue
        previous = domain.types.get(type_name)
        if previous is not None and previous != parent:
            raise error(f"type '{type_name}' declared with two parents ({previous}, {parent})", type_name)
        domain.types[str(type_name)] = parent
    for type_name, parent in domain.types.items():
        if parent != "object" and parent not in domain.types:
            raise error(f"unknown type '{parent}' (parent of type '{type_name}')", section)
    for type_name in domain.types:
        seen = [type_name]
        current = domain.types[type_name]
        while current != "object":
            if current in seen:
                raise error(f"type hierarchy has a cycle through '{type_name}'", section)
            seen.append(current)
            current = domain.types[current]


def _check_types_declared(domain: Domain, typed: List[Tuple[Symbol, str]]) -> None:
    for name, type_name in typed:
        for member in either_members(type_name):
            if member != "object" and member not in domain.types:
                raise error(f"unknown type '{member}' (of '{name}')", name)


def _check_variables(variables: List[Tuple[Symbol, str]], domain: Optional[Domain]) -> None:
    seen = set()
    for name, _ in variables:
        if not name.startswith("?"):
            raise error(f"parameter '{name}' must start with '?'", name)
        if name in seen:
            raise error(f"parameter {name} declared twice", name)
        seen.add(name)
    if domain is not None:
        _check_types_declared(domain, variables)


def _parse_predicates(domain: Domain, section: SList) -> List[Predicate]:
    predicates: List[Predicate] = []
    for item in section[1:]:
        skeleton = _list(item, "a predicate like (name ?x - type)")
        if not skeleton:
            raise error("empty predicate declaration", skeleton)
        name = _symbol(skeleton[0], "a predicate name")
        params = _typed_list(skeleton[1:], f"parameters of predicate '{name}'")
        _check_variables(params, domain)
        if any(p.name == name for p in predicates):
            raise error(f"predicate '{name}' declared twice", skeleton)
        predicates.append(Predicate(str(name), [(str(n), t) for n, t in params]))
    return predicates


def _parse_functions(domain: Domain, section: SList) -> List[Function]:
    functions: List[Function] = []
    pending: List[Function] = []
    items = section[1:]
    index = 0
    while index < len(items):
        item = items[index]
        if isinstance(item, Symbol) and item == "-":
            if index + 1 >= len(items) or not pending:
                raise error("misplaced '-' in :functions", item)
            return_type = _symbol(items[index + 1], "a function type")
            if return_type != "number":
                raise error(f"only numeric functions are supported, found type '{return_type}'", return_type)
            for function in pending:
                function.return_type = str(return_type)
            pending = []
            index += 2
            continue
        skeleton = _list(item, "a function like (name ?x - type)")
        if not skeleton:
            raise error("empty function declaration", skeleton)
        name = _symbol(skeleton[0], "a function name")
        params = _typed_list(skeleton[1:], f"parameters of function '{name}'")
        _check_variables(params, domain)
        if any(f.name == name for f in functions):
            raise error(f"function '{name}' declared twice", skeleton)
        function = Function(str(name), [(str(n), t) for n, t in params])
        functions.append(function)
        pending.append(function)
        index += 1
    return functions


def _action_fields(section: SList, kind: str) -> Tuple[Symbol, Dict[str, SExpr]]:
    if len(section) < 2:
        raise error(f"{kind} without a name", section)
    name = _symbol(section[1], "an action name")
    fields: Dict[str, SExpr] = {}
    items = section[2:]
    if len(items) % 2:
        raise error(f"{kind} '{name}': every keyword (:parameters, :effect ...) needs one value", section)
    for keyword, value in zip(items[0::2], items[1::2]):
        keyword = _symbol(keyword, "an action keyword like :parameters")
        if not keyword.startswith(":"):
            raise error(f"{kind} '{name}': expected a keyword like :parameters, found '{keyword}'", keyword)
        if keyword in fields:
            raise error(f"{kind} '{name}': {keyword} given twice", keyword)
        fields[str(keyword)] = value
    return name, fields


def _parse_action(domain: Domain, section: SList) -> Action:
    durative = section[0] == ":durative-action"
    kind = ":durative-action" if durative else ":action"
    name, fields = _action_fields(section, kind)
    allowed = {":parameters", ":duration", ":condition", ":effect"} if durative else \
        {":parameters", ":precondition", ":effect"}
    for keyword in fields:
        if keyword not in allowed:
            raise error(f"{kind} '{name}': unexpected keyword {keyword}", section)
    params = _typed_list(_list(fields.get(":parameters", SList([], section.line)), "a parameter list"),
                         f"parameters of action '{name}'")
    _check_variables(params, domain)
    constants = {n: t for n, t in domain.constants}
    scope = _Scope(domain, objects=constants, duration_allowed=durative, where=f"action '{name}'")
    scope = scope.with_variables(params)
    action = Action(str(name), [(str(n), t) for n, t in params], durative=durative)
    if durative:
        if ":duration" not in fields:
            raise error(f"durative action '{name}' has no :duration", section)
        action.duration = _parse_duration(fields[":duration"], scope)
        for item in _flatten_and(fields.get(":condition", SList([], section.line))):
            time, body = _timed(item, "condition", ("start", "end", "all"))
            action.conditions.append(TimedCondition(time, _formula(body, scope)))
        effect_times: Tuple[str, ...] = ("start", "end")
    else:
        for item in _flatten_and(fields.get(":precondition", SList([], section.line))):
            action.conditions.append(TimedCondition("start", _formula(item, scope)))
        effect_times = ()
    for item in _flatten_and(fields.get(":effect", SList([], section.line))):
        if durative:
            time, body = _timed(item, "effect", effect_times)
        else:
            time, body = "start", item
        for literal in _flatten_and(body):
            action.effects.append(TimedEffect(time, _effect_literal(literal, scope)))
    return action


def _parse_duration(expr: SExpr, scope: _Scope) -> List[DurationConstraint]:
    constraints: List[DurationConstraint] = []
    for item in _flatten_and(expr):
        lst = _list(item, "a duration constraint")
        time = "start"
        if len(lst) == 3 and (lst[0], lst[1]) in _TIME_WORDS and isinstance(lst[2], SList):
            time = _TIME_WORDS[(lst[0], lst[1])]
            if time == "all":
                raise error("a duration constraint cannot be 'over all'", lst)
            lst = lst[2]
        if len(lst) != 3 or lst[0] not in DURATION_OPS or lst[1] != "?duration":
            raise error(f"expected a duration constraint like (= ?duration <expr>), found '{_show(lst)[:50]}'",
                        lst)
        constraints.append(DurationConstraint(str(lst[0]), _expr(lst[2], scope), time))
    if not constraints:
        raise error("empty :duration", expr)
    return constraints


# ---- problem ---------------------------------------------------------------------------------


def parse_problem(text: str, domain: Optional[Domain] = None) -> Problem:
    """Parses a PDDL 2.1 problem; with ``domain`` it also checks names, arities and object types.

    Raises:
        PddlError: on a syntax error, a domain-name mismatch, or an unknown type, object, predicate or
            function (the message starts with the line number where it is known).
    """
    root = parse_single(text, "problem")
    name, sections = _sections(root, "problem")
    known = {":domain", ":requirements", ":objects", ":init", ":goal", ":metric"}
    for keyword, section in sections.items():
        if keyword not in known:
            raise error(f"unsupported problem section {keyword}", section)
    if ":domain" not in sections or len(sections[":domain"]) != 2:
        raise error("the problem needs '(:domain <name>)'", root)
    domain_name = _symbol(sections[":domain"][1], "the domain name")
    if domain is not None and domain_name != domain.name:
        raise error(f"problem is for domain '{domain_name}' but the domain is '{domain.name}'", domain_name)
    problem = Problem(name=str(name), domain_name=str(domain_name))

    objects = _typed_list(sections[":objects"][1:], "objects") if ":objects" in sections else []
    if domain is not None:
        _check_types_declared(domain, objects)
    known_objects: Dict[str, str] = dict(domain.constants) if domain is not None else {}
    declared: Set[str] = set()  # a set, not a scan of problem.objects: O(n), not O(n^2) (issue 12)
    for obj, type_name in objects:
        if obj.startswith("?"):
            raise error(f"object name '{obj}' must not start with '?'", obj)
        previous = known_objects.get(obj)
        if previous is not None and previous != type_name:
            raise error(f"object '{obj}' declared with two types ({previous}, {type_name})", obj)
        if str(obj) in declared:
            continue
        declared.add(str(obj))
        known_objects[str(obj)] = type_name
        problem.objects.append((str(obj), type_name))
    scope = _Scope(domain, objects=known_objects if domain is not None else None, where="problem")

    if ":init" in sections:
        seen_facts: Set[Atom] = set()
        for item in sections[":init"][1:]:
            _parse_init_item(problem, _list(item, "an initial fact"), scope, seen_facts)
    if ":goal" in sections:
        if len(sections[":goal"]) != 2:
            raise error("(:goal ...) takes exactly one condition", sections[":goal"])
        problem.goal = _formula(sections[":goal"][1], _Scope(domain, objects=scope.objects, where="goal"))
    if ":metric" in sections:
        metric = sections[":metric"]
        if len(metric) != 3 or metric[1] not in ("minimize", "maximize"):
            raise error("expected (:metric minimize|maximize <expr>)", metric)
        problem.metric = Metric(str(metric[1]), _expr(metric[2], _Scope(domain, objects=scope.objects,
                                                                           where="metric")))
    return problem


def parse_formula_text(text: str, domain: Domain, objects: Dict[str, str]) -> Formula:
    """One goal condition (``(and (p a) (> (f a) 1))``...) checked against ``domain`` and the
    ``objects`` in scope (name -> type), as a problem's ``:goal``.

    Raises:
        PddlError: a syntax error, more than one expression, or an unknown predicate, function or object.
    """
    exprs = parse_sexprs(text)
    if len(exprs) != 1 or not isinstance(exprs[0], SList):
        raise PddlError(f"expected one parenthesised condition, found {len(exprs)} expression(s)")
    try:
        return _formula(exprs[0], _Scope(domain, objects=objects, where="goal"))
    except RecursionError:
        raise PddlError("the condition is nested too deeply") from None


def _parse_init_item(problem: Problem, item: SList, scope: _Scope, seen_facts: Set[Atom]) -> None:
    if len(item) == 3 and item[0] == "at" and is_number(item[1]) and isinstance(item[2], SList):
        time = float(item[1])
        if time < 0:
            raise error("a timed initial literal needs a time >= 0", item)
        literal = _list(item[2], "a timed literal")
        if _head(literal) == "=":
            fluent, value = _init_fluent(literal, scope)
            problem.timed_literals.append(TimedLiteral(time, Assign("assign", fluent, Num(value))))
        elif _head(literal) == "not":
            if len(literal) != 2:
                raise error("'not' takes exactly one atom", literal)
            atom = _atom(_list(literal[1], "an atom"), scope, check_types=True)
            problem.timed_literals.append(TimedLiteral(time, Not(atom)))
        else:
            problem.timed_literals.append(TimedLiteral(time, _atom(literal, scope, check_types=True)))
        return
    if _head(item) == "=":
        fluent, value = _init_fluent(item, scope)
        problem.init_fluents[fluent] = value
        return
    if _head(item) == "not" and len(item) == 2:
        # An explicitly false initial fact (ROSPlan's problem generator writes them): checked
        # like an atom, then dropped, since the initial state is closed-world anyway.
        _atom(_list(item[1], "an atom"), scope, check_types=True)
        return
    if _head(item) in ("not", "and", "or", "") or _head(item) in COMPARISON_OPS:
        raise error(f"an initial fact must be an atom, (= (f ...) number) or (at <time> ...), found "
                    f"'{_show(item)[:50]}'", item)
    atom = _atom(item, scope, check_types=True)
    if atom not in seen_facts:
        seen_facts.add(atom)
        problem.init_facts.append(atom)


def _init_fluent(item: SList, scope: _Scope) -> Tuple[FluentRef, float]:
    if len(item) != 3:
        raise error("expected (= (function args) number)", item)
    fluent = _fluent(item[1], scope, check_types=True)
    if any(arg.startswith("?") for arg in fluent.args):
        raise error("initial fluents must be ground", item)
    value_expr = item[2]
    if isinstance(value_expr, SList) and len(value_expr) == 2 and value_expr[0] == "-":
        return fluent, -_number(value_expr[1], "an initial value")
    return fluent, _number(value_expr, "an initial value")
