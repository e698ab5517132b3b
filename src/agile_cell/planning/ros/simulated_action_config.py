"""The simulated action interface's own ``~`` parameters (a frozen, validated config; ROS-free).

``get_param`` is passed in: ``rospy.get_param`` in the node, a dict lookup in a test.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

from agile_cell.params import MAX_SECONDS, GetParam, flag, integer, items, number, read_params


def _prefixes(entries: Tuple[str, ...]) -> Tuple[Tuple[str, ...], ...]:
    """``"Goto_Waypoint kenny"`` -> ``("goto_waypoint", "kenny")``; blank entries dropped."""
    return tuple(tuple(entry.lower().split()) for entry in entries if entry.split())


@dataclass(frozen=True)
class SimulatedActionConfig:
    """The simulation's ``~`` parameters (see SimulatedActionNode)."""
    action_duration_s: float = number(-1.0, ge=-1.0, le=MAX_SECONDS, param="action_duration")
    action_duration_stddev_s: float = number(0.0, ge=0.0, le=MAX_SECONDS, param="action_duration_stddev")
    action_probability: float = number(1.0, ge=0.0, le=1.0)
    time_scale: float = number(1.0, gt=0.0, le=1.0e6)
    fail_action_ids: Tuple[int, ...] = items((), of="integer")
    fail_once_on_args: Tuple[Tuple[str, ...], ...] = items((), then=_prefixes)
    restore_on_failure: bool = flag(True)
    random_seed: Optional[int] = integer(None, ge=0, le=2 ** 32 - 1)

    @classmethod
    def from_params(cls, get_param: GetParam) -> "SimulatedActionConfig":
        """Read and validate the parameters (ParamError: one breaks its rule)."""
        return read_params(cls, get_param)
