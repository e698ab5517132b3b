"""PDDL 2.1 reader: domain and problem text to the model of ``model.py``, with reference checks.

The rules domain and problem share live in ``syntax`` (names, typed lists, sections) and
``formulas`` (conditions, expressions, effects)."""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Optional, Set, Tuple, Union

from agile_cell.planning.errors import PddlError
from agile_cell.planning.pddl.model import (
    Action, Assign, Atom, Domain, DurationConstraint, FluentRef, Formula, Function, Metric, Not, Num, Predicate,
    Problem, TimedCondition, TimedEffect, TimedLiteral,
)
from agile_cell.planning.pddl.formulas import (
    TIME_WORDS, Scope, flatten_and, parse_atom, parse_effect_literal, parse_expr, parse_fluent, parse_formula,
    parse_timed)
from agile_cell.planning.pddl.operators import COMPARISON_OPS, DURATION_OPS
from agile_cell.planning.pddl.sexpr import SExpr, SList, Symbol, error, is_number, line_of, parse_sexprs, parse_single
from agile_cell.planning.pddl.syntax import (
    as_list, as_number, as_symbol, check_types_declared, check_variables, head_of, show, split_sections, typed_list)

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


# ---- domain ----------------------------------------------------------------------------------


def parse_domain(text: str) -> Domain:
    """Parses a PDDL 2.1 domain and checks its internal references.

    Raises:
        PddlError: on a syntax error or an unknown type, predicate, function, variable or arity mismatch
            (the message starts with the line number where it is known).
    """
    root = parse_single(text, "domain")
    name, sections = split_sections(root, "domain")
    known = {":requirements", ":types", ":constants", ":predicates", ":functions", ":action",
             ":durative-action"}
    for keyword, section in sections.items():
        if keyword not in known:
            raise error(f"unsupported domain section {keyword}", section)
    domain = Domain(name=str(name))
    if ":requirements" in sections:
        domain.requirements = [str(as_symbol(r, "a requirement")) for r in sections[":requirements"][1:]]
    if ":types" in sections:
        _parse_types(domain, sections[":types"])
    if ":constants" in sections:
        constants = typed_list(sections[":constants"][1:], "constants")
        check_types_declared(domain, constants)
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
    for type_name, parent in typed_list(section[1:], "types", allow_either=False):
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


def _parse_predicates(domain: Domain, section: SList) -> List[Predicate]:
    predicates: List[Predicate] = []
    for item in section[1:]:
        skeleton = as_list(item, "a predicate like (name ?x - type)")
        if not skeleton:
            raise error("empty predicate declaration", skeleton)
        name = as_symbol(skeleton[0], "a predicate name")
        params = typed_list(skeleton[1:], f"parameters of predicate '{name}'")
        check_variables(params, domain)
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
            return_type = as_symbol(items[index + 1], "a function type")
            if return_type != "number":
                raise error(f"only numeric functions are supported, found type '{return_type}'", return_type)
            for function in pending:
                function.return_type = str(return_type)
            pending = []
            index += 2
            continue
        skeleton = as_list(item, "a function like (name ?x - type)")
        if not skeleton:
            raise error("empty function declaration", skeleton)
        name = as_symbol(skeleton[0], "a function name")
        params = typed_list(skeleton[1:], f"parameters of function '{name}'")
        check_variables(params, domain)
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
    name = as_symbol(section[1], "an action name")
    fields: Dict[str, SExpr] = {}
    items = section[2:]
    if len(items) % 2:
        raise error(f"{kind} '{name}': every keyword (:parameters, :effect ...) needs one value", section)
    for keyword, value in zip(items[0::2], items[1::2]):
        keyword = as_symbol(keyword, "an action keyword like :parameters")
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
    params = typed_list(as_list(fields.get(":parameters", SList([], section.line)), "a parameter list"),
                         f"parameters of action '{name}'")
    check_variables(params, domain)
    constants = {n: t for n, t in domain.constants}
    scope = Scope(domain, objects=constants, duration_allowed=durative, where=f"action '{name}'")
    scope = scope.with_variables(params)
    action = Action(str(name), [(str(n), t) for n, t in params], durative=durative)
    if durative:
        if ":duration" not in fields:
            raise error(f"durative action '{name}' has no :duration", section)
        action.duration = _parse_duration(fields[":duration"], scope)
        for item in flatten_and(fields.get(":condition", SList([], section.line))):
            time, body = parse_timed(item, "condition", ("start", "end", "all"))
            action.conditions.append(TimedCondition(time, parse_formula(body, scope)))
        effect_times: Tuple[str, ...] = ("start", "end")
    else:
        for item in flatten_and(fields.get(":precondition", SList([], section.line))):
            action.conditions.append(TimedCondition("start", parse_formula(item, scope)))
        effect_times = ()
    for item in flatten_and(fields.get(":effect", SList([], section.line))):
        if durative:
            time, body = parse_timed(item, "effect", effect_times)
        else:
            time, body = "start", item
        for literal in flatten_and(body):
            action.effects.append(TimedEffect(time, parse_effect_literal(literal, scope)))
    return action


