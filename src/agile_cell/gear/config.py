"""The cell node's ``~`` parameters, read once into a validated, frozen dataclass (no rospy)."""
from __future__ import annotations

from dataclasses import dataclass, replace

from agile_cell.params import MAX_SECONDS, GetParam, ParamError, flag, integer, number, read_params, seconds, text

MAX_PHYSICS_DT_S = 0.01              # coarser steps break the gripper and belt models


@dataclass(frozen=True)
class CellNodeConfig:
    """What the node was asked to do. Periods are sim seconds; the service timeout is wall seconds."""

    trial_path: str = text("", param="trial")                  # "": the default trial
    gui: bool = flag(False)
    real_time_factor: float = number(1.0, ge=0.0, le=1.0e6)    # 0: as fast as it can
    physics_dt_s: float = number(0.001, gt=0.0, le=MAX_PHYSICS_DT_S)
    seed: int = integer(0, ge=0, le=2 ** 32 - 1)
    score_log_path: str = text("")
    print_score: bool = flag(True)
    exit_on_done: bool = flag(False)
    development_mode: bool = flag(False)
    clock_period_s: float = number(0.002, gt=0.0, le=MAX_SECONDS)
    coarse_clock_period_s: float = number(0.01, gt=0.0, le=MAX_SECONDS)
    gripper_state_period_s: float = number(0.002, gt=0.0, le=MAX_SECONDS)
    service_timeout_s: float = seconds(5.0)
    planning_status_topic: str = text("/rosplan_planner_interface/planning_status")
    planning_cycle_topic: str = text("/rosplan_planning_loop/cycle")
    motion_search_topic: str = text("/cell_actions/motion_search")
    planning_real_time_factor: float = number(1.0, ge=0.0, le=1.0e6)   # 0: no limit
    init_real_time_factor: float = number(0.0, ge=0.0, le=1.0e6)       # 0: no limit

    @classmethod
    def from_params(cls, get_param: GetParam, default_trial_path: str) -> "CellNodeConfig":
        """Read every ``~`` parameter through ``get_param(name, default)`` and validate it.

        Raises:
            ParamError: a parameter has the wrong type or is out of range (the message names it).
        """
        config = read_params(cls, get_param, trial_path=default_trial_path)
        for name in ("clock_period_s", "coarse_clock_period_s", "gripper_state_period_s"):
            period_s = getattr(config, name)
            if period_s < config.physics_dt_s - 1e-12:
                raise ParamError("~" + name, period_s, f"must be >= ~physics_dt_s ({config.physics_dt_s} s)")
        return config if config.trial_path else replace(config, trial_path=default_trial_path)

    @property
    def paced(self) -> bool:
        """True when the loop sleeps to hold ``real_time_factor``."""
        return self.real_time_factor > 0.0
