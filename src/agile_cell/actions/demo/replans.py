"""Replans and their latency, from what the demo supervisor receives (pure; times in sim s).

A replan is a failed planning cycle that another cycle follows (PlanningCycle ``phase`` failed,
``replanning`` or a new cycle, not ``gave_up``), with its typed ``cause``
(``planning.outcomes.ReplanCause`` values), plus a new run after a finished one when an order
came (cause ``goals_changed``). Its latency is the time from the triggering event to the dispatch
of the first action of the next plan (the first ActionDispatch with a new ``plan_id``):

* ``action_failed``: the first ACTION_FAILED / PRECONDITION_FALSE feedback of the dispatch (the
  action interfaces report a failure after halting the others and re-sensing, so this is a
  little after the failure itself);
* ``goals_changed``: the first order received after the failed cycle began (else the latest order
  since the running plan's first dispatch), if no earlier replan was timed from that order; else
  the failed report (the goals also change without an order: the population gives up slots it
  has no parts for);
* every other cause: the failed cycle's report (the planner's "no plan", a timeout, a lost peer).

A chain (an action failed, then no plan, then a plan) gives one replan per failed cycle, each
with its latency to the plan that finally ran.
"""
from __future__ import annotations

import statistics
from dataclasses import dataclass
from typing import Dict, List, Optional

from agile_cell.planning.outcomes import ReplanCause


@dataclass(frozen=True)
class Replan:
    """One replan: the cycle that failed, its cause, the event time and the latency (None: no plan ran after it)."""

    cycle: int
    cause: str
    event_s: float
    latency_s: Optional[float] = None

    def as_dict(self) -> Dict[str, object]:
        return {"cycle": self.cycle, "cause": self.cause, "event_s": round(self.event_s, 3),
                "latency_s": None if self.latency_s is None else round(self.latency_s, 3)}


class ReplanTimeline:
    """Feed it the supervisor's messages in arrival order; read :attr:`replans`."""

    def __init__(self) -> None:
        self.replans: List[Replan] = []
        self._pending: List[Replan] = []          # waiting for the next plan's first dispatch
        self._orders_s: List[float] = []
        self._orders_timed: List[float] = []      # orders a replan's latency was already measured from
        self._first_failure_s: Optional[float] = None
        self._cycle_start_s: Optional[float] = None
        self._plan_id: Optional[int] = None
        self._plan_start_s: Optional[float] = None
        self._run_done = False

    def on_order(self, now_s: float) -> None:
        """An order (or update) was announced."""
        self._orders_s.append(now_s)
        if self._run_done:
            self._run_done = False
            self._pending.append(Replan(-1, ReplanCause.GOALS_CHANGED.value, now_s))

    def on_cycle_start(self, now_s: float) -> None:
        """A cycle began (phase ``generating``)."""
        self._cycle_start_s = now_s

    def on_run_done(self) -> None:
        """A run achieved its goal (phase ``done``): an order after it starts a new run."""
        self._run_done = True

    def on_action_failed(self, now_s: float) -> None:
        """An action reported ACTION_FAILED or PRECONDITION_FALSE."""
        if self._first_failure_s is None:
            self._first_failure_s = now_s

    def on_cycle_failed(self, now_s: float, cycle: int, cause: str, gave_up: bool) -> None:
        """A cycle failed with ``cause`` (a ReplanCause value, '' if unknown); a replan unless ``gave_up``."""
        if gave_up:
            self._first_failure_s = None
            return
        cause = cause or "unknown"
        self._pending.append(Replan(cycle, cause, self._event_s(now_s, cause)))
        self._first_failure_s = None

    def on_dispatch(self, now_s: float, plan_id: int) -> None:
        """An action was dispatched; the first of a new plan ends the pending replans' latency."""
        if plan_id == self._plan_id:
            return
        self._plan_id = plan_id
        self._plan_start_s = now_s
        self._first_failure_s = None
        for replan in self._pending:
            self.replans.append(Replan(replan.cycle, replan.cause, replan.event_s, max(0.0, now_s - replan.event_s)))
        self._pending = []

    def finish(self) -> List[Replan]:
        """Every replan, those no plan followed last (latency None)."""
        self.replans.extend(self._pending)
        self._pending = []
        return list(self.replans)

    def _event_s(self, now_s: float, cause: str) -> float:
        if cause == ReplanCause.ACTION_FAILED.value and self._first_failure_s is not None:
            return self._first_failure_s
        if cause == ReplanCause.GOALS_CHANGED.value and self._orders_s:
            start = self._cycle_start_s if self._cycle_start_s is not None else -float("inf")
            since = self._plan_start_s if self._plan_start_s is not None else -float("inf")
            untimed = [t for t in self._orders_s if since <= t <= now_s and t not in self._orders_timed]
            after = [t for t in untimed if t >= start]
            order = after[0] if after else (untimed[-1] if untimed else None)
            if order is not None:
                self._orders_timed.append(order)
                return order
        return now_s


def latency_summary(replans: List[Replan]) -> Dict[str, object]:
    """kpi.json's ``replan_latency_s`` (every measured latency, in order), ``replan_latency_median_s``,
    ``replan_causes`` (every replan's cause) and ``replan_details`` (cycle, cause, event, latency)."""
    latencies = [round(r.latency_s, 3) for r in replans if r.latency_s is not None]
    return {"replan_latency_s": latencies,
            "replan_latency_median_s": round(statistics.median(latencies), 3) if latencies else None,
            "replan_causes": [r.cause for r in replans],
            "replan_details": [r.as_dict() for r in replans]}
