"""Esterel plan graph (ROSPlan's ``PDDLEsterelPlanParser::createGraph``) as plain dataclasses.

Nodes: 0 is PLAN_START; action i has ACTION_START node ``1 + 2i`` and ACTION_END node ``2 + 2i``.
Nodes are visited in time order (start = planned start, end = start + duration; ties by node id).
Edges into each visited node:

* START_END_ACTION from the action's start node, bounds ``[d, d]``;
* CONDITION from the latest earlier node whose effects support each condition literal (start node:
  at-start and over-all; end node: at-end; a negative condition is supported by a delete);
  a timed initial literal can support a condition too (edge from PLAN_START, lower bound = its time)
  or threaten it (edge from PLAN_START, upper bound = its time - epsilon);
* INTERFERENCE from every earlier node that conflicts: the node's effects negate the earlier node's
  conditions (an earlier start: at-start; an earlier end: at-end and over-all) or contradict its
  effects. With ``numeric_interference`` (default; ROSPlan has no such rule) a numeric effect that
  writes a fluent the other node reads or writes also counts;
* a CONDITION edge from PLAN_START when a node got no condition or interference edge (ROSPlan's rule:
  an end node with only its START_END edge gets one as well).

Bounds default to ``[0.001, inf]`` and a zero bound becomes 0.001; a second edge between the same two
nodes is merged into the first by tightening its bounds. ``math.inf`` stands for "no upper bound"
(ROSPlan writes ``DBL_MAX``).
"""
from __future__ import annotations

import bisect
import contextlib
import gc
import math
from dataclasses import dataclass, field
from typing import Dict, FrozenSet, Iterator, List, Mapping, Optional, Sequence, Set, Tuple

from agile_cell.planning.action_literals import ActionLiterals, action_literals
from agile_cell.planning.errors import PlanParseError
from agile_cell.planning.pddl.model import Atom, Domain, Not, TimedLiteral
from agile_cell.planning.plan import Plan, PlannedAction

# Constants as in EsterelPlanNode.msg / EsterelPlanEdge.msg
ACTION_START = 0
ACTION_END = 1
PLAN_START = 2
CONDITION_EDGE = 0
START_END_ACTION_EDGE = 1
INTERFERENCE_EDGE = 2
#: ROSPlan's epsilon separation replacing a zero bound.
MIN_BOUND_S = 0.001


@dataclass
class EsterelNode:
    node_id: int
    node_type: int
    name: str
    action: Optional[PlannedAction]
    time_s: float
    edges_out: List[int] = field(default_factory=list)
    edges_in: List[int] = field(default_factory=list)


@dataclass
class EsterelEdge:
    edge_id: int
    edge_type: int
    edge_name: str
    source_ids: List[int]
    sink_ids: List[int]
    lower_s: float = MIN_BOUND_S
    upper_s: float = math.inf
    signal_type: int = 0


@dataclass
class EsterelGraph:
    nodes: List[EsterelNode]
    edges: List[EsterelEdge]
    plan: Plan

    def start_node(self, action_id: int) -> EsterelNode:
        return self.nodes[1 + 2 * action_id]

    def end_node(self, action_id: int) -> EsterelNode:
        return self.nodes[2 + 2 * action_id]

    def edge_between(self, source_id: int, sink_id: int) -> Optional[EsterelEdge]:
        for edge_id in self.nodes[source_id].edges_out:
            if sink_id in self.edges[edge_id].sink_ids:
                return self.edges[edge_id]
        return None

    def incoming(self, node_id: int) -> List[EsterelEdge]:
        return [self.edges[e] for e in self.nodes[node_id].edges_in]


def _node_effects(action: ActionLiterals, node_type: int) -> Tuple[FrozenSet[Atom], FrozenSet[Atom]]:
    time = "start" if node_type == ACTION_START else "end"
    return action.adds[time], action.dels[time]


def _conditions_of(action: ActionLiterals, node_type: int) -> List[Tuple[Atom, bool, bool]]:
    """(literal, negative, over_all) of the conditions checked at this node."""
    if node_type == ACTION_START:
        return ([(a, False, False) for a in sorted(action.pos["start"], key=repr)]
                + [(a, False, True) for a in sorted(action.pos["all"], key=repr)]
                + [(a, True, False) for a in sorted(action.neg["start"], key=repr)]
                + [(a, True, True) for a in sorted(action.neg["all"], key=repr)])
    return ([(a, False, False) for a in sorted(action.pos["end"], key=repr)]
            + [(a, True, False) for a in sorted(action.neg["end"], key=repr)])


