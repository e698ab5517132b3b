"""Helpers shared by the planning rostest nodes (waiting, recording topics, pushing a problem into the KB)."""
from __future__ import annotations

import threading
from typing import Callable, Generic, List, Optional, Sequence, Type, TypeVar

import rospy

import rostest_support

from agile_cell.msg import PlanningCycle
from rosplan_dispatch_msgs.msg import ActionFeedback
from agile_cell.planning.knowledge import Fact, FunctionValue, Instance, Metric, Update, UpdateType, flatten_goal
from agile_cell.planning.pddl.model import Domain, Problem
from agile_cell.planning.ros import convert
from rosplan_knowledge_msgs.srv import (
    GetAttributeService, KnowledgeQueryService, KnowledgeUpdateServiceArray)

KB = "/rosplan_knowledge_base/"
LOOP = "/rosplan_planning_loop/"
DISPATCHER = "/rosplan_plan_dispatcher/"
T = TypeVar("T")



def wait_for(condition: Callable[[], bool], timeout_s: float, poll_s: float = 0.05) -> bool:
    """Wall-clock wait that also gives up when rospy shuts down."""
    return rostest_support.wait_for(lambda: rospy.is_shutdown() or condition(), timeout_s, poll_s) and condition()


class Recorder(Generic[T]):
    """Keeps every message of a topic."""

    def __init__(self, topic: str, msg_class: Type[T]) -> None:
        self._lock = threading.Lock()
        self._messages: List[T] = []
        self._sub = rospy.Subscriber(topic, msg_class, self._on_message, queue_size=1000)

    def _on_message(self, msg: T) -> None:
        with self._lock:
            self._messages.append(msg)

    @property
    def messages(self) -> List[T]:
        with self._lock:
            return list(self._messages)

    def last(self) -> Optional[T]:
        messages = self.messages
        return messages[-1] if messages else None

    def close(self) -> None:
        self._sub.unregister()


def cycle_recorder() -> Recorder:
    return Recorder(LOOP + "cycle", PlanningCycle)


def feedback_recorder() -> Recorder:
    return Recorder(DISPATCHER + "action_feedback", ActionFeedback)


def run_finished(cycles: Recorder) -> Optional[PlanningCycle]:
    """The loop's final message of a run (phase done, or failed while giving up), else None."""
    for msg in reversed(cycles.messages):
        if msg.phase == "done" or (msg.phase == "failed" and msg.gave_up):
            return msg
    return None


def describe_cycles(cycles: Recorder) -> str:
    return "; ".join(f"{m.cycle}:{m.phase}:{m.message}" for m in cycles.messages if m.phase in ("done", "failed"))


def problem_updates(problem: Problem, domain: Domain) -> List[Update]:
    """The updates that put ``problem`` into an empty KB: objects, facts, fluents, metric, then goals."""
    updates: List[Update] = [Update(UpdateType.ADD_KNOWLEDGE, Instance(t, n)) for n, t in problem.objects]
    updates += [Update(UpdateType.ADD_KNOWLEDGE, Fact(a.predicate, tuple(a.args))) for a in problem.init_facts]
    updates += [Update(UpdateType.ADD_KNOWLEDGE, FunctionValue(f.name, f.args, v)) for f, v in
                problem.init_fluents.items()]
    if problem.metric is not None:
        updates.append(Update(UpdateType.ADD_METRIC, Metric(problem.metric.optimization, problem.metric.expr)))
    updates += [Update(UpdateType.ADD_GOAL, goal) for goal in flatten_goal(problem.goal)]
    return updates


def push_updates(updates: Sequence[Update], domain: Optional[Domain] = None) -> bool:
    """One update_array call to the KB."""
    request = convert.updates_to_array_request(updates, domain)
    proxy = rospy.ServiceProxy(KB + "update_array", KnowledgeUpdateServiceArray)
    return proxy(update_type=request.update_type, knowledge=request.knowledge).success


def kb_goals_hold() -> bool:
    """query_state of every KB goal (no goals: True)."""
    goals = rospy.ServiceProxy(KB + "state/goals", GetAttributeService)(predicate_name="").attributes
    if not goals:
        return True
    return rospy.ServiceProxy(KB + "query_state", KnowledgeQueryService)(knowledge=list(goals)).all_true


def kb_goal_count() -> int:
    return len(rospy.ServiceProxy(KB + "state/goals", GetAttributeService)(predicate_name="").attributes)
