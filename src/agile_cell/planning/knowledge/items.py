"""Knowledge items: plain dataclasses mirroring ROSPlan's KnowledgeItem (no ROS messages here).

A ``KnowledgeItem`` message is one of INSTANCE, FACT, FUNCTION, INEQUALITY or EXPRESSION (metric).
Here each kind is its own frozen dataclass. Names are lowercase once they are in the store.
Wildcards (used by REMOVE and queries, as in ROSPlan's comparator): an empty predicate/function
name matches any name, an empty argument matches any argument, and an empty argument tuple
matches any argument list.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import Optional, Tuple, Union

from agile_cell.planning.pddl.model import Comparison, Metric
from agile_cell.planning.pddl.operators import ASSIGN_OPS

__all__ = [
    "ASSIGN_OPS", "Fact", "FormulaGoal", "FunctionValue", "Goal", "Inequality", "Instance",
    "Knowledge", "Metric", "TimedKnowledge", "Update", "UpdateType",
]


class UpdateType(IntEnum):
    """KnowledgeUpdateService.update_type."""
    ADD_KNOWLEDGE = 0
    ADD_GOAL = 1
    REMOVE_KNOWLEDGE = 2
    REMOVE_GOAL = 3
    ADD_METRIC = 4
    REMOVE_METRIC = 5


@dataclass(frozen=True)
class Instance:
    """An object of the problem (KnowledgeItem INSTANCE). ``name == ""`` in a REMOVE: all of ``type``."""
    type: str
    name: str


@dataclass(frozen=True)
class Fact:
    """A ground proposition (KnowledgeItem FACT); ``is_negative`` marks it explicitly false."""
    predicate: str
    args: Tuple[str, ...] = ()
    is_negative: bool = False

    def __str__(self) -> str:
        text = "(" + " ".join((self.predicate,) + tuple(self.args)) + ")"
        return f"(not {text})" if self.is_negative else text


@dataclass(frozen=True)
class FunctionValue:
    """A ground numeric fluent and its value (KnowledgeItem FUNCTION).

    ``assign_op`` only matters in an ADD update: "assign" sets (or creates) the fluent,
    "increase"/"decrease" add/subtract ``value``, "scale-up"/"scale-down" multiply/divide by it.
    Values held by the store always have ``assign_op == "assign"``.
    """
    function: str
    args: Tuple[str, ...] = ()
    value: float = 0.0
    assign_op: str = "assign"

    def __str__(self) -> str:
        return "(= (" + " ".join((self.function,) + tuple(self.args)) + f") {self.value:g})"


@dataclass(frozen=True)
class Inequality:
    """A ground numeric comparison (KnowledgeItem INEQUALITY), used as a goal or in a query."""
    comparison: Comparison


@dataclass(frozen=True)
class FormulaGoal:
    """A goal that is neither a literal nor a comparison (or, imply, forall, exists, object equality).

    ROSPlan drops these (ROSPlan#318); the store keeps them as lowercase PDDL text, the problem
    writer copies the text into ``:goal`` and the ROS layer carries it as an EXPRESSION goal item
    whose ``attribute_name`` is the text.
    """
    text: str


@dataclass(frozen=True)
class TimedKnowledge:
    """A pending timed initial literal/fluent: ``item`` is applied when the clock reaches ``time_s``.

    A Fact with ``is_negative`` is applied as a removal, a positive Fact as an add, a FunctionValue
    as an assign. ``time_s`` is absolute (the store's clock).
    """
    time_s: float
    item: Union[Fact, FunctionValue]


Knowledge = Union[Instance, Fact, FunctionValue, Inequality, Metric, FormulaGoal]
Goal = Union[Fact, Inequality, FormulaGoal]


@dataclass(frozen=True)
class Update:
    """One knowledge update (a KnowledgeUpdateService request).

    ``initial_time_s > now`` in an ADD_KNOWLEDGE of a Fact/FunctionValue makes it a timed initial
    literal; in a REMOVE_KNOWLEDGE it removes the matching pending literal with that time.
    ``item`` may be None for REMOVE_METRIC.
    """
    update_type: UpdateType
    item: Optional[Knowledge]
    initial_time_s: float = 0.0
