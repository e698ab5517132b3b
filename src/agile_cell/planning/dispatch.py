"""Plan dispatch logic (ROSPlan's esterel and simple dispatchers) with an injectable clock.

The dispatcher never sleeps and never talks to ROS: the node calls ``tick()`` periodically (ROSPlan
ticks at 10 Hz), forwards action feedback with ``on_feedback(action_id, status)`` and publishes
what the callbacks are given. Differences from ROSPlan, all deliberate:

* ACTION_FAILED (10) ends the dispatch with ``success=False`` (ROSPlan's esterel dispatcher never
  recognises it and hangs; PR #313).
* A false precondition ends the dispatch with "precondition false: ..." instead of waiting forever
  (ROSPlan#224); ``precondition_wait_s`` allows waiting up to that long first.
* Per-action timeouts are on by default: an action running longer than
  ``planned duration x per_action_timeout_factor + per_action_timeout_margin_s`` (plus
  ``extra_margin_s[operator]``, for operators that may wait on the world, e.g. a quality-control check
  waiting out a sensor blackout) fails the dispatch.
* SUCCEEDED is accepted even if ENABLED was never received.
* With ``deadline_s`` (see ``dispatch_deadline_s``) the whole dispatch fails once it has run that long,
  whatever the actions report: a service call that dispatches must never block its caller unboundedly.
  Malformed plans (cycles, NaN or negative durations: ``esterel.graph_defect``, ``plan.plan_defect``)
  are refused by the node before a dispatcher is made.
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Callable, Dict, List, Mapping, NamedTuple, Optional, Sequence, Set, Tuple, Union

from agile_cell.planning.esterel import (ACTION_END, ACTION_START, NODE_ACTIVE, NODE_CANCELLED, NODE_COMPLETED,
                                         NODE_FAILED, NODE_PENDING, PLAN_START, START_END_ACTION_EDGE,
                                         EsterelGraph)
from agile_cell.planning.outcomes import DispatchStatus
from agile_cell.planning.plan import Plan, PlannedAction

# ActionFeedback.msg status constants (post ROSPlan PR #285)
ACTION_PRECONDITION_FALSE = 0
ACTION_ENABLED = 1
ACTION_DISPATCHED_TO_GOAL_STATE = 1
ACTION_SUCCEEDED_TO_GOAL_STATE = 2
ACTION_DISPATCHED_TO_START_STATE = 3
ACTION_SUCCEEDED_TO_START_STATE = 4
ACTION_FAILED = 10

#: Slack allowed on time bounds (ROSPlan's 0.001 epsilon bound itself).
BOUND_TOLERANCE_S = 0.001

ConditionResult = Union[bool, Tuple[bool, str]]
ConditionsFn = Callable[[PlannedAction], ConditionResult]


class ExecutedAction(NamedTuple):
    """When an action ran, in seconds since the dispatch started; ``end_s`` is None if it never ended."""
    action_id: int
    start_s: float
    end_s: Optional[float]


@dataclass(frozen=True)
class DispatchResult:
    """How a dispatch ended.

    ``goal_achieved`` is None: only the knowledge base can tell (the node queries it).
    ``failed_action_id`` names the action that failed, timed out or had a false precondition.
    """
    status: DispatchStatus
    reason: str
    executed: List[ExecutedAction]
    goal_achieved: Optional[bool] = None
    failed_action_id: Optional[int] = None
    elapsed_s: float = 0.0

    @property
    def success(self) -> bool:
        """Every action succeeded."""
        return self.status is DispatchStatus.SUCCEEDED


@dataclass
class _ActionRun:
    dispatched_at: Optional[float] = None
    enabled: bool = False
    ended_at: Optional[float] = None
    succeeded: bool = False
    failed: bool = False
    cancelled: bool = False
    false_since: Optional[float] = None


def _condition_outcome(result: ConditionResult) -> Tuple[bool, str]:
    if isinstance(result, tuple):
        return bool(result[0]), str(result[1])
    return bool(result), ""


def parse_extra_margins(entries: Sequence[str]) -> Dict[str, float]:
    """``("goto_waypoint:40", ...)`` -> ``{"goto_waypoint": 40.0}``: extra timeout margin (s) per operator.

    Raises:
        ValueError: an entry is not ``operator:seconds`` with a finite, non-negative number, or an
            operator is named twice.
    """
    margins: Dict[str, float] = {}
    for entry in entries:
        name, sep, value = str(entry).partition(":")
        name = name.strip().lower()
        try:
            seconds_ = float(value) if sep else math.nan
        except ValueError:
            seconds_ = math.nan
        if not name or not math.isfinite(seconds_) or seconds_ < 0:
            raise ValueError(f"{entry!r} is not operator:seconds (a finite number >= 0)")
        if name in margins:
            raise ValueError(f"operator {name!r} is named twice")
        margins[name] = seconds_
    return margins


def dispatch_deadline_s(actions: Sequence[PlannedAction], per_action_timeout_factor: float,
                        per_action_timeout_margin_s: float, precondition_wait_s: float,
                        lower_bounds_s: Sequence[float] = (),
                        extra_margin_s: Optional[Mapping[str, float]] = None) -> float:
    """A bound on how long a dispatch of ``actions`` can legitimately take (seconds): the latest
    planned start, plus every action's timeout (with its operator's extra margin) and precondition
    wait, plus every finite edge lower bound, as if nothing overlapped. Generous, but finite for any
    well-formed plan."""
    extra = extra_margin_s or {}
    total = max((a.start_s for a in actions), default=0.0)
    total += sum(a.duration_s * per_action_timeout_factor + per_action_timeout_margin_s + extra.get(a.name, 0.0)
                 + precondition_wait_s for a in actions)
    total += sum(b for b in lower_bounds_s if math.isfinite(b))
    return max(total, 1.0)


class _DispatcherBase:
    """Feedback, timeouts, cancel and results shared by both dispatchers."""

    def __init__(self, actions: Tuple[PlannedAction, ...], clock: Callable[[], float],
                 dispatch_fn: Callable[[PlannedAction], None], check_conditions_fn: ConditionsFn,
                 per_action_timeout_factor: float = 2.0, timeouts_enabled: bool = True,
                 per_action_timeout_margin_s: float = 5.0, precondition_wait_s: float = 0.0,
                 cancel_fn: Optional[Callable[[PlannedAction], None]] = None,
                 deadline_s: Optional[float] = None, extra_margin_s: Optional[Mapping[str, float]] = None):
        extra = dict(extra_margin_s or {})
        if not (per_action_timeout_factor > 0 and per_action_timeout_margin_s >= 0 and precondition_wait_s >= 0
                and all(math.isfinite(v) and v >= 0 for v in extra.values())):
            raise ValueError("timeout factor must be > 0, margins and precondition wait >= 0")
        if deadline_s is not None and not deadline_s > 0:
            raise ValueError("deadline_s must be > 0 (or None)")
        self.actions = {a.action_id: a for a in actions}
        self.clock = clock
        self.dispatch_fn = dispatch_fn
        self.check_conditions_fn = check_conditions_fn
        self.cancel_fn = cancel_fn
        self.per_action_timeout_factor = per_action_timeout_factor
        self.per_action_timeout_margin_s = per_action_timeout_margin_s
        self.extra_margin_s = extra
        self.timeouts_enabled = timeouts_enabled
        self.precondition_wait_s = precondition_wait_s
        self.deadline_s = deadline_s
        self.runs: Dict[int, _ActionRun] = {a: _ActionRun() for a in self.actions}
        self.dispatch_order: List[int] = []
        self.started_at: Optional[float] = None
        self.result: Optional[DispatchResult] = None
        self._lock = threading.RLock()

    @property
    def done(self) -> bool:
        return self.result is not None

    # -- feedback -------------------------------------------------------------------------------
    def on_feedback(self, action_id: int, status: int, message: str = "") -> bool:
        """Record an ActionFeedback; returns False if it was ignored (unknown or undispatched action)."""
        with self._lock:
            run = self.runs.get(action_id)
            if run is None or run.dispatched_at is None or self.result is not None:
                return False
            if run.ended_at is not None:
                return False
            now = self.clock()
            if status in (ACTION_ENABLED, ACTION_DISPATCHED_TO_START_STATE, ACTION_SUCCEEDED_TO_START_STATE):
                run.enabled = True
            elif status == ACTION_SUCCEEDED_TO_GOAL_STATE:
                run.enabled, run.succeeded, run.ended_at = True, True, now
            elif status in (ACTION_FAILED, ACTION_PRECONDITION_FALSE):
                run.failed, run.ended_at = True, now
                what = "failed" if status == ACTION_FAILED else "reported precondition false"
                detail = f": {message}" if message else ""
                self._finish(DispatchStatus.ACTION_FAILED, f"action {self._describe(action_id)} {what}{detail}",
                             action_id, now)
            else:
                return False
            return True

    # -- control --------------------------------------------------------------------------------
    def cancel(self, reason: str = "dispatch cancelled") -> DispatchResult:
        """Stop: running actions get ``cancel_fn``; the result is a failure with ``reason``."""
        with self._lock:
            if self.result is None:
                self._finish(DispatchStatus.CANCELLED, reason, None, self.clock())
            return self.result

    def tick(self) -> Optional[DispatchResult]:
        """Advance the dispatch at ``clock()``; returns the result once finished, else None."""
        with self._lock:
            if self.result is not None:
                return self.result
            now = self.clock()
            if self.started_at is None:
                self.started_at = now
                self._on_start(now)
            self._advance(now)
            if self.result is None:
                self._check_timeouts(now)
            if self.result is None and self.deadline_s is not None and now - self.started_at > self.deadline_s:
                self._finish(False, f"dispatch deadline: not finished after {now - self.started_at:.2f} s "
                                    f"(deadline {self.deadline_s:.2f} s)", None, now)
            if self.result is None and self._all_finished():
                self._finish(DispatchStatus.SUCCEEDED, "plan executed", None, now)
            return self.result

    def run(self, sleep_fn: Callable[[float], None], period_s: float = 0.1,
            stop_event: Optional[threading.Event] = None) -> DispatchResult:
        """Tick every ``period_s`` (via ``sleep_fn``) until finished or ``stop_event`` is set."""
        while True:
            result = self.tick()
            if result is not None:
                return result
            if stop_event is not None and stop_event.is_set():
                return self.cancel("dispatch cancelled")
            sleep_fn(period_s)

    # -- helpers --------------------------------------------------------------------------------
    def _describe(self, action_id: int) -> str:
        return f"{action_id} {self.actions[action_id].signature()}"

    def _timeout_s(self, action: PlannedAction) -> float:
        return (action.duration_s * self.per_action_timeout_factor + self.per_action_timeout_margin_s
                + self.extra_margin_s.get(action.name, 0.0))

    def _check_timeouts(self, now: float) -> None:
        if not self.timeouts_enabled:
            return
        for action_id in self.dispatch_order:
            run = self.runs[action_id]
            if run.ended_at is not None:
                continue
            action = self.actions[action_id]
            running_s = now - run.dispatched_at
            if running_s > self._timeout_s(action):
                run.failed, run.ended_at = True, now
                self._finish(DispatchStatus.TIMED_OUT, f"action {self._describe(action_id)} timed out: running "
                             f"{running_s:.2f} s, planned {action.duration_s:.2f} s", action_id, now)
                return

    def _try_dispatch(self, action: PlannedAction, now: float) -> bool:
        """Check conditions and dispatch; False if it must wait (or the dispatch just failed)."""
        run = self.runs[action.action_id]
        ok, message = _condition_outcome(self.check_conditions_fn(action))
        if not ok:
            if run.false_since is None:
                run.false_since = now
            if now - run.false_since < self.precondition_wait_s:
                return False
            detail = f": {message}" if message else ""
            self._finish(DispatchStatus.PRECONDITION_FALSE,
                         f"precondition false: action {self._describe(action.action_id)}{detail}",
                         action.action_id, now)
            return False
        run.dispatched_at = now
        self.dispatch_order.append(action.action_id)
        self.dispatch_fn(action)
        return True

    def _finish(self, status: DispatchStatus, reason: str, failed_action_id: Optional[int], now: float) -> None:
        for action_id in self.dispatch_order:
            run = self.runs[action_id]
            if run.ended_at is None:
                run.cancelled, run.ended_at = True, None
                if self.cancel_fn is not None:
                    self.cancel_fn(self.actions[action_id])
        origin = self.started_at if self.started_at is not None else now
        executed = []
        for action_id in self.dispatch_order:
            run = self.runs[action_id]
            end = run.ended_at - origin if run.ended_at is not None and not run.cancelled else None
            executed.append(ExecutedAction(action_id, run.dispatched_at - origin, end))
        self.result = DispatchResult(status=status, reason=reason, executed=executed,
                                     failed_action_id=failed_action_id, elapsed_s=now - origin)

    def _all_finished(self) -> bool:
        return all(run.succeeded for run in self.runs.values())

    def _on_start(self, now: float) -> None:
        """Hook: the first tick."""

    def _advance(self, now: float) -> None:
        raise NotImplementedError


class EsterelDispatcher(_DispatcherBase):
    """Dispatch an esterel graph: every start node whose incoming edges are satisfied starts in the same tick.

    An edge becomes active when its source node fires (PLAN_START at the first tick, a start node
    when its action is dispatched, an end node when its action succeeded). A start node fires when
    all its incoming edges are active and their lower bounds have passed, (with
    ``wait_for_planned_start``) its planned start offset has passed, and ``check_conditions_fn``
    accepts the action (at-start and over-all conditions; return ``bool`` or ``(bool, reason)``).
    ``dispatch_fn(action)`` then publishes it. Times are ``clock()`` seconds.
    """

    def __init__(self, graph: EsterelGraph, clock: Callable[[], float],
                 dispatch_fn: Callable[[PlannedAction], None], check_conditions_fn: ConditionsFn,
                 per_action_timeout_factor: float = 2.0, timeouts_enabled: bool = True,
                 per_action_timeout_margin_s: float = 5.0, wait_for_planned_start: bool = True,
                 precondition_wait_s: float = 0.0, cancel_fn: Optional[Callable[[PlannedAction], None]] = None,
                 deadline_s: Optional[float] = None, extra_margin_s: Optional[Mapping[str, float]] = None):
        super().__init__(graph.plan.actions, clock, dispatch_fn, check_conditions_fn, per_action_timeout_factor,
                         timeouts_enabled, per_action_timeout_margin_s, precondition_wait_s, cancel_fn, deadline_s,
                         extra_margin_s)
        self.graph = graph
        self.wait_for_planned_start = wait_for_planned_start
        self.edge_active_since: Dict[int, float] = {}
        self.fired_at: Dict[int, float] = {}

    def _fire(self, node_id: int, at: float) -> None:
        self.fired_at[node_id] = at
        node = self.graph.nodes[node_id]
        for edge_id in node.edges_in:
            self.edge_active_since.pop(edge_id, None)
        for edge_id in node.edges_out:
            self.edge_active_since[edge_id] = at

    def _on_start(self, now: float) -> None:
        for node in self.graph.nodes:
            if node.node_type == PLAN_START:
                self._fire(node.node_id, now)

    def _edges_ready(self, node_id: int, now: float) -> bool:
        for edge in self.graph.incoming(node_id):
            since = self.edge_active_since.get(edge.edge_id)
            if since is None:
                return False
            if edge.edge_type != START_END_ACTION_EDGE and now - since < edge.lower_s - BOUND_TOLERANCE_S:
                return False
        return True

    def _advance(self, now: float) -> None:
        changed = True
        while changed and self.result is None:
            changed = False
            for node in self.graph.nodes:
                if node.node_id in self.fired_at or node.node_type == PLAN_START:
                    continue
                action = node.action
                run = self.runs[action.action_id]
                if node.node_type == ACTION_END:
                    if run.succeeded and self._edges_ready(node.node_id, max(now, run.ended_at)):
                        self._fire(node.node_id, run.ended_at)
                        changed = True
                    continue
                if run.dispatched_at is not None or not self._edges_ready(node.node_id, now):
                    continue
                if self.wait_for_planned_start and now - self.started_at < action.start_s - BOUND_TOLERANCE_S:
                    continue
                if self._try_dispatch(action, now):
                    self._fire(node.node_id, now)
                    changed = True
                if self.result is not None:
                    return

    def _all_finished(self) -> bool:
        return len(self.fired_at) == len(self.graph.nodes)

    def node_states(self) -> Dict[int, str]:
        """Node id -> NODE_* state, for ``esterel.to_dot``."""
        with self._lock:
            states: Dict[int, str] = {}
            for node in self.graph.nodes:
                if node.node_type == PLAN_START:
                    states[node.node_id] = NODE_COMPLETED if self.started_at is not None else NODE_PENDING
                    continue
                run = self.runs[node.action.action_id]
                if node.node_id in self.fired_at:
                    states[node.node_id] = NODE_COMPLETED
                elif run.failed and (node.node_type == ACTION_END or run.dispatched_at is None):
                    states[node.node_id] = NODE_FAILED
                elif run.cancelled and node.node_type == ACTION_END:
                    states[node.node_id] = NODE_CANCELLED
                elif node.node_type == ACTION_END and run.dispatched_at is not None:
                    states[node.node_id] = NODE_ACTIVE
                elif (node.node_type == ACTION_START and self.result is not None
                      and self.result.failed_action_id == node.action.action_id):
                    states[node.node_id] = NODE_FAILED
                else:
                    states[node.node_id] = NODE_PENDING
            return states

    def active_edges(self) -> Set[int]:
        with self._lock:
            return set(self.edge_active_since)


class SimpleDispatcher(_DispatcherBase):
    """ROSPlan's simple dispatcher: one action at a time in chronological order, planned times ignored."""

    def __init__(self, plan: Plan, clock: Callable[[], float], dispatch_fn: Callable[[PlannedAction], None],
                 check_conditions_fn: ConditionsFn, per_action_timeout_factor: float = 2.0,
                 timeouts_enabled: bool = True, per_action_timeout_margin_s: float = 5.0,
                 precondition_wait_s: float = 0.0, cancel_fn: Optional[Callable[[PlannedAction], None]] = None,
                 deadline_s: Optional[float] = None, extra_margin_s: Optional[Mapping[str, float]] = None):
        super().__init__(plan.actions, clock, dispatch_fn, check_conditions_fn, per_action_timeout_factor,
                         timeouts_enabled, per_action_timeout_margin_s, precondition_wait_s, cancel_fn, deadline_s,
                         extra_margin_s)
        self.sequence = [a.action_id for a in plan.actions]
        self.current_index = 0

    def _advance(self, now: float) -> None:
        while self.result is None and self.current_index < len(self.sequence):
            action_id = self.sequence[self.current_index]
            run = self.runs[action_id]
            if run.dispatched_at is None:
                if not self._try_dispatch(self.actions[action_id], now):
                    return
            if not run.succeeded:
                return
            self.current_index += 1
