"""The knowledge base node's ``~`` parameters (a frozen, validated config; ROS-free)."""
from __future__ import annotations

from dataclasses import dataclass

from agile_cell.params import GetParam, number, read_params, text


@dataclass(frozen=True)
class KnowledgeBaseConfig:
    """The node's ``~`` parameters (see KnowledgeBaseNode)."""
    domain_path: str = text("", non_empty=True, hint="set it to the PDDL domain file, e.g. in "
                                                     "launch/includes/knowledge_base.launch")
    problem_path: str = text("")
    kb_rate_hz: float = number(10.0, gt=0.0, le=1000.0, param="kb_rate")

    @classmethod
    def from_params(cls, get_param: GetParam) -> "KnowledgeBaseConfig":
        """Read and validate the parameters (ParamError: one breaks its rule)."""
        return read_params(cls, get_param)
