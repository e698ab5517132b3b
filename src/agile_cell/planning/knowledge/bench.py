"""Growth of the user-triggerable planning operations with the knowledge size.

A user can send the knowledge base any number of items, so each operation must stay near
linear in it; this benchmark shows how each grows.

CPU times, at n = 10^3, 10^4, 10^5 by default, on a synthetic road domain (trucks driving between
locations; one chain of drives per truck, so the esterel graph has O(n) edges):

* ``instance add``: one ``update_array`` of n instance adds;
* ``instance remove``: the same list as removes (each removal cascades to facts and goals);
* ``fact add`` / ``goal add``: one ``update_array`` of n facts / n goals;
* ``problem parse``: ``parse_problem`` of a problem with n objects, n facts and n fluents;
* ``plan parse``: ``parse_plan_text`` of an n-action plan text;
* ``esterel build``: ``build_esterel_graph`` of that plan.

    scripts/bench_kb               # 1000 10000 100000
    scripts/bench_kb --sizes 1000 4000

``measure(sizes)`` is what the unit test calls (with smaller sizes); it returns CPU seconds per
operation and size.
"""
from __future__ import annotations

import argparse
import gc
import time
from typing import Callable, Dict, List, Sequence

from agile_cell.planning.esterel import build_esterel_graph
from agile_cell.planning.knowledge.items import Fact, Instance, Update, UpdateType
from agile_cell.planning.knowledge.store import KnowledgeStore
from agile_cell.planning.pddl.model import Domain
from agile_cell.planning.pddl.parser import parse_domain, parse_problem
from agile_cell.planning.plan import parse_plan_text

BENCH_DOMAIN = """
(define (domain roads)
  (:requirements :typing :durative-actions :fluents)
  (:types location truck)
  (:predicates (at ?t - truck ?l - location) (road ?a - location ?b - location)
               (visited ?l - location))
  (:functions (distance ?a - location ?b - location))
  (:durative-action drive
    :parameters (?t - truck ?a - location ?b - location)
    :duration (= ?duration (distance ?a ?b))
    :condition (and (at start (at ?t ?a)) (over all (road ?a ?b)))
    :effect (and (at start (not (at ?t ?a))) (at end (at ?t ?b)) (at end (visited ?b)))))
"""
TRUCKS = 10


def bench_domain() -> Domain:
    """The road domain of the benchmark."""
    return parse_domain(BENCH_DOMAIN)


def _problem_text(n: int) -> str:
    objects = " ".join(f"l{i}" for i in range(n))
    init = "\n".join(f"(road l{i} l{i + 1}) (= (distance l{i} l{i + 1}) 1)" for i in range(n - 1))
    return (f"(define (problem p{n}) (:domain roads)\n(:objects {objects} - location t0 - truck)\n"
            f"(:init (at t0 l0)\n{init})\n(:goal (and (visited l{n - 1}))))\n")


def _plan_text(n: int) -> str:
    """n drives: truck k drives its own chain of locations, one after the other."""
    lines = []
    for i in range(n):
        truck, step = i % TRUCKS, i // TRUCKS
        lines.append(f"{step:.3f}: (drive t{truck} l{truck}_{step} l{truck}_{step + 1})  [1.000]")
    return "\n".join(lines) + "\n"


def _timed(fn: Callable[[], object]) -> float:
    """CPU seconds ``fn`` takes (this process's), with the cyclic garbage collector off meanwhile.

    CPU time, not wall time: on a busy machine the wall time of one run counts whatever else the
    cores ran (a second pytest worker, say), which swamps the growth being measured. The
    collector: a full collection inside an operation walks every object of the process, so its
    cost is the process's heap (in a pytest worker, whatever earlier tests left), not the
    operation's.
    """
    was_enabled = gc.isenabled()
    gc.collect()
    gc.disable()
    try:
        started = time.process_time()
        fn()
        return time.process_time() - started
    finally:
        if was_enabled:
            gc.enable()


def measure(sizes: Sequence[int]) -> Dict[str, List[float]]:
    """Seconds of each operation at each size (see the module doc)."""
    domain = bench_domain()
    times: Dict[str, List[float]] = {k: [] for k in (
        "instance add", "instance remove", "fact add", "goal add", "problem parse", "plan parse",
        "esterel build")}
    for n in sizes:
        store = KnowledgeStore(domain, clock=lambda: 0.0)
        add = [Update(UpdateType.ADD_KNOWLEDGE, Instance("location", f"l{i}")) for i in range(n)]
        times["instance add"].append(_timed(lambda: store.update_array(add)))
        facts = [Update(UpdateType.ADD_KNOWLEDGE, Fact("visited", (f"l{i}",))) for i in range(n)]
        times["fact add"].append(_timed(lambda: store.update_array(facts)))
        goals = [Update(UpdateType.ADD_GOAL, Fact("visited", (f"l{i}",))) for i in range(n)]
        times["goal add"].append(_timed(lambda: store.update_array(goals)))
        remove = [Update(UpdateType.REMOVE_KNOWLEDGE, Instance("location", f"l{i}")) for i in range(n)]
        times["instance remove"].append(_timed(lambda: store.update_array(remove)))
        problem = _problem_text(n)
        times["problem parse"].append(_timed(lambda: parse_problem(problem, domain)))
        plan_text = _plan_text(n)
        plans = []
        times["plan parse"].append(_timed(lambda: plans.append(parse_plan_text(plan_text))))
        times["esterel build"].append(_timed(lambda: build_esterel_graph(plans[0], domain)))
    return times


def format_table(sizes: Sequence[int], times: Dict[str, List[float]]) -> str:
    """A text table: one row per operation, seconds per size."""
    header = f"{'operation':<16}" + "".join(f"{n:>12}" for n in sizes)
    rows = [f"{name:<16}" + "".join(f"{t:>11.3f}s" for t in values) for name, values in times.items()]
    return "\n".join([header] + rows)


def main(argv: Sequence[str] = ()) -> int:
    """Entry point of scripts/bench_kb."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    args = parser.parse_args(list(argv) or None)
    print(format_table(args.sizes, measure(args.sizes)))
    return 0
