"""The problem interface node's ``~`` parameters (a frozen, validated config; ROS-free)."""
from __future__ import annotations

from dataclasses import dataclass

from agile_cell.params import GetParam, ParamError, flag, read_params, text


def _node_name(name: str) -> str:
    return name.strip("/")


@dataclass(frozen=True)
class ProblemInterfaceConfig:
    """The node's ``~`` parameters (see ProblemInterfaceNode)."""
    knowledge_base: str = text("rosplan_knowledge_base", non_empty=True, then=_node_name)
    domain_path: str = text("")
    problem_path: str = text("")
    problem_topic: str = text("problem_instance", non_empty=True)
    include_timed_fluents: bool = flag(False)
    include_negative_facts: bool = flag(True)

    @classmethod
    def from_params(cls, get_param: GetParam) -> "ProblemInterfaceConfig":
        """Read and validate the parameters (ParamError: one breaks its rule, e.g. an empty name)."""
        config = read_params(cls, get_param)
        if not config.knowledge_base:
            raise ParamError("~knowledge_base", config.knowledge_base, "must name a node, not only slashes")
        return config
