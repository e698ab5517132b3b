"""The demo supervisor's ``~`` parameters (a frozen, validated config; ROS-free)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from agile_cell.params import GetParam, flag, number, read_params, seconds, text


@dataclass(frozen=True)
class DemoSupervisorConfig:
    """The node's ``~`` parameters (see DemoSupervisorNode)."""

    output_dir: str = text("")
    trial: str = text("")
    real_time_factor: Optional[float] = number(None, ge=0.0, le=1.0e6)    # None: not given
    duration_model_path: str = text("")
    setup_timeout_s: float = seconds(240.0)
    max_wall_time_s: float = seconds(1800.0)
    score_log_wait_s: float = seconds(10.0)
    population_node: str = text("/knowledge_population", empty_is_default=True)
    interface_node: str = text("/cell_actions", empty_is_default=True)
    planning_loop: str = text("/rosplan_planning_loop", empty_is_default=True)
    plan_dispatcher: str = text("/rosplan_plan_dispatcher", empty_is_default=True)
    end_launch: bool = flag(False)

    @classmethod
    def from_params(cls, get_param: GetParam) -> "DemoSupervisorConfig":
        """Read and validate the parameters (ParamError: one breaks its rule)."""
        return read_params(cls, get_param)
