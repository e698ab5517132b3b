"""The planner interface's ``~`` parameters (a frozen, validated config; ROS-free, so peers may read it).

``get_param`` is passed in: ``rospy.get_param`` in the node, a dict lookup in a test.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Tuple

from agile_cell.params import GetParam, ParamError, flag, integer, items, number, read_params, seconds, text
from agile_cell.planning.planner.command import disallowed_reason
from agile_cell.planning.planner.improvers import ImproverLoadError, PlanImprover, load_improvers
from agile_cell.planning.planner.lpg import ANYTIME_LPG_COMMAND

MAX_WORKERS = 256
DEFAULT_PROBLEM_TOPIC = "/rosplan_problem_interface/problem_instance"
DEFAULT_DATA_PATH = "/tmp/agile_cell_planning/"


def directory(path: str) -> str:
    """``path`` with one trailing ``/`` (ROSPlan's data_path rule)."""
    return path if path.endswith("/") else path + "/"


def _cores(workers: int) -> int:
    """``workers``, or the number of cores for 0."""
    return workers or (os.cpu_count() or 1)


@dataclass(frozen=True)
class PlannerInterfaceConfig:
    """The node's ``~`` parameters (see PlannerInterfaceNode)."""
    domain_path: str = text("")
    problem_path: str = text("")
    data_path: str = text(DEFAULT_DATA_PATH, empty_is_default=True, then=directory)
    use_problem_topic: bool = flag(True)
    problem_topic: str = text(DEFAULT_PROBLEM_TOPIC, empty_is_default=True)
    planner_topic: str = text("planner_output", empty_is_default=True)
    planner_command: str = text(ANYTIME_LPG_COMMAND, empty_is_default=True)
    max_planning_time_s: float = seconds(10.0)
    workers: int = integer(0, ge=0, le=MAX_WORKERS, then=_cores)
    restart_s: float = seconds(0.0, positive=False)
    order_search_s: float = seconds(0.0, positive=False)
    epsilon_s: float = number(0.001, ge=0.0, le=1.0)
    repair_plans: bool = flag(True)
    allowed_planners: Tuple[str, ...] = items((), split=True)
    plan_improvers: Tuple[str, ...] = items((), split=True)
    replan_planning_time_s: float = seconds(0.0, positive=False)
    cycle_topic: str = text("")

    @classmethod
    def from_params(cls, get_param: GetParam) -> "PlannerInterfaceConfig":
        """Read and validate the parameters.

        Raises:
            ParamError: a parameter breaks its rule, ``~planner_command`` runs a program that
                ``~allowed_planners`` does not list, or a ``~plan_improvers`` spec does not load.
        """
        config = read_params(cls, get_param)
        refusal = disallowed_reason(config.planner_command, config.allowed_planners)
        if refusal is not None:
            raise ParamError("~planner_command", config.planner_command, refusal)
        config.improvers()
        return config

    def improvers(self) -> Tuple[PlanImprover, ...]:
        """The improvers ``~plan_improvers`` names (ParamError: a spec does not load)."""
        try:
            return load_improvers(self.plan_improvers)
        except ImproverLoadError as error:
            raise ParamError("~plan_improvers", error.spec, error.reason) from None
