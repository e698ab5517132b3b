"""The knowledge population node's ``~`` parameters (a frozen, validated config; ROS-free)."""
from __future__ import annotations

import os
from dataclasses import dataclass

import rospkg

from agile_cell.params import GetParam, flag, read_params, seconds, text
from agile_cell.planning.ros.rosplan_names import DEFAULT_KNOWLEDGE_BASE


@dataclass(frozen=True)
class KnowledgePopulationConfig:
    """The node's ``~`` parameters (see KnowledgePopulationNode)."""

    knowledge_base: str = text(DEFAULT_KNOWLEDGE_BASE, empty_is_default=True)
    duration_model_path: str = text("")
    order_batch_s: float = seconds(0.5, positive=False)
    setup_timeout_s: float = seconds(120.0)
    watch_period_s: float = seconds(1.0, positive=False)
    watch_confirm_s: float = seconds(2.0, positive=False)
    plan_topic: str = text("/rosplan_planner_interface/planner_output", empty_is_default=True)
    kinematics_cache: bool = flag(True)
    kinematics_cache_dir: str = text("")

    def cache_dir(self) -> str:
        """Where the kinematics' facts are kept ("" = not kept): ``~kinematics_cache_dir``, or
        ``<ROS home>/agile_cell`` (``$ROS_HOME``, else ``~/.ros``) when that is empty."""
        if not self.kinematics_cache:
            return ""
        if self.kinematics_cache_dir:
            return os.path.expanduser(self.kinematics_cache_dir)
        return os.path.join(rospkg.get_ros_home(), "agile_cell")

    @classmethod
    def from_params(cls, get_param: GetParam) -> "KnowledgePopulationConfig":
        """Read and validate the parameters (ParamError: one breaks its rule)."""
        return read_params(cls, get_param)
