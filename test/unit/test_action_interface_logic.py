"""Operator grounding for the dispatcher and action interfaces, and the simulated actions' failure rules."""
from __future__ import annotations

from pathlib import Path

import pytest
from diagnostic_msgs.msg import KeyValue

from agile_cell.planning.dispatch import ACTION_SUCCEEDED_TO_GOAL_STATE, EsterelDispatcher
from agile_cell.planning.esterel import build_esterel_graph
from agile_cell.planning.knowledge import Fact, FunctionValue, Inequality, KnowledgeStore, Update, UpdateType
from agile_cell.planning.pddl.model import FluentRef
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.plan import parse_plan_text
from agile_cell.planning.ros import convert
from agile_cell.planning.ros.action_interface import ActionInterfaceConfig, ActionInterfaceError
from agile_cell.planning.ros.operator_grounding import (
    GroundingError, bind_arguments, dispatch_conditions, effect_updates, ground_operator, operator_labels,
    restore_updates, touched_facts, touched_fluents)
from agile_cell.planning.ros.simulated_action_node import FailurePlan, SimulatedActionConfig

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "pddl" / "paper"
ROVERS = ROOT / "test" / "data" / "rovers_like"


@pytest.fixture(scope="module")
def paper():
    return load_domain(PAPER / "domain.pddl")


@pytest.fixture(scope="module")
def rovers():
    return load_domain(ROVERS / "domain.pddl")


def op_of(domain, name):
    """The DomainOperator the KB serves on domain/operator_details."""
    return convert.operator_to_msg(domain.action(name), domain)


def params(**pairs):
    return [KeyValue(key=k, value=v) for k, v in pairs.items()]


def params_getter(values):
    return lambda name, default=None: values.get(name, default)


# ---- binding -------------------------------------------------------------------------------


def test_arguments_are_bound_by_key_in_operator_order(paper):
    op = op_of(paper, "ur_move")
    assert operator_labels(op) == ("ur", "from", "to")
    dispatched = params(to="YellowBox4", ur="UR", **{"?from": "yellowbox3"})
    assert bind_arguments(op, dispatched) == ("ur", "yellowbox3", "yellowbox4")


def test_a_missing_key_is_an_error_naming_it(paper):
    with pytest.raises(GroundingError, match="to"):
        bind_arguments(op_of(paper, "ur_move"), params(ur="ur", **{"from": "yellowbox3"}))


def test_an_empty_operator_cannot_be_grounded():
    from rosplan_knowledge_msgs.msg import DomainOperator
    with pytest.raises(GroundingError, match="does not know"):
        ground_operator(DomainOperator(), ())


def test_wrong_arity_is_an_error(paper):
    with pytest.raises(GroundingError):
        ground_operator(op_of(paper, "ur_move"), ("ur", "yellowbox3"))


# ---- dispatch conditions -------------------------------------------------------------------


def test_dispatch_conditions_cover_at_start_and_over_all_literals(paper):
    grounded = ground_operator(op_of(paper, "ur_pick"), ("ur", "yellowbox3", "yellowbox3", "disk7"))
    items = dispatch_conditions(grounded)
    assert Fact("ur_at", ("ur", "yellowbox3")) in items
    assert Fact("is_in", ("disk7", "yellowbox3")) in items
    assert Fact("is_reachable", ("yellowbox3", "yellowbox3")) in items  # over all only
    assert items.count(Fact("ur_at", ("ur", "yellowbox3"))) == 1  # at start and over all: once
    without_over_all = dispatch_conditions(grounded, include_over_all=False)
    assert Fact("is_reachable", ("yellowbox3", "yellowbox3")) not in without_over_all


def test_dispatch_conditions_include_numeric_comparisons(paper):
    grounded = ground_operator(op_of(paper, "shippingbox_move"),
                               ("shippingbox1", "shippingbox2", "yellowbox1", "yellowbox2", "yellowbox2", "yellowbox3"))
    comparisons = [i for i in dispatch_conditions(grounded) if isinstance(i, Inequality)]
    assert len(comparisons) == 2
    assert comparisons[0].comparison.lhs == FluentRef("yellowbox-position", ("yellowbox2",))


def test_negative_conditions_are_negative_facts():
    domain = load_domain(ROOT / "test" / "data" / "satellite_like" / "domain.pddl")
    negatives = []
    for action in domain.actions:
        args = tuple(f"o{i}" for i in range(len(action.params)))
        grounded = ground_operator(convert.operator_to_msg(action, domain), args)
        negatives += [i for i in dispatch_conditions(grounded) if isinstance(i, Fact) and i.is_negative]
    assert negatives, "satellite_like has negative preconditions"


