"""Small rules of PDDL text shared by the domain and the problem reader: names, lists, typed
lists (``a b - t``), ``(define ...)`` sections, declared types and variables."""
from __future__ import annotations

from typing import Dict, List, Optional, Sequence, Tuple

from agile_cell.planning.pddl.model import Domain, either_members, either_type
from agile_cell.planning.pddl.sexpr import SExpr, SList, Symbol, error, is_number


def as_symbol(expr: SExpr, what: str) -> Symbol:
    if not isinstance(expr, Symbol):
        raise error(f"expected {what}, found a list", expr)
    return expr


def as_list(expr: SExpr, what: str) -> SList:
    if not isinstance(expr, SList):
        raise error(f"expected {what} in parentheses, found '{expr}'", expr)
    return expr


def head_of(expr: SExpr) -> str:
    return expr[0] if isinstance(expr, SList) and expr and isinstance(expr[0], Symbol) else ""


def typed_list(items: Sequence[SExpr], what: str, allow_either: bool = True) -> List[Tuple[Symbol, str]]:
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
        pending.append(as_symbol(item, f"a name in the {what} list"))
        index += 1
    result.extend((name, "object") for name in pending)
    return result


def _type_spec(expr: SExpr, what: str, allow_either: bool) -> str:
    if isinstance(expr, Symbol):
        return str(expr)
    if not allow_either or head_of(expr) != "either" or len(expr) < 2:
        raise error(f"bad type in the {what} list (only a name{' or (either ...)' if allow_either else ''})", expr)
    return either_type(tuple(str(as_symbol(m, "a type name")) for m in expr[1:]))


def as_number(expr: SExpr, what: str) -> float:
    if not is_number(expr):
        raise error(f"expected a number for {what}, found '{show(expr)}'", expr)
    return float(expr)


def show(expr: SExpr) -> str:
    if isinstance(expr, Symbol):
        return str(expr)
    return "(" + " ".join(show(e) for e in expr) + ")"


def split_sections(root: SList, kind: str) -> Tuple[Symbol, Dict[str, SList]]:
    """Checks ``(define (kind name) (:section ...)...)`` and returns the name and the sections by keyword."""
    if head_of(root) != "define" or len(root) < 2:
        raise error(f"a {kind} must start with '(define ({kind} <name>)'", root)
    header = as_list(root[1], f"({kind} <name>)")
    if len(header) != 2 or header[0] != kind:
        raise error(f"expected '({kind} <name>)' after define, found '{show(header)}'", header)
    name = as_symbol(header[1], f"the {kind} name")
    sections: Dict[str, SList] = {}
    for item in root[2:]:
        section = as_list(item, "a section like (:keyword ...)")
        keyword = head_of(section)
        if not keyword.startswith(":"):
            raise error(f"expected a section keyword like ':predicates', found '{show(section)[:40]}'", section)
        if keyword in (":action", ":durative-action"):
            sections.setdefault(keyword, SList([], section.line)).append(section)
            continue
        if keyword in sections:
            raise error(f"section {keyword} appears twice", section)
        sections[keyword] = section
    return name, sections


def check_types_declared(domain: Domain, typed: List[Tuple[Symbol, str]]) -> None:
    for name, type_name in typed:
        for member in either_members(type_name):
            if member != "object" and member not in domain.types:
                raise error(f"unknown type '{member}' (of '{name}')", name)


def check_variables(variables: List[Tuple[Symbol, str]], domain: Optional[Domain]) -> None:
    seen = set()
    for name, _ in variables:
        if not name.startswith("?"):
            raise error(f"parameter '{name}' must start with '?'", name)
        if name in seen:
            raise error(f"parameter {name} declared twice", name)
        seen.add(name)
    if domain is not None:
        check_types_declared(domain, variables)
