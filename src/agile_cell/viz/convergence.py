"""LPG-td convergence study (seed paper, section 5.1, figure 5.1) and the anytime portfolio beside it.

R runs (default 10), each LPG-td with its own seed (1..R) improving its plan for up to M solutions
(``-n M``, default 10) within a CPU time limit per run (default 10 s; the paper used 600 s), up to
``workers`` runs at once (default: the core count). Every solution is recorded with its time (LPG's
own CPU stamp), its makespan (= the metric, ``total-time``) and whether it is valid (the project's
PDDL 2.1 validator). Then the planner interface's AnytimePlanner portfolio gets the same total
budget, R x T CPU seconds spread over its workers (wall budget R x T / workers), and its
improvement sequence is recorded (its times are wall seconds). Outputs: a CSV (columns
CSV_COLUMNS: one row per solution, ``run`` = 1..R or ``portfolio``) and a PNG: makespan over the
solution number, one line per run, the portfolio on the same axes (filled markers valid, hollow
invalid), and a second panel over time. A summary (first-solution makespans, the best, and from
which solution the runs are within 1 % of the best) is printed.

Usage::

    rosrun agile_cell planner_convergence                      # defaults: the paper's problem, ~2 min on 2 cores
    rosrun agile_cell planner_convergence --runs 10 --solutions 10 --time-limit-s 600   # the paper's setting
    rosrun agile_cell planner_convergence --out-dir /tmp/conv --no-portfolio --workers 2
"""
from __future__ import annotations

import argparse
import csv
import os
import statistics
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, TextIO

from agile_cell.package_paths import PackageNotFound, paper_problem_paths
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.plan import Plan
from agile_cell.planning.planner.anytime import AnytimePlanner
from agile_cell.planning.planner.lpg import ANYTIME_LPG_COMMAND, run_planner
from agile_cell.planning.planner.repair import make_repairer, make_validator
from agile_cell.viz.errors import VizError
from agile_cell.viz.progress import ProgressTicker

CSV_COLUMNS = ("run", "seed", "solution_index", "time_s", "wall_s", "makespan", "metric", "valid", "source")
PORTFOLIO_RUN = "portfolio"
WITHIN_FRACTION = 0.01


def lpg_command(solutions: int) -> str:
    """The per-run LPG-td command template: ``-n`` solutions within ``-cputime`` TIMEOUT."""
    return f"lpg -o DOMAIN -f PROBLEM -n {int(solutions)} -cputime TIMEOUT -seed SEED -out OUTPUT"


@dataclass(frozen=True)
class SolutionRecord:
    """One solution: ``run`` 1..R or "portfolio"; ``time_s`` is LPG's CPU stamp (the portfolio: wall
    seconds), ``wall_s`` the wall time since the run started; ``metric`` the validator's value (valid
    plans only)."""
    run: str
    seed: Optional[int]
    solution_index: int
    time_s: float
    wall_s: float
    makespan: float
    metric: Optional[float]
    valid: Optional[bool]
    source: str

    def row(self) -> Dict[str, object]:
        return {"run": self.run, "seed": "" if self.seed is None else self.seed,
                "solution_index": self.solution_index, "time_s": f"{self.time_s:.3f}",
                "wall_s": f"{self.wall_s:.3f}", "makespan": f"{self.makespan:.4f}",
                "metric": "" if self.metric is None else f"{self.metric:.4f}",
                "valid": "" if self.valid is None else str(self.valid).lower(), "source": self.source}


@dataclass(frozen=True)
class StudySettings:
    domain_path: str
    problem_path: str
    runs: int = 10
    solutions: int = 10
    time_limit_s: float = 10.0
    workers: int = 2
    first_seed: int = 1
    validate: bool = True
    portfolio: bool = True
    portfolio_time_s: Optional[float] = None  # default: runs * time_limit_s / workers
    command_template: Optional[str] = None  # default: lpg_command(solutions)
    portfolio_command_template: str = ANYTIME_LPG_COMMAND
    work_dir: Optional[str] = None

    @property
    def portfolio_budget_s(self) -> float:
        if self.portfolio_time_s is not None:
            return self.portfolio_time_s
        return self.runs * self.time_limit_s / max(1, self.workers)

    def check(self) -> None:
        if self.runs < 1 or self.solutions < 1:
            raise VizError("--runs and --solutions must be >= 1")
        if self.time_limit_s <= 0 or self.portfolio_budget_s <= 0:
            raise VizError("time limits must be > 0")
        if self.workers < 1:
            raise VizError("--workers must be >= 1")
        for path in (self.domain_path, self.problem_path):
            if not os.path.isfile(path):
                raise VizError(f"no such file: {path}")


