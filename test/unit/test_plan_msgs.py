"""Plans and esterel graphs <-> ROSPlan plan messages (no ROS master needed)."""
from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

from rosplan_dispatch_msgs.msg import CompletePlan, EsterelPlan
from agile_cell.planning.errors import PlanParseError
from agile_cell.planning.esterel import PLAN_START, build_esterel_graph
from agile_cell.planning.pddl.parser import load_domain
from agile_cell.planning.plan import make_plan, parse_plan_text
from agile_cell.planning.ros import convert
from agile_cell.planning.ros.plan_msgs import (
    CANCEL_ACTION, cancel_msg, complete_plan_msg, dispatch_msg, esterel_plan_msg, graph_from_esterel_msg,
    plan_from_complete_plan, plan_id_of)

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def domain():
    return load_domain(ROOT / "pddl" / "paper" / "domain.pddl")


@pytest.fixture(scope="module")
def plan():
    return parse_plan_text((ROOT / "test" / "data" / "paper" / "optimal_plan.txt").read_text())


def labels_of(domain):
    return lambda name: [convert.label(p) for p, _ in domain.action(name).params]


def test_dispatch_parameters_are_keyed_by_operator_labels(domain, plan):
    msg = dispatch_msg(plan.actions[0], labels_of(domain)(plan.actions[0].name), plan_id=7)
    assert msg.name == "ur_pick" and msg.plan_id == 7 and msg.action_id == 0
    assert [(p.key, p.value) for p in msg.parameters] == [
        ("ur", "ur"), ("locationa", "yellowbox3"), ("locationb", "yellowbox3"), ("piece", "disk7")]
    assert msg.duration == pytest.approx(1.5) and msg.dispatch_time == pytest.approx(0.0)
    with pytest.raises(PlanParseError):
        dispatch_msg(plan.actions[0], ["ur"])


def test_complete_plan_round_trip_keeps_ids_and_order(domain, plan):
    msg = complete_plan_msg(plan, labels_of(domain), plan_id=3)
    assert isinstance(msg, CompletePlan) and len(msg.plan) == len(plan.actions)
    back, dispatches = plan_from_complete_plan(msg)
    assert [a.action_id for a in back.actions] == [a.action_id for a in plan.actions]
    assert [a.args for a in back.actions] == [a.args for a in plan.actions]
    assert back.makespan == pytest.approx(plan.makespan, abs=1e-4)
    assert set(dispatches) == set(range(len(plan.actions))) and plan_id_of(msg) == 3


def test_esterel_round_trip_keeps_nodes_edges_and_unbounded_edges(domain, plan):
    graph = build_esterel_graph(plan, domain)
    msg = esterel_plan_msg(graph, labels_of(domain), plan_id=2)
    assert isinstance(msg, EsterelPlan) and len(msg.nodes) == 1 + 2 * len(plan.actions)
    assert any(e.duration_upper_bound == sys.float_info.max for e in msg.edges)
    back, dispatches = graph_from_esterel_msg(msg)
    assert [(n.node_id, n.node_type, n.edges_in, n.edges_out) for n in back.nodes] == \
        [(n.node_id, n.node_type, n.edges_in, n.edges_out) for n in graph.nodes]
    assert [(e.source_ids, e.sink_ids, e.edge_type) for e in back.edges] == \
        [(e.source_ids, e.sink_ids, e.edge_type) for e in graph.edges]
    assert any(math.isinf(e.upper_s) for e in back.edges)
    assert back.nodes[2].time_s == pytest.approx(plan.actions[0].end_s, abs=1e-4)
    assert plan_id_of(msg) == 2 and len(dispatches) == len(plan.actions)


def test_an_empty_plan_is_a_plan_start_node_only(domain):
    graph = build_esterel_graph(make_plan(()), domain)
    msg = esterel_plan_msg(graph, labels_of(domain), plan_id=4)
    assert [n.node_type for n in msg.nodes] == [PLAN_START] and plan_id_of(msg) == 4
    back, dispatches = graph_from_esterel_msg(msg)
    assert back.plan.actions == () and dispatches == {}


def test_malformed_esterel_messages_are_rejected(domain, plan):
    msg = esterel_plan_msg(build_esterel_graph(plan, domain), labels_of(domain))
    msg.nodes[1].node_id = 5
    with pytest.raises(PlanParseError, match="listed by id"):
        graph_from_esterel_msg(msg)
    msg = esterel_plan_msg(build_esterel_graph(plan, domain), labels_of(domain))
    msg.edges[0].sink_ids = [999]
    with pytest.raises(PlanParseError, match="missing node"):
        graph_from_esterel_msg(msg)


def test_cancel_message_names_the_running_action(domain, plan):
    msg = dispatch_msg(plan.actions[1], labels_of(domain)(plan.actions[1].name), plan_id=9)
    cancel = cancel_msg(msg)
    assert (cancel.name, cancel.action_id, cancel.plan_id) == (CANCEL_ACTION, 1, 9)
