"""The ~params of the planning nodes (read once into validated dataclasses) and their small pure helpers."""
from __future__ import annotations

from pathlib import Path

import genpy
import pytest

from rosplan_knowledge_msgs.msg import KnowledgeItem
from agile_cell.planning.errors import PlanParseError
from agile_cell.planning.pddl.model import Atom, Not
from agile_cell.planning.pddl.parser import load_domain
from agile_cell.planning.planner.command import disallowed_reason
from agile_cell.planning.planner.lpg import ANYTIME_LPG_COMMAND
from agile_cell.planning.plan import parse_plan_text
from agile_cell.params import ParamError
from agile_cell.planning.ros.parsing_interface_node import (ParsingInterfaceConfig, check_plan_fits,
                                                            timed_literals_from_items)
from agile_cell.planning.ros.plan_dispatcher_node import PlanDispatcherConfig
from agile_cell.planning.ros.planner_interface_config import PlannerInterfaceConfig
from agile_cell.planning.ros.planning_loop_node import PlanningLoopConfig

ROOT = Path(__file__).resolve().parents[2]


def getter(values):
    return lambda name, default=None: values.get(name, default)


def test_planner_interface_defaults_are_rosplans_with_the_anytime_lpg_command():
    config = PlannerInterfaceConfig.from_params(getter({"~data_path": "/tmp/x"}))
    assert config.planner_command == ANYTIME_LPG_COMMAND and config.use_problem_topic
    assert config.problem_topic == "/rosplan_problem_interface/problem_instance"
    assert config.data_path == "/tmp/x/" and config.max_planning_time_s == 10.0 and config.workers >= 1
    for bad in ({"~max_planning_time_s": 0}, {"~workers": -1}, {"~max_planning_time_s": "soon"}):
        with pytest.raises(ParamError):
            PlannerInterfaceConfig.from_params(getter(bad))


def test_parsing_interface_plan_type_is_checked():
    assert ParsingInterfaceConfig.from_params(getter({})).plan_type == "esterel"
    assert ParsingInterfaceConfig.from_params(getter({"~plan_type": "Simple"})).plan_type == "simple"
    with pytest.raises(ParamError, match="plan_type"):
        ParsingInterfaceConfig.from_params(getter({"~plan_type": "pop"}))


def test_dispatcher_timeouts_are_on_by_default_and_fraction_sets_the_factor():
    config = PlanDispatcherConfig.from_params(getter({}))
    assert config.timeout_actions and config.action_timeout_factor == 2.0 and config.time_scale == 1.0
    assert PlanDispatcherConfig.from_params(getter({"~action_timeout_fraction": 0.5})).action_timeout_factor == 1.5
    assert config.extra_margins_s == {}
    extended = PlanDispatcherConfig.from_params(getter({"~action_timeout_extra_s": "qc_check:60"}))
    assert extended.extra_margins_s == {"qc_check": 60.0}
    for bad in ({"~plan_type": "x"}, {"~time_scale": 0}, {"~precondition_wait_s": -1},
                {"~action_timeout_extra_s": "qc_check"}, {"~action_timeout_extra_s": ["qc_check:-2"]}):
        with pytest.raises(ParamError):
            PlanDispatcherConfig.from_params(getter(bad))


def test_planning_loop_config():
    config = PlanningLoopConfig.from_params(getter({}))
    assert config.autostart and config.max_replans == 10 and config.wait_for_goals
    assert config.plan_dispatcher == "rosplan_plan_dispatcher"
    with pytest.raises(ParamError):
        PlanningLoopConfig.from_params(getter({"~max_replans": -1}))


def test_plans_must_fit_the_domain():
    domain = load_domain(ROOT / "pddl" / "paper" / "domain.pddl")
    check_plan_fits(parse_plan_text("0.0: (UR_MOVE ur yellowbox3 yellowbox4) [2.0]"), domain)
    with pytest.raises(PlanParseError, match="no operator"):
        check_plan_fits(parse_plan_text("0.0: (fly ur a b) [2.0]"), domain)
    with pytest.raises(PlanParseError, match="takes 3"):
        check_plan_fits(parse_plan_text("0.0: (ur_move ur a) [2.0]"), domain)


def test_timed_knowledge_becomes_timed_literals_relative_to_now():
    items = [KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="open", is_negative=True,
                           initial_time=genpy.Time.from_sec(105.0)),
             KnowledgeItem(knowledge_type=KnowledgeItem.FUNCTION, attribute_name="f", function_value=1.0,
                           initial_time=genpy.Time.from_sec(110.0))]
    literals = timed_literals_from_items(items, now_s=100.0)
    assert len(literals) == 1 and literals[0].time == pytest.approx(5.0)
    assert literals[0].literal == Not(Atom("open", ()))


