"""In-process coordination of the running actions when one of them fails or is cancelled (pure).

The dispatcher answers a failure by cancelling the other running actions, and the planning
loop makes the next problem from the knowledge base right after. For that problem to describe
the world, the world must be still and re-sensed first. So, in the process that runs every
action: when one action fails (or is cancelled), every running action is asked to *halt* (stop
at its next safe point: an arm motion finishes its segment, the belt stops at the next logical
position); each reports to :meth:`HaltCoordinator.end` once its hardware is still, and the
last one to do so re-senses the world (``resense()``) before any of them returns. Only then do
their ACTION_FAILED feedbacks go out, so the dispatcher, and then the loop, see the re-sensed
knowledge base.
"""
from __future__ import annotations

import threading
from typing import Callable, Dict, Hashable, Optional

DEFAULT_HALT_WAIT_S = 30.0


class HaltCoordinator:
    """Tracks running actions; halts them all on the first failure and re-senses once still.

    Args:
        resense: re-senses the world into the knowledge base; returns False on failure.
        log: where to say what happens (e.g. rospy.loginfo).
    """

    def __init__(self, resense: Callable[[], bool], log: Callable[[str], None] = lambda text: None,
                 halt_wait_s: float = DEFAULT_HALT_WAIT_S) -> None:
        self._resense = resense
        self._log = log
        self._halt_wait_s = halt_wait_s
        self._lock = threading.Condition()
        self._running: Dict[Hashable, str] = {}
        self._reason: Optional[str] = None
        self._generation = 0          # bumps when a halt completes
        self.resense_count = 0

    def begin(self, key: Hashable, description: str) -> None:
        """An action starts running."""
        with self._lock:
            self._running[key] = description

    def halted(self) -> bool:
        """True while a halt is in progress (running actions should stop)."""
        with self._lock:
            return self._reason is not None

    @property
    def reason(self) -> Optional[str]:
        with self._lock:
            return self._reason

    def request_halt(self, reason: str) -> None:
        """Ask every running action to stop (the first reason is kept)."""
        with self._lock:
            if self._reason is None:
                self._reason = reason
                others = [d for d in self._running.values()]
                self._log(f"halting {len(others)} running action(s): {reason}")
                self._lock.notify_all()

    def end(self, key: Hashable, succeeded: bool) -> bool:
        """The action's hardware is still; returns whether it may report success.

        A success while no halt is in progress returns at once. Otherwise (a failure, or any end
        during a halt) the halt is joined: the last running action re-senses, and every one
        returns after that (or after the halt wait, logged).
        """
        with self._lock:
            if succeeded and self._reason is None:
                self._running.pop(key, None)
                return True
            if self._reason is None:
                self._reason = f"{self._running.get(key, key)} ended without success"
            self._running.pop(key, None)
            generation = self._generation
            if not self._running:
                self._finish_halt()
                return False
            if not self._lock.wait_for(lambda: self._generation != generation, self._halt_wait_s):
                self._log(f"halt: {len(self._running)} action(s) did not stop within {self._halt_wait_s:.0f} s: "
                          f"{', '.join(self._running.values())}; re-sensing anyway")
                self._running.clear()
                self._finish_halt()
            return False

    def _finish_halt(self) -> None:
        """Re-sense (lock held: nothing else may start or end meanwhile), then release everyone."""
        try:
            ok = self._resense()
        except Exception as error:  # noqa: BLE001 - a failing re-sense must not leave actions stuck
            self._log(f"re-sensing failed: {type(error).__name__}: {error}")
            ok = False
        self.resense_count += 1
        self._log(f"world re-sensed after: {self._reason}" if ok else
                  f"re-sensing after '{self._reason}' FAILED: the knowledge base may be stale")
        self._reason = None
        self._generation += 1
        self._lock.notify_all()
