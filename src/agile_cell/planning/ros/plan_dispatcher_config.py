"""The plan dispatcher's ``~`` parameters (a frozen, validated config; ROS-free, so peers may read it)."""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Dict, Tuple

from agile_cell.params import GetParam, ParamError, Rule, flag, items, number, read_params, read_value, seconds, text
from agile_cell.planning.dispatch import parse_extra_margins
from agile_cell.planning.ros.rosplan_names import DEFAULT_KNOWLEDGE_BASE

PLAN_TYPES = ("esterel", "simple")
DEFAULT_PLAN_TOPIC = "/rosplan_parsing_interface/complete_plan"
#: ``~action_timeout_fraction`` (ROSPlan's name): the timeout is (1 + f) x the planned duration.
TIMEOUT_FRACTION = Rule("number", gt=-1.0, le=999.0, optional=True)


@dataclass(frozen=True)
class PlanDispatcherConfig:
    """The node's ``~`` parameters (see PlanDispatcherNode)."""
    knowledge_base: str = text(DEFAULT_KNOWLEDGE_BASE, empty_is_default=True)
    plan_topic: str = text(DEFAULT_PLAN_TOPIC, empty_is_default=True)
    plan_type: str = text("esterel", choices=PLAN_TYPES, lower=True)
    action_dispatch_topic: str = text("action_dispatch")
    action_feedback_topic: str = text("action_feedback")
    plan_graph_topic: str = text("plan_graph")
    display_edge_type: bool = flag(False)
    timeout_actions: bool = flag(True)
    action_timeout_factor: float = number(2.0, gt=0.0, le=1000.0)
    action_timeout_margin_s: float = seconds(5.0, positive=False)
    action_timeout_extra_s: Tuple[str, ...] = items((), split=True)
    precondition_wait_s: float = seconds(2.0, positive=False)
    wait_for_planned_start: bool = flag(True)
    check_over_all: bool = flag(True)
    time_scale: float = number(1.0, gt=0.0, le=1.0e6)
    dispatch_rate_hz: float = number(20.0, gt=0.0, le=1000.0, param="dispatch_rate")
    wait_for_plan_s: float = seconds(2.0, positive=False)
    cancel_wait_s: float = seconds(2.0, positive=False)
    subscriber_wait_s: float = seconds(5.0, positive=False)

    @classmethod
    def from_params(cls, get_param: GetParam) -> "PlanDispatcherConfig":
        """Read and validate the parameters (``~action_timeout_fraction`` f sets the factor to 1 + f).

        Raises:
            ParamError: a parameter breaks its rule.
        """
        config = read_params(cls, get_param)
        try:
            parse_extra_margins(config.action_timeout_extra_s)
        except ValueError as error:
            raise ParamError("~action_timeout_extra_s", config.action_timeout_extra_s, str(error)) from None
        fraction = read_value(get_param, "~action_timeout_fraction", None, TIMEOUT_FRACTION)
        return config if fraction is None else replace(config, action_timeout_factor=1.0 + fraction)

    @property
    def extra_margins_s(self) -> Dict[str, float]:
        """Operator -> extra timeout margin (unscaled s), from ``~action_timeout_extra_s``."""
        return parse_extra_margins(self.action_timeout_extra_s)
