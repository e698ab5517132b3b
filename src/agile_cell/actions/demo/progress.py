"""A trial as the demo supervisor follows it: the KPI report and the console lines (pure: no rospy).

The supervisor node feeds :class:`TrialProgress` what it hears (competition state, orders, the
planning loop's cycles, dispatched actions and their feedback) with the sim time, and prints the
lines it answers. Thread-safe: the node's callbacks run in several threads.
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from agile_cell.actions.demo.kpi import ActionTiming, CycleRecord, KpiReport, max_score_of_orders
from agile_cell.actions.demo.replans import ReplanTimeline
from agile_cell.actions.orders import OrderSpec
from agile_cell.planning.dispatch import ACTION_FAILED, ACTION_PRECONDITION_FALSE, ACTION_SUCCEEDED_TO_GOAL_STATE

ENDED_STATES = ("end_game", "done")
ENDING = (ACTION_SUCCEEDED_TO_GOAL_STATE, ACTION_FAILED, ACTION_PRECONDITION_FALSE)


@dataclass
class _Running:
    signature: str
    kind: str
    planned_s: float
    dispatched_s: float


class TrialProgress:
    """The trial so far: ``report`` (the KPIs) and what the console shows of it."""

    def __init__(self, report: KpiReport) -> None:
        self.report = report
        self.state = ""
        self.go_time_s: Optional[float] = None
        self._lock = threading.Lock()
        self._orders: List[OrderSpec] = []
        self._running: Dict[Tuple[int, int], _Running] = {}
        self._replans = ReplanTimeline()
        self.gave_up = threading.Event()

    @property
    def ended(self) -> bool:
        return self.state in ENDED_STATES

    def on_state(self, state: str, now_s: float) -> Tuple[Optional[str], bool]:
        """(line or None for no change, True when the competition just went ``go``)."""
        with self._lock:
            if state == self.state:
                return None, False
            self.state = state
            went = state == "go" and self.go_time_s is None
            if went:
                self.go_time_s = now_s
        return f"competition state: {state}", went

    def on_order(self, spec: OrderSpec, now_s: float) -> Optional[str]:
        """A line on an order announced (None: announced again to a new connection; ids are unique)."""
        with self._lock:
            if any(seen.order_id == spec.order_id for seen in self._orders):
                return None
            self._orders.append(spec)
            self._replans.on_order(now_s)
        return f"order {spec.order_id}: " + "; ".join(
            f"{s.shipment_type} ({len(s.products)} products: "
            f"{', '.join(sorted(set(p.type for p in s.products)))})" for s in spec.shipments)

    def on_cycle(self, msg: Any, now_s: float) -> Optional[str]:
        """A planning loop's cycle report (agile_cell/PlanningCycle); a loop that gives up sets ``gave_up``."""
        with self._lock:
            if msg.phase == "generating":
                self._replans.on_cycle_start(now_s)
            elif msg.phase == "failed":
                self._replans.on_cycle_failed(now_s, msg.cycle, msg.cause, msg.gave_up)
            elif msg.phase == "done":
                self._replans.on_run_done()
            if msg.phase == "parsing":
                self.report.cycles.append(CycleRecord(msg.cycle, True, msg.plan_makespan_s, msg.planning_time_s))
            elif msg.phase == "failed":
                if not msg.plan_found and msg.planning_time_s > 0:
                    self.report.cycles.append(CycleRecord(msg.cycle, False, 0.0, msg.planning_time_s))
                if msg.replanning:
                    self.report.replans += 1
                if msg.gave_up:
                    self.report.planning_gave_up = msg.message
        if msg.phase == "failed" and msg.gave_up:
            self.gave_up.set()
        if msg.phase == "planning":
            return f"planning (cycle {msg.cycle}) ..."
        if msg.phase == "parsing":
            return (f"plan found (cycle {msg.cycle}): makespan {msg.plan_makespan_s:.2f} s, planned in "
                    f"{msg.planning_time_s:.2f} s")
        if msg.phase == "failed":
            return f"cycle {msg.cycle} ended: {msg.message}"
        if msg.phase == "done":
            return f"cycle {msg.cycle} done: {msg.message}"
        return None

    def on_dispatch(self, name: str, args: Sequence[str], plan_id: int, action_id: int, duration_s: float,
                    now_s: float, since_launch_s: float) -> Optional[str]:
        """An action dispatched (None for a cancel); the first sets the start-up time (wall s since launch)."""
        if name == "cancel_action":
            return None
        signature = "(" + " ".join([name] + list(args)) + ")"
        with self._lock:
            if math.isnan(self.report.startup_s):
                self.report.startup_s = round(since_launch_s, 3)
            self._running[(plan_id, action_id)] = _Running(signature, name, float(duration_s), now_s)
            self._replans.on_dispatch(now_s, plan_id)
        return f"dispatch #{action_id} {signature} [{duration_s:.2f} s]"

    def on_feedback(self, plan_id: int, action_id: int, status: int, why: str, now_s: float) -> Optional[str]:
        """An action's end (other feedback and actions not seen dispatched: None)."""
        if status not in ENDING:
            return None
        ok = status == ACTION_SUCCEEDED_TO_GOAL_STATE
        with self._lock:
            running = self._running.pop((plan_id, action_id), None)
            if running is None:
                return None
            if not ok:
                self._replans.on_action_failed(now_s)
            executed = now_s - running.dispatched_s
            self.report.timings.append(ActionTiming(running.signature, running.kind, running.planned_s, executed,
                                                    ok))
        if ok:
            return f"done     #{action_id} {running.kind} in {executed:.2f} s (planned {running.planned_s:.2f})"
        return f"FAILED   #{action_id} {running.kind} after {executed:.2f} s: {why or 'no reason given'}"

    def finish(self) -> None:
        """The report's maximum score (from the orders) and replans, at the end of the trial."""
        with self._lock:
            self.report.competition_state = self.state
            self.report.max_score = max_score_of_orders(self._orders) if self._orders else math.nan
            self.report.replan_events = self._replans.finish()


def summary_lines(data: Mapping[str, Any]) -> List[str]:
    """The console lines of a finished trial's KPIs (``KpiReport.as_dict``)."""
    lines = [f"game score {data['game_score']} / {data['max_score']}, total process time "
             f"{data['total_process_time']} s, product travel time {data['product_travel_time']} s, "
             f"{data['replans']} replan(s), planning {data['planning_time_s']} s, wall {data['wall_time_s']} s, "
             f"start-up {data['startup_s']} s (launch to first dispatch)"]
    if data.get("replan_causes"):
        lines.append(f"  replans: {', '.join(data['replan_causes'])}; latency {data['replan_latency_s']} s "
                     f"(median {data['replan_latency_median_s']} s)")
    for kind, stats in (data.get("duration_ratios") or {}).items():
        lines.append(f"  {kind}: executed/planned {stats['ratio']:.3f} over {stats['samples']} "
                     f"({100 * stats['within_10_percent']:.0f} % within 10 %)")
    return lines