@dataclass
class StudyResult:
    settings: StudySettings
    records: List[SolutionRecord] = field(default_factory=list)
    run_endings: Dict[int, str] = field(default_factory=dict)
    portfolio_reason: str = ""
    elapsed_s: float = 0.0

    def lpg_records(self) -> List[SolutionRecord]:
        return [r for r in self.records if r.run != PORTFOLIO_RUN]

    def portfolio_records(self) -> List[SolutionRecord]:
        return [r for r in self.records if r.run == PORTFOLIO_RUN]


class _Progress:
    """Shared progress state of the LPG phase (updated from worker threads)."""

    def __init__(self, runs: int, time_limit_s: float):
        self.lock = threading.Lock()
        self.runs = runs
        self.time_limit_s = time_limit_s
        self.started: Dict[int, float] = {}
        self.done: set = set()
        self.solutions = 0
        self.best: Optional[float] = None

    def found(self, makespan: float) -> None:
        with self.lock:
            self.solutions += 1
            self.best = makespan if self.best is None else min(self.best, makespan)

    def __call__(self):
        with self.lock:
            now = time.monotonic()
            parts = [1.0 if run in self.done else min(0.95, (now - start) / self.time_limit_s)
                     for run, start in self.started.items()]
            best = f", best {self.best:g}" if self.best is not None else ""
            return (sum(parts) / self.runs,
                    f"{len(self.done)}/{self.runs} runs, {self.solutions} solutions{best}")


def _validity(validate: Optional[Callable], plan: Plan):
    if validate is None:
        return None, None
    try:
        result = validate(plan)
    except PlanningError:
        return False, None
    return bool(result.valid), (result.metric_value if result.valid else None)


def _one_run(run: int, settings: StudySettings, validate: Optional[Callable], progress: _Progress
             ) -> tuple:
    seed = settings.first_seed + run - 1
    with progress.lock:
        progress.started[run] = time.monotonic()
    template = settings.command_template or lpg_command(settings.solutions)
    outcome = run_planner(template, settings.domain_path, settings.problem_path, settings.time_limit_s, seed=seed,
                          wall_timeout_s=2.0 * settings.time_limit_s + 5.0, work_dir=settings.work_dir,
                          on_plan=lambda _t, plan: progress.found(plan.makespan))
    records = []
    for index, (found_at_s, plan) in enumerate(outcome.plans[:settings.solutions], start=1):
        valid, metric = _validity(validate, plan)
        cpu = plan.planner_cpu_time_s
        records.append(SolutionRecord(str(run), seed, index, cpu if cpu is not None else found_at_s, found_at_s,
                                      plan.makespan, metric, valid, "lpg"))
    with progress.lock:
        progress.done.add(run)
    return run, records, outcome.describe()


def run_study(settings: StudySettings, stream: Optional[TextIO] = None) -> StudyResult:
    """Run the LPG runs, then the portfolio; ``stream`` (e.g. sys.stderr) shows progress bars.

    Raises VizError for bad settings or PDDL files, PlannerError if the planner cannot be started.
    """
    settings.check()
    started = time.monotonic()
    try:
        domain = load_domain(settings.domain_path)
        problem = load_problem(settings.problem_path, domain)
    except PlanningError as error:
        raise VizError(f"cannot read the PDDL files: {error}") from error
    validate = make_validator(domain, problem) if settings.validate else None
    result = StudyResult(settings)
    progress = _Progress(settings.runs, settings.time_limit_s)
    ticker = ProgressTicker("LPG-td runs", progress, stream) if stream is not None else None
    if ticker is not None:
        ticker.__enter__()
    try:
        with ThreadPoolExecutor(max_workers=settings.workers) as pool:
            futures = [pool.submit(_one_run, run, settings, validate, progress)
                       for run in range(1, settings.runs + 1)]
            outcomes = [future.result() for future in futures]
    finally:
        if ticker is not None:
            ticker.close()
    for run, records, ending in sorted(outcomes, key=lambda item: item[0]):
        result.records.extend(records)
        result.run_endings[run] = ending
    if settings.portfolio:
        result.records.extend(_portfolio(settings, domain, problem, validate, result, stream))
    result.elapsed_s = time.monotonic() - started
    return result


