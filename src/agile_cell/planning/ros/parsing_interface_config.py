"""The parsing interface node's ``~`` parameters (a frozen, validated config; ROS-free)."""
from __future__ import annotations

from dataclasses import dataclass

from agile_cell.params import GetParam, flag, integer, number, read_params, seconds, text
from agile_cell.planning.ros.rosplan_names import DEFAULT_KNOWLEDGE_BASE

PLAN_TYPES = ("esterel", "simple")
DEFAULT_PLANNER_TOPIC = "/rosplan_planner_interface/planner_output"


@dataclass(frozen=True)
class ParsingInterfaceConfig:
    """The node's ``~`` parameters (see ParsingInterfaceNode)."""
    knowledge_base: str = text(DEFAULT_KNOWLEDGE_BASE, empty_is_default=True)
    domain_path: str = text("")
    planner_topic: str = text(DEFAULT_PLANNER_TOPIC, empty_is_default=True)
    plan_topic: str = text("complete_plan", empty_is_default=True)
    plan_type: str = text("esterel", choices=PLAN_TYPES, lower=True)
    epsilon_time_s: float = number(0.01, ge=0.0, le=10.0, param="epsilon_time")
    wait_for_plan_s: float = seconds(2.0, positive=False)
    use_timed_knowledge: bool = flag(True)
    max_graph_edges: int = integer(200000, ge=1, le=10 ** 8)

    @classmethod
    def from_params(cls, get_param: GetParam) -> "ParsingInterfaceConfig":
        """Read and validate the parameters (ParamError: one breaks its rule)."""
        return read_params(cls, get_param)