class _Builder:
    """Builds the graph in O(n log n + E): per-atom and per-fluent indexes of the nodes seen so far
    replace ROSPlan's scans of every earlier node, which make the build quadratic in the plan's length.

    E is the number of (node, earlier node) pairs that share an atom or fluent in a conflicting role,
    so a plan whose actions all touch one atom still has a quadratic graph: that is its size, not
    the builder's cost. The result is the same graph, edge for edge, as the scanning builder.
    """

    def __init__(self, plan: Plan, domain: Domain, timed_literals: Sequence[TimedLiteral], epsilon_s: float,
                 numeric_interference: bool, max_edges: Optional[int] = None):
        self.plan = plan
        self.max_edges = max_edges
        self.epsilon_s = epsilon_s
        self.numeric_interference = numeric_interference
        self.literals: Dict[int, ActionLiterals] = {a.action_id: action_literals(domain, a.name, a.args)
                                                    for a in plan.actions}
        self.nodes: List[EsterelNode] = [EsterelNode(0, PLAN_START, "plan_start", None, 0.0)]
        for action in plan.actions:
            self.nodes.append(EsterelNode(len(self.nodes), ACTION_START, f"{action.name}_start", action,
                                          action.start_s))
            self.nodes.append(EsterelNode(len(self.nodes), ACTION_END, f"{action.name}_end", action, action.end_s))
        self.edges: List[EsterelEdge] = []
        self.edge_index: Dict[Tuple[int, int], EsterelEdge] = {}
        # timed literals: (atom, is_delete) -> their times, ascending
        self.til_times: Dict[Tuple[Atom, bool], List[float]] = {}
        for til in sorted(timed_literals, key=lambda t: t.time):
            literal = til.literal
            if isinstance(literal, Atom):
                self.til_times.setdefault((literal, False), []).append(til.time)
            elif isinstance(literal, Not) and isinstance(literal.operand, Atom):
                self.til_times.setdefault((literal.operand, True), []).append(til.time)
        # indexes of the nodes already visited (action nodes only), in visiting order
        self.position: Dict[int, int] = {}
        self.latest_support: Dict[Tuple[Atom, bool], EsterelNode] = {}
        self.by_role: Dict[str, Dict[object, List[int]]] = {
            role: {} for role in ("pos", "neg", "add", "del", "read", "write")}

    def make_edge(self, source: int, sink: int, edge_type: int, lower: float = 0.0, upper: float = math.inf) -> None:
        lower = MIN_BOUND_S if lower == 0 else lower
        upper = MIN_BOUND_S if upper == 0 else upper
        edge = self.edge_index.get((source, sink))
        if edge is not None:
            edge.lower_s = max(edge.lower_s, lower)
            edge.upper_s = min(edge.upper_s, upper)
            return
        if self.max_edges is not None and len(self.edges) >= self.max_edges:
            raise PlanParseError(f"the esterel graph of this {len(self.plan.actions)}-action plan has more than "
                                 f"{self.max_edges} edges [hint: its actions interfere pairwise; a simple plan "
                                 f"(plan_type simple) has no graph]")
        edge = EsterelEdge(len(self.edges), edge_type, f"edge_{len(self.edges)}", [source], [sink], lower, upper)
        self.edges.append(edge)
        self.edge_index[(source, sink)] = edge
        self.nodes[source].edges_out.append(edge.edge_id)
        self.nodes[sink].edges_in.append(edge.edge_id)

    def build(self) -> EsterelGraph:
        order = sorted(self.nodes, key=lambda n: (n.time_s, n.node_id))
        for index, node in enumerate(order):
            self.position[node.node_id] = index
            if node.node_type == PLAN_START:
                continue
            if node.node_type == ACTION_END:
                duration = node.action.duration_s
                self.make_edge(node.node_id - 1, node.node_id, START_END_ACTION_EDGE, duration, duration)
            created = False
            for atom, negative, over_all in _conditions_of(self.literals[node.action.action_id], node.node_type):
                created = self.condition_edge(node, atom, negative, over_all) or created
            created = self.interference_edges(node) or created
            if not created:
                self.make_edge(0, node.node_id, CONDITION_EDGE)
            self.register(node)
        return EsterelGraph(self.nodes, self.edges, self.plan)

    def _roles(self, node: EsterelNode) -> Dict[str, FrozenSet[object]]:
        """What an already-visited node offers to later nodes' interference checks."""
        action = self.literals[node.action.action_id]
        adds, dels = _node_effects(action, node.node_type)
        if node.node_type == ACTION_START:
            pos, neg, time = action.pos["start"], action.neg["start"], "start"
            reads = action.fluents_read("start")
        else:
            pos, neg, time = action.pos["end"] | action.pos["all"], action.neg["end"] | action.neg["all"], "end"
            reads = action.fluents_read("end") | action.fluents_read("all")
        roles = {"pos": pos, "neg": neg, "add": adds, "del": dels}
        if self.numeric_interference:
            roles.update(read=frozenset(reads), write=action.fluents_written(time))
        return roles

    def register(self, node: EsterelNode) -> None:
        for role, keys in self._roles(node).items():
            index = self.by_role[role]
            for key in keys:
                index.setdefault(key, []).append(node.node_id)
        adds, dels = _node_effects(self.literals[node.action.action_id], node.node_type)
        for atom in adds:
            self.latest_support[(atom, False)] = node
        for atom in dels:
            self.latest_support[(atom, True)] = node

    def condition_edge(self, node: EsterelNode, atom: Atom, negative: bool, over_all: bool) -> bool:
        # the first timed literal after this node that negates the condition gives a deadline
        threats = self.til_times.get((atom, not negative), [])
        first = bisect.bisect_right(threats, node.time_s)
        if first < len(threats):
            sink = node.node_id + 1 if over_all else node.node_id
            self.make_edge(0, sink, CONDITION_EDGE, 0.0, threats[first] - self.epsilon_s)
        # latest supporter: a timed literal after the latest supporting node (and not after this
        # node), else that node
        supporter = self.latest_support.get((atom, negative))
        after_s = supporter.time_s if supporter is not None else 0.0
        supports = self.til_times.get((atom, negative), [])
        latest = bisect.bisect_right(supports, node.time_s) - 1
        if latest >= 0 and supports[latest] > after_s:
            self.make_edge(0, node.node_id, CONDITION_EDGE, supports[latest], math.inf)
            return True
        if supporter is not None:
            self.make_edge(supporter.node_id, node.node_id, CONDITION_EDGE)
            return True
        return False

    def interference_edges(self, node: EsterelNode) -> bool:
        """Edges from every earlier node that conflicts (see module doc), latest first."""
        action = self.literals[node.action.action_id]
        adds, dels = _node_effects(action, node.node_type)
        lookups: List[Tuple[str, FrozenSet[object]]] = [("pos", dels), ("add", dels), ("neg", adds),
                                                        ("del", adds)]
        if self.numeric_interference:
            time = "start" if node.node_type == ACTION_START else "end"
            writes = action.fluents_written(time)
            reads = action.fluents_read(time) | (action.fluents_read("all") if time == "start" else frozenset())
            lookups += [("read", writes), ("write", writes), ("write", frozenset(reads))]
        conflicting: Set[int] = set()
        for role, keys in lookups:
            index = self.by_role[role]
            for key in keys:
                conflicting.update(index.get(key, ()))
        for previous_id in sorted(conflicting, key=self.position.__getitem__, reverse=True):
            self.make_edge(previous_id, node.node_id, INTERFERENCE_EDGE)
        return bool(conflicting)


