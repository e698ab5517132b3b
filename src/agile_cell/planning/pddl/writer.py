"""PDDL 2.1 writer: the model back to readable domain/problem text, plus one-line formatters."""
from __future__ import annotations

import math

import io
from typing import IO, Iterable, List, Sequence, Tuple, Union

from agile_cell.planning.pddl.model import (
    Action, And, Assign, Atom, BinOp, Comparison, Domain, DurationConstraint, Equals, Expr, FluentRef,
    Formula, Imply, Neg, Not, Num, Or, Problem, Quantified, Special, TimedLiteral,
)

_TIME_TEXT = {"start": "at start", "end": "at end", "all": "over all"}
_INDENT = "  "


def format_number(value: float) -> str:
    """A PDDL number: ``3.0`` -> ``3``, ``0.25`` -> ``0.25``; never exponent notation (LPG-td rejects
    ``1e-05``), at most 9 decimals. Raises ValueError for inf/nan, which PDDL cannot write."""
    if not math.isfinite(value):
        raise ValueError(f"cannot write the non-finite number {value} in PDDL")
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    text = f"{value:.9f}".rstrip("0").rstrip(".")
    return "0" if text in ("", "-0") else text


def format_expr(expr: Expr) -> str:
    """One-line PDDL text of a numeric expression."""
    if isinstance(expr, Num):
        return format_number(expr.value)
    if isinstance(expr, FluentRef):
        return "(" + " ".join((expr.name,) + tuple(expr.args)) + ")"
    if isinstance(expr, BinOp):
        return f"({expr.op} {format_expr(expr.lhs)} {format_expr(expr.rhs)})"
    if isinstance(expr, Neg):
        return f"(- {format_expr(expr.operand)})"
    if isinstance(expr, Special):
        return "(total-time)" if expr.name == "total-time" else expr.name
    raise TypeError(f"not a PDDL expression: {expr!r}")


def format_atom(atom: Atom) -> str:
    return "(" + " ".join((atom.predicate,) + tuple(atom.args)) + ")"


def format_formula(formula: Formula) -> str:
    """One-line PDDL text of a condition."""
    if isinstance(formula, Atom):
        return format_atom(formula)
    if isinstance(formula, Not):
        return f"(not {format_formula(formula.operand)})"
    if isinstance(formula, And):
        return "(and " + " ".join(format_formula(f) for f in formula.operands) + ")" if formula.operands else \
            "(and)"
    if isinstance(formula, Or):
        return "(or " + " ".join(format_formula(f) for f in formula.operands) + ")" if formula.operands else "(or)"
    if isinstance(formula, Imply):
        return f"(imply {format_formula(formula.antecedent)} {format_formula(formula.consequent)})"
    if isinstance(formula, Equals):
        return f"(= {formula.lhs} {formula.rhs})"
    if isinstance(formula, Comparison):
        return f"({formula.op} {format_expr(formula.lhs)} {format_expr(formula.rhs)})"
    if isinstance(formula, Quantified):
        return f"({formula.quantifier} ({format_typed_list(formula.variables)}) {format_formula(formula.body)})"
    raise TypeError(f"not a PDDL formula: {formula!r}")


def format_effect(effect: Union[Atom, Not, Assign]) -> str:
    """One-line PDDL text of an effect literal or numeric effect."""
    if isinstance(effect, Assign):
        return f"({effect.op} {format_expr(effect.fluent)} {format_expr(effect.expr)})"
    return format_formula(effect)


def format_duration(constraint: DurationConstraint) -> str:
    text = f"({constraint.op} ?duration {format_expr(constraint.expr)})"
    return f"(at end {text})" if constraint.time == "end" else text


def format_typed_list(items: Sequence[Tuple[str, str]]) -> str:
    """``[(a, t), (b, t), (c, u)]`` -> ``a b - t c - u``; all-"object" lists are written untyped."""
    if all(type_name == "object" for _, type_name in items):
        return " ".join(name for name, _ in items)
    parts: List[str] = []
    for index, (name, type_name) in enumerate(items):
        parts.append(name)
        if index + 1 == len(items) or items[index + 1][1] != type_name:
            parts.extend(["-", type_name])
    return " ".join(parts)


# ---- domain ----------------------------------------------------------------------------------


def dump_domain(domain: Domain, out: IO[str]) -> None:
    """Writes ``domain`` as PDDL text to ``out``."""
    out.write(f"(define (domain {domain.name})\n")
    if domain.requirements:
        out.write(f"{_INDENT}(:requirements {' '.join(domain.requirements)})\n")
    if domain.types:
        out.write(f"{_INDENT}(:types\n")
        for line in _type_lines(domain):
            out.write(f"{_INDENT * 2}{line}\n")
        out.write(f"{_INDENT})\n")
    if domain.constants:
        out.write(f"{_INDENT}(:constants {format_typed_list(domain.constants)})\n")
    if domain.predicates:
        out.write(f"{_INDENT}(:predicates\n")
        for predicate in domain.predicates:
            out.write(f"{_INDENT * 2}{_skeleton(predicate.name, predicate.params)}\n")
        out.write(f"{_INDENT})\n")
    if domain.functions:
        out.write(f"{_INDENT}(:functions\n")
        for function in domain.functions:
            out.write(f"{_INDENT * 2}{_skeleton(function.name, function.params)} - {function.return_type}\n")
        out.write(f"{_INDENT})\n")
    for action in domain.actions:
        out.write("\n")
        _dump_action(action, out)
    out.write(")\n")


