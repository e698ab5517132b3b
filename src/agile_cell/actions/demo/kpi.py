"""The demo's key performance indicators (pure): ARIAC's score block, planning and action timing.

``kpi.json`` keys: ``game_score``, ``max_score``, ``total_process_time``, ``product_travel_time``
(ARIAC's, sim s), ``plan_makespan`` (the last plan's, s), ``plan_makespans`` (every plan's),
``planning_time_s`` (sum over the planning cycles), ``replans`` (cycles that followed a failed
one; a new cycle for changed goals is not a replan),
``wall_time_s``, ``setup_s`` and ``startup_s`` (wall s from the launch, i.e. the start of the
roslaunch or rostest process, ``startup_from``, to the competition start and to the first
dispatched action), ``real_time_factor``, ``actions`` (every action that ended, in dispatch order:
``{action, kind, planned_s, executed_s, succeeded}``) and ``duration_ratios`` (per action kind:
executed / planned over the successful actions, with the sample count), plus
``duration_factors`` (the calibration factors the plans were made with), ``trial`` and
``competition_state`` (at the end), and the replans' causes and latencies (see
:mod:`agile_cell.actions.demo.replans`): ``replan_causes`` (one per failed cycle another followed,
changed goals included), ``replan_latency_s`` (event to the next plan's first dispatch, sim s),
``replan_latency_median_s`` and ``replan_details``.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Mapping, Optional, Sequence

from agile_cell.actions.demo.replans import Replan, latency_summary

_FIELD = re.compile(r"^(Total game score|Total process time|Product travel time):\s*\[([^\]]*)\]",
                    re.MULTILINE)
_FINAL = re.compile(r"Final score:\s*([-+0-9.eE]+)")


@dataclass(frozen=True)
class ScoreSummary:
    """The three game-level numbers of ARIAC's end-of-trial printout."""

    game_score: float
    total_process_time_s: float
    product_travel_time_s: float


def parse_score_report(text: str) -> Optional[ScoreSummary]:
    """The game-level numbers of an ARIAC score printout, or None if it has none."""
    values: Dict[str, float] = {}
    for match in _FIELD.finditer(text):
        try:
            values[match.group(1)] = float(match.group(2))
        except ValueError:
            continue
    if "Total game score" not in values:
        final = _FINAL.search(text)
        if final is None:
            return None
        values["Total game score"] = float(final.group(1))
    return ScoreSummary(values["Total game score"], values.get("Total process time", math.nan),
                        values.get("Product travel time", math.nan))


@dataclass(frozen=True)
class ActionTiming:
    """One dispatched action: what was planned and how long it ran (sim s; None: never ended)."""

    action: str          # "(ur_pick ur10 station_bin3 ...)"
    kind: str            # operator name
    planned_s: float
    executed_s: Optional[float]
    succeeded: bool

    def as_dict(self) -> Dict[str, object]:
        return {"action": self.action, "kind": self.kind, "planned_s": round(self.planned_s, 4),
                "executed_s": None if self.executed_s is None else round(self.executed_s, 4),
                "succeeded": self.succeeded}


@dataclass(frozen=True)
class CycleRecord:
    """One planning cycle as the loop reported it."""

    cycle: int
    plan_found: bool
    plan_makespan_s: float
    planning_time_s: float


def duration_ratios(timings: Iterable[ActionTiming]) -> Dict[str, Dict[str, float]]:
    """Per kind: {ratio: sum executed / sum planned, mean_abs_error: mean |executed/planned - 1|,
    samples} over the successful actions with a planned duration > 0."""
    grouped: Dict[str, List[ActionTiming]] = {}
    for timing in timings:
        if timing.succeeded and timing.executed_s is not None and timing.planned_s > 0:
            grouped.setdefault(timing.kind, []).append(timing)
    result = {}
    for kind, items in sorted(grouped.items()):
        planned = sum(t.planned_s for t in items)
        executed = sum(t.executed_s for t in items)
        errors = [abs(t.executed_s / t.planned_s - 1.0) for t in items]
        result[kind] = {"ratio": round(executed / planned, 4),
                        "mean_abs_error": round(sum(errors) / len(errors), 4),
                        "within_10_percent": round(sum(1 for e in errors if e <= 0.10) / len(errors), 4),
                        "samples": len(items)}
    return result


@dataclass
class KpiReport:
    """Everything kpi.json holds; fill it as the run goes, then :meth:`as_dict`."""

    max_score: float = math.nan
    score: Optional[ScoreSummary] = None
    current_score: Optional[float] = None
    cycles: List[CycleRecord] = field(default_factory=list)
    timings: List[ActionTiming] = field(default_factory=list)
    wall_time_s: float = math.nan
    real_time_factor: float = math.nan
    competition_state: str = ""
    duration_factors: Dict[str, float] = field(default_factory=dict)
    trial: str = ""
    replans: int = 0
    achieved_real_time_factor: float = math.nan
    planning_gave_up: str = ""
    replan_events: List[Replan] = field(default_factory=list)
    setup_s: float = math.nan            # wall s, launch -> competition started
    startup_s: float = math.nan          # wall s, launch -> first action dispatched
    launched_by: str = ""

    def as_dict(self) -> Dict[str, object]:
        """The kpi.json content (NaN becomes null)."""
        plans = [c for c in self.cycles if c.plan_found]
        game_score = self.score.game_score if self.score else self.current_score
        data = {
            "game_score": game_score,
            "max_score": self.max_score,
            "total_process_time": self.score.total_process_time_s if self.score else None,
            "product_travel_time": self.score.product_travel_time_s if self.score else None,
            "plan_makespan": plans[-1].plan_makespan_s if plans else None,
            "plan_makespans": [round(c.plan_makespan_s, 4) for c in plans],
            "planning_time_s": round(sum(c.planning_time_s for c in self.cycles), 4),
            "replans": self.replans,
            "planning_gave_up": self.planning_gave_up or None,
            "wall_time_s": self.wall_time_s,
            "setup_s": self.setup_s,
            "startup_s": self.startup_s,
            "startup_from": self.launched_by or None,
            "real_time_factor": self.real_time_factor,
            "achieved_real_time_factor": self.achieved_real_time_factor,
            "competition_state": self.competition_state,
            "trial": self.trial,
            "duration_factors": dict(self.duration_factors),
            "actions": [t.as_dict() for t in self.timings],
            "duration_ratios": duration_ratios(self.timings),
            **latency_summary(self.replan_events),
        }
        return {key: _json_number(value) for key, value in data.items()}


def _json_number(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def full_score(report: Mapping[str, object]) -> bool:
    """True when kpi.json says the game score reached the maximum."""
    score, best = report.get("game_score"), report.get("max_score")
    return isinstance(score, (int, float)) and isinstance(best, (int, float)) and score >= best > 0


def max_score_of_orders(orders: Sequence["OrderLike"]) -> float:
    """ARIAC's best game score for the announced orders: 3 points per product per shipment
    (presence, all-products bonus, pose). An update (``<order>_update_<n>``) replaces its base order."""
    latest: Dict[str, float] = {}
    for order in orders:
        base = order.order_id.split("_update", 1)[0]
        latest[base] = float(sum(3 * len(shipment.products) for shipment in order.shipments))
    return sum(latest.values())


class OrderLike:  # pragma: no cover - typing only
    order_id: str
    shipments: Sequence