def test_over_all_literal_made_true_by_the_own_start_effect_is_not_checked_before_the_start():
    domain = load_domain(ROOT / "test" / "data" / "kb_test" / "domain.pddl")
    from agile_cell.planning.pddl.model import Action, Atom, TimedCondition, TimedEffect
    action = Action("hold", [("?r", "robot")], conditions=[TimedCondition("all", Atom("free", ("?r",)))],
                    effects=[TimedEffect("start", Atom("free", ("?r",)))])
    grounded = ground_operator(convert.operator_to_msg(action, domain), ("r1",))
    assert dispatch_conditions(grounded) == []


# ---- effects -------------------------------------------------------------------------------


def test_effects_are_deletes_then_adds_and_skip_sensed_predicates(paper):
    grounded = ground_operator(op_of(paper, "ur_move"), ("ur", "yellowbox3", "yellowbox4"))
    start = effect_updates(grounded, "start", {}, 2.0)
    assert [(u.update_type, u.item) for u in start] == [
        (UpdateType.REMOVE_KNOWLEDGE, Fact("ur_at", ("ur", "yellowbox3"))),
        (UpdateType.REMOVE_KNOWLEDGE, Fact("is_unoccupied", ("yellowbox4",))),
        (UpdateType.ADD_KNOWLEDGE, Fact("is_unoccupied", ("yellowbox3",)))]
    sensed = effect_updates(grounded, "start", {}, 2.0, sensed_predicates={"UR_AT"})
    assert Fact("ur_at", ("ur", "yellowbox3")) not in [u.item for u in sensed]
    assert effect_updates(grounded, "end", {}, 2.0) == [
        Update(UpdateType.ADD_KNOWLEDGE, Fact("ur_at", ("ur", "yellowbox4")))]


def test_numeric_assign_is_evaluated_on_the_kb_values(paper):
    grounded = ground_operator(op_of(paper, "shippingbox_move"),
                               ("shippingbox1", "shippingbox2", "yellowbox1", "yellowbox2", "yellowbox2", "yellowbox3"))
    values = {FluentRef("yellowbox-position", ("yellowbox2",)): 3.0,
              FluentRef("yellowbox-position", ("yellowbox3",)): 4.0}
    numeric = [u.item for u in effect_updates(grounded, "end", values, 2.0) if isinstance(u.item, FunctionValue)]
    assert numeric == [FunctionValue("abs_x_position", ("shippingbox1",), 3.0, "assign"),
                       FunctionValue("abs_x_position", ("shippingbox2",), 4.0, "assign")]


def test_increase_uses_the_dispatched_duration(rovers):
    grounded = ground_operator(op_of(rovers, "charge"), ("alpha", "base"))
    values = {FluentRef("charge_rate", ("alpha",)): 4.0}
    assert effect_updates(grounded, "end", values, 5.0) == [
        Update(UpdateType.ADD_KNOWLEDGE, FunctionValue("battery", ("alpha",), 20.0, "increase"))]
    with pytest.raises(GroundingError, match="charge_rate"):
        effect_updates(grounded, "end", {}, 5.0)


def test_restore_updates_give_back_the_values_from_before(rovers):
    grounded = ground_operator(op_of(rovers, "fly"), ("alpha", "base", "meadow"))
    values = {FluentRef("drain", ("base", "meadow")): 10.0, FluentRef("battery", ("alpha",)): 40.0,
              FluentRef("energy_used", ()): 0.0}
    applied = effect_updates(grounded, "start", values, 5.0)
    assert touched_facts(applied) == [Fact("drone_at", ("alpha", "base"))]
    assert touched_fluents(applied) == [FluentRef("battery", ("alpha",)), FluentRef("energy_used", ())]
    restore = restore_updates(applied, {Fact("drone_at", ("alpha", "base")): True},
                              {f: values.get(f) for f in touched_fluents(applied)})
    assert restore == [Update(UpdateType.ADD_KNOWLEDGE, Fact("drone_at", ("alpha", "base"))),
                       Update(UpdateType.ADD_KNOWLEDGE, FunctionValue("battery", ("alpha",), 40.0)),
                       Update(UpdateType.ADD_KNOWLEDGE, FunctionValue("energy_used", (), 0.0))]


# ---- the whole execution logic on a store, without ROS --------------------------------------


