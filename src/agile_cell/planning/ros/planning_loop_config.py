"""The planning loop's ``~`` parameters (a frozen, validated config; ROS-free)."""
from __future__ import annotations

from dataclasses import dataclass

from agile_cell.params import GetParam, flag, integer, read_params, seconds, text
from agile_cell.planning.ros.rosplan_names import DEFAULT_KNOWLEDGE_BASE


@dataclass(frozen=True)
class PlanningLoopConfig:
    """The node's ``~`` parameters (see PlanningLoopNode)."""
    knowledge_base: str = text(DEFAULT_KNOWLEDGE_BASE, empty_is_default=True)
    problem_interface: str = text("rosplan_problem_interface", empty_is_default=True)
    planner_interface: str = text("rosplan_planner_interface", empty_is_default=True)
    parsing_interface: str = text("rosplan_parsing_interface", empty_is_default=True)
    plan_dispatcher: str = text("rosplan_plan_dispatcher", empty_is_default=True)
    autostart: bool = flag(True)
    max_replans: int = integer(10, ge=0, le=100000)
    wait_for_goals: bool = flag(True)
    output_dir: str = text("")
    data_path: str = text("")
    use_planning_params: bool = flag(True)
    setup_timeout_s: float = seconds(60.0)
    goal_poll_s: float = seconds(1.0)
    plan_topic_wait_s: float = seconds(2.0)
    resense_service: str = text("")
    domain_path: str = text("")
    peer_wait_s: float = seconds(20.0)
    max_peer_losses: int = integer(5, ge=0, le=100000)
    world_change_topic: str = text("")

    @classmethod
    def from_params(cls, get_param: GetParam) -> "PlanningLoopConfig":
        """Read and validate the parameters (ParamError: one breaks its rule)."""
        return read_params(cls, get_param)
