"""The plan-execute-replan loop ROSPlan leaves to user scripts, as pure logic with injected steps.

A run repeats cycles until the goal holds: check the goal, generate the problem from the KB,
plan, parse, dispatch. A cycle that ends without the goal (no plan, a parse or dispatch failure,
a plan executed without reaching the goal) is followed by a replan, at most ``max_replans``
times. A cycle interrupted because the goals changed (``goals_changed()``) is followed by a new
cycle that does not count as a replan; so is one interrupted because the sensed world changed in a
way the plan relies on (``world_changed()``: continuous sensing, e.g. a part the plan picks is gone).
A cycle that found no plan is followed by ``resense()``
(if given) before the replan: an incomplete sensed state is the usual cause, and planning the same
problem again would fail the same way; when the re-sensed problem is the same text as the last one
without a plan, the run gives up at once (the same failure would repeat). A run that uses up its
replans reports ``gave_up``.
A cycle that fails because a peer's service is gone (``PeerLostError``: the node died) is not the
plan's fault and uses up no replan: the loop waits for the peer to come back (``wait_for_peer``,
e.g. a respawned planner), re-senses and starts a new cycle; a peer that does not come back, or is
lost more than ``max_peer_losses`` times, ends the run (``gave_up``, naming the node).
``report(CycleReport)`` is called at every phase change; the failed report of a cycle that another
follows carries its typed ``cause`` (:class:`~agile_cell.planning.outcomes.ReplanCause`).
The ROS node (``ros/planning_loop_node.py``) provides the steps as service calls.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Optional, Protocol

from agile_cell.planning.errors import PlanningError
from agile_cell.planning.outcomes import ReplanCause
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.plan import parse_plan_text
from agile_cell.planning.reachability import diagnose_unreachable

_log = logging.getLogger(__name__)

PHASE_GENERATING = "generating"
PHASE_PLANNING = "planning"
PHASE_PARSING = "parsing"
PHASE_DISPATCHING = "dispatching"
PHASE_DONE = "done"
PHASE_FAILED = "failed"


class LoopStepError(PlanningError):
    """A step of the loop could not be carried out; the cycle fails."""


class PeerLostError(LoopStepError):
    """A step failed because the service it calls is gone (its node died); ``service`` names it."""

    def __init__(self, service: str, message: str) -> None:
        super().__init__(message)
        self.service = service


def node_of_service(service: str) -> str:
    """The node that provides ``service`` by the ROSPlan naming rule (``/node/service``)."""
    head, _, _ = service.rstrip("/").rpartition("/")
    return head or service


@dataclass(frozen=True)
class PlanOutcome:
    """What planning gave: ``found``, the plan's makespan and how long planning took (wall s)."""
    found: bool
    makespan_s: float = 0.0
    planning_time_s: float = 0.0
    message: str = ""


@dataclass(frozen=True)
class DispatchOutcome:
    """What dispatching gave (DispatchService's ``success`` and ``goal_achieved``; ``action_failed``:
    an action reported ACTION_FAILED or PRECONDITION_FALSE during it)."""
    success: bool
    goal_achieved: bool
    message: str = ""
    action_failed: bool = False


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
    lost_service: str = ""
    cause: Optional[ReplanCause] = None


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

    def generate(self) -> Optional[str]:
        """Write the problem from the KB's current state; its text if known (None: not known)."""

    def plan(self) -> PlanOutcome:
        """Plan for the problem just generated."""

    def parse(self) -> None:
        """Parse the plan just found (publishes it to the dispatcher)."""

    def dispatch(self) -> DispatchOutcome:
        """Execute the parsed plan; blocks until it ends."""


