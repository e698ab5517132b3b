"""The ``~`` parameters every action interface reads (a frozen, validated config; ROS-free).

``get_param`` is passed in: ``rospy.get_param`` in a node, a dict lookup in a test.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Sequence, Tuple

from agile_cell.params import GetParam, ParamError, read_params, text
from agile_cell.planning.ros.rosplan_names import DEFAULT_KNOWLEDGE_BASE

DEFAULT_DISPATCH_TOPIC = "/rosplan_plan_dispatcher/action_dispatch"
DEFAULT_FEEDBACK_TOPIC = "/rosplan_plan_dispatcher/action_feedback"


def _names(param: str, value: Any) -> Tuple[str, ...]:
    if value is None or value == "":
        return ()
    if isinstance(value, str):
        return tuple(n for n in value.replace(",", " ").split() if n)
    if isinstance(value, (list, tuple)):
        return tuple(str(n).strip() for n in value if str(n).strip())
    raise ParamError(param, value, "must be an operator name, a comma-separated string or a list")


@dataclass(frozen=True)
class ActionInterfaceConfig:
    """The ``~`` parameters every action interface reads.

    ``pddl_action_names`` empty and ``all_operators`` True: serve every operator of the domain.
    """
    pddl_action_names: Tuple[str, ...] = ()
    knowledge_base: str = text(DEFAULT_KNOWLEDGE_BASE, empty_is_default=True)
    action_dispatch_topic: str = text(DEFAULT_DISPATCH_TOPIC)
    action_feedback_topic: str = text(DEFAULT_FEEDBACK_TOPIC)
    all_operators: bool = False

    @classmethod
    def from_params(cls, get_param: GetParam, default_names: Sequence[str] = (),
                    all_operators_by_default: bool = False) -> "ActionInterfaceConfig":
        """Read ``~pddl_action_name`` (one name) and/or ``~pddl_action_names`` (list), the KB and topics.

        Raises:
            ParamError: a parameter breaks its rule, or no operator name and ``all_operators_by_default`` False.
        """
        names = _names("~pddl_action_name", get_param("~pddl_action_name", "")) + \
            _names("~pddl_action_names", get_param("~pddl_action_names", []))
        names = tuple(dict.fromkeys(n.lower() for n in (names or tuple(default_names))))
        if not names and not all_operators_by_default:
            raise ParamError("~pddl_action_name", "", "is required [hint: the PDDL operator this interface "
                             "executes, e.g. _pddl_action_name:=goto_waypoint]")
        return replace(read_params(cls, get_param), pddl_action_names=names, all_operators=not names)
