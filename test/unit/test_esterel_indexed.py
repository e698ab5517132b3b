"""The indexed esterel builder gives the same graphs as the scanning one (test/unit/esterel_reference.py)."""
import os
import random

import pytest

from agile_cell.planning.esterel import build_esterel_graph
from agile_cell.planning.knowledge.bench import bench_domain
from agile_cell.planning.pddl.model import Atom, Not, TimedLiteral
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.plan import make_plan

from esterel_reference import reference_esterel_graph

PLANNER_DATA = os.path.join(os.path.dirname(__file__), "..", "data", "planner")


def _shape(graph):
    return ([(n.node_id, n.node_type, n.edges_in, n.edges_out) for n in graph.nodes],
            [(e.edge_id, e.edge_type, e.source_ids, e.sink_ids, e.lower_s, e.upper_s) for e in graph.edges])


def _random_minicell_plan(rng, objects, n):
    arms, parts, bins, boxes = objects["arm"], objects["part"], objects["bin"], objects["box"]
    locations = bins + boxes
    rows = []
    for _ in range(n):
        kind = rng.choice(["arm_move", "pick", "place", "belt_move"])
        if kind == "arm_move":
            args = (rng.choice(arms), rng.choice(locations), rng.choice(locations))
        elif kind == "pick":
            args = (rng.choice(arms), rng.choice(parts), rng.choice(bins))
        elif kind == "place":
            args = (rng.choice(arms), rng.choice(parts), rng.choice(boxes))
        else:
            args = (rng.choice(boxes), rng.choice(bins), rng.choice(bins))
        rows.append((kind, args, round(rng.uniform(0, 10), 1), rng.choice([0.0, 0.5, 1.0, 2.0])))
    return make_plan(rows)


@pytest.mark.parametrize("seed", range(12))
def test_same_graph_as_the_scanning_builder_on_random_minicell_plans(seed):
    domain = load_domain(os.path.join(PLANNER_DATA, "minicell_domain.pddl"))
    problem = load_problem(os.path.join(PLANNER_DATA, "minicell_problem.pddl"), domain)
    objects = {}
    for name, type_name in list(problem.objects) + list(domain.constants):
        objects.setdefault(type_name, []).append(name)
    for type_name in ("arm", "part", "bin", "box"):
        objects.setdefault(type_name, [f"{type_name}_x"])
    rng = random.Random(seed)
    plan = _random_minicell_plan(rng, objects, 30)
    atoms = [Atom(a.predicate, a.args) for a in problem.init_facts][:6]
    tils = [TimedLiteral(round(rng.uniform(0, 12), 1), rng.choice([a, Not(a)])) for a in atoms for _ in range(2)]
    for numeric in (True, False):
        new = build_esterel_graph(plan, domain, tils, 0.01, numeric)
        old = reference_esterel_graph(plan, domain, tils, 0.01, numeric)
        assert _shape(new) == _shape(old)


def test_same_graph_on_the_benchmark_chain_plans():
    domain = bench_domain()
    rows = [("drive", (f"t{i % 3}", f"l{i // 3}", f"l{i // 3 + 1}"), float(i // 3), 1.0) for i in range(60)]
    plan = make_plan(rows)
    tils = [TimedLiteral(4.5, Not(Atom("road", ("l4", "l5")))), TimedLiteral(2.5, Atom("at", ("t0", "l2")))]
    assert _shape(build_esterel_graph(plan, domain, tils)) == _shape(reference_esterel_graph(plan, domain, tils))
