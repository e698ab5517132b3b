"""The cell node's ``~`` parameters, read once into a validated, frozen dataclass (no rospy)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Optional

from agile_cell.gear.errors import GearError

GetParam = Callable[[str, Any], Any]

DEFAULT_REAL_TIME_FACTOR = 1.0
DEFAULT_PHYSICS_DT_S = 0.001
MAX_PHYSICS_DT_S = 0.01              # coarser steps break the gripper and belt models
DEFAULT_CLOCK_PERIOD_S = 0.002
DEFAULT_GRIPPER_STATE_PERIOD_S = 0.002
DEFAULT_SERVICE_TIMEOUT_S = 5.0


@dataclass(frozen=True)
class CellNodeConfig:
    """What the node was asked to do. Periods are sim seconds; the service timeout is wall seconds."""

    trial_path: str
    gui: bool = False
    real_time_factor: float = DEFAULT_REAL_TIME_FACTOR     # 0: as fast as it can
    physics_dt_s: float = DEFAULT_PHYSICS_DT_S
    seed: int = 0
    score_log_path: str = ""
    print_score: bool = True
    exit_on_done: bool = False
    development_mode: bool = True
    clock_period_s: float = DEFAULT_CLOCK_PERIOD_S
    gripper_state_period_s: float = DEFAULT_GRIPPER_STATE_PERIOD_S
    service_timeout_s: float = DEFAULT_SERVICE_TIMEOUT_S

    @classmethod
    def from_params(cls, get_param: GetParam, default_trial_path: str) -> "CellNodeConfig":
        """Read every ``~`` parameter through ``get_param(name, default)`` and validate it.

        Raises:
            GearError: a parameter has the wrong type or is out of range (the message names it).
        """
        trial_path = _text(get_param("~trial", default_trial_path), "~trial") or default_trial_path
        physics_dt_s = _number(get_param("~physics_dt_s", DEFAULT_PHYSICS_DT_S), "~physics_dt_s")
        if not 0.0 < physics_dt_s <= MAX_PHYSICS_DT_S:
            raise GearError(f"parameter ~physics_dt_s must be in (0, {MAX_PHYSICS_DT_S}] s, "
                            f"not {physics_dt_s}")
        real_time_factor = _number(get_param("~real_time_factor", DEFAULT_REAL_TIME_FACTOR),
                                   "~real_time_factor")
        if real_time_factor < 0.0:
            raise GearError(f"parameter ~real_time_factor must be >= 0 (0 = as fast as it can), "
                            f"not {real_time_factor}")
        config = cls(
            trial_path=trial_path,
            gui=_flag(get_param("~gui", False), "~gui"),
            real_time_factor=real_time_factor,
            physics_dt_s=physics_dt_s,
            seed=_integer(get_param("~seed", 0), "~seed"),
            score_log_path=_text(get_param("~score_log_path", ""), "~score_log_path"),
            print_score=_flag(get_param("~print_score", True), "~print_score"),
            exit_on_done=_flag(get_param("~exit_on_done", False), "~exit_on_done"),
            development_mode=_flag(get_param("~development_mode", True), "~development_mode"),
            clock_period_s=_period(get_param("~clock_period_s", DEFAULT_CLOCK_PERIOD_S),
                                   "~clock_period_s", physics_dt_s),
            gripper_state_period_s=_period(
                get_param("~gripper_state_period_s", DEFAULT_GRIPPER_STATE_PERIOD_S),
                "~gripper_state_period_s", physics_dt_s),
            service_timeout_s=_number(get_param("~service_timeout_s", DEFAULT_SERVICE_TIMEOUT_S),
                                      "~service_timeout_s"),
        )
        if config.service_timeout_s <= 0.0:
            raise GearError(f"parameter ~service_timeout_s must be > 0, not {config.service_timeout_s}")
        return config

    @property
    def paced(self) -> bool:
        """True when the loop sleeps to hold ``real_time_factor``."""
        return self.real_time_factor > 0.0


def _flag(value: Any, name: str) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.strip().lower() in ("true", "false"):
        return value.strip().lower() == "true"
    raise GearError(f"parameter {name} must be true or false, not {value!r}")


def _number(value: Any, name: str) -> float:
    if isinstance(value, bool):
        raise GearError(f"parameter {name} must be a number, not {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise GearError(f"parameter {name} must be a number, not {value!r}") from None
    if not math.isfinite(number):
        raise GearError(f"parameter {name} must be finite, not {value!r}")
    return number


def _integer(value: Any, name: str) -> int:
    number = _number(value, name)
    if not number.is_integer():
        raise GearError(f"parameter {name} must be an integer, not {value!r}")
    return int(number)


def _period(value: Any, name: str, physics_dt_s: float) -> float:
    period_s = _number(value, name)
    if period_s < physics_dt_s - 1e-12:
        raise GearError(f"parameter {name} must be >= ~physics_dt_s ({physics_dt_s} s), not {period_s}")
    return period_s


def _text(value: Optional[Any], name: str) -> str:
    if value is None:
        return ""
    if not isinstance(value, str):
        raise GearError(f"parameter {name} must be a string, not {value!r}")
    return value.strip()
