"""``bench_planner --suite``: per problem, the lower bound, the best makespan and the gap, and each
post-processing technique's share of the gain.

Problems (each with the wall budget its aim is set for): the paper problem (10 s; its proven optimum 62.5 too), the
default cell problem (the generator's 12 parts / 2 boxes, the default trial's facts; 5 s, and the
demo's 3 s), 24 parts / 4 boxes (10 s), 48 parts / 8 boxes (60 s). Each is planned three ways, each
with the whole wall budget:

* ``LPG``: the planner interface's portfolio without the order search (LPG-td seeds in parallel,
  every plan validated and rescheduled);
* ``LPG+search``: the portfolio as the planner interface runs it: the planners stop
  ``search_share`` of the budget early and the order search (from the decomposition by order, then
  from the shorter of its plan and the planners' best) improves the best plan. Its gain over
  LPG-td's plan as printed (the ``LPG`` run's) is split into rescheduling (-> the ``LPG`` run's
  plan) and order search (-> final);
* ``by order+search``: decomposition by order (``order_search.constructive_plan``: the cell's boxes
  one after the other; the paper's (source, box) groups in their best order) and the order search for
  the whole budget, no planner.

The last columns give the project's tighter bounds for the cell problems and the gap of the best of
the three plans to each: ``belt_aware`` (it also counts the belt travel that picks and moves cannot
hide) and ``walk_aware`` (the arm's walk between places, the belt between them and the bin of each
pick, by dynamic programming; "-" where its state space is too large). The aims' gaps stay against
the reference bound (``arm_work``).

The plan's ``source`` says which start the order search's best came from (``constructive (by
order)``, or the planner's plan).
"""
from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

from agile_cell.domains.bounds.arm_work import lower_bound
from agile_cell.domains.bounds.belt_aware import belt_aware_bound
from agile_cell.domains.bounds.walk_aware import walk_aware_bound
from agile_cell.domains.generate import cell_problem_text
from agile_cell.domains.order_search import ORDER_SEARCHES, constructive_plan, improve_order
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.planner.anytime import make_checked_planner
from agile_cell.planning.planner.lpg import ANYTIME_LPG_COMMAND
from agile_cell.planning.planner.repair import make_validator

PAPER_OPTIMUM_S = 62.5  # pddl/paper/README.md (exhaustive A*)


@dataclass(frozen=True)
class SuiteProblem:
    name: str
    domain_path: str
    problem_path: str
    wall_s: float
    aim: str
    optimum_s: Optional[float] = None


def suite_problems(package_file, work_dir: str) -> List[SuiteProblem]:
    """The suite's problems; generated cell problems are written to ``work_dir``."""
    cell_domain = package_file("pddl", "domain.pddl")
    problems = [SuiteProblem("paper", package_file("pddl", "paper", "domain.pddl"),
                             package_file("pddl", "paper", "problem.pddl"), 10.0, "<= 2 % over the optimum",
                             PAPER_OPTIMUM_S)]
    for parts, boxes, wall_s, aim in ((12, 2, 3.0, "demo budget"), (12, 2, 5.0, "<= 3 % over the bound"),
                                      (24, 4, 10.0, "valid, <= 10 % over the bound"), (48, 8, 60.0, "valid")):
        path = os.path.join(work_dir, f"cell_{parts}_{boxes}.pddl")
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(cell_problem_text(parts, boxes))
        problems.append(SuiteProblem(f"cell {parts}/{boxes}", cell_domain, path, wall_s, aim))
    return problems


def _gap(value: Optional[float], reference: Optional[float]) -> str:
    if value is None or not reference:
        return "-"
    return f"{100.0 * (value / reference - 1.0):+.1f}%"


def _num(value: Optional[float]) -> str:
    return "-" if value is None else f"{value:.2f}"


def run_problem(problem: SuiteProblem, workers: int, search_share: float, seed: int) -> dict:
    domain = load_domain(problem.domain_path)
    model = load_problem(problem.problem_path, domain)
    bound = lower_bound(domain, model)
    cell = bound is not None and bound.model == "cell"
    belt = belt_aware_bound(model) if cell else None
    walk = walk_aware_bound(model) if cell else None
    validate = make_validator(domain, model)
    seeds = range(seed, seed + 10000)
    plain = make_checked_planner(domain, model, ANYTIME_LPG_COMMAND, problem.wall_s, workers=workers,
                                 seeds=seeds).plan(problem.domain_path, problem.problem_path)
    searched = make_checked_planner(domain, model, ANYTIME_LPG_COMMAND, problem.wall_s, workers=workers, seeds=seeds,
                                    improvers=ORDER_SEARCHES, improve_s=search_share * problem.wall_s
                                    ).plan(problem.domain_path, problem.problem_path)
    by_order = None
    start = constructive_plan(domain, model)
    if start is not None:
        started = time.monotonic()
        by_order = improve_order(start, domain, model, validate, problem.wall_s - (time.monotonic() - started),
                                 seed=seed).plan
        if not validate(by_order).valid:
            by_order = None
    return {"bound": bound, "belt_bound": belt, "walk_bound": walk, "plain": plain, "searched": searched,
            "by_order": by_order, "by_order_start": start.makespan if start is not None else None}