def _portfolio(settings: StudySettings, domain, problem, validate, result: StudyResult,
               stream: Optional[TextIO]) -> List[SolutionRecord]:
    budget_s = settings.portfolio_budget_s
    planner = AnytimePlanner(command_template=settings.portfolio_command_template, validate=validate,
                             max_planning_time_s=budget_s, workers=settings.workers,
                             repair=make_repairer(domain, problem) if validate is not None else None,
                             work_dir=settings.work_dir)
    best: List[float] = []
    begun = time.monotonic()

    def source():
        text = f"best {best[-1]:g}" if best else "no plan yet"
        return (time.monotonic() - begun) / budget_s, text
    ticker = ProgressTicker("portfolio  ", source, stream) if stream is not None else None
    if ticker is not None:
        ticker.__enter__()
    try:
        outcome = planner.plan(settings.domain_path, settings.problem_path,
                               on_improvement=lambda _t, _plan, metric: best.append(metric))
    finally:
        if ticker is not None:
            ticker.close()
    result.portfolio_reason = outcome.reason
    return [SolutionRecord(PORTFOLIO_RUN, step.seed, index, step.elapsed_s, step.elapsed_s, step.makespan,
                           step.metric if validate is not None else None, True if validate is not None else None,
                           "anytime" + (" repaired" if step.repaired else ""))
            for index, step in enumerate(outcome.improvements, start=1)]


def write_csv(records: Sequence[SolutionRecord], path: str) -> str:
    """Write the records (columns CSV_COLUMNS) and return the path."""
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        for record in records:
            writer.writerow(record.row())
    return os.path.abspath(path)


def read_csv(path: str) -> List[SolutionRecord]:
    """The records of a CSV written by ``write_csv`` (to re-plot or re-summarise a study)."""
    def optional(text: str, convert):
        return convert(text) if text != "" else None
    records = []
    with open(path, newline="", encoding="utf-8") as handle:
        for row in csv.DictReader(handle):
            records.append(SolutionRecord(row["run"], optional(row["seed"], int), int(row["solution_index"]),
                                          float(row["time_s"]), float(row["wall_s"]), float(row["makespan"]),
                                          optional(row["metric"], float), optional(row["valid"], lambda v: v == "true"),
                                          row["source"]))
    return records


@dataclass(frozen=True)
class ConvergenceSummary:
    """The study's key numbers (LPG runs; makespans as LPG reports them, valid or not)."""
    runs: int
    runs_with_solution: int
    solutions: int
    valid_solutions: int
    first_makespans: Dict[str, float]
    first_valid: Dict[str, Optional[bool]]
    best_makespan: Optional[float]
    best_at: Optional[SolutionRecord]
    best_valid_makespan: Optional[float]
    reached_best: Dict[str, Optional[int]]  # run -> first solution within 1 % of the overall best
    reached_own_best: Dict[str, int]  # run -> first solution within 1 % of its own final best
    final_makespans: Dict[str, float]
    portfolio_first: Optional[SolutionRecord]
    portfolio_best: Optional[SolutionRecord]
    portfolio_improvements: int = 0


def summarize(records: Sequence[SolutionRecord], runs: Optional[int] = None) -> ConvergenceSummary:
    """The summary of a study's records (see ConvergenceSummary)."""
    lpg = [r for r in records if r.run != PORTFOLIO_RUN]
    by_run: Dict[str, List[SolutionRecord]] = {}
    for record in sorted(lpg, key=lambda r: (int(r.run) if r.run.isdigit() else 0, r.run, r.solution_index)):
        by_run.setdefault(record.run, []).append(record)
    best_at = min(lpg, key=lambda r: (r.makespan, r.time_s)) if lpg else None
    best = best_at.makespan if best_at else None
    valid = [r.makespan for r in lpg if r.valid]
    reached_best: Dict[str, Optional[int]] = {}
    reached_own: Dict[str, int] = {}
    for run, items in by_run.items():
        reached_best[run] = next((r.solution_index for r in items if best is not None
                                  and r.makespan <= best * (1 + WITHIN_FRACTION) + 1e-9), None)
        own = min(r.makespan for r in items)
        reached_own[run] = next(r.solution_index for r in items if r.makespan <= own * (1 + WITHIN_FRACTION) + 1e-9)
    portfolio = [r for r in records if r.run == PORTFOLIO_RUN]
    return ConvergenceSummary(
        runs=runs if runs is not None else len(by_run), runs_with_solution=len(by_run), solutions=len(lpg),
        valid_solutions=len(valid), first_makespans={run: items[0].makespan for run, items in by_run.items()},
        first_valid={run: items[0].valid for run, items in by_run.items()}, best_makespan=best, best_at=best_at,
        best_valid_makespan=min(valid) if valid else None, reached_best=reached_best, reached_own_best=reached_own,
        final_makespans={run: min(r.makespan for r in items) for run, items in by_run.items()},
        portfolio_first=portfolio[0] if portfolio else None,
        portfolio_best=min(portfolio, key=lambda r: (r.makespan, r.time_s)) if portfolio else None,
        portfolio_improvements=len(portfolio))


