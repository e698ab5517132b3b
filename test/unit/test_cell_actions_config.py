"""cell_actions reads the plan dispatcher's timeouts with the dispatcher's own rules."""
from __future__ import annotations

import math
from typing import Any, Callable, Dict

import pytest

from agile_cell.actions.interfaces.cell_actions_config import dispatcher_timeouts
from agile_cell.actions.sensor_silence import DispatchTimeouts
from agile_cell.params import ParamError, params_of
from agile_cell.planning.ros.plan_dispatcher_config import PlanDispatcherConfig

DISPATCHER = "/rosplan_plan_dispatcher"


def _getter(values: Dict[str, Any]) -> Callable[[str, Any], Any]:
    return lambda name, default=None: values.get(name, default)


@pytest.mark.parametrize("param, value", [
    ("action_timeout_factor", math.nan),
    ("action_timeout_factor", "fast"),
    ("action_timeout_factor", -2.0),
    ("action_timeout_margin_s", math.inf),
    ("timeout_actions", "maybe"),
    ("action_timeout_extra_s", "qc_check:soon"),
    ("action_timeout_fraction", -1.0),
])
def test_a_bad_dispatcher_value_is_refused_by_both_nodes_naming_it(param, value):
    values = {f"{DISPATCHER}/{param}": value}
    with pytest.raises(ParamError) as in_dispatcher:
        PlanDispatcherConfig.from_params(params_of(DISPATCHER, _getter(values)))
    with pytest.raises(ParamError) as in_cell_actions:
        dispatcher_timeouts(DISPATCHER, _getter(values))
    assert str(in_cell_actions.value) == str(in_dispatcher.value)
    assert param in str(in_cell_actions.value)


def test_the_timeouts_are_the_dispatchers_own_settings():
    values = {f"{DISPATCHER}/action_timeout_fraction": 0.5, f"{DISPATCHER}/action_timeout_margin_s": "3",
              f"{DISPATCHER}/timeout_actions": "true", f"{DISPATCHER}/action_timeout_extra_s": "qc_check:60"}
    assert dispatcher_timeouts(DISPATCHER, _getter(values)) == DispatchTimeouts(
        factor=1.5, margin_s=3.0, enabled=True, extra_s=(("qc_check", 60.0),))
    assert dispatcher_timeouts(DISPATCHER + "/", _getter(values)).factor == 1.5


def test_an_unset_dispatcher_gives_its_defaults():
    assert dispatcher_timeouts(DISPATCHER, _getter({})) == DispatchTimeouts()


def test_params_of_reads_only_private_names_in_the_peers_namespace():
    seen = []
    get = params_of("/peer", lambda name, default: seen.append(name) or default)
    get("~rate", 1.0)
    get("/global", 2.0)
    assert seen == ["/peer/rate", "/global"]
