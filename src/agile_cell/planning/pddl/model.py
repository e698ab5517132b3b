"""PDDL 2.1 abstract syntax: the data every planning module shares.

All names are stored lowercase (PDDL is case-insensitive); the parser lowercases on input.
Formulas and expressions are small frozen dataclasses, so they hash and compare by value.
Time specifiers of durative conditions/effects are "start", "end" or "all" (over all);
conditions/effects of a plain ``:action`` use "start" and the action has ``durative=False``.
A type written ``(either t1 t2)`` in a parameter list is stored as the string "(either t1 t2)";
``either_members`` splits it and ``Domain.is_subtype`` understands it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple, Union

# ---- expressions -------------------------------------------------------------------------


@dataclass(frozen=True)
class Num:
    """A numeric constant."""
    value: float


@dataclass(frozen=True)
class FluentRef:
    """A numeric fluent term, e.g. ``(abs_x_position ?loc)``; args are variables (``?x``) or objects."""
    name: str
    args: Tuple[str, ...] = ()


@dataclass(frozen=True)
class BinOp:
    """``(op lhs rhs)`` with op in + - * /."""
    op: str
    lhs: "Expr"
    rhs: "Expr"


@dataclass(frozen=True)
class Neg:
    """Unary minus ``(- e)``."""
    operand: "Expr"


@dataclass(frozen=True)
class Special:
    """``?duration``, ``total-time`` or ``#t``: name is "?duration", "total-time" or "#t"."""
    name: str


Expr = Union[Num, FluentRef, BinOp, Neg, Special]

# ---- formulas ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Atom:
    """A predicate application ``(pred a1 a2)``; args are variables (``?x``) or objects."""
    predicate: str
    args: Tuple[str, ...] = ()


@dataclass(frozen=True)
class Not:
    operand: "Formula"


@dataclass(frozen=True)
class And:
    operands: Tuple["Formula", ...]


@dataclass(frozen=True)
class Or:
    operands: Tuple["Formula", ...]


@dataclass(frozen=True)
class Imply:
    antecedent: "Formula"
    consequent: "Formula"


@dataclass(frozen=True)
class Equals:
    """Object equality ``(= ?a ?b)`` between two terms (requires :equality)."""
    lhs: str
    rhs: str


@dataclass(frozen=True)
class Comparison:
    """Numeric comparison ``(op lhs rhs)`` with op in < <= = >= >."""
    op: str
    lhs: Expr
    rhs: Expr


@dataclass(frozen=True)
class Quantified:
    """``(forall|exists (?v - t ...) body)``."""
    quantifier: str
    variables: Tuple[Tuple[str, str], ...]
    body: "Formula"


Formula = Union[Atom, Not, And, Or, Imply, Equals, Comparison, Quantified]

# ---- effects -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Assign:
    """Numeric effect ``(op fluent expr)`` with op in assign increase decrease scale-up scale-down."""
    op: str
    fluent: FluentRef
    expr: Expr


@dataclass(frozen=True)
class TimedCondition:
    """A condition of an action with its time specifier ("start", "end" or "all")."""
    time: str
    formula: Formula


@dataclass(frozen=True)
class TimedEffect:
    """An effect literal (Atom, Not(Atom)) or Assign with its time specifier ("start" or "end")."""
    time: str
    effect: Union[Atom, Not, Assign]


@dataclass(frozen=True)
class DurationConstraint:
    """``(op ?duration expr)`` with op in = <= >= ; time is "start" (normal) or "end"."""
    op: str
    expr: Expr
    time: str = "start"

# ---- domain and problem ------------------------------------------------------------------

TypedList = List[Tuple[str, str]]  # [(name, type)], untyped -> "object"


def either_type(members: Tuple[str, ...]) -> str:
    """The stored spelling of ``(either m1 m2 ...)``; a single member is returned as is."""
    if len(members) == 1:
        return members[0]
    return "(either " + " ".join(members) + ")"


def either_members(type_name: str) -> Tuple[str, ...]:
    """The member types of an ``(either ...)`` type string, or ``(type_name,)`` for a plain type."""
    text = type_name.strip()
    if text.startswith("(either") and text.endswith(")"):
        return tuple(text[len("(either"):-1].split())
    return (text,)


@dataclass
class Predicate:
    name: str
    params: TypedList = field(default_factory=list)


