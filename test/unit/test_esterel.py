"""Esterel plan graph construction (ROSPlan's PDDLEsterelPlanParser semantics) and its DOT output."""
import math
import os

import pytest

from agile_cell.planning.action_literals import PlanActionError
from agile_cell.planning.esterel import (ACTION_END, ACTION_START, CONDITION_EDGE, INTERFERENCE_EDGE, PLAN_START,
                                         START_END_ACTION_EDGE, build_esterel_graph, to_dot)
from agile_cell.planning.pddl.model import Action, Atom, Domain, Not, TimedCondition, TimedEffect, TimedLiteral
from agile_cell.planning.pddl.parser import load_domain
from agile_cell.planning.plan import parse_plan_text

PLANNER_DATA = os.path.join(os.path.dirname(__file__), "..", "data", "planner")

# pick (nodes 1,2) and belt_move (3,4) at 0, arm_move (5,6) at 1.501, place (7,8) at 2.502
MINICELL_PLAN = """0.000: (pick ur part1 bin1)  [1.500]
0.000: (belt_move box1 bin1 bin3)  [2.000]
1.501: (arm_move ur bin1 box1)  [1.000]
2.502: (place ur part1 box1)  [1.500]
"""


@pytest.fixture(scope="module")
def minicell():
    return load_domain(os.path.join(PLANNER_DATA, "minicell_domain.pddl"))


def atom(predicate, *args):
    return Atom(predicate, tuple(args))


def plain_action(name, params, preconditions, effects):
    return Action(name, params, [], [TimedCondition("start", f) for f in preconditions],
                  [TimedEffect("start", e) for e in effects], durative=False)


def driverlog_simple():
    """The classic driverlog-simple domain (ROSPlan's test/pddl/amazon), written as a model."""
    return Domain("driverlog-simple", actions=[
        plain_action("load-truck", [("?item", "item"), ("?truck", "truck"), ("?loc", "place")],
                     [atom("at", "?truck", "?loc"), atom("at", "?item", "?loc")],
                     [Not(atom("at", "?item", "?loc")), atom("in", "?item", "?truck")]),
        plain_action("unload-truck", [("?item", "item"), ("?truck", "truck"), ("?loc", "place")],
                     [atom("at", "?truck", "?loc"), atom("in", "?item", "?truck")],
                     [Not(atom("in", "?item", "?truck")), atom("at", "?item", "?loc")]),
        plain_action("board-truck", [("?driver", "driver"), ("?truck", "truck"), ("?loc", "place")],
                     [atom("at", "?truck", "?loc"), atom("at", "?driver", "?loc")],
                     [Not(atom("at", "?driver", "?loc")), atom("in", "?driver", "?truck")]),
        plain_action("drive-truck", [("?truck", "truck"), ("?from", "place"), ("?to", "place"), ("?driver", "driver")],
                     [atom("at", "?truck", "?from"), atom("in", "?driver", "?truck"), atom("link", "?from", "?to")],
                     [Not(atom("at", "?truck", "?from")), atom("at", "?truck", "?to")]),
        plain_action("walk", [("?driver", "driver"), ("?from", "place"), ("?to", "place")],
                     [atom("at", "?driver", "?from"), atom("path", "?from", "?to")],
                     [Not(atom("at", "?driver", "?from")), atom("at", "?driver", "?to")]),
    ])


def test_rosplan_amazon_plan_gives_13_nodes_and_21_edges():
    # ROSPlan's ParsingInterfaceTests Test6 expects exactly these counts for this 6-action plan
    plan = parse_plan_text("""0.000: (load-truck mydvd truck amazon)  [0.001]
0.000: (walk driver home amazon)  [0.001]
0.001: (board-truck driver truck amazon)  [0.001]
0.002: (drive-truck truck amazon london driver)  [0.001]
0.003: (drive-truck truck london myhouse driver)  [0.001]
0.004: (unload-truck mydvd truck myhouse)  [0.001]
""")
    graph = build_esterel_graph(plan, driverlog_simple())
    assert (len(graph.nodes), len(graph.edges)) == (13, 21)
    assert len({n.node_id for n in graph.nodes}) == 13 and len({e.edge_id for e in graph.edges}) == 21


