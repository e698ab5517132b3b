"""Run LPG-td 1.4 (or any planner given by a command template) once and collect every plan it finds.

What this LPG binary really does (checked on IPC domains, see test/data/lpg_outputs/):

* ``-n N`` (N solutions): each improving solution is written to ``<out>_K.SOL`` (K = 1, 2...) and the
  latest also to ``<out>``; stdout then prints ``Solution number: K``, ``Total time: <cpu s>``,
  ``Duration``, ``Plan quality`` and ``Plan file: <out>_K.SOL`` (after the file is complete).
* ``-speed``: one plan in ``<out>`` and ``<out>.SOL``; stdout announces ``<out>_1.SOL``, which it
  does not write.
* It stops by itself after N solutions or ``-cputime`` CPU seconds; it may crash (SIGSEGV).

Plans are collected as they appear (``on_plan`` callback) from the ``Plan file:`` lines, and the
output folder is swept once more when the process ends. A planner whose template has no OUTPUT
placeholder (e.g. POPF) is read from stdout instead: every block of plan lines is one plan.
A crash, a timeout or no plan is a PlannerRun, never an exception.
"""
from __future__ import annotations

import os
import re
import shutil
import tempfile
import threading
from dataclasses import dataclass, field, replace
from typing import Callable, Dict, List, Optional, Tuple

from agile_cell.planning.errors import PlanParseError
from agile_cell.planning.plan import Plan, is_action_line, parse_plan_blocks, parse_plan_text
from agile_cell.planning.planner.command import (CommandResult, build_argv, describe_returncode, run_command,
                                                 template_placeholders)

#: Anytime setting: keep improving until the CPU budget is used up.
ANYTIME_LPG_COMMAND = "lpg -o DOMAIN -f PROBLEM -n 1000 -cputime TIMEOUT -seed SEED -out OUTPUT"
#: Extra wall seconds given to a run beyond its time budget before it is killed.
DEFAULT_WALL_GRACE_S = 1.0

_SOLUTION_NUMBER = re.compile(r"^\s*Solution number:\s*(\d+)")
_SOLUTION_FOUND = re.compile(r"^\s*Solution found:")
_TOTAL_TIME = re.compile(r"^\s*Total time:\s*([0-9.eE+-]+)")
_PLAN_FILE = re.compile(r"Plan file:\s*(\S+)")
_NUMBERED_SOL = re.compile(r"_(\d+)\.SOL$")

PlanCallback = Callable[[float, Plan], None]


@dataclass(frozen=True)
class PlannerRun:
    """The outcome of one planner process.

    ``plans``: ``(found_at_s, plan)`` in the order found; found_at_s is wall time since the start
    (a plan first seen in the final sweep gets the process' end time). Each plan carries the
    planner's CPU stamp (``planner_cpu_time_s``) and seed when the planner printed them.
    """
    plans: List[Tuple[float, Plan]]
    returncode: Optional[int]
    timed_out: bool
    crashed: bool
    stdout_tail: str
    cancelled: bool = False
    seed: Optional[int] = None
    wall_time_s: float = 0.0
    argv: List[str] = field(default_factory=list)
    skipped_files: List[str] = field(default_factory=list)

    @property
    def found(self) -> bool:
        return bool(self.plans)

    @property
    def first(self) -> Optional[Tuple[float, Plan]]:
        return self.plans[0] if self.plans else None

    @property
    def best(self) -> Optional[Tuple[float, Plan]]:
        """The plan with the smallest makespan (the earliest of equals)."""
        return min(self.plans, key=lambda item: (item[1].makespan, item[0])) if self.plans else None

    def describe(self) -> str:
        """One line: how many plans, and how the process ended."""
        if self.cancelled:
            end = "cancelled"
        elif self.timed_out:
            end = f"killed at the time limit after {self.wall_time_s:.1f} s"
        elif self.crashed:
            end = f"crashed ({describe_returncode(self.returncode)})"
        else:
            end = f"ended ({describe_returncode(self.returncode)})"
        seed = f"seed {self.seed}: " if self.seed is not None else ""
        return f"{seed}{len(self.plans)} plan(s), planner {end}"


