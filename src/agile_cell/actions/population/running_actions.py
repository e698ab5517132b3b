"""Which dispatched actions are running, and which strays a finished take-out removed from a box
(ROS glue over the dispatcher's ``action_dispatch`` and ``action_feedback``).

The population needs both: continuous sensing does not compare a box a running action works in
(its contents change before the action's effects reach the KB), and the boxes' reader forgets a
stray, and the quality-control reports about it, once an action took it out, so that a good
product placed later where a faulty one lay is not taken for that faulty one.
"""
from __future__ import annotations

import threading
from typing import Dict, FrozenSet, List, Sequence, Tuple

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback

from agile_cell.cell.naming import STRAY_PREFIX

DEFAULT_DISPATCHER = "/rosplan_plan_dispatcher"
#: the operators whose success takes their stray argument out of its box
TAKE_OUT_OPERATORS = frozenset({"ur_take_out", "ur_clear_slot"})
_ENDED = (ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE, ActionFeedback.ACTION_FAILED,
          ActionFeedback.ACTION_PRECONDITION_FALSE)


def taken_out_strays(operator: str, args: Sequence[str]) -> List[str]:
    """The strays a successful ``operator`` with ``args`` took out of their box."""
    return [arg for arg in args if arg.startswith(STRAY_PREFIX)] if operator in TAKE_OUT_OPERATORS else []


class RunningActions:
    """Follows ``<dispatcher>/action_dispatch`` and ``<dispatcher>/action_feedback``."""

    def __init__(self, dispatcher: str = DEFAULT_DISPATCHER) -> None:
        self._lock = threading.Lock()
        self._running: Dict[Tuple[int, int], Tuple[str, Tuple[str, ...]]] = {}   # (plan, action) -> operator, args
        self._taken_out: List[str] = []
        self._dispatch_sub = rospy.Subscriber(dispatcher + "/action_dispatch", ActionDispatch, self._on_dispatch,
                                              queue_size=50)
        self._feedback_sub = rospy.Subscriber(dispatcher + "/action_feedback", ActionFeedback, self._on_feedback,
                                              queue_size=100)

    def _on_dispatch(self, msg: ActionDispatch) -> None:
        if msg.name != "cancel_action":
            with self._lock:
                self._running[(msg.plan_id, msg.action_id)] = (msg.name, tuple(kv.value for kv in msg.parameters))

    def _on_feedback(self, msg: ActionFeedback) -> None:
        if msg.status not in _ENDED:
            return
        with self._lock:
            action = self._running.pop((msg.plan_id, msg.action_id), None)
            if action is not None and msg.status == ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE:
                self._taken_out += taken_out_strays(*action)

    def busy(self) -> FrozenSet[str]:
        """The objects the running actions work on."""
        with self._lock:
            return frozenset(arg for _, args in self._running.values() for arg in args)

    def pop_taken_out(self) -> List[str]:
        """The strays taken out of their boxes since the last call."""
        with self._lock:
            taken, self._taken_out = self._taken_out, []
        return taken
