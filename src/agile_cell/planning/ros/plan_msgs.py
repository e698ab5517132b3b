"""Plans and esterel graphs <-> ROSPlan plan messages (CompletePlan, EsterelPlan, ActionDispatch).

Pure (no rospy). Conventions, as ROSPlan's parsers:

* ``ActionDispatch.parameters`` are ``KeyValue(key=<operator parameter label without ?>, value=<object>)``
  in the operator's parameter order; ``dispatch_time`` is the planned start, ``duration`` the planned
  duration (both seconds from the plan start); ``plan_id`` is set by the parsing interface (ROSPlan
  leaves it 0), so feedback of an older plan can be told apart.
* EsterelPlan nodes are listed by id (0 = PLAN_START, action i: start ``1 + 2i``, end ``2 + 2i``); an
  unbounded edge has ``duration_upper_bound = DBL_MAX`` (ROSPlan's value), read back as infinity.
"""
from __future__ import annotations

import math
import sys
from typing import Callable, Dict, List, Sequence, Tuple

from diagnostic_msgs.msg import KeyValue

from rosplan_dispatch_msgs.msg import (
    ActionDispatch, CompletePlan, EsterelPlan, EsterelPlanEdge, EsterelPlanNode)
from agile_cell.planning.errors import PlanParseError
from agile_cell.planning.esterel import ACTION_END, ACTION_START, PLAN_START, EsterelEdge, EsterelGraph, EsterelNode
from agile_cell.planning.plan import Plan, PlannedAction

#: ROSPlan's "no upper bound" (C++ DBL_MAX); values at least this large are read back as infinity.
UNBOUNDED_S = sys.float_info.max
CANCEL_ACTION = "cancel_action"

LabelsOf = Callable[[str], Sequence[str]]


def dispatch_msg(action: PlannedAction, labels: Sequence[str], plan_id: int = 0) -> ActionDispatch:
    """The ActionDispatch of a plan action; ``labels`` are its operator's parameter labels.

    Raises:
        PlanParseError: the number of labels differs from the number of arguments.
    """
    if len(labels) != len(action.args):
        raise PlanParseError(f"action {action.signature()} has {len(action.args)} argument(s), its operator "
                             f"{len(labels)} parameter(s)")
    return ActionDispatch(action_id=action.action_id, plan_id=plan_id, name=action.name,
                          parameters=[KeyValue(key=label, value=arg) for label, arg in zip(labels, action.args)],
                          duration=float(action.duration_s), dispatch_time=float(action.start_s))


def planned_action_from_msg(msg: ActionDispatch) -> PlannedAction:
    """The PlannedAction of an ActionDispatch (arguments in parameter-list order, names lowercased)."""
    return PlannedAction(action_id=int(msg.action_id), name=msg.name.strip().lower(),
                         args=tuple(p.value.strip().lower() for p in msg.parameters),
                         start_s=float(msg.dispatch_time), duration_s=float(msg.duration))


def _plan_of(actions: Sequence[PlannedAction]) -> Plan:
    ordered = tuple(sorted(actions, key=lambda a: (a.start_s, a.action_id)))
    return Plan(actions=ordered, makespan=max((a.end_s for a in ordered), default=0.0), source="message")


def complete_plan_msg(plan: Plan, labels_of: LabelsOf, plan_id: int = 0) -> CompletePlan:
    """A CompletePlan (simple plan) of ``plan``; ``labels_of(name)`` gives an operator's labels."""
    return CompletePlan(plan=[dispatch_msg(a, labels_of(a.name), plan_id) for a in plan.actions])


def plan_from_complete_plan(msg: CompletePlan) -> Tuple[Plan, Dict[int, ActionDispatch]]:
    """The Plan of a CompletePlan (chronological, ids kept) and its dispatches by action id.

    Raises:
        PlanParseError: two actions share an id.
    """
    dispatches: Dict[int, ActionDispatch] = {}
    for item in msg.plan:
        if item.action_id in dispatches:
            raise PlanParseError(f"two actions with id {item.action_id} in the plan")
        dispatches[item.action_id] = item
    return _plan_of([planned_action_from_msg(d) for d in dispatches.values()]), dispatches


def _bound_to_msg(value: float) -> float:
    return UNBOUNDED_S if math.isinf(value) else float(value)


def _bound_from_msg(value: float) -> float:
    return math.inf if value >= UNBOUNDED_S or math.isinf(value) else float(value)


