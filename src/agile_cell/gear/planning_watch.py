"""Whether the planning system works in wall time, from its topics (the cell node paces by it)."""
from __future__ import annotations

import rospy
from std_msgs.msg import Bool

from agile_cell.gear.timing import loop_thinking, planner_busy
from agile_cell.msg import PlanningCycle


class PlanningWatch:
    """Whether the planning system works in wall time (:mod:`agile_cell.gear.timing`): the planner
    interface's status says ``planning``, the planning loop's cycle is between plans, or an arm
    action waits for its motion (``cell_actions``' motion search signal)."""

    def __init__(self, status_topic: str, cycle_topic: str, search_topic: str = "") -> None:
        self._planner = False        # bools written by the subscriber threads, read by the loop
        self._loop = False
        self._search = False
        self._subscribers = [rospy.Subscriber(topic, PlanningCycle, callback, queue_size=10)
                             for topic, callback in ((status_topic, self._on_status), (cycle_topic, self._on_cycle))
                             if topic]
        if search_topic:
            self._subscribers.append(rospy.Subscriber(search_topic, Bool, self._on_search, queue_size=10))

    @property
    def active(self) -> bool:
        """The planning system works: the cell holds ``~planning_real_time_factor``."""
        return self._planner or self._loop or self._search

    def _on_search(self, searching: Bool) -> None:
        self._search = bool(searching.data)

    def _on_status(self, status: PlanningCycle) -> None:
        self._planner = planner_busy(status.phase)

    def _on_cycle(self, cycle: PlanningCycle) -> None:
        self._loop = loop_thinking(cycle.phase, cycle.replanning)

    def close(self) -> None:
        """Stop listening."""
        for subscriber in self._subscribers:
            subscriber.unregister()
