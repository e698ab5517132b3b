"""The plan dispatcher node's logic without rospy: the latest plan kept, a plan message read and
checked, the dispatcher made for it, and what feedback and conditions say.

The node (:mod:`~agile_cell.planning.ros.plan_dispatcher_node`) wires these to its topics and services.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Set, Tuple, Union

from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback, CompletePlan, EsterelPlan
from agile_cell.planning.dispatch import (ACTION_FAILED, ACTION_PRECONDITION_FALSE, DispatchResult,
                                          EsterelDispatcher, SimpleDispatcher, dispatch_deadline_s)
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.esterel import EsterelGraph, graph_defect, to_dot
from agile_cell.planning.outcomes import DispatchStatus
from agile_cell.planning.plan import Plan, PlannedAction, plan_defect
from agile_cell.planning.ros.plan_dispatcher_config import PlanDispatcherConfig
from agile_cell.planning.ros.plan_msgs import graph_from_esterel_msg, plan_from_complete_plan

Dispatcher = Union[EsterelDispatcher, SimpleDispatcher]
PlanMsg = Union[EsterelPlan, CompletePlan]


class PlanMailbox:
    """The latest plan message received, and whether it was dispatched already (thread-safe)."""

    def __init__(self) -> None:
        self._condition = threading.Condition()
        self._latest: Optional[PlanMsg] = None
        self._received = 0
        self._dispatched_upto = 0

    def put(self, msg: PlanMsg) -> None:
        with self._condition:
            self._latest = msg
            self._received += 1
            self._condition.notify_all()

    def take(self, wait_s: float) -> Tuple[Optional[PlanMsg], bool]:
        """(the latest plan, True if it was taken before). When it was, wait up to ``wait_s`` for a
        newer one first: the parser's topic may lag behind its service answer."""
        with self._condition:
            if self._received <= self._dispatched_upto:
                self._condition.wait_for(lambda: self._received > self._dispatched_upto, wait_s)
            again = self._latest is not None and self._received <= self._dispatched_upto
            self._dispatched_upto = self._received
            return self._latest, again


@dataclass(frozen=True)
class PlanRead:
    """A plan message read: its esterel graph (None for a simple plan), actions, dispatch messages by
    action id, and what is wrong with it (None: nothing)."""
    graph: Optional[EsterelGraph]
    actions: Tuple[PlannedAction, ...]
    dispatches: Dict[int, ActionDispatch]
    defect: Optional[str] = None

    @property
    def plan_id(self) -> int:
        return next(iter(self.dispatches.values())).plan_id if self.dispatches else 0


def read_plan(msg: PlanMsg) -> PlanRead:
    """The plan in ``msg``; an unreadable message, a cycle, a NaN or negative duration or bound is a defect."""
    try:
        if isinstance(msg, EsterelPlan):
            graph, dispatches = graph_from_esterel_msg(msg)
            return PlanRead(graph, tuple(graph.plan.actions), dispatches, graph_defect(graph))
        plan, dispatches = plan_from_complete_plan(msg)
        return PlanRead(None, tuple(plan.actions), dispatches, plan_defect(plan.actions))
    except PlanningError as error:
        return PlanRead(None, (), {}, str(error))


@dataclass
class ActiveDispatch:
    """The dispatch in progress: its dispatcher, plan id and the dispatch messages by action id."""
    dispatcher: Dispatcher
    plan_id: int
    dispatches: Dict[int, ActionDispatch]
    graph: Optional[EsterelGraph]
    ended: Set[int] = field(default_factory=set)       # action ids with SUCCEEDED/FAILED feedback
    cancel_sent: Set[int] = field(default_factory=set)
    last_dot: str = ""

    def claim_cancel(self, action_id: int) -> bool:
        """True the first time ``action_id`` is to be cancelled (a cancel is sent once)."""
        if action_id in self.cancel_sent:
            return False
        self.cancel_sent.add(action_id)
        return True

    def still_running(self) -> List[PlannedAction]:
        """The dispatched actions that have not ended and were not cancelled, in dispatch order."""
        return [self.dispatcher.actions[i] for i in self.dispatcher.dispatch_order
                if i not in self.ended and i not in self.cancel_sent]

    def new_dot(self, show_edge_types: bool) -> Optional[str]:
        """The esterel graph as DOT with the nodes' states, when it changed since the last call (else None)."""
        if self.graph is None or not isinstance(self.dispatcher, EsterelDispatcher):
            return None
        dot = to_dot(self.graph, self.dispatcher.node_states(), self.dispatcher.active_edges(),
                     show_edge_types=show_edge_types)
        if dot == self.last_dot:
            return None
        self.last_dot = dot
        return dot