def _parse_duration(expr: SExpr, scope: Scope) -> List[DurationConstraint]:
    constraints: List[DurationConstraint] = []
    for item in flatten_and(expr):
        lst = as_list(item, "a duration constraint")
        time = "start"
        if len(lst) == 3 and (lst[0], lst[1]) in TIME_WORDS and isinstance(lst[2], SList):
            time = TIME_WORDS[(lst[0], lst[1])]
            if time == "all":
                raise error("a duration constraint cannot be 'over all'", lst)
            lst = lst[2]
        if len(lst) != 3 or lst[0] not in DURATION_OPS or lst[1] != "?duration":
            raise error(f"expected a duration constraint like (= ?duration <expr>), found '{show(lst)[:50]}'",
                        lst)
        constraints.append(DurationConstraint(str(lst[0]), parse_expr(lst[2], scope), time))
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
    name, sections = split_sections(root, "problem")
    known = {":domain", ":requirements", ":objects", ":init", ":goal", ":metric"}
    for keyword, section in sections.items():
        if keyword not in known:
            raise error(f"unsupported problem section {keyword}", section)
    if ":domain" not in sections or len(sections[":domain"]) != 2:
        raise error("the problem needs '(:domain <name>)'", root)
    domain_name = as_symbol(sections[":domain"][1], "the domain name")
    if domain is not None and domain_name != domain.name:
        raise error(f"problem is for domain '{domain_name}' but the domain is '{domain.name}'", domain_name)
    problem = Problem(name=str(name), domain_name=str(domain_name))

    objects = typed_list(sections[":objects"][1:], "objects") if ":objects" in sections else []
    if domain is not None:
        check_types_declared(domain, objects)
    known_objects: Dict[str, str] = dict(domain.constants) if domain is not None else {}
    declared: Set[str] = set()  # a set, not a scan of problem.objects: O(n), not O(n^2)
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
    scope = Scope(domain, objects=known_objects if domain is not None else None, where="problem")

    if ":init" in sections:
        seen_facts: Set[Atom] = set()
        for item in sections[":init"][1:]:
            _parse_init_item(problem, as_list(item, "an initial fact"), scope, seen_facts)
    if ":goal" in sections:
        if len(sections[":goal"]) != 2:
            raise error("(:goal ...) takes exactly one condition", sections[":goal"])
        problem.goal = parse_formula(sections[":goal"][1], Scope(domain, objects=scope.objects, where="goal"))
    if ":metric" in sections:
        metric = sections[":metric"]
        if len(metric) != 3 or metric[1] not in ("minimize", "maximize"):
            raise error("expected (:metric minimize|maximize <expr>)", metric)
        problem.metric = Metric(str(metric[1]), parse_expr(metric[2], Scope(domain, objects=scope.objects,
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
        return parse_formula(exprs[0], Scope(domain, objects=objects, where="goal"))
    except RecursionError:
        raise PddlError("the condition is nested too deeply") from None


def _parse_init_item(problem: Problem, item: SList, scope: Scope, seen_facts: Set[Atom]) -> None:
    if len(item) == 3 and item[0] == "at" and is_number(item[1]) and isinstance(item[2], SList):
        time = float(item[1])
        if time < 0:
            raise error("a timed initial literal needs a time >= 0", item)
        literal = as_list(item[2], "a timed literal")
        if head_of(literal) == "=":
            fluent, value = _init_fluent(literal, scope)
            problem.timed_literals.append(TimedLiteral(time, Assign("assign", fluent, Num(value))))
        elif head_of(literal) == "not":
            if len(literal) != 2:
                raise error("'not' takes exactly one atom", literal)
            atom = parse_atom(as_list(literal[1], "an atom"), scope, check_types=True)
            problem.timed_literals.append(TimedLiteral(time, Not(atom)))
        else:
            problem.timed_literals.append(TimedLiteral(time, parse_atom(literal, scope, check_types=True)))
        return
    if head_of(item) == "=":
        fluent, value = _init_fluent(item, scope)
        problem.init_fluents[fluent] = value
        return
    if head_of(item) == "not" and len(item) == 2:
        # An explicitly false initial fact (ROSPlan's problem generator writes them): checked
        # like an atom, then dropped, since the initial state is closed-world anyway.
        parse_atom(as_list(item[1], "an atom"), scope, check_types=True)
        return
    if head_of(item) in ("not", "and", "or", "") or head_of(item) in COMPARISON_OPS:
        raise error(f"an initial fact must be an atom, (= (f ...) number) or (at <time> ...), found "
                    f"'{show(item)[:50]}'", item)
    atom = parse_atom(item, scope, check_types=True)
    if atom not in seen_facts:
        seen_facts.add(atom)
        problem.init_facts.append(atom)


def _init_fluent(item: SList, scope: Scope) -> Tuple[FluentRef, float]:
    if len(item) != 3:
        raise error("expected (= (function args) number)", item)
    fluent = parse_fluent(item[1], scope, check_types=True)
    if any(arg.startswith("?") for arg in fluent.args):
        raise error("initial fluents must be ground", item)
    value_expr = item[2]
    if isinstance(value_expr, SList) and len(value_expr) == 2 and value_expr[0] == "-":
        return fluent, -as_number(value_expr[1], "an initial value")
    return fluent, as_number(value_expr, "an initial value")
