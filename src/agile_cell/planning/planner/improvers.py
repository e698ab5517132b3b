"""The planner core's extension point for domain-specific plan improvers.

The portfolio (``anytime``) knows no domain. A model that has a better way to shorten its plans
than more planner seeds (a local search over its action order, say) supplies a
:class:`PlanImprover`: an object that says which domains it recognises and improves a valid plan
within a wall budget. The planner interface loads the improvers its ``~plan_improvers`` parameter
names, as ``"package.module:attribute"`` specs, with :func:`load_improvers`; the first that
recognises a problem's domain gets the last part of the budget. Pure Python, no ROS.
"""
from __future__ import annotations

import importlib
import re
from typing import Callable, Optional, Protocol, Sequence, Tuple, runtime_checkable

from agile_cell.planning.errors import PlanningError
from agile_cell.planning.pddl.model import Domain, Problem
from agile_cell.planning.plan import Plan

Validator = Callable[[Plan], object]  # returns an object with .valid (and .reason, .metric_value)
_DOTTED = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$")
_NAME = re.compile(r"^[A-Za-z_]\w*$")


@runtime_checkable
class PlanImprover(Protocol):
    """Shortens valid plans of the domains it recognises.

    ``improve`` gets a plan ``validate`` accepts and returns a plan at least as good (``plan``
    itself when it finds nothing better) within about ``budget_s`` wall seconds; the portfolio
    validates what it returns again and keeps it only if it is valid and better.
    """
    name: str

    def recognises(self, domain: Domain) -> bool:
        """True for the domains this improver handles."""

    def improve(self, plan: Plan, domain: Domain, problem: Problem, validate: Validator, budget_s: float) -> Plan:
        """A plan at least as good as ``plan``, found within ``budget_s`` wall seconds."""


class ImproverLoadError(PlanningError):
    """A ``module:attribute`` spec does not name a loadable PlanImprover; ``spec`` and ``reason`` say why."""

    def __init__(self, spec: str, reason: str) -> None:
        self.spec, self.reason = spec, " ".join(reason.split())  # one line, whatever the import said
        super().__init__(f"plan improver {spec!r}: {self.reason}")


def load_improver(spec: str) -> PlanImprover:
    """The object ``spec`` (``"package.module:attribute"``) names, imported with importlib.

    Raises:
        ImproverLoadError: the spec is malformed, the module cannot be imported, it has no such
            attribute, or the attribute is not a PlanImprover instance.
    """
    module_name, colon, attribute = spec.strip().partition(":")
    if not colon or not _DOTTED.match(module_name) or not _NAME.match(attribute):
        raise ImproverLoadError(spec, "is not 'package.module:attribute'")
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise ImproverLoadError(spec, f"cannot import {module_name}: {error}") from None
    improver = getattr(module, attribute, None)
    if improver is None:
        raise ImproverLoadError(spec, f"{module_name} has no attribute {attribute}")
    if isinstance(improver, type) or not isinstance(improver, PlanImprover) or not isinstance(improver.name, str):
        raise ImproverLoadError(spec, "is not a PlanImprover instance (name, recognises(domain), improve(...))")
    return improver


def load_improvers(specs: Sequence[str]) -> Tuple[PlanImprover, ...]:
    """The improvers ``specs`` name, in order (blank specs skipped). Raises ImproverLoadError."""
    return tuple(load_improver(spec) for spec in specs if spec.strip())


def improver_for(improvers: Sequence[PlanImprover], domain: Domain) -> Optional[PlanImprover]:
    """The first of ``improvers`` that recognises ``domain``, or None."""
    return next((improver for improver in improvers if improver.recognises(domain)), None)