class _Collector:
    """Turns a planner's output lines and files into plans (called from the reader thread)."""

    def __init__(self, output_path: Optional[str], seed: Optional[int], on_plan: Optional[PlanCallback]):
        self.output_path = output_path
        self.seed = seed
        self.on_plan = on_plan
        self.lock = threading.Lock()
        self.plans: List[Tuple[float, Plan]] = []
        self.seen_files: Dict[str, int] = {}
        self.cpu_by_solution: Dict[int, float] = {}
        self.skipped: List[str] = []
        self._solution: Optional[int] = None
        self._stdout_block: List[str] = []
        self._stdout_header: List[str] = []

    # -- LPG style: plan files announced on stdout --------------------------------------------
    def on_line(self, line: str, elapsed_s: float) -> None:
        if self.output_path is None:
            self._stdout_line(line, elapsed_s)
            return
        number = _SOLUTION_NUMBER.match(line)
        if number:
            self._solution = int(number.group(1))
            return
        if _SOLUTION_FOUND.match(line):
            self._solution = self._solution or 1
            return
        total = _TOTAL_TIME.match(line)
        if total and self._solution is not None:
            self.cpu_by_solution[self._solution] = float(total.group(1))
            return
        announced = _PLAN_FILE.search(line)
        if announced:
            path = announced.group(1)
            candidates = [path, self.output_path + ".SOL", self.output_path]
            existing = next((p for p in candidates if os.path.isfile(p)), None)
            if existing is not None:
                self._add_file(existing, elapsed_s, self._solution, announced=True)

    def sweep(self, elapsed_s: float) -> None:
        """After the process ended: pick up every plan file not announced (e.g. killed before)."""
        if self.output_path is None:
            self._flush_stdout_block(elapsed_s)
            return
        folder, base = os.path.split(self.output_path)
        numbered = []
        for name in os.listdir(folder):
            match = _NUMBERED_SOL.search(name)
            if name.startswith(base + "_") and match:
                numbered.append((int(match.group(1)), os.path.join(folder, name)))
        for solution, path in sorted(numbered):
            self._add_file(path, elapsed_s, solution)
        for path in (self.output_path + ".SOL", self.output_path):
            if os.path.isfile(path):
                self._add_file(path, elapsed_s, None, skip_duplicate=True)

    def _add_file(self, path: str, elapsed_s: float, solution: Optional[int], announced: bool = False,
                  skip_duplicate: bool = False) -> None:
        """Parse one plan file. A file without actions is an empty plan only if LPG announced it and
        it does not say "no solution" (LPG writes such files for unreachable goals, exit code 1)."""
        with self.lock:
            if path in self.seen_files:
                return
            try:
                with open(path, encoding="utf-8", errors="replace") as handle:
                    text = handle.read()
                plan = parse_plan_text(text, source=os.path.basename(path))
            except (OSError, PlanParseError) as error:
                self.skipped.append(f"{os.path.basename(path)}: {error}")
                return
            self.seen_files[path] = len(self.plans)
            if not plan.actions and (not announced or "no solution" in text.lower()):
                self.skipped.append(f"{os.path.basename(path)}: no plan in the file")
                return
            if skip_duplicate and any(p.actions == plan.actions for _, p in self.plans):
                return
            plan = self._complete(plan, self.cpu_by_solution.get(solution) if solution else None)
            self.plans.append((elapsed_s, plan))
        if self.on_plan is not None:
            self.on_plan(elapsed_s, plan)

    def _complete(self, plan: Plan, cpu_time_s: Optional[float]) -> Plan:
        return replace(plan,
                       planner_seed=plan.planner_seed if plan.planner_seed is not None else self.seed,
                       planner_cpu_time_s=cpu_time_s if cpu_time_s is not None else plan.planner_cpu_time_s)

    # -- stdout style (POPF, fake planners): blocks of plan lines --------------------------------
    def _stdout_line(self, line: str, elapsed_s: float) -> None:
        if is_action_line(line):
            self._stdout_block.append(line)
            return
        self._flush_stdout_block(elapsed_s)
        if line.lstrip().startswith(";"):
            self._stdout_header.append(line)

    def _flush_stdout_block(self, elapsed_s: float) -> None:
        if not self._stdout_block:
            return
        text = "\n".join(self._stdout_header + self._stdout_block)
        self._stdout_block, self._stdout_header = [], []
        try:
            blocks = parse_plan_blocks(text, source="stdout")
        except PlanParseError as error:
            self.skipped.append(f"stdout: {error}")
            return
        for plan in blocks:
            plan = self._complete(plan, None)
            with self.lock:
                self.plans.append((elapsed_s, plan))
            if self.on_plan is not None:
                self.on_plan(elapsed_s, plan)


