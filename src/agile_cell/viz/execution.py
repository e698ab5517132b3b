"""What the dispatcher did with a plan, for the live picture (pure: no rospy, duck-typed messages).

``ExecutionTracker`` turns action dispatches and feedback into an executed schedule in seconds since
the first dispatch (the live picture's time axis); ``as_executed_plan`` re-times a plan with it.
"""
from __future__ import annotations

from typing import Dict, Iterable, Mapping, Optional, Set, Tuple

from agile_cell.planning.plan import Plan
from agile_cell.viz.timeline import plan_from_steps

#: ActionFeedback status values (ROSPlan after PR #285) that end an action.
ACTION_SUCCEEDED_TO_GOAL_STATE = 2
ACTION_FAILED = 10
TERMINAL_STATUSES = (ACTION_SUCCEEDED_TO_GOAL_STATE, ACTION_FAILED)

Executed = Dict[int, Tuple[float, Optional[float]]]


def plan_from_dispatches(dispatches: Iterable[object]) -> Plan:
    """A Plan from ActionDispatch-like objects (action_id, name, parameters[].value, dispatch_time,
    duration), keeping their action ids."""
    return plan_from_steps([(d.action_id, d.name, [kv.value for kv in d.parameters],  # type: ignore[attr-defined]
                             max(0.0, float(d.dispatch_time)), max(0.0, float(d.duration)))  # type: ignore[attr-defined]
                            for d in dispatches])


def plan_from_esterel(esterel_plan: object, action_start: int = 0) -> Plan:
    """A Plan from an EsterelPlan-like object: the ``action`` of every ACTION_START node."""
    return plan_from_dispatches(node.action for node in esterel_plan.nodes  # type: ignore[attr-defined]
                                if node.node_type == action_start)


def as_executed_plan(plan: Plan, executed: Mapping[int, Tuple[float, Optional[float]]], now_s: float) -> Plan:
    """``plan`` re-timed by what happened (times relative to the first dispatch).

    Finished actions get their executed start and duration, running ones their start and at least
    their planned duration (longer if they are late); pending ones keep their planned times shifted
    by the lag of the latest dispatched action (its executed minus planned start).
    """
    planned = {a.action_id: a for a in plan.actions}
    started = [(start, action_id) for action_id, (start, _) in executed.items() if action_id in planned]
    lag_s = 0.0
    if started:
        start, action_id = max(started)
        lag_s = start - planned[action_id].start_s
    steps = []
    for action in plan.actions:
        if action.action_id in executed:
            start, end = executed[action.action_id]
            duration = end - start if end is not None else max(action.duration_s, now_s - start)
        else:
            start, duration = max(0.0, action.start_s + lag_s), action.duration_s
        steps.append((action.action_id, action.name, action.args, start, max(0.0, duration)))
    return plan_from_steps(steps, source=plan.source)


class ExecutionTracker:
    """Dispatch and feedback times of one plan's actions, relative to the first dispatch.

    Not thread-safe: the node calls it under its lock. Times passed in are absolute (ROS time).
    """

    def __init__(self, plan: Plan):
        self.plan = plan
        self.action_ids: Set[int] = {a.action_id for a in plan.actions}
        self.origin_s: Optional[float] = None
        self.starts: Dict[int, float] = {}
        self.ends: Dict[int, float] = {}
        self.failed: Set[int] = set()
        self.active_action_id: Optional[int] = None

    def relative(self, time_s: float) -> float:
        """``time_s`` in seconds since the first dispatch (0 before it)."""
        return 0.0 if self.origin_s is None else time_s - self.origin_s

    def on_dispatch(self, action_id: int, time_s: float) -> bool:
        """An action was dispatched at ``time_s``; False (ignored) if it is not in the plan."""
        if action_id not in self.action_ids:
            return False
        if self.origin_s is None:
            self.origin_s = time_s
        self.starts.setdefault(action_id, self.relative(time_s))
        self.active_action_id = action_id
        return True

    def on_feedback(self, action_id: int, status: int, time_s: float) -> bool:
        """Feedback for an action; True if it completed the plan (every action ended)."""
        if action_id not in self.action_ids or status not in TERMINAL_STATUSES or action_id in self.ends:
            return False
        was_complete = self.complete
        if self.origin_s is None:
            self.origin_s = time_s
        self.starts.setdefault(action_id, self.relative(time_s))
        self.ends[action_id] = self.relative(time_s)
        if status == ACTION_FAILED:
            self.failed.add(action_id)
        if self.active_action_id == action_id:
            running = [(start, i) for i, start in self.starts.items() if i not in self.ends]
            self.active_action_id = max(running)[1] if running else None
        return self.complete and not was_complete

    @property
    def executed(self) -> Executed:
        """action_id -> (start_s, end_s or None while running)."""
        return {i: (start, self.ends.get(i)) for i, start in self.starts.items()}

    @property
    def complete(self) -> bool:
        return bool(self.action_ids) and self.action_ids <= set(self.ends)