def _shares(plain, searched) -> str:
    """The gain of LPG+search over LPG-td's printed plan (the plain portfolio's best, as LPG-td printed
    it), split into rescheduling (-> the plain portfolio's plan) and order search (-> LPG+search)."""
    raw, before, final = plain.raw_makespan, plain.metric, searched.metric
    if raw is None or final is None:
        return "-"
    before = final if before is None else min(before, raw)
    gain = raw - final
    if gain <= 1e-9:
        return f"printed {raw:.2f}: no gain"
    return (f"printed {raw:.2f} -> rescheduled {before:.2f} ({100 * (raw - before) / gain:.0f} %) -> "
            f"search {final:.2f} ({100 * (before - final) / gain:.0f} %); the plan: {searched.plan.source}")


def print_suite(problems: Sequence[SuiteProblem], workers: int, search_share: float, seed: int) -> int:
    load = os.getloadavg()
    print(f"{os.cpu_count()} cores, load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the start; workers {workers}, "
          f"order search: the last {100 * search_share:.0f} % of each budget; seeds from {seed}")
    header = (f"{'problem':<10} {'wall':>5} | {'bound':>7} | {'LPG':>7} {'gap':>7} | {'LPG+search':>10} {'gap':>7} | "
              f"{'by order+search':>15} {'gap':>7} | aim | {'belt bound':>10} {'gap':>7} | "
              f"{'walk bound':>10} {'gap':>7}")
    print(header)
    print("-" * len(header))
    details: List[Tuple[str, str]] = []
    for problem in problems:
        row = run_problem(problem, workers, search_share, seed)
        bound = row["bound"].value_s if row["bound"] is not None else None
        reference = problem.optimum_s or bound
        plain, searched, by_order = row["plain"].metric, row["searched"].metric, row["by_order"]
        by_order_value = by_order.makespan if by_order is not None else None
        belt = row["belt_bound"].value_s if row["belt_bound"] is not None else None
        walk = row["walk_bound"].value_s if row["walk_bound"] is not None else None
        best = min((v for v in (plain, searched, by_order_value) if v is not None), default=None)
        print(f"{problem.name:<10} {problem.wall_s:>4g}s | {_num(bound):>7} | {_num(plain):>7} {_gap(plain, reference):>7} "
              f"| {_num(searched):>10} {_gap(searched, reference):>7} | {_num(by_order_value):>15} "
              f"{_gap(by_order_value, reference):>7} | {problem.aim} | {_num(belt):>10} {_gap(best, belt):>7} "
              f"| {_num(walk):>10} {_gap(best, walk):>7}")
        details.append((f"{problem.name} {problem.wall_s:g}s", _shares(row["plain"], row["searched"])))
        if row["bound"] is not None:
            details.append(("", f"bound {row['bound'].describe()}"
                                + (f"; optimum {problem.optimum_s:g} (gaps against it)" if problem.optimum_s else "")))
        if row["belt_bound"] is not None:
            details.append(("", f"belt bound {row['belt_bound'].describe()}"))
        if row["walk_bound"] is not None:
            details.append(("", f"walk bound {row['walk_bound'].describe()}"))
        if row["by_order_start"] is not None:
            details.append(("", f"by order: constructed {row['by_order_start']:.2f}"))
    print("gaps: against the optimum where known, else the bound (the reference of the aims); the last two: the best of the "
          "three against the belt-aware bound (bounds/belt_aware.py) and the walk-aware one (bounds/walk_aware.py). "
          "LPG+search gain, by technique:")
    for name, text in details:
        print(f"  {name:<14} {text}")
    return 0


def main_suite(package_file, workers: int, search_share: float, seed: int) -> int:
    with tempfile.TemporaryDirectory(prefix="bench_planner_") as work_dir:
        return print_suite(suite_problems(package_file, work_dir), workers, search_share, seed)