def make_dispatcher(config: PlanDispatcherConfig, plan: PlanRead, clock: Callable[[], float],
                    dispatch_fn: Callable[[PlannedAction], None],
                    check_conditions_fn: Callable[[PlannedAction], Tuple[bool, str]],
                    cancel_fn: Callable[[PlannedAction], None]) -> Dispatcher:
    """The esterel (or simple) dispatcher of ``plan`` with the config's timeouts; ``clock``: unscaled
    ROS s (the dispatcher's clock is it times ``~time_scale``, and so are its margins and waits)."""
    scale = config.time_scale
    extra = {name: s * scale for name, s in config.extra_margins_s.items()}
    common = dict(clock=lambda: clock() * scale, dispatch_fn=dispatch_fn, check_conditions_fn=check_conditions_fn,
                  per_action_timeout_factor=config.action_timeout_factor, timeouts_enabled=config.timeout_actions,
                  per_action_timeout_margin_s=config.action_timeout_margin_s * scale,
                  precondition_wait_s=config.precondition_wait_s * scale, cancel_fn=cancel_fn, extra_margin_s=extra)
    if config.timeout_actions:
        bounds = [e.lower_s for e in plan.graph.edges] if plan.graph is not None else []
        common["deadline_s"] = dispatch_deadline_s(plan.actions, config.action_timeout_factor,
                                                   config.action_timeout_margin_s * scale,
                                                   config.precondition_wait_s * scale, bounds, extra)
    if plan.graph is not None:
        return EsterelDispatcher(plan.graph, wait_for_planned_start=config.wait_for_planned_start, **common)
    return SimpleDispatcher(Plan(actions=plan.actions, makespan=max((a.end_s for a in plan.actions), default=0.0)),
                            **common)


def feedback_text(information: Iterable) -> str:
    """An action feedback's KeyValue information as one text (``message`` values bare, others ``key=value``)."""
    return "; ".join(f"{kv.value}" if kv.key == "message" else f"{kv.key}={kv.value}" for kv in information)


def false_conditions(descriptions: Sequence[str], holds: Sequence[bool]) -> str:
    """Why an action waits: the conditions that do not hold."""
    return "false: " + ", ".join(text for text, ok in zip(descriptions, holds) if not ok)


def own_failure_feedback(result: DispatchResult, active: ActiveDispatch) -> Optional[ActionFeedback]:
    """The feedback the dispatcher publishes for an action it failed itself (PRECONDITION_FALSE, or
    FAILED on a timeout), or None: the dispatch succeeded, or the action reported its own end."""
    action_id = result.failed_action_id
    if result.success or action_id is None or action_id in active.ended:
        return None
    status = ACTION_PRECONDITION_FALSE if result.status is DispatchStatus.PRECONDITION_FALSE else ACTION_FAILED
    return ActionFeedback(action_id=action_id, plan_id=active.plan_id, status=status,
                          information=[KeyValue(key="message", value=result.reason)])


def wait_until(done: Callable[[], bool], timeout_s: float, pause: Callable[[], None]) -> bool:
    """``done()`` once true within ``timeout_s`` wall s, calling ``pause()`` between looks."""
    deadline = time.monotonic() + timeout_s
    while not done():
        if time.monotonic() >= deadline:
            return False
        pause()
    return True
