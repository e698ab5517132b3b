"""Plans the arm's next motion while the current one runs (a speed-up, never a shortcut).

The parsed plan (``/rosplan_parsing_interface/complete_plan``) says which arm action comes
next; once the current action knows where its motion ends (and, after a pick, how the part sits
on the cup), a background thread plans the next pick or place from there, with the part or box
pose the sensors report now. The next action's handler uses that motion only if it starts
where the arm really is and its target is still what the sensors say (otherwise it plans
afresh), so a stale guess costs nothing but the background work.
"""
from __future__ import annotations

import threading
from concurrent.futures import CancelledError, Future, ThreadPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import rospy

from agile_cell.cell.poses import Pose, distance, yaw_difference
from rosplan_dispatch_msgs.msg import EsterelPlan

#: the arm's operators in the plan (take-outs and discards are not prefetched, but they are arm steps)
ARM_OPERATORS = ("ur_move", "ur_pick", "ur_place", "ur_take_out", "ur_clear_slot", "ur_discard")
Q_TOLERANCE = 0.01             # rad / m: the arm must start where the prefetched motion starts
POSE_TOLERANCE_M = 0.003
YAW_TOLERANCE_RAD = 0.02
TAKE_TIMEOUT_S = 3.0           # wall s to wait for a prefetch still running


@dataclass(frozen=True)
class PlanStep:
    """One action of the parsed plan."""

    action_id: int
    name: str
    args: Tuple[str, ...]
    start_s: float


@dataclass(frozen=True)
class Prefetched:
    """A motion planned ahead: where it starts and the target pose it was planned for."""

    q_start: np.ndarray
    target: Pose
    motion: object
    extra: Tuple = ()

    def usable(self, q_now: Sequence[float], target: Pose) -> bool:
        """True if it starts at ``q_now`` and aims at ``target`` (within tolerance)."""
        if float(np.max(np.abs(np.asarray(q_now) - self.q_start))) > Q_TOLERANCE:
            return False
        return (distance(target[0], self.target[0]) <= POSE_TOLERANCE_M
                and yaw_difference(target[1], self.target[1]) <= YAW_TOLERANCE_RAD)


class PlanFollower:
    """Keeps the latest parsed plan's arm actions in planned order."""

    def __init__(self, topic: str = "/rosplan_parsing_interface/complete_plan") -> None:
        self._lock = threading.Lock()
        self._steps: List[PlanStep] = []
        self._sub = rospy.Subscriber(topic, EsterelPlan, self._on_plan, queue_size=2)

    def _on_plan(self, msg: EsterelPlan) -> None:
        steps = {}
        for node in msg.nodes:
            action = node.action
            if node.node_type == node.ACTION_START and action.name in ARM_OPERATORS:
                steps[action.action_id] = PlanStep(action.action_id, action.name,
                                                   tuple(kv.value for kv in action.parameters),
                                                   float(action.dispatch_time))
        with self._lock:
            self._steps = sorted(steps.values(), key=lambda s: (s.start_s, s.action_id))

    def next_arm_step(self, action_id: int) -> Optional[PlanStep]:
        """The arm action planned right after ``action_id`` (None if last or unknown)."""
        with self._lock:
            ids = [s.action_id for s in self._steps]
            if action_id not in ids:
                return None
            index = ids.index(action_id) + 1
            return self._steps[index] if index < len(self._steps) else None


class Prefetcher:
    """One background worker; results keyed by the action id they are for."""

    def __init__(self) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="prefetch")
        self._lock = threading.Lock()
        self._jobs: Dict[int, Future] = {}

    def submit(self, action_id: int, job: Callable[[], Optional[Prefetched]]) -> None:
        """Plan for ``action_id`` in the background (replacing an older job for it)."""
        with self._lock:
            self._jobs = {k: f for k, f in self._jobs.items() if not f.done() or k == action_id}
            self._jobs[action_id] = self._pool.submit(self._guarded, job)

    @staticmethod
    def _guarded(job: Callable[[], Optional[Prefetched]]) -> Optional[Prefetched]:
        try:
            return job()
        except Exception as error:  # noqa: BLE001 - a failed guess only means planning afresh
            rospy.logdebug("prefetch failed: %s: %s", type(error).__name__, error)
            return None

    def take(self, action_id: int, timeout_s: float = TAKE_TIMEOUT_S) -> Optional[Prefetched]:
        """The prefetched motion for ``action_id`` (waiting for a running job), or None."""
        with self._lock:
            future = self._jobs.pop(action_id, None)
        if future is None:
            return None
        try:
            return future.result(timeout=timeout_s)
        except (FutureTimeout, CancelledError):
            return None
