"""The cell actions node's ``~`` parameters, and the plan dispatcher's timeouts it bounds its waits by.

ROS-free: ``get_param`` is passed in (``rospy.get_param`` in the node, a dict lookup in a test).
"""
from __future__ import annotations

from dataclasses import dataclass

from agile_cell.actions.sensor_silence import DispatchTimeouts
from agile_cell.params import GetParam, params_of, read_params, seconds, text
from agile_cell.planning.ros.plan_dispatcher_config import PlanDispatcherConfig


@dataclass(frozen=True)
class CellActionsConfig:
    """The node's own ``~`` parameters (the base reads its own, see ActionInterface)."""

    resense_service: str = text("/knowledge_population/resense", empty_is_default=True)
    resense_timeout_s: float = seconds(10.0)
    setup_timeout_s: float = seconds(120.0)
    plan_dispatcher: str = text("/rosplan_plan_dispatcher", empty_is_default=True)
    max_blackout_s: float = seconds(90.0)

    @classmethod
    def from_params(cls, get_param: GetParam) -> "CellActionsConfig":
        """Read and validate the parameters (ParamError: one breaks its rule)."""
        return read_params(cls, get_param)


def dispatcher_timeouts(dispatcher: str, get_param: GetParam) -> DispatchTimeouts:
    """The per-action timeout of the plan dispatcher named ``dispatcher``, read from its parameters
    with its own rules (:class:`PlanDispatcherConfig`; its defaults for those it has not set).

    Raises:
        ParamError: one of the dispatcher's parameters breaks its rule (the dispatcher refuses to
            start on it too, so the two nodes never disagree on the timeouts).
    """
    config = PlanDispatcherConfig.from_params(params_of(dispatcher, get_param))
    return DispatchTimeouts(factor=config.action_timeout_factor, margin_s=config.action_timeout_margin_s,
                            enabled=config.timeout_actions, extra_s=tuple(sorted(config.extra_margins_s.items())))
