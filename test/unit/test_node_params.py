"""Every node's numeric ~parameters are finite and in range; valid defaults still load."""
from __future__ import annotations

import math
from typing import Any, Callable, Dict, List, Tuple

import pytest

from agile_cell.actions.demo.demo_supervisor_config import DemoSupervisorConfig
from agile_cell.actions.interfaces.cell_actions_config import CellActionsConfig
from agile_cell.actions.population.config import KnowledgePopulationConfig
from agile_cell.gear.config import CellNodeConfig
from agile_cell.params import ParamError, param_name, rules_of
from agile_cell.planning.ros.action_interface import ActionInterfaceConfig
from agile_cell.planning.ros.knowledge_base_node import KnowledgeBaseConfig
from agile_cell.planning.ros.parsing_interface_node import ParsingInterfaceConfig
from agile_cell.planning.ros.plan_dispatcher_config import PlanDispatcherConfig
from agile_cell.planning.ros.planner_interface_node import PlannerInterfaceConfig
from agile_cell.planning.ros.planning_loop_config import PlanningLoopConfig
from agile_cell.planning.ros.problem_interface_node import ProblemInterfaceConfig
from agile_cell.planning.ros.simulated_action_node import SimulatedActionConfig
from agile_cell.viz.plan_viz_config import PlanVizConfig

Values = Dict[str, Any]
# config class -> how a node reads it, given its ~params (the required ones filled in)
READERS: Dict[type, Callable[[Values], Any]] = {
    CellNodeConfig: lambda v: CellNodeConfig.from_params(_getter(v), "/tmp/trial.yaml"),
    KnowledgeBaseConfig: lambda v: KnowledgeBaseConfig.from_params(_getter({"~domain_path": "/d.pddl", **v})),
    ProblemInterfaceConfig: lambda v: ProblemInterfaceConfig.from_params(_getter(v)),
    PlannerInterfaceConfig: lambda v: PlannerInterfaceConfig.from_params(_getter(v)),
    ParsingInterfaceConfig: lambda v: ParsingInterfaceConfig.from_params(_getter(v)),
    PlanDispatcherConfig: lambda v: PlanDispatcherConfig.from_params(_getter(v)),
    PlanningLoopConfig: lambda v: PlanningLoopConfig.from_params(_getter(v)),
    SimulatedActionConfig: lambda v: SimulatedActionConfig.from_params(_getter(v)),
    ActionInterfaceConfig: lambda v: ActionInterfaceConfig.from_params(_getter(v), default_names=("ur_move",)),
    KnowledgePopulationConfig: lambda v: KnowledgePopulationConfig.from_params(_getter(v)),
    CellActionsConfig: lambda v: CellActionsConfig.from_params(_getter(v)),
    DemoSupervisorConfig: lambda v: DemoSupervisorConfig.from_params(_getter(v)),
    PlanVizConfig: lambda v: PlanVizConfig.from_params(_getter(v)),
}


def _getter(values: Values) -> Callable[[str, Any], Any]:
    return lambda name, default=None: values.get(name, default)


def _numeric_params() -> List[Tuple[type, str, Any]]:
    return [(cls, param_name(field, rule), rule) for cls in READERS for field, rule in rules_of(cls).items()
            if rule.kind in ("number", "integer")]


def _bad_values(rule: Any) -> List[Any]:
    bad: List[Any] = [math.nan, "nan", math.inf, -math.inf, "fast"]
    low = rule.gt if rule.gt is not None else rule.ge
    high = rule.lt if rule.lt is not None else rule.le
    bad.append(low - 1.0 if rule.ge is not None else low)
    bad.append(high + 1.0 if rule.le is not None else high)
    if low >= 0:
        bad.append(-1.0)
    return bad


@pytest.mark.parametrize("cls", list(READERS), ids=lambda cls: cls.__name__)
def test_the_defaults_load(cls):
    assert isinstance(READERS[cls]({}), cls)


def _param_id(value) -> str:
    """A test id that is the same in every process (pytest-xdist compares them): no reprs."""
    return getattr(value, "__name__", None) or (value if isinstance(value, str) else type(value).__name__)


@pytest.mark.parametrize("cls, param, rule", _numeric_params(), ids=_param_id)
def test_every_numeric_parameter_has_both_bounds_and_refuses_nan_inf_and_out_of_range(cls, param, rule):
    assert (rule.gt is not None or rule.ge is not None) and (rule.lt is not None or rule.le is not None), \
        f"{cls.__name__} {param} needs a range"
    for value in _bad_values(rule):
        with pytest.raises(ParamError) as caught:
            READERS[cls]({param: value})
        assert caught.value.param == param and param in str(caught.value), (param, value)


@pytest.mark.parametrize("cls, param, value", [
    (PlannerInterfaceConfig, "~max_planning_time_s", "nan"),
    (PlanDispatcherConfig, "~time_scale", math.nan),
    (PlanDispatcherConfig, "~action_timeout_factor", math.nan),
    (PlanDispatcherConfig, "~action_timeout_fraction", math.nan),
    (PlanDispatcherConfig, "~action_timeout_fraction", -1.0),
    (KnowledgeBaseConfig, "~kb_rate", "nan"),
    (SimulatedActionConfig, "~fail_action_ids", [1, math.nan]),
])
def test_the_known_nan_cases_are_refused_by_name(cls, param, value):
    with pytest.raises(ParamError, match=param):
        READERS[cls]({param: value})