def test_the_optimal_paper_plan_executes_to_the_goal_on_a_store(paper):
    """Dispatcher + grounding + effects on a KnowledgeStore: what the nodes do over ROS."""
    problem = load_problem(PAPER / "problem.pddl", paper)
    store = KnowledgeStore(paper, clock=lambda: 0.0)
    store.load_problem(problem)
    plan = parse_plan_text((ROOT / "test" / "data" / "paper" / "optimal_plan.txt").read_text())
    graph = build_esterel_graph(plan, paper)
    ops = {a.name: op_of(paper, a.name) for a in paper.actions}
    now = [0.0]
    running = {}

    def values():
        return {FluentRef(v.function, v.args): v.value for v in store.functions()}

    def grounded(action):
        return ground_operator(ops[action.name], action.args)

    def check(action):
        items = dispatch_conditions(grounded(action))
        results = store.query(items)
        return all(results), str([i for i, r in zip(items, results) if not r])

    def dispatch(action):
        store.update_array(effect_updates(grounded(action), "start", values(), action.duration_s))
        running[action.action_id] = (now[0] + action.duration_s, action)

    dispatcher = EsterelDispatcher(graph, clock=lambda: now[0], dispatch_fn=dispatch, check_conditions_fn=check)
    result = None
    while result is None and now[0] < 200:
        result = dispatcher.tick()
        for action_id, (end, action) in sorted(running.items()):
            if end <= now[0]:
                del running[action_id]
                store.update_array(effect_updates(grounded(action), "end", values(), action.duration_s))
                dispatcher.on_feedback(action_id, ACTION_SUCCEEDED_TO_GOAL_STATE)
        now[0] += 0.05
    assert result is not None and result.success, result
    assert all(store.holds(goal) for goal in store.goals())
    assert store.function_value("abs_x_position", ("shippingbox1",)) is not None


# ---- configuration and failure injection ----------------------------------------------------


def test_action_interface_config_reads_one_or_several_names():
    config = ActionInterfaceConfig.from_params(params_getter({"~pddl_action_name": "UR_Move"}))
    assert config.pddl_action_names == ("ur_move",)
    several = ActionInterfaceConfig.from_params(params_getter({"~pddl_action_names": ["ur_pick", "ur_place"]}))
    assert several.pddl_action_names == ("ur_pick", "ur_place") and not several.all_operators
    assert ActionInterfaceConfig.from_params(params_getter({}), all_operators_by_default=True).all_operators
    assert ActionInterfaceConfig.from_params(params_getter({}), default_names=("ur_move",)).pddl_action_names == \
        ("ur_move",)
    with pytest.raises(ActionInterfaceError, match="pddl_action_name"):
        ActionInterfaceConfig.from_params(params_getter({}))


def test_simulated_config_defaults_use_the_planned_duration():
    config = SimulatedActionConfig.from_params(params_getter({}))
    assert config.action_duration_s == -1.0 and config.action_probability == 1.0 and config.time_scale == 1.0
    parsed = SimulatedActionConfig.from_params(params_getter({"~fail_once_on_args": ["UR_Place", "ur_pick ur"],
                                                              "~fail_action_ids": [3]}))
    assert parsed.fail_once_on_args == (("ur_place",), ("ur_pick", "ur")) and parsed.fail_action_ids == (3,)
    for bad in ({"~action_probability": 1.5}, {"~time_scale": 0}, {"~action_duration": "x"}):
        with pytest.raises(ActionInterfaceError):
            SimulatedActionConfig.from_params(params_getter(bad))


def test_failure_plan_fails_each_rule_once():
    failures = FailurePlan(action_ids=(2,), signature_prefixes=(("ur_place",), ("ur_pick", "ur", "yellowbox4")))
    assert failures.should_fail(0, "ur_pick", ("ur", "yellowbox3", "yellowbox3", "disk7")) is None
    assert "ur_pick ur yellowbox4" in failures.should_fail(1, "ur_pick", ("ur", "yellowbox4", "yellowbox4", "disk10"))
    assert failures.should_fail(1, "ur_pick", ("ur", "yellowbox4", "yellowbox4", "disk11")) is None
    assert "action id 2" in failures.should_fail(2, "ur_move", ("ur", "a", "b"))
    assert failures.should_fail(2, "ur_move", ("ur", "a", "b")) is None
    assert failures.should_fail(5, "UR_PLACE", ("ur", "a", "b", "disk1")) is not None
    assert failures.should_fail(6, "ur_place", ("ur", "a", "b", "disk1")) is None


def test_simulated_node_is_named_after_its_operator():
    from agile_cell.planning.ros.simulated_action_node import default_node_name
    assert default_node_name(["simulated_action", "_pddl_action_name:=UR_Move"]) == "rosplan_interface_ur_move"
    assert default_node_name(["simulated_action"]) == "rosplan_interface_simulated_actions"