def write_domain(domain: Domain) -> str:
    """The PDDL text of ``domain``."""
    buffer = io.StringIO()
    dump_domain(domain, buffer)
    return buffer.getvalue()


def _type_lines(domain: Domain) -> List[str]:
    by_parent: dict = {}
    for type_name, parent in domain.types.items():
        by_parent.setdefault(parent, []).append(type_name)
    return [" ".join(children) + f" - {parent}" for parent, children in by_parent.items()]


def _skeleton(name: str, params: Sequence[Tuple[str, str]]) -> str:
    return f"({name} {format_typed_list(params)})" if params else f"({name})"


def _dump_action(action: Action, out: IO[str]) -> None:
    pad, pad2 = _INDENT, _INDENT * 2
    keyword = ":durative-action" if action.durative else ":action"
    out.write(f"{pad}({keyword} {action.name}\n")
    out.write(f"{pad2}:parameters ({format_typed_list(action.params)})\n")
    if action.durative:
        durations = [format_duration(d) for d in action.duration]
        text = durations[0] if len(durations) == 1 else "(and " + " ".join(durations) + ")"
        out.write(f"{pad2}:duration {text}\n")
        conditions = [f"({_TIME_TEXT[c.time]} {format_formula(c.formula)})" for c in action.conditions]
        effects = [f"({_TIME_TEXT[e.time]} {format_effect(e.effect)})" for e in action.effects]
        _dump_conjunction(":condition", conditions, out)
    else:
        _dump_conjunction(":precondition", [format_formula(c.formula) for c in action.conditions], out)
        effects = [format_effect(e.effect) for e in action.effects]
    _dump_conjunction(":effect", effects, out)
    out.write(f"{pad})\n")


def _dump_conjunction(keyword: str, items: Iterable[str], out: IO[str]) -> None:
    items = list(items)
    pad2, pad3 = _INDENT * 2, _INDENT * 3
    if not items:
        out.write(f"{pad2}{keyword} (and)\n")
        return
    out.write(f"{pad2}{keyword} (and\n")
    for item in items:
        out.write(f"{pad3}{item}\n")
    out.write(f"{pad2})\n")


# ---- problem ---------------------------------------------------------------------------------


def dump_problem(problem: Problem, out: IO[str]) -> None:
    """Writes ``problem`` as PDDL text to ``out``."""
    pad, pad2 = _INDENT, _INDENT * 2
    out.write(f"(define (problem {problem.name})\n")
    out.write(f"{pad}(:domain {problem.domain_name})\n")
    if problem.objects:
        out.write(f"{pad}(:objects\n")
        for line in _object_lines(problem.objects):
            out.write(f"{pad2}{line}\n")
        out.write(f"{pad})\n")
    out.write(f"{pad}(:init\n")
    for atom in problem.init_facts:
        out.write(f"{pad2}{format_atom(atom)}\n")
    for fluent, value in problem.init_fluents.items():
        out.write(f"{pad2}(= {format_expr(fluent)} {format_number(value)})\n")
    for timed in problem.timed_literals:
        out.write(f"{pad2}{format_timed_literal(timed)}\n")
    out.write(f"{pad})\n")
    if problem.goal is not None:
        out.write(f"{pad}(:goal {_multiline_formula(problem.goal, 1)})\n")
    if problem.metric is not None:
        out.write(f"{pad}(:metric {problem.metric.optimization} {format_expr(problem.metric.expr)})\n")
    out.write(")\n")


def write_problem(problem: Problem) -> str:
    """The PDDL text of ``problem``."""
    buffer = io.StringIO()
    dump_problem(problem, buffer)
    return buffer.getvalue()


def format_timed_literal(timed: TimedLiteral) -> str:
    literal = timed.literal
    if isinstance(literal, Assign):
        text = f"(= {format_expr(literal.fluent)} {format_expr(literal.expr)})"
    else:
        text = format_formula(literal)
    return f"(at {format_number(timed.time)} {text})"


def _object_lines(objects: Sequence[Tuple[str, str]]) -> List[str]:
    """One line per run of objects of the same type, in declaration order."""
    if all(type_name == "object" for _, type_name in objects):
        return [" ".join(name for name, _ in objects)]
    lines: List[str] = []
    run: List[str] = []
    for index, (name, type_name) in enumerate(objects):
        run.append(name)
        if index + 1 == len(objects) or objects[index + 1][1] != type_name:
            lines.append(" ".join(run) + f" - {type_name}")
            run = []
    return lines


def _multiline_formula(formula: Formula, depth: int) -> str:
    if isinstance(formula, And) and formula.operands:
        pad = _INDENT * (depth + 1)
        inner = "\n".join(pad + format_formula(f) for f in formula.operands)
        return f"(and\n{inner}\n{_INDENT * depth})"
    return format_formula(formula)