def run_planner(command_template: str, domain_path: str, problem_path: str, time_budget_s: float,
                seed: Optional[int] = None, wall_timeout_s: Optional[float] = None,
                work_dir: Optional[str] = None, on_plan: Optional[PlanCallback] = None,
                cancel_event: Optional[threading.Event] = None, keep_files: bool = False) -> PlannerRun:
    """Run the planner once in a fresh folder and return every plan it produced.

    ``time_budget_s`` fills TIMEOUT; the process is killed (whole group) after ``wall_timeout_s``
    wall seconds (default: budget + DEFAULT_WALL_GRACE_S). ``on_plan(found_at_s, plan)`` is called
    from a reader thread as each plan appears. The run folder (under ``work_dir``, default the
    system temp dir) is deleted unless ``keep_files``. A template with SEED and no ``seed`` uses
    seed 1. Raises PlannerError only for a bad template or a planner that cannot be started.
    """
    run_dir = tempfile.mkdtemp(prefix="planner_run_", dir=work_dir)
    try:
        uses_output = "OUTPUT" in template_placeholders(command_template) or _is_lpg(command_template)
        output_path = os.path.join(run_dir, "plan") if uses_output else None
        if seed is None and "SEED" in template_placeholders(command_template):
            seed = 1
        argv = build_argv(command_template, domain_path, problem_path, output_path, time_budget_s, seed)
        collector = _Collector(output_path, seed, on_plan)
        limit_s = wall_timeout_s if wall_timeout_s is not None else time_budget_s + DEFAULT_WALL_GRACE_S
        result: CommandResult = run_command(argv, limit_s, cwd=run_dir, on_line=collector.on_line,
                                            cancel_event=cancel_event)
        collector.sweep(result.wall_time_s)
        return PlannerRun(plans=list(collector.plans), returncode=result.returncode, timed_out=result.timed_out,
                          crashed=result.crashed, stdout_tail=result.stdout_tail, cancelled=result.cancelled,
                          seed=seed, wall_time_s=result.wall_time_s, argv=result.argv,
                          skipped_files=list(collector.skipped))
    finally:
        if not keep_files:
            shutil.rmtree(run_dir, ignore_errors=True)


def _is_lpg(command_template: str) -> bool:
    first = command_template.strip().split(None, 1)[0] if command_template.strip() else ""
    return os.path.basename(first).lower().startswith("lpg")


@dataclass(frozen=True)
class LpgBenchResult:
    """Plain LPG once (for scripts/bench_planner): first-plan and best-plan numbers."""
    seed: Optional[int]
    n_plans: int
    first_plan_cpu_s: Optional[float]
    first_plan_wall_s: Optional[float]
    first_makespan: Optional[float]
    best_makespan: Optional[float]
    best_plan_cpu_s: Optional[float]
    run: PlannerRun


def run_lpg_once(domain_path: str, problem_path: str, cpu_budget_s: float, seed: int = 1,
                 command_template: str = ANYTIME_LPG_COMMAND, wall_timeout_s: Optional[float] = None,
                 work_dir: Optional[str] = None) -> LpgBenchResult:
    """Run plain LPG once with a CPU budget; report when its first plan came and its best makespan.

    No validation: these are LPG's own plans (``scripts/bench_planner`` compares them with the
    AnytimePlanner's validated ones). CPU times are LPG's ``Total time`` stamps.
    """
    run = run_planner(command_template, domain_path, problem_path, cpu_budget_s, seed=seed,
                      wall_timeout_s=wall_timeout_s if wall_timeout_s is not None else 2 * cpu_budget_s + 5.0,
                      work_dir=work_dir)
    first = run.first
    best = run.best
    return LpgBenchResult(
        seed=seed, n_plans=len(run.plans),
        first_plan_cpu_s=first[1].planner_cpu_time_s if first else None,
        first_plan_wall_s=first[0] if first else None,
        first_makespan=first[1].makespan if first else None,
        best_makespan=best[1].makespan if best else None,
        best_plan_cpu_s=best[1].planner_cpu_time_s if best else None,
        run=run)
