"""S-expression reader for PDDL text: lowercased symbols and nested lists that remember their line."""
from __future__ import annotations

import re
from typing import List, Union

from agile_cell.planning.errors import PddlError

_NUMBER_RE = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_TOKEN_RE = re.compile(r"\(|\)|[^\s()]+")
_SECTION_KEYWORDS = {":requirements", ":types", ":constants", ":predicates", ":functions", ":action",
                     ":durative-action", ":derived", ":domain", ":objects", ":init", ":goal", ":metric"}


class Symbol(str):
    """A lowercased token; ``line`` is its 1-based line number in the source text."""

    line: int

    def __new__(cls, text: str, line: int = 0) -> "Symbol":
        obj = super().__new__(cls, text)
        obj.line = line
        return obj


class SList(list):
    """A parenthesised list of ``SExpr``; ``line`` is the line of its opening parenthesis."""

    def __init__(self, items: List["SExpr"] = (), line: int = 0) -> None:  # type: ignore[assignment]
        super().__init__(items)
        self.line = line


SExpr = Union[Symbol, SList]


def is_number(token: object) -> bool:
    """True for a symbol that spells a decimal number (``3``, ``-1``, ``0.25``, ``1e3``)."""
    return isinstance(token, Symbol) and bool(_NUMBER_RE.match(token))


def line_of(expr: object, default: int = 0) -> int:
    """The line number stored on a symbol or list, ``default`` for anything else."""
    return getattr(expr, "line", default) or default


def error(message: str, at: object = None) -> PddlError:
    """A ``PddlError`` whose message starts with the line of ``at`` when it is known."""
    line = line_of(at)
    return PddlError(f"line {line}: {message}" if line else message)


def _strip_comment(line: str) -> str:
    cut = line.find(";")
    return line if cut < 0 else line[:cut]


def parse_sexprs(text: str) -> List[SExpr]:
    """Reads every top-level s-expression of ``text`` (``;`` comments removed, names lowercased).

    Raises:
        PddlError: on an unbalanced parenthesis, naming the line of the problem.
    """
    stack: List[SList] = []
    top: List[SExpr] = []
    nested_section = 0  # first line where a section keyword starts deeper than (define (...) ...)
    for line_no, raw_line in enumerate(text.splitlines(), start=1):
        for match in _TOKEN_RE.finditer(_strip_comment(raw_line)):
            token = match.group(0)
            if token == "(":
                stack.append(SList([], line_no))
            elif token == ")":
                if not stack:
                    raise PddlError(f"line {line_no}: unbalanced parentheses: ')' without a matching '('")
                closed = stack.pop()
                (stack[-1] if stack else top).append(closed)
            else:
                symbol = Symbol(token.lower(), line_no)
                if symbol in _SECTION_KEYWORDS and len(stack) > 2 and not stack[-1] and not nested_section:
                    nested_section = line_no
                (stack[-1] if stack else top).append(symbol)
    if stack:
        hint = (f"; a ')' is probably missing before line {nested_section}, where a section starts inside "
                f"another expression") if nested_section else ""
        raise PddlError(f"line {stack[-1].line}: unbalanced parentheses: '(' opened here is never closed{hint}")
    return top


def parse_single(text: str, what: str) -> SList:
    """The one top-level list of a PDDL file (``(define ...)``); ``what`` names the file kind in errors."""
    exprs = parse_sexprs(text)
    lists = [e for e in exprs if isinstance(e, SList)]
    stray = [e for e in exprs if not isinstance(e, SList)]
    if stray:
        raise error(f"unexpected text '{stray[0]}' outside the {what} definition", stray[0])
    if not lists:
        raise PddlError(f"empty {what}: no '(define ...)' found")
    if len(lists) > 1:
        raise error(f"more than one top-level expression in the {what} text", lists[1])
    return lists[0]