def format_summary(summary: ConvergenceSummary) -> str:
    """The summary as the lines the script prints."""
    lines = [f"LPG-td: {summary.solutions} solutions from {summary.runs_with_solution} of {summary.runs} runs "
             f"({summary.valid_solutions} valid)"]
    if summary.first_makespans:
        firsts = list(summary.first_makespans.values())
        valid_firsts = sum(1 for v in summary.first_valid.values() if v)
        lines.append(f"first solution makespan: median {statistics.median(firsts):.1f}, min {min(firsts):.1f}, "
                     f"max {max(firsts):.1f} ({valid_firsts} of {len(firsts)} valid)")
        finals = list(summary.final_makespans.values())
        lines.append(f"best per run: median {statistics.median(finals):.1f}, min {min(finals):.1f}, "
                     f"max {max(finals):.1f}")
    if summary.best_at is not None:
        at = summary.best_at
        validity = {True: "valid", False: "invalid", None: "not validated"}[at.valid]
        best_valid = f"{summary.best_valid_makespan:.1f}" if summary.best_valid_makespan is not None else "-"
        lines.append(f"best makespan {summary.best_makespan:.1f} (run {at.run}, seed {at.seed}, solution "
                     f"{at.solution_index}, {at.time_s:.2f} s CPU, {validity}); best valid: {best_valid}")
        reached = {run: index for run, index in summary.reached_best.items() if index is not None}
        if reached:
            lines.append(f"within 1 % of the best ({summary.best_makespan:.1f}): {len(reached)} of "
                         f"{summary.runs_with_solution} runs (run: from solution) "
                         + ", ".join(f"{run}: {index}" for run, index in reached.items()))
        own = list(summary.reached_own_best.values())
        lines.append(f"within 1 % of their own best from solution: median {statistics.median(own):g} (run: from "
                     "solution) " + ", ".join(f"{run}: {index}" for run, index in summary.reached_own_best.items()))
    if summary.portfolio_best is not None:
        first, best = summary.portfolio_first, summary.portfolio_best
        lines.append(f"portfolio (AnytimePlanner): first {first.makespan:.1f} at {first.time_s:.2f} s, best "
                     f"{best.makespan:.1f} at {best.time_s:.2f} s wall ({summary.portfolio_improvements} improvements)")
    return "\n".join(lines)


