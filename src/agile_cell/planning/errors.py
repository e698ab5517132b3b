"""Exception base of the planning subpackage."""


class PlanningError(Exception):
    """Base class of every error raised by agile_cell.planning."""


class PddlError(PlanningError):
    """A PDDL text could not be parsed or is inconsistent (unknown type, predicate, arity...)."""


class KnowledgeError(PlanningError):
    """A knowledge-base update or query is invalid (unknown predicate, wrong arity or type...)."""


class PlannerError(PlanningError):
    """The planner could not be run (missing binary, bad command template)."""


class PlanParseError(PlanningError):
    """A plan text could not be parsed."""


class ValidationError(PlanningError):
    """An expression or condition cannot be evaluated (undefined fluent, unbound variable, division by zero)."""
