"""The plan-execute-replan loop ROSPlan leaves to user scripts, as pure logic with injected steps.

A run repeats cycles until the goal holds: check the goal, generate the problem from the KB,
plan, parse, dispatch. A cycle that ends without the goal (no plan, a parse or dispatch failure,
a plan executed without reaching the goal) is followed by a replan, at most ``max_replans``
times. A cycle interrupted because the goals changed (``goals_changed()``) is followed by a new
cycle that does not count as a replan. A cycle that found no plan is followed by ``resense()``
(if given) before the replan: an incomplete sensed state is the usual cause, and planning the same
problem again would fail the same way. A run that uses up its replans reports ``gave_up``.
``report(CycleReport)`` is called at every phase change.
The ROS node (``ros/planning_loop_node.py``) provides the steps as service calls.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from typing import Callable, Optional, Protocol

from agile_cell.planning.errors import PlanningError

_log = logging.getLogger(__name__)

PHASE_GENERATING = "generating"
PHASE_PLANNING = "planning"
PHASE_PARSING = "parsing"
PHASE_DISPATCHING = "dispatching"
PHASE_DONE = "done"
PHASE_FAILED = "failed"


class LoopStepError(PlanningError):
    """A step of the loop could not be carried out (e.g. a service is gone); the cycle fails."""


@dataclass(frozen=True)
class PlanOutcome:
    """What planning gave: ``found``, the plan's makespan and how long planning took (wall s)."""
    found: bool
    makespan_s: float = 0.0
    planning_time_s: float = 0.0
    message: str = ""


@dataclass(frozen=True)
class DispatchOutcome:
    """What dispatching gave (DispatchService's ``success`` and ``goal_achieved``)."""
    success: bool
    goal_achieved: bool
    message: str = ""


@dataclass(frozen=True)
class CycleReport:
    """One cycle's state (fields of agile_cell/PlanningCycle). ``cycle`` is 0 for the first plan."""
    cycle: int
    phase: str
    plan_found: bool = False
    plan_makespan_s: float = 0.0
    planning_time_s: float = 0.0
    dispatch_success: bool = False
    goal_achieved: bool = False
    message: str = ""
    replanning: bool = False
    gave_up: bool = False


@dataclass(frozen=True)
class RunOutcome:
    """How a run ended: ``goal_achieved``, the number of cycles, replans and a message."""
    goal_achieved: bool
    cycles: int
    replans: int
    message: str
    stopped: bool = False


class LoopSteps(Protocol):
    """The steps of a cycle. Each may raise LoopStepError (the cycle then fails)."""

    def goal_holds(self) -> bool:
        """True if every goal holds in the KB now (no goals: True)."""

    def generate(self) -> None:
        """Write the problem from the KB's current state."""

    def plan(self) -> PlanOutcome:
        """Plan for the problem just generated."""

    def parse(self) -> None:
        """Parse the plan just found (publishes it to the dispatcher)."""

    def dispatch(self) -> DispatchOutcome:
        """Execute the parsed plan; blocks until it ends."""


class PlanningLoop:
    """Run cycles of ``steps`` until the goal holds or ``max_replans`` replans failed.

    ``goals_changed()`` is asked after a dispatch and after planning: True means the goals changed
    since the cycle began (the node cancels the dispatch when that happens). ``should_stop()``
    ends the run between steps.
    """

    def __init__(self, steps: LoopSteps, max_replans: int = 10,
                 report: Optional[Callable[[CycleReport], None]] = None,
                 goals_changed: Callable[[], bool] = lambda: False,
                 should_stop: Callable[[], bool] = lambda: False,
                 clock: Callable[[], float] = time.monotonic,
                 resense: Optional[Callable[[], None]] = None):
        if max_replans < 0:
            raise ValueError("max_replans must be >= 0")
        self.steps = steps
        self.max_replans = max_replans
        self.report = report or (lambda _report: None)
        self.goals_changed = goals_changed
        self.should_stop = should_stop
        self.clock = clock
        self.resense = resense

    def run(self) -> RunOutcome:
        """Cycles until done; never raises for step failures (they end or repeat a cycle)."""
        cycle = 0
        replans = 0
        while True:
            if self.should_stop():
                return RunOutcome(False, cycle, replans, "stopped", stopped=True)
            report = CycleReport(cycle=cycle, phase=PHASE_GENERATING)
            outcome = self._cycle(report)
            if outcome.goal_achieved:
                self.report(replace(outcome, phase=PHASE_DONE))
                return RunOutcome(True, cycle + 1, replans, outcome.message)
            if self.should_stop():
                self.report(replace(outcome, phase=PHASE_FAILED, message=outcome.message + "; stopped"))
                return RunOutcome(False, cycle + 1, replans, "stopped", stopped=True)
            if self.goals_changed():
                self.report(replace(outcome, phase=PHASE_FAILED,
                                    message=outcome.message + "; goals changed: new cycle"))
                cycle += 1
                continue
            if replans >= self.max_replans:
                message = f"{outcome.message}; giving up after {replans} replan(s)"
                self.report(replace(outcome, phase=PHASE_FAILED, message=message, gave_up=True))
                return RunOutcome(False, cycle + 1, replans, message)
            if not outcome.plan_found and self.resense is not None:
                try:
                    self.resense()
                except LoopStepError as error:
                    _log.warning("cycle %d: re-sensing failed: %s", cycle, error)
            self.report(replace(outcome, phase=PHASE_FAILED, message=outcome.message + "; replanning",
                                replanning=True))
            replans += 1
            cycle += 1

    def _cycle(self, report: CycleReport) -> CycleReport:
        """One cycle; returns its final report (goal_achieved set when the goal holds)."""
        try:
            self.report(report)
            if self.steps.goal_holds():
                return replace(report, goal_achieved=True, message="the goal holds")
            self.steps.generate()
            report = replace(report, phase=PHASE_PLANNING)
            self.report(report)
            started = self.clock()
            planned = self.steps.plan()
            report = replace(report, plan_found=planned.found, plan_makespan_s=planned.makespan_s,
                             planning_time_s=planned.planning_time_s or self.clock() - started)
            if not planned.found:
                return replace(report, message=f"no plan: {planned.message}" if planned.message else "no plan")
            if self.goals_changed():
                return replace(report, message="goals changed while planning")
            report = replace(report, phase=PHASE_PARSING)
            self.report(report)
            self.steps.parse()
            report = replace(report, phase=PHASE_DISPATCHING)
            self.report(report)
            dispatched = self.steps.dispatch()
        except LoopStepError as error:
            _log.warning("cycle %d: %s", report.cycle, error)
            return replace(report, message=str(error))
        report = replace(report, dispatch_success=dispatched.success, goal_achieved=dispatched.goal_achieved)
        if dispatched.goal_achieved:
            return replace(report, message="goal achieved")
        what = "plan executed but the goal does not hold" if dispatched.success else "dispatch failed"
        return replace(report, message=f"{what}: {dispatched.message}" if dispatched.message else what)
