"""The configs of the knowledge base, problem interface and parsing interface nodes: ROS-free
modules beside their nodes, read through any ``get_param``."""
from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any, Dict

import pytest

from agile_cell.params import ParamError
from test_import_rules import imports_of

SRC = Path(__file__).resolve().parents[2] / "src"
#: config module -> (its config class, the node module that uses it)
CONFIGS = {
    "agile_cell.planning.ros.knowledge_base_config": ("KnowledgeBaseConfig", "knowledge_base_node"),
    "agile_cell.planning.ros.problem_interface_config": ("ProblemInterfaceConfig", "problem_interface_node"),
    "agile_cell.planning.ros.parsing_interface_config": ("ParsingInterfaceConfig", "parsing_interface_node"),
}
ROS_PACKAGES = ("rospy", "rosplan_knowledge_msgs", "rosplan_dispatch_msgs", "std_msgs", "std_srvs", "genpy")


def _getter(values: Dict[str, Any]):
    return lambda name, default: values.get(name, default)


@pytest.mark.parametrize("module", sorted(CONFIGS))
def test_a_config_module_imports_nothing_of_ros(module):
    path = SRC / Path(*module.split(".")).with_suffix(".py")
    wrong = sorted(n for n in imports_of(path.read_text(), module)
                   if n.split(".")[0] in ROS_PACKAGES or n.endswith("_node"))
    assert not wrong, f"{module} imports {wrong}"


@pytest.mark.parametrize("module", sorted(CONFIGS))
def test_the_node_module_uses_the_config_of_its_config_module(module):
    class_name, node = CONFIGS[module]
    node_module = importlib.import_module(f"agile_cell.planning.ros.{node}")
    assert getattr(node_module, class_name) is getattr(importlib.import_module(module), class_name)


def test_the_configs_read_and_validate_their_parameters():
    from agile_cell.planning.ros.knowledge_base_config import KnowledgeBaseConfig
    from agile_cell.planning.ros.parsing_interface_config import ParsingInterfaceConfig
    from agile_cell.planning.ros.problem_interface_config import ProblemInterfaceConfig

    assert KnowledgeBaseConfig.from_params(_getter({"~domain_path": "/d.pddl", "~kb_rate": 5})).kb_rate_hz == 5.0
    with pytest.raises(ParamError):
        KnowledgeBaseConfig.from_params(_getter({}))  # the domain is required
    assert ProblemInterfaceConfig.from_params(_getter({"~knowledge_base": "/kb/"})).knowledge_base == "kb"
    with pytest.raises(ParamError):
        ProblemInterfaceConfig.from_params(_getter({"~knowledge_base": "//"}))
    assert ParsingInterfaceConfig.from_params(_getter({"~plan_type": "Simple"})).plan_type == "simple"
