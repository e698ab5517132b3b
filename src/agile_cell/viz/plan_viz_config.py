"""The plan picture node's ``~`` parameters (a frozen, validated config; ROS-free)."""
from __future__ import annotations

from dataclasses import dataclass

from agile_cell.params import GetParam, flag, number, read_params, text

PLAN_TYPES = ("esterel", "complete")


@dataclass(frozen=True)
class PlanVizConfig:
    """The node's parameters (see PlanVizNode)."""
    plan_topic: str = text("/rosplan_parsing_interface/complete_plan")
    plan_type: str = text("esterel", choices=PLAN_TYPES)
    action_dispatch_topic: str = text("/rosplan_plan_dispatcher/action_dispatch")
    action_feedback_topic: str = text("/rosplan_plan_dispatcher/action_feedback")
    plan_graph_topic: str = text("/rosplan_plan_dispatcher/plan_graph")
    show_plan_graph: bool = flag(False)
    output_dir: str = text("")
    domain_path: str = text("")
    problem_path: str = text("")
    title: str = text("plan")
    dpi: float = number(60.0, ge=10.0, le=300.0)

    @classmethod
    def from_params(cls, get_param: GetParam) -> "PlanVizConfig":
        """Read every ``~param`` once (ParamError: one breaks its rule)."""
        return read_params(cls, get_param)