@dataclass
class Function:
    name: str
    params: TypedList = field(default_factory=list)
    return_type: str = "number"


@dataclass
class Action:
    """A durative action (``durative=True``) or a plain ``:action`` (conditions/effects at "start")."""
    name: str
    params: TypedList = field(default_factory=list)
    duration: List[DurationConstraint] = field(default_factory=list)
    conditions: List[TimedCondition] = field(default_factory=list)
    effects: List[TimedEffect] = field(default_factory=list)
    durative: bool = True

    def conditions_at(self, time: str) -> List[Formula]:
        """The condition formulas with time specifier ``time`` ("start", "end" or "all")."""
        return [c.formula for c in self.conditions if c.time == time]

    def effects_at(self, time: str) -> List[Union[Atom, Not, Assign]]:
        """The effects with time specifier ``time`` ("start" or "end")."""
        return [e.effect for e in self.effects if e.time == time]


@dataclass
class Domain:
    name: str
    requirements: List[str] = field(default_factory=list)
    types: Dict[str, str] = field(default_factory=dict)  # type -> parent type ("object" at the root)
    constants: TypedList = field(default_factory=list)
    predicates: List[Predicate] = field(default_factory=list)
    functions: List[Function] = field(default_factory=list)
    actions: List[Action] = field(default_factory=list)

    def action(self, name: str) -> Optional[Action]:
        name = name.lower()
        return next((a for a in self.actions if a.name == name), None)

    def predicate(self, name: str) -> Optional[Predicate]:
        name = name.lower()
        return next((p for p in self.predicates if p.name == name), None)

    def function(self, name: str) -> Optional[Function]:
        name = name.lower()
        return next((f for f in self.functions if f.name == name), None)

    def is_subtype(self, child: str, ancestor: str) -> bool:
        """True if ``child`` equals ``ancestor`` or descends from it ("object" is the root).

        Either ``child`` or ``ancestor`` may be an ``(either ...)`` type: a child either-type must fit
        with every member, an ancestor either-type with at least one member.
        """
        child, ancestor = child.lower(), ancestor.lower()
        child_members, ancestor_members = either_members(child), either_members(ancestor)
        if len(child_members) > 1 or len(ancestor_members) > 1:
            return all(any(self.is_subtype(c, a) for a in ancestor_members) for c in child_members)
        seen = set()
        while child not in seen:
            if child == ancestor or ancestor == "object":
                return True
            seen.add(child)
            parent = self.types.get(child)
            if parent is None:
                return False
            child = parent
        return False

    def type_names(self) -> List[str]:
        """Every declared type plus "object"."""
        return ["object"] + [t for t in self.types if t != "object"]

    def type_ancestors(self, type_name: str) -> List[str]:
        """``type_name`` followed by its ancestors up to and including "object"."""
        chain, current = [], type_name.lower()
        while current not in chain:
            chain.append(current)
            if current == "object":
                break
            current = self.types.get(current, "object")
        if chain[-1] != "object":
            chain.append("object")
        return chain

    def constant_type(self, name: str) -> Optional[str]:
        name = name.lower()
        return next((t for n, t in self.constants if n == name), None)


@dataclass
class TimedLiteral:
    """A timed initial literal or fluent: ``(at t (p a))``, ``(at t (not (p a)))`` or ``(at t (= (f a) v))``."""
    time: float
    literal: Union[Atom, Not, Assign]


@dataclass
class Metric:
    optimization: str  # "minimize" or "maximize"
    expr: Expr


@dataclass
class Problem:
    name: str
    domain_name: str
    objects: TypedList = field(default_factory=list)
    init_facts: List[Atom] = field(default_factory=list)
    init_fluents: Dict[FluentRef, float] = field(default_factory=dict)  # ground FluentRef -> value
    timed_literals: List[TimedLiteral] = field(default_factory=list)
    goal: Optional[Formula] = None
    metric: Optional[Metric] = None

    def goal_atoms(self) -> List[Atom]:
        """The atoms the goal requires: those of its top-level conjunction (or the goal itself)."""
        return _conjunct_atoms(self.goal)


def _conjunct_atoms(formula: Optional[Formula]) -> List[Atom]:
    if isinstance(formula, Atom):
        return [formula]
    if isinstance(formula, And):
        return [atom for operand in formula.operands for atom in _conjunct_atoms(operand)]
    return []
