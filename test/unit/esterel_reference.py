"""The plain esterel builder (quadratic scans, as ROSPlan builds), kept as an oracle: the indexed builder
of agile_cell.planning.esterel must produce the same graphs."""
from __future__ import annotations

import math
from typing import Dict, FrozenSet, List, Sequence, Tuple

from agile_cell.planning.action_literals import ActionLiterals, action_literals
from agile_cell.planning.esterel import (ACTION_END, ACTION_START, CONDITION_EDGE, INTERFERENCE_EDGE, MIN_BOUND_S,
                                         PLAN_START, START_END_ACTION_EDGE, EsterelEdge, EsterelGraph, EsterelNode)
from agile_cell.planning.pddl.model import Atom, Domain, Not, TimedLiteral
from agile_cell.planning.plan import Plan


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
    def __init__(self, plan: Plan, domain: Domain, timed_literals: Sequence[TimedLiteral], epsilon_s: float,
                 numeric_interference: bool):
        self.plan = plan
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
        self.tils: List[Tuple[float, Atom, bool]] = []  # (time, atom, is_delete)
        for til in timed_literals:
            literal = til.literal
            if isinstance(literal, Atom):
                self.tils.append((til.time, literal, False))
            elif isinstance(literal, Not) and isinstance(literal.operand, Atom):
                self.tils.append((til.time, literal.operand, True))
        self.tils.sort(key=lambda item: item[0])

    def make_edge(self, source: int, sink: int, edge_type: int, lower: float = 0.0, upper: float = math.inf) -> None:
        lower = MIN_BOUND_S if lower == 0 else lower
        upper = MIN_BOUND_S if upper == 0 else upper
        for edge_id in self.nodes[source].edges_out:
            edge = self.edges[edge_id]
            if sink in edge.sink_ids:
                edge.lower_s = max(edge.lower_s, lower)
                edge.upper_s = min(edge.upper_s, upper)
                return
        edge = EsterelEdge(len(self.edges), edge_type, f"edge_{len(self.edges)}", [source], [sink], lower, upper)
        self.edges.append(edge)
        self.nodes[source].edges_out.append(edge.edge_id)
        self.nodes[sink].edges_in.append(edge.edge_id)

    def supports(self, node: EsterelNode, atom: Atom, negative: bool) -> bool:
        if node.node_type == PLAN_START:
            return False
        adds, dels = _node_effects(self.literals[node.action.action_id], node.node_type)
        return atom in (dels if negative else adds)

    def build(self) -> EsterelGraph:
        order = sorted(self.nodes, key=lambda n: (n.time_s, n.node_id))
        for index, node in enumerate(order):
            if node.node_type == PLAN_START:
                continue
            earlier = order[:index]
            if node.node_type == ACTION_END:
                duration = node.action.duration_s
                self.make_edge(node.node_id - 1, node.node_id, START_END_ACTION_EDGE, duration, duration)
            created = False
            for atom, negative, over_all in _conditions_of(self.literals[node.action.action_id], node.node_type):
                created = self.condition_edge(earlier, node, atom, negative, over_all) or created
            created = self.interference_edges(earlier, node) or created
            if not created:
                self.make_edge(0, node.node_id, CONDITION_EDGE)
        return EsterelGraph(self.nodes, self.edges, self.plan)

    def condition_edge(self, earlier: List[EsterelNode], node: EsterelNode, atom: Atom, negative: bool,
                       over_all: bool) -> bool:
        # timed literals after this node that negate the condition give a deadline
        for til_time, til_atom, til_delete in self.tils:
            if til_time > node.time_s and til_atom == atom and til_delete != negative:
                sink = node.node_id + 1 if over_all else node.node_id
                self.make_edge(0, sink, CONDITION_EDGE, 0.0, til_time - self.epsilon_s)
        # latest earlier supporter: an action node, or a timed literal between it and this node
        later_bound = node.time_s
        for previous in reversed(earlier):
            for til_time, til_atom, til_delete in reversed(self.tils):
                if previous.time_s < til_time <= later_bound and til_atom == atom and til_delete == negative:
                    self.make_edge(0, node.node_id, CONDITION_EDGE, til_time, math.inf)
                    return True
            later_bound = previous.time_s
            if self.supports(previous, atom, negative):
                self.make_edge(previous.node_id, node.node_id, CONDITION_EDGE)
                return True
        return False

    def interference_edges(self, earlier: List[EsterelNode], node: EsterelNode) -> bool:
        added = False
        adds, dels = _node_effects(self.literals[node.action.action_id], node.node_type)
        for previous in reversed(earlier):
            if previous.node_type == PLAN_START:
                continue
            if self.interferes(previous, node, adds, dels):
                self.make_edge(previous.node_id, node.node_id, INTERFERENCE_EDGE)
                added = True
        return added

    def interferes(self, previous: EsterelNode, node: EsterelNode, adds: FrozenSet[Atom],
                   dels: FrozenSet[Atom]) -> bool:
        action = self.literals[previous.action.action_id]
        if previous.node_type == ACTION_START:
            pos, neg = action.pos["start"], action.neg["start"]
        else:
            pos, neg = action.pos["end"] | action.pos["all"], action.neg["end"] | action.neg["all"]
        prev_adds, prev_dels = _node_effects(action, previous.node_type)
        if pos & dels or neg & adds or prev_adds & dels or prev_dels & adds:
            return True
        if not self.numeric_interference:
            return False
        time = "start" if node.node_type == ACTION_START else "end"
        prev_time = "start" if previous.node_type == ACTION_START else "end"
        current = self.literals[node.action.action_id]
        writes = current.fluents_written(time)
        prev_writes = action.fluents_written(prev_time)
        prev_reads = action.fluents_read(prev_time) | (action.fluents_read("all") if prev_time == "end" else set())
        reads = current.fluents_read(time) | (current.fluents_read("all") if time == "start" else set())
        return bool(writes & (prev_reads | prev_writes) or prev_writes & reads)


def reference_esterel_graph(plan: Plan, domain: Domain, timed_literals: Sequence[TimedLiteral] = (),
                        epsilon_s: float = 0.01, numeric_interference: bool = True) -> EsterelGraph:
    """The esterel graph of ``plan`` (see module doc). ``timed_literals`` are relative to plan start.

    Raises PlanActionError (a PlanningError) if an action does not fit the domain.
    """
    return _Builder(plan, domain, timed_literals, epsilon_s, numeric_interference).build()