def build_esterel_graph(plan: Plan, domain: Domain, timed_literals: Sequence[TimedLiteral] = (),
                        epsilon_s: float = 0.01, numeric_interference: bool = True,
                        max_edges: Optional[int] = None) -> EsterelGraph:
    """The esterel graph of ``plan`` (see module doc). ``timed_literals`` are relative to plan start.

    ``max_edges`` bounds the work: the graph of n actions that all touch one atom has ~n^2 edges
    (3000 such actions: 6.7 million, minutes to build and send), so past it the plan is refused.

    Raises:
        PlanActionError (a PlanningError): an action does not fit the domain.
        PlanParseError: the graph would have more than ``max_edges`` edges.
    """
    with _collector_paused():
        return _Builder(plan, domain, timed_literals, epsilon_s, numeric_interference, max_edges).build()


@contextlib.contextmanager
def _collector_paused() -> Iterator[None]:
    """Pause Python's cyclic garbage collector: building allocates millions of small acyclic
    objects, and the collector's repeated passes over them doubled the time at 10^5 actions."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


# ---- validation ---------------------------------------------------------------------------


def graph_defect(graph: EsterelGraph) -> Optional[str]:
    """Why ``graph`` cannot be dispatched, or None if it can (O(nodes + edges)).

    Refused: a node id that is not its index, an edge naming a missing node, an action node without
    its action, a start or duration that is not finite and >= 0, a NaN or negative lower bound, a
    NaN upper bound, and a cycle (a dispatcher would wait forever for its nodes).
    """
    count = len(graph.nodes)
    for index, node in enumerate(graph.nodes):
        if node.node_id != index:
            return f"node {index} has id {node.node_id}"
        if node.node_type == PLAN_START:
            continue
        if node.action is None:
            return f"node {index} ({node.name}) has no action"
        start, duration = node.action.start_s, node.action.duration_s
        if not (math.isfinite(start) and math.isfinite(duration)) or start < 0 or duration < 0:
            return (f"action {node.action.action_id} {node.action.signature()}: start {start} / duration "
                    f"{duration} must be finite and >= 0")
    successors: List[List[int]] = [[] for _ in range(count)]
    indegree = [0] * count
    for edge in graph.edges:
        if math.isnan(edge.lower_s) or edge.lower_s < 0 or math.isnan(edge.upper_s):
            return f"edge {edge.edge_id}: bounds [{edge.lower_s}, {edge.upper_s}] (NaN or a negative lower bound)"
        for node_id in list(edge.source_ids) + list(edge.sink_ids):
            if not 0 <= node_id < count:
                return f"edge {edge.edge_id} names node {node_id}, the plan has {count} nodes"
        for source in edge.source_ids:
            for sink in edge.sink_ids:
                successors[source].append(sink)
                indegree[sink] += 1
    ready = [n for n in range(count) if indegree[n] == 0]
    visited = 0
    while ready:
        node_id = ready.pop()
        visited += 1
        for sink in successors[node_id]:
            indegree[sink] -= 1
            if indegree[sink] == 0:
                ready.append(sink)
    if visited < count:
        cyclic = [graph.nodes[n].name for n in range(count) if indegree[n] > 0][:5]
        return f"the graph has a cycle (through {', '.join(cyclic)})"
    return None


# ---- DOT ----------------------------------------------------------------------------------

#: Node states used by the dispatchers and ``to_dot``.
NODE_PENDING = "pending"
NODE_ACTIVE = "active"          # start dispatched / action running
NODE_COMPLETED = "completed"
NODE_FAILED = "failed"
NODE_CANCELLED = "cancelled"

_NODE_STYLE = {
    NODE_PENDING: "",
    NODE_ACTIVE: ",style=filled,fillcolor=darkgoldenrod2",
    NODE_COMPLETED: ",style=filled,fillcolor=darkolivegreen,fontcolor=white",
    NODE_FAILED: ",style=filled,fillcolor=firebrick,fontcolor=white",
    NODE_CANCELLED: ",style=filled,fillcolor=gray70",
}
_EDGE_COLOUR = {CONDITION_EDGE: "green", START_END_ACTION_EDGE: "red", INTERFERENCE_EDGE: "blue"}


def _bound_text(value: float) -> str:
    return "inf" if math.isinf(value) else f"{value:g}"


def to_dot(graph: EsterelGraph, node_states: Optional[Mapping[int, str]] = None,
           active_edges: Optional[Set[int]] = None, show_edge_types: bool = False) -> str:
    """The graph as DOT like ROSPlan's ``plan_graph`` topic: nodes coloured by state.

    ``node_states`` maps node id -> one of the NODE_* states (missing: pending). Edges are drawn
    red when in ``active_edges``, or coloured by type with ``show_edge_types``.
    """
    states = node_states or {}
    lines = ["digraph plan {"]
    for node in graph.nodes:
        if node.node_type == PLAN_START:
            lines.append(f'{node.node_id}[ label="{node.name}",style=filled,fillcolor=black,fontcolor=white];')
            continue
        params = ",".join(node.action.args)
        style = _NODE_STYLE.get(states.get(node.node_id, NODE_PENDING), "")
        lines.append(f'{node.node_id}[ label="{node.name}\\n({params})"{style}];')
    for edge in graph.edges:
        if show_edge_types:
            colour = _EDGE_COLOUR.get(edge.edge_type, "black")
        else:
            colour = "red" if active_edges and edge.edge_id in active_edges else "black"
        for sink in edge.sink_ids:
            for source in edge.source_ids:
                lines.append(f'"{source}" -> "{sink}" [ label="[{_bound_text(edge.lower_s)}, '
                             f'{_bound_text(edge.upper_s)}]" , penwidth=2, color="{colour}"]')
    lines.append("}")
    return "\n".join(lines) + "\n"