def plot_convergence(result: StudyResult, out_png: str, reference_makespan: Optional[float] = None) -> str:
    """Figure 5.1: makespan over the solution number per run (and over time), the portfolio on top."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    settings = result.settings
    figure = Figure(figsize=(15.0, 5.8), dpi=100, layout="constrained")
    FigureCanvasAgg(figure)
    by_iteration, by_time = figure.subplots(1, 2)
    colours = [f"C{i % 10}" for i in range(settings.runs)]
    runs: Dict[str, List[SolutionRecord]] = {}
    for record in result.lpg_records():
        runs.setdefault(record.run, []).append(record)
    for run, items in sorted(runs.items(), key=lambda item: int(item[0]) if item[0].isdigit() else 0):
        colour = colours[(int(run) - 1) % len(colours)] if run.isdigit() else "C9"
        items = sorted(items, key=lambda r: r.solution_index)
        xs, ys = [r.solution_index for r in items], [r.makespan for r in items]
        by_iteration.plot(xs, ys, color=colour, linewidth=1.2, label=f"run {run} (seed {items[0].seed})")
        times = [max(r.time_s, 1e-3) for r in items]
        by_time.plot(times, ys, color=colour, linewidth=1.0, drawstyle="steps-post")
        for axes, x_values in ((by_iteration, xs), (by_time, times)):
            for x, record in zip(x_values, items):
                hollow = record.valid is False
                axes.plot([x], [record.makespan], marker="o", markersize=5, color=colour,
                          markerfacecolor="white" if hollow else colour, linestyle="")
    portfolio = result.portfolio_records()
    if portfolio:
        xs = [r.solution_index for r in portfolio]
        ys = [r.makespan for r in portfolio]
        label = f"portfolio ({settings.workers} workers, {settings.portfolio_budget_s:g} s wall)"
        by_iteration.plot(xs, ys, color="black", linewidth=2.4, marker="s", markersize=5, label=label)
        by_time.plot([max(r.time_s, 1e-3) for r in portfolio], ys, color="black", linewidth=2.4, marker="s",
                     markersize=5, drawstyle="steps-post")
    if reference_makespan is not None:
        for axes in (by_iteration, by_time):
            axes.axhline(reference_makespan, color="0.4", linestyle="--", linewidth=1.0)
            bottom, top = axes.get_ylim()
            axes.set_ylim(min(bottom, reference_makespan - 0.05 * (top - reference_makespan)), top)
    by_iteration.set_xlabel("solution number (LPG-td iteration; portfolio: improvement number)")
    by_iteration.set_ylabel("makespan (metric total-time) [s]")
    by_time.set_xlabel("time [s] (LPG-td: CPU seconds of the run; portfolio: wall seconds), log scale")
    by_time.set_xscale("log")
    by_iteration.grid(color="0.9")
    by_time.grid(color="0.9")
    handles, labels = by_iteration.get_legend_handles_labels()
    handles += [Line2D([], [], marker="o", color="0.3", linestyle="", label="valid"),
                Line2D([], [], marker="o", color="0.3", markerfacecolor="white", linestyle="", label="invalid")]
    if reference_makespan is not None:
        handles.append(Line2D([], [], color="0.4", linestyle="--", label=f"reference {reference_makespan:g}"))
    by_time.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    figure.suptitle(f"LPG-td convergence on {os.path.basename(settings.problem_path)}: {settings.runs} runs x up "
                    f"to {settings.solutions} solutions, {settings.time_limit_s:g} s CPU each", fontsize=11)
    figure.savefig(out_png)
    return os.path.abspath(out_png)


def parser() -> argparse.ArgumentParser:
    cores = os.cpu_count() or 1
    p = argparse.ArgumentParser(prog="planner_convergence", description="LPG-td convergence study "
                                "(seed paper, figure 5.1) and the anytime portfolio with the same budget.")
    p.add_argument("--domain", default=None, help="default: the package's pddl/paper/domain.pddl")
    p.add_argument("--problem", default=None, help="default: the package's pddl/paper/problem.pddl")
    p.add_argument("--runs", type=int, default=10, help="LPG-td runs, seeds first-seed.. (default 10)")
    p.add_argument("--solutions", type=int, default=10, help="solutions per run, LPG -n (default 10)")
    p.add_argument("--time-limit-s", type=float, default=10.0, help="CPU seconds per run (default 10; paper 600)")
    p.add_argument("--workers", type=int, default=cores, help=f"runs at once (default: {cores} cores)")
    p.add_argument("--first-seed", type=int, default=1)
    p.add_argument("--out-dir", default="output/convergence", help="where the CSV and PNG go")
    p.add_argument("--name", default="convergence", help="file name stem (default convergence)")
    p.add_argument("--no-portfolio", action="store_true", help="skip the AnytimePlanner portfolio")
    p.add_argument("--portfolio-time-s", type=float, default=None,
                   help="portfolio wall budget (default: runs x time limit / workers)")
    p.add_argument("--no-validate", action="store_true", help="do not validate the plans")
    p.add_argument("--reference-makespan", type=float, default=None, help="draw a reference line (e.g. 57)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--from-csv", default=None, metavar="CSV",
                   help="do not plan: re-plot and summarise a CSV written before (give the same settings)")
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    from agile_cell.viz.cli import ros_free_argv

    args = parser().parse_args(ros_free_argv(sys.argv[1:] if argv is None else argv))
    try:
        args.domain, args.problem = paper_problem_paths(args.domain, args.problem)
    except PackageNotFound as error:
        print(f"planner_convergence: {error}", file=sys.stderr)
        return 2
    settings = StudySettings(domain_path=args.domain, problem_path=args.problem, runs=args.runs,
                             solutions=args.solutions, time_limit_s=args.time_limit_s, workers=args.workers,
                             first_seed=args.first_seed, validate=not args.no_validate,
                             portfolio=not args.no_portfolio, portfolio_time_s=args.portfolio_time_s)
    try:
        os.makedirs(args.out_dir, exist_ok=True)
        if args.from_csv:
            result = StudyResult(settings, records=read_csv(args.from_csv))
        else:
            result = run_study(settings, stream=None if args.no_progress else sys.stderr)
        csv_path = write_csv(result.records, os.path.join(args.out_dir, args.name + ".csv"))
        png_path = plot_convergence(result, os.path.join(args.out_dir, args.name + ".png"), args.reference_makespan)
    except (VizError, PlanningError, OSError, KeyError, ValueError) as error:
        print(f"planner_convergence: error: {error}", file=sys.stderr)
        return 1
    print(format_summary(summarize(result.records, settings.runs)))
    if result.portfolio_reason:
        print(f"portfolio: {result.portfolio_reason}")
    print(f"wrote {csv_path}\nwrote {png_path} ({result.elapsed_s:.0f} s)")
    return 0
