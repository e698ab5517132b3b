"""Plain LPG-td (one call) versus the planner interface's anytime portfolio, with the same CPU budget.

For each budget B (CPU seconds): one ``lpg -n 1000 -cputime B`` run, every plan checked with the
project's validator; and the portfolio of /rosplan_planner_interface (``make_checked_planner``: seeds in
parallel, validated, repaired) with ``workers`` runs for B / workers wall seconds (B CPU seconds in
all; ``--same-wall`` gives it B wall seconds instead). Prints the time to the first plan, the best
valid makespan and the ratio plain / portfolio (> 1: the portfolio's plan is shorter).

    scripts/bench_planner --budgets 10 60
    scripts/bench_planner --quick
    scripts/bench_planner --suite     # bounds, gaps and each technique's share (bench_suite.py)
"""
import argparse
import os
import resource
import sys

from agile_cell.domains.bench_suite import main_suite
from agile_cell.package_paths import PackageNotFound, package_file, paper_problem_paths
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.planner.anytime import make_checked_planner
from agile_cell.planning.planner.lpg import ANYTIME_LPG_COMMAND, run_lpg_once
from agile_cell.planning.planner.repair import make_validator


def _fmt(value, unit="") -> str:
    return "-" if value is None else f"{value:.2f}{unit}"


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def bench(domain_path: str, problem_path: str, budget_s: float, workers: int, seed: int, same_wall: bool) -> dict:
    domain = load_domain(domain_path)
    problem = load_problem(problem_path, domain)
    validate = make_validator(domain, problem)
    cpu_before = _children_cpu_s()
    plain = run_lpg_once(domain_path, problem_path, budget_s, seed=seed)
    plain_cpu = _children_cpu_s() - cpu_before
    valid = [(at, plan) for at, plan in plain.run.plans if validate(plan).valid]
    best_plain = min((plan.makespan for _, plan in valid), default=None)
    best_plain_at = min((at for at, plan in valid if plan.makespan == best_plain), default=None)
    wall_budget = budget_s if same_wall else budget_s / workers
    cpu_before = _children_cpu_s()
    portfolio = make_checked_planner(domain, problem, ANYTIME_LPG_COMMAND, wall_budget, workers=workers,
                                     seeds=range(seed, seed + 10000)).plan(domain_path, problem_path)
    portfolio_cpu = _children_cpu_s() - cpu_before
    best_portfolio = portfolio.plan.makespan if portfolio.plan is not None else None
    return {
        "budget": budget_s, "plain_first_cpu": plain.first_plan_cpu_s, "plain_first_wall": plain.first_plan_wall_s,
        "plain_first_valid_wall": valid[0][0] if valid else None, "plain_best": best_plain,
        "plain_best_at": best_plain_at,
        "plain_plans": f"{len(valid)}/{plain.n_plans}", "wall_budget": wall_budget,
        "plain_cpu": plain_cpu, "plain_wall": plain.run.wall_time_s, "port_cpu": portfolio_cpu,
        "port_first_wall": portfolio.first_plan_at_s, "port_first_valid_wall": portfolio.first_valid_at_s,
        "port_best": best_portfolio, "port_best_at": portfolio.found_at_s,
        "port_plans": f"{portfolio.plans_valid}+{portfolio.plans_repaired}r/{portfolio.plans_total}",
        "port_runs": len(portfolio.runs),
        "ratio": best_plain / best_portfolio if best_plain and best_portfolio else None,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--domain", default=None, help="default: pddl/paper/domain.pddl of the package")
    parser.add_argument("--problem", default=None, help="default: pddl/paper/problem.pddl of the package")
    parser.add_argument("--budgets", type=float, nargs="+", default=[10.0, 60.0], help="CPU budgets (s)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--seed", type=int, default=1, help="seed of the plain run and first portfolio seed")
    parser.add_argument("--same-wall", action="store_true", help="give the portfolio the budget as wall time")
    parser.add_argument("--quick", action="store_true", help="one short budget (2 s)")
    parser.add_argument("--suite", action="store_true",
                        help="the benchmark problems: bound, best makespan, gap, share of each technique")
    parser.add_argument("--search-share", type=float, default=1 / 3,
                        help="--suite: share of the wall budget given to the order search (default 1/3)")
    args = parser.parse_args()
    if args.suite:
        if not 0 <= args.search_share <= 0.5:
            parser.error("--search-share must be in [0, 0.5]")
        try:
            return main_suite(package_file, args.workers, args.search_share, args.seed)
        except (PackageNotFound, PlanningError) as error:
            print(f"bench_planner: {error}", file=sys.stderr)
            return 1
    try:
        args.domain, args.problem = paper_problem_paths(args.domain, args.problem)
    except PackageNotFound as error:
        print(f"bench_planner: {error}", file=sys.stderr)
        return 2
    budgets = [2.0] if args.quick else args.budgets
    print(f"domain {args.domain}\nproblem {args.problem}\nworkers {args.workers}, seed {args.seed}; "
          f"times are wall seconds since the start (plain LPG also: its own CPU stamp, 'c'); "
          f"'used' is the CPU the planner processes really got (wall / CPU s)")
    header = (f"{'CPU budget':>10} | {'plain: 1st plan':>15} {'1st valid':>9} {'best valid':>10} {'at':>6} "
              f"{'valid/all':>9} "
              f"{'used':>11} | {'portfolio: wall':>15} {'1st plan':>8} {'1st valid':>9} {'best':>8} {'at':>6} "
              f"{'valid+rep/all':>13} {'CPU used':>8} | {'ratio':>5}")
    print(header)
    print("-" * len(header))
    for budget in budgets:
        try:
            row = bench(args.domain, args.problem, budget, args.workers, args.seed, args.same_wall)
        except PlanningError as error:
            print(f"{budget:>10g} | error: {error}")
            return 1
        first = f"{_fmt(row['plain_first_wall'])} ({_fmt(row['plain_first_cpu'])}c)"
        print(f"{budget:>9g}s | {first:>15} {_fmt(row['plain_first_valid_wall']):>9} {_fmt(row['plain_best']):>10} "
              f"{_fmt(row['plain_best_at']):>6} "
              f"{row['plain_plans']:>9} {row['plain_wall']:>5.1f}/{row['plain_cpu']:<5.1f} | "
              f"{row['wall_budget']:>14.2f}s {_fmt(row['port_first_wall']):>8} "
              f"{_fmt(row['port_first_valid_wall']):>9} {_fmt(row['port_best']):>8} {_fmt(row['port_best_at']):>6} "
              f"{row['port_plans']:>13} {row['port_cpu']:>8.1f} | {_fmt(row['ratio']):>5}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