class PlanningLoop:
    """Run cycles of ``steps`` until the goal holds or ``max_replans`` replans failed.

    ``goals_changed()`` is asked after a dispatch and after planning: True means the goals changed
    since the cycle began (the node cancels the dispatch when that happens); ``world_changed()`` the
    same for a change of the sensed world the plan relies on. ``should_stop()``
    ends the run between steps.
    """

    def __init__(self, steps: LoopSteps, max_replans: int = 10,
                 report: Optional[Callable[[CycleReport], None]] = None,
                 goals_changed: Callable[[], bool] = lambda: False,
                 world_changed: Callable[[], bool] = lambda: False,
                 should_stop: Callable[[], bool] = lambda: False,
                 clock: Callable[[], float] = time.monotonic,
                 resense: Optional[Callable[[], None]] = None,
                 wait_for_peer: Optional[Callable[[str], bool]] = None, max_peer_losses: int = 5):
        if max_replans < 0:
            raise ValueError("max_replans must be >= 0")
        self.steps = steps
        self.max_replans = max_replans
        self.report = report or (lambda _report: None)
        self.goals_changed = goals_changed
        self.world_changed = world_changed
        self.should_stop = should_stop
        self.clock = clock
        self.resense = resense
        self._problem: Optional[str] = None        # the text of the last problem generated
        self._unsolved: Optional[str] = None       # that of the last one without a plan
        self.wait_for_peer = wait_for_peer
        self.max_peer_losses = max_peer_losses

    def _resense(self, cycle: int) -> None:
        if self.resense is None:
            return
        try:
            self.resense()
        except LoopStepError as error:
            _log.warning("cycle %d: re-sensing failed: %s", cycle, error)

    def run(self) -> RunOutcome:
        """Cycles until done; never raises for step failures (they end or repeat a cycle)."""
        cycle = 0
        replans = 0
        peer_losses = 0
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
                self.report(replace(outcome, phase=PHASE_FAILED, cause=ReplanCause.GOALS_CHANGED,
                                    message=outcome.message + "; goals changed: new cycle"))
                cycle += 1
                continue
            if self.world_changed():
                self.report(replace(outcome, phase=PHASE_FAILED, cause=ReplanCause.WORLD_CHANGED,
                                    message=outcome.message + "; the sensed world changed: new cycle"))
                cycle += 1
                continue
            if outcome.lost_service:
                peer_losses += 1
                node = node_of_service(outcome.lost_service)
                back = (self.wait_for_peer is not None and peer_losses <= self.max_peer_losses
                        and self.wait_for_peer(outcome.lost_service))
                if not back:
                    why = "lost too often" if peer_losses > self.max_peer_losses else "did not come back"
                    message = f"{outcome.message}; {node} {why}: giving up"
                    self.report(replace(outcome, phase=PHASE_FAILED, message=message, gave_up=True))
                    return RunOutcome(False, cycle + 1, replans, message)
                self._resense(cycle)
                self.report(replace(outcome, phase=PHASE_FAILED, cause=ReplanCause.PEER_LOST,
                                    message=f"{outcome.message}; {node} is back: new cycle (not a replan)"))
                cycle += 1
                continue
            if replans >= self.max_replans:
                message = f"{outcome.message}; giving up after {replans} replan(s)"
                self.report(replace(outcome, phase=PHASE_FAILED, message=message, gave_up=True))
                return RunOutcome(False, cycle + 1, replans, message)
            if not outcome.plan_found and self._problem is not None and self._problem == self._unsolved:
                message = (f"{outcome.message}; the re-sensed problem is the same as the last one without a plan: "
                           f"giving up after {replans} replan(s)")
                self.report(replace(outcome, phase=PHASE_FAILED, message=message, gave_up=True))
                return RunOutcome(False, cycle + 1, replans, message)
            if not outcome.plan_found:
                self._unsolved = self._problem
                self._resense(cycle)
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
            self._problem = self.steps.generate()
            report = replace(report, phase=PHASE_PLANNING)
            self.report(report)
            started = self.clock()
            planned = self.steps.plan()
            report = replace(report, plan_found=planned.found, plan_makespan_s=planned.makespan_s,
                             planning_time_s=planned.planning_time_s or self.clock() - started)
            if not planned.found:
                return replace(report, cause=ReplanCause.NO_PLAN,
                               message=f"no plan: {planned.message}" if planned.message else "no plan")
            if self.goals_changed():
                return replace(report, cause=ReplanCause.GOALS_CHANGED, message="goals changed while planning")
            if self.world_changed():
                return replace(report, cause=ReplanCause.WORLD_CHANGED,
                               message="the sensed world changed while planning")
            report = replace(report, phase=PHASE_PARSING)
            self.report(report)
            self.steps.parse()
            report = replace(report, phase=PHASE_DISPATCHING)
            self.report(report)
            dispatched = self.steps.dispatch()
        except PeerLostError as error:
            _log.warning("cycle %d: %s", report.cycle, error)
            return replace(report, message=str(error), lost_service=error.service, cause=ReplanCause.PEER_LOST)
        except LoopStepError as error:
            _log.warning("cycle %d: %s", report.cycle, error)
            return replace(report, message=str(error), cause=ReplanCause.STEP_FAILED)
        report = replace(report, dispatch_success=dispatched.success, goal_achieved=dispatched.goal_achieved)
        if dispatched.goal_achieved:
            return replace(report, message="goal achieved")
        what = "plan executed but the goal does not hold" if dispatched.success else "dispatch failed"
        return replace(report, cause=dispatch_cause(dispatched),
                       message=f"{what}: {dispatched.message}" if dispatched.message else what)


def dispatch_cause(dispatched: DispatchOutcome) -> ReplanCause:
    """The cause of a replan after a dispatch that did not achieve the goal."""
    if dispatched.success:
        return ReplanCause.GOAL_NOT_ACHIEVED
    return ReplanCause.ACTION_FAILED if dispatched.action_failed else ReplanCause.DISPATCH_FAILED


def plan_makespan_s(text: str) -> float:
    """The makespan of a plan's text (0 when it cannot be read: the dispatcher refuses such a plan)."""
    try:
        return parse_plan_text(text).makespan
    except PlanningError:
        return 0.0


def no_plan_diagnosis(domain_path: str, problem_path: Path) -> str:
    """Why the problem has no plan, to append to the cycle's message: which goals it cannot reach and
    the facts behind them ("" without a domain or problem file)."""
    if not domain_path or not problem_path.is_file():
        return ""
    try:
        domain = load_domain(domain_path)
        diagnosis = diagnose_unreachable(domain, load_problem(problem_path, domain))
    except (PlanningError, OSError) as error:
        return f" (no diagnosis: {error})"
    return f" ({diagnosis.message})"


def cycle_line(report: CycleReport) -> str:
    """The log line of a cycle's phase."""
    details = ""
    if report.plan_found:
        details = f" (plan makespan {report.plan_makespan_s:.3f} s, planned in {report.planning_time_s:.2f} s)"
    return f"cycle {report.cycle} {report.phase}{details}" + (f": {report.message}" if report.message else "")