def test_nodes_are_plan_start_then_start_end_per_action(minicell):
    graph = build_esterel_graph(parse_plan_text(MINICELL_PLAN), minicell)
    assert [n.node_type for n in graph.nodes] == [PLAN_START] + [ACTION_START, ACTION_END] * 4
    assert graph.start_node(2).name == "arm_move_start" and graph.end_node(2).name == "arm_move_end"
    assert graph.end_node(3).time_s == pytest.approx(4.002)


def test_start_end_edges_have_the_duration_as_both_bounds(minicell):
    graph = build_esterel_graph(parse_plan_text(MINICELL_PLAN), minicell)
    for action in graph.plan.actions:
        edge = graph.edge_between(graph.start_node(action.action_id).node_id, graph.end_node(action.action_id).node_id)
        assert edge.edge_type == START_END_ACTION_EDGE
        assert (edge.lower_s, edge.upper_s) == (pytest.approx(action.duration_s), pytest.approx(action.duration_s))


def test_causal_edges_come_from_the_supporting_nodes(minicell):
    graph = build_esterel_graph(parse_plan_text(MINICELL_PLAN), minicell)
    # place needs holding (pick's end effect) and arm_at box1 (arm_move's end effect)
    assert graph.edge_between(2, 7).edge_type == CONDITION_EDGE
    assert graph.edge_between(6, 7).edge_type == CONDITION_EDGE
    edge = graph.edge_between(6, 7)
    assert (edge.lower_s, edge.upper_s) == (0.001, math.inf)


def test_interference_edges_order_conflicting_nodes(minicell):
    graph = build_esterel_graph(parse_plan_text(MINICELL_PLAN), minicell)
    # arm_move's start deletes arm_at bin1, which pick needs at start and over all
    assert graph.edge_between(1, 5).edge_type == INTERFERENCE_EDGE
    assert graph.edge_between(2, 5).edge_type == INTERFERENCE_EDGE
    # belt_move's end assigns the box position that arm_move's duration read at its start
    assert graph.edge_between(5, 4).edge_type == INTERFERENCE_EDGE
    assert len(graph.edges) == 14
    rosplan_like = build_esterel_graph(parse_plan_text(MINICELL_PLAN), minicell, numeric_interference=False)
    assert rosplan_like.edge_between(5, 4) is None
    assert len(rosplan_like.edges) == 13


def test_nodes_without_other_edges_hang_from_plan_start(minicell):
    graph = build_esterel_graph(parse_plan_text(MINICELL_PLAN), minicell)
    assert graph.edge_between(0, 1) is not None and graph.edge_between(0, 3) is not None
    assert graph.edge_between(0, 6) is not None  # arm_move's end: only its start-end edge otherwise
    assert graph.edge_between(0, 5) is None


def test_zero_durations_become_the_epsilon_bound(minicell):
    graph = build_esterel_graph(parse_plan_text("0.0: (pick ur part1 bin1) [0.0]\n"), minicell)
    edge = graph.edge_between(1, 2)
    assert (edge.lower_s, edge.upper_s) == (0.001, 0.001)


def test_timed_literal_deadline_bounds_the_edge_from_plan_start(minicell):
    til = TimedLiteral(10.0, Not(Atom("belt_free", ())))
    graph = build_esterel_graph(parse_plan_text(MINICELL_PLAN), minicell, timed_literals=[til], epsilon_s=0.01)
    assert graph.edge_between(0, 3).upper_s == pytest.approx(9.99)


def test_unknown_action_is_reported(minicell):
    with pytest.raises(PlanActionError):
        build_esterel_graph(parse_plan_text("0.0: (teleport ur bin1) [1.0]\n"), minicell)


def test_dot_colours_nodes_by_state(minicell):
    graph = build_esterel_graph(parse_plan_text(MINICELL_PLAN), minicell)
    dot = to_dot(graph, {1: "completed", 2: "active", 3: "failed"})
    assert dot.startswith("digraph plan {") and dot.rstrip().endswith("}")
    assert '1[ label="pick_start\\n(ur,part1,bin1)",style=filled,fillcolor=darkolivegreen' in dot
    assert '2[ label="pick_end\\n(ur,part1,bin1)",style=filled,fillcolor=darkgoldenrod2' in dot
    assert "fillcolor=firebrick" in dot
    assert '"6" -> "7" [ label="[0.001, inf]"' in dot
    assert 'color="red"' in to_dot(graph, active_edges={0})
