"""What interrupts a run of the planning loop, and when the node cancels the running dispatch (pure).

The planning loop node hears the knowledge base's goal changes, continuous sensing's world changes
and the action feedback while :class:`~agile_cell.planning.planning_loop.PlanningLoop` runs in its
worker. :class:`RunInterrupts` holds what they mean for the run (thread-safe: callbacks and the
worker share it) and answers the node what to do: cancel the dispatch, start a new run, nothing.
"""
from __future__ import annotations

import enum
import threading
from dataclasses import dataclass
from typing import FrozenSet, Optional

Goals = FrozenSet


class GoalChange(enum.Enum):
    """What a change of the KB's goals means."""
    NONE = "none"
    DURING_CYCLE = "during_cycle"       # the cycle plans for goals that are no longer the KB's: new cycle
    NEW_RUN = "new_run"                 # idle with ``~autostart``, and the goals differ from the last run's


@dataclass(frozen=True)
class Reaction:
    """The node's answer to an event: ``cancel`` the running dispatch; ``change``: what it was."""
    change: GoalChange = GoalChange.NONE
    cancel: bool = False


class RunInterrupts:
    """The state of the run the callbacks change: running, dispatching, goals or world changed, the
    goals of the cycle and of the last run, and why the last dispatch failed."""

    def __init__(self, autostart: bool) -> None:
        self.autostart = autostart
        self._lock = threading.Lock()
        self.running = False
        self.dispatching = False
        self.goals_changed = False
        self.world_changed = False
        self.cycle_goals: Optional[Goals] = None
        self.last_run_goals: Optional[Goals] = None
        self._failure: Optional[str] = None

    # ---- runs and cycles --------------------------------------------------------------------

    def start_run(self) -> None:
        with self._lock:
            self.running = True

    def end_run(self) -> None:
        with self._lock:
            self.running = False
            self.cycle_goals = None

    def begin_cycle(self, goals: Optional[Goals]) -> None:
        """A cycle begins planning for ``goals`` (None: unknown): nothing has changed yet."""
        with self._lock:
            self.cycle_goals = goals
            self.goals_changed = False
            self.world_changed = False

    def set_dispatching(self, dispatching: bool) -> bool:
        """The dispatch starts (or ended); True: cancel it at once, the cycle is already outdated."""
        with self._lock:
            self.dispatching = dispatching
            if dispatching:
                self._failure = None
        return dispatching and (self.goals_changed or self.world_changed)

    # ---- events ---------------------------------------------------------------------------

    def wants_goals(self) -> bool:
        """True if a KB change matters: a cycle runs (its goals may have changed), or the node is idle
        with ``~autostart`` after a run (new goals start a new run). The node then reads the goals."""
        with self._lock:
            if self.running:
                return self.cycle_goals is not None
            return self.autostart and self.last_run_goals is not None

    def on_goals(self, goals: Optional[Goals]) -> Reaction:
        """The KB's goals read after a change (None: could not be read)."""
        with self._lock:
            if self.running and self.cycle_goals is not None:
                if goals is None or goals == self.cycle_goals or self.goals_changed:
                    return Reaction()
                self.goals_changed = True
                return Reaction(GoalChange.DURING_CYCLE, cancel=self.dispatching)
            if not self.running and self.autostart and self.last_run_goals is not None:
                if goals and goals != self.last_run_goals:
                    return Reaction(GoalChange.NEW_RUN)
        return Reaction()

    def on_world_change(self, replan: bool) -> Optional[Reaction]:
        """Continuous sensing saw a change; ``replan``: the plan relies on it. None: it changes nothing
        (no run, not relied on, or the cycle is interrupted already)."""
        with self._lock:
            if not replan or not self.running or self.world_changed:
                return None
            self.world_changed = True
            return Reaction(cancel=self.dispatching)

    def on_action_failure(self, action_id: int, text: str) -> None:
        """ACTION_FAILED / PRECONDITION_FALSE feedback: the first one of a dispatch (a cancel is not one)
        says why the dispatch failed."""
        with self._lock:
            if self.dispatching and self._failure is None and text != "cancelled":
                self._failure = f"action {action_id}: {text or 'failed'}"

    @property
    def failure(self) -> str:
        """Why the last dispatch failed, from its action feedback ("" if unknown)."""
        with self._lock:
            return self._failure or ""

    @property
    def action_failed(self) -> bool:
        """True if an action reported a failure (not a cancel) in the last dispatch."""
        with self._lock:
            return self._failure is not None