def esterel_plan_msg(graph: EsterelGraph, labels_of: LabelsOf, plan_id: int = 0) -> EsterelPlan:
    """The EsterelPlan of an esterel graph (see module doc)."""
    nodes = []
    for node in graph.nodes:
        action = (dispatch_msg(node.action, labels_of(node.action.name), plan_id)
                  if node.action is not None else ActionDispatch(plan_id=plan_id))
        nodes.append(EsterelPlanNode(node_type=node.node_type, node_id=node.node_id, name=node.name,
                                     action=action, edges_out=list(node.edges_out), edges_in=list(node.edges_in)))
    edges = [EsterelPlanEdge(edge_type=e.edge_type, edge_id=e.edge_id, edge_name=e.edge_name,
                             signal_type=e.signal_type, source_ids=list(e.source_ids), sink_ids=list(e.sink_ids),
                             duration_lower_bound=_bound_to_msg(e.lower_s),
                             duration_upper_bound=_bound_to_msg(e.upper_s))
             for e in graph.edges]
    return EsterelPlan(nodes=nodes, edges=edges)


def graph_from_esterel_msg(msg: EsterelPlan) -> Tuple[EsterelGraph, Dict[int, ActionDispatch]]:
    """The EsterelGraph of an EsterelPlan and the dispatch message of each action by id.

    Raises:
        PlanParseError: node or edge ids are not 0..n-1 in order, an edge names a missing node,
            or an action lacks its start or end node.
    """
    nodes: List[EsterelNode] = []
    dispatches: Dict[int, ActionDispatch] = {}
    actions: Dict[int, PlannedAction] = {}
    for index, item in enumerate(msg.nodes):
        if item.node_id != index:
            raise PlanParseError(f"esterel node {index} has id {item.node_id} [hint: nodes must be listed by id]")
        action = None
        if item.node_type in (ACTION_START, ACTION_END):
            action = actions.get(item.action.action_id)
            if action is None:
                action = planned_action_from_msg(item.action)
                actions[action.action_id] = action
                dispatches[action.action_id] = item.action
            time_s = action.start_s if item.node_type == ACTION_START else action.end_s
        elif item.node_type == PLAN_START:
            time_s = 0.0
        else:
            raise PlanParseError(f"esterel node {index} has the unknown type {item.node_type}")
        nodes.append(EsterelNode(item.node_id, item.node_type, item.name, action, time_s,
                                 list(item.edges_out), list(item.edges_in)))
    edges: List[EsterelEdge] = []
    for index, item in enumerate(msg.edges):
        if item.edge_id != index:
            raise PlanParseError(f"esterel edge {index} has id {item.edge_id} [hint: edges must be listed by id]")
        for node_id in list(item.source_ids) + list(item.sink_ids):
            if not 0 <= node_id < len(nodes):
                raise PlanParseError(f"esterel edge {index} names the missing node {node_id}")
        edges.append(EsterelEdge(item.edge_id, item.edge_type, item.edge_name, list(item.source_ids),
                                 list(item.sink_ids), _bound_from_msg(item.duration_lower_bound),
                                 _bound_from_msg(item.duration_upper_bound), item.signal_type))
    for node in nodes:
        for edge_id in node.edges_in + node.edges_out:
            if not 0 <= edge_id < len(edges):
                raise PlanParseError(f"esterel node {node.node_id} names the missing edge {edge_id}")
    for action_id in actions:
        kinds = {n.node_type for n in nodes if n.action is not None and n.action.action_id == action_id}
        if kinds != {ACTION_START, ACTION_END}:
            raise PlanParseError(f"action {action_id} needs one start and one end node")
    return EsterelGraph(nodes, edges, _plan_of(list(actions.values()))), dispatches


def plan_id_of(msg) -> int:
    """The plan id of a CompletePlan or EsterelPlan (0 when it has no action)."""
    if isinstance(msg, CompletePlan):
        return int(msg.plan[0].plan_id) if msg.plan else 0
    for node in msg.nodes:
        if node.node_type != PLAN_START:
            return int(node.action.plan_id)
    return int(msg.nodes[0].action.plan_id) if msg.nodes else 0


def cancel_msg(dispatch: ActionDispatch) -> ActionDispatch:
    """ROSPlan's ``cancel_action`` dispatch for a running action."""
    return ActionDispatch(action_id=dispatch.action_id, plan_id=dispatch.plan_id, name=CANCEL_ACTION,
                          parameters=list(dispatch.parameters), duration=dispatch.duration,
                          dispatch_time=dispatch.dispatch_time)