def test_allowed_planners_empty_runs_any_program_as_rosplan():
    config = PlannerInterfaceConfig.from_params(getter({"~planner_command": "popf DOMAIN PROBLEM"}))
    assert config.allowed_planners == () and disallowed_reason(config.planner_command, ()) is None


def test_allowed_planners_refuses_other_programs_by_basename():
    config = PlannerInterfaceConfig.from_params(getter({"~allowed_planners": "lpg, popf"}))
    assert config.allowed_planners == ("lpg", "popf")
    assert disallowed_reason("/opt/planners/popf DOMAIN PROBLEM", config.allowed_planners) is None
    reason = disallowed_reason("bash -c 'rm -rf ~' DOMAIN PROBLEM", config.allowed_planners)
    assert "'bash'" in reason and "~allowed_planners" in reason
    assert "no program" in disallowed_reason("", ("lpg",))
    assert PlannerInterfaceConfig.from_params(getter({"~allowed_planners": ["lpg"]})).allowed_planners == ("lpg",)


def test_a_planner_command_outside_allowed_planners_is_a_bad_parameter():
    with pytest.raises(ParamError, match="~planner_command.*not in ~allowed_planners"):
        PlannerInterfaceConfig.from_params(getter({"~allowed_planners": ["popf"]}))


def test_a_replan_gets_the_replan_budget_once_the_loop_says_it_is_one():
    from types import SimpleNamespace
    from agile_cell.planning.ros.planning_call import planning_budget_s
    config = PlannerInterfaceConfig.from_params(getter({"~max_planning_time_s": 3.0, "~replan_planning_time_s": 1.5}))
    assert planning_budget_s(config, None) == 3.0                                    # no loop: every call
    assert planning_budget_s(config, SimpleNamespace(cycle=0, phase="planning")) == 3.0
    assert planning_budget_s(config, SimpleNamespace(cycle=0, phase="failed")) == 1.5  # a late report
    assert planning_budget_s(config, SimpleNamespace(cycle=2, phase="planning")) == 1.5
    off = PlannerInterfaceConfig.from_params(getter({"~max_planning_time_s": 3.0}))
    assert planning_budget_s(off, SimpleNamespace(cycle=2, phase="planning")) == 3.0


def test_a_requests_empty_fields_take_the_planner_interfaces_parameters():
    from agile_cell.planning.ros.planning_call import make_request
    config = PlannerInterfaceConfig.from_params(getter({"~domain_path": "/d.pddl", "~data_path": "/tmp/p"}))
    default = make_request(config)
    assert (default.domain_path, default.problem_path, default.data_path) == ("/d.pddl", "/tmp/p/problem.pddl", "/tmp/p/")
    assert default.planner_command == ANYTIME_LPG_COMMAND and default.use_problem_topic
    given = make_request(config, " /e.pddl ", data_path="/tmp/q", planner_command="popf DOMAIN PROBLEM",
                         use_problem_topic=False)
    assert (given.domain_path, given.problem_path, given.data_path) == ("/e.pddl", "/tmp/q/problem.pddl", "/tmp/q/")
    assert given.planner_command == "popf DOMAIN PROBLEM" and not given.use_problem_topic


def test_the_problem_comes_from_the_topic_written_to_the_file_or_from_the_file(tmp_path):
    from agile_cell.planning.errors import PlannerError
    from agile_cell.planning.ros.planning_call import make_request, problem_text
    config = PlannerInterfaceConfig.from_params(getter({"~data_path": str(tmp_path)}))
    request = make_request(config)
    with pytest.raises(PlannerError, match="no problem received on /topic"):
        problem_text(request, None, "/topic")
    assert problem_text(request, "(define (problem p))", "/topic") == "(define (problem p))"
    assert (tmp_path / "problem.pddl").read_text() == "(define (problem p))"
    from_file = make_request(config, use_problem_topic=False)
    assert problem_text(from_file, "ignored", "/topic") == "(define (problem p))"


def test_a_call_without_a_domain_or_with_a_refused_planner_is_answered_not_raised():
    import threading
    from agile_cell.planning.outcomes import PlanStatus
    from agile_cell.planning.ros.planning_call import make_request, run_planning_call
    config = PlannerInterfaceConfig.from_params(getter({"~allowed_planners": "lpg"}))

    def call(request):
        return run_planning_call(request, config, (), lambda r: "", 1.0, 0.0, threading.Event(),
                                 lambda *args: None, lambda text: None)
    assert call(make_request(config)).status is PlanStatus.BAD_INPUT
    refused = call(make_request(config, "/d.pddl", planner_command="popf DOMAIN PROBLEM"))
    assert refused.status is PlanStatus.REFUSED and not refused.found and "popf" in refused.message

