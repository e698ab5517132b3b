"""Anytime planning portfolio: several LPG-td seeds in parallel, every plan validated, the best kept.

Within ``max_planning_time_s`` (wall clock) up to ``workers`` planner processes run at once, each
with the next seed and the remaining time as its budget (TIMEOUT); when one ends early another
seed starts. With ``restart_s``, each run gets at most that budget and the next seed starts after it
(restarts). LPG-td's local search finds most of a seed's best plan early, so on an idle machine
several short runs can beat fewer long ones; where the runs share the cores with other work they
may not, so restarts are off unless asked for. With an improver (``improve``: a domain's
``PlanImprover``, see ``improvers.py``), the planners stop ``improve_time_s`` before the end if
there is a valid plan by then (else they go on, and the improver gets what is left after the first
one) and the improver gets the best plan for that time; its plan is kept if it validates and is
better. Every plan is validated as it appears; an invalid plan is repaired if a repairer is given
(LPG's stale durations, see ``repair.py``) and its candidates are validated in turn. The best
valid plan (by the validator's metric value, else the makespan) is kept, and
``on_improvement(elapsed_s, plan, metric)`` is called for every improvement. All planners are
stopped at the deadline. Validation and callbacks run in the caller's thread.
"""
from __future__ import annotations

import itertools
import math
import os
import queue
import threading
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple

from agile_cell.planning.errors import PlanningError
from agile_cell.planning.outcomes import PlanStatus
from agile_cell.planning.pddl.model import Domain, Problem
from agile_cell.planning.plan import Plan, PlannedAction
from agile_cell.planning.planner.lpg import ANYTIME_LPG_COMMAND, PlannerRun, run_planner
from agile_cell.planning.planner.command import template_placeholders
from agile_cell.planning.planner.improvers import PlanImprover, improver_for
from agile_cell.planning.planner.repair import make_duration_evaluator, make_repairer, make_validator

_NO_MORE_SEEDS = object()
#: wall s a restarted run may overrun its CPU budget (LPG counts CPU time; on a busy machine it lags)
RESTART_GRACE_S = 0.2
ImprovementCallback = Callable[[float, Plan, float], None]
Validator = Callable[[Plan], object]  # returns an object with .valid, .reason and optional .metric_value
Repairer = Callable[[Plan], List[Plan]]
Improver = Callable[[Plan, float], Plan]  # (valid plan, wall budget s) -> a plan at least as good


@dataclass(frozen=True)
class Improvement:
    """A new best valid plan: when (seconds since plan() started), its metric, and where it came from."""
    elapsed_s: float
    metric: float
    makespan: float
    seed: Optional[int]
    repaired: bool


@dataclass(frozen=True)
class AnytimeResult:
    """The portfolio's outcome. ``plan`` is the best valid plan (its ``metric`` set) or None; ``reason`` says why."""
    plan: Optional[Plan]
    metric: Optional[float]
    reason: str
    found_at_s: Optional[float]
    elapsed_s: float
    improvements: List[Improvement] = field(default_factory=list)
    runs: List[PlannerRun] = field(default_factory=list)
    first_plan_at_s: Optional[float] = None
    first_valid_at_s: Optional[float] = None
    plans_total: int = 0
    plans_valid: int = 0
    plans_repaired: int = 0
    plans_invalid: int = 0
    cancelled: bool = False
    #: the best plan's metric before the improver (None: no improver ran), and the improver's time
    searched_from: Optional[float] = None
    search_s: float = 0.0
    #: the makespan of the planner's plan behind the best plan before the improver (as printed, before
    #: rescheduling or repair)
    raw_makespan: Optional[float] = None

    @property
    def success(self) -> bool:
        return self.plan is not None

    @property
    def status(self) -> PlanStatus:
        """SOLVED, CANCELLED, ALL_INVALID (plans found, none valid) or NO_PLAN."""
        if self.plan is not None:
            return PlanStatus.SOLVED
        if self.cancelled:
            return PlanStatus.CANCELLED
        return PlanStatus.ALL_INVALID if self.plans_total > 0 else PlanStatus.NO_PLAN


def _validation_outcome(validate: Optional[Validator], plan: Plan) -> Tuple[bool, str, Optional[float]]:
    if validate is None:
        return True, "not validated", plan.makespan
    try:
        result = validate(plan)
    except PlanningError as error:
        return False, f"validator error: {error}", None
    metric = getattr(result, "metric_value", None)
    return bool(result.valid), str(getattr(result, "reason", "")), metric


class AnytimePlanner:
    """Run a planner portfolio within a time budget and return the best valid plan.

    ``command_template`` needs a SEED placeholder to run several seeds (without one, a single run
    is made). ``validate(plan)`` returns a ValidationResult-like object (``.valid``, ``.reason``,
    ``.metric_value``); None accepts every plan (not recommended for LPG). ``repair(plan)`` returns
    candidate repaired plans. ``seeds``: the seeds to use in order (default 1, 2, 3...).
    ``stop_at_metric``: stop early once a valid plan this good (e.g. a known lower bound) is found.
    ``exact_durations(plan)``: the plan with each duration as the model evaluates it (LPG prints 4
    decimals); used instead of the plan when it validates, so a published plan reads back exactly.
    """

    def __init__(self, command_template: str = ANYTIME_LPG_COMMAND, validate: Optional[Validator] = None,
                 max_planning_time_s: float = 10.0, workers: Optional[int] = None,
                 seeds: Optional[Iterable[int]] = None, repair: Optional[Repairer] = None,
                 on_improvement: Optional[ImprovementCallback] = None, work_dir: Optional[str] = None,
                 minimize: bool = True, stop_at_metric: Optional[float] = None, min_run_budget_s: float = 0.2,
                 clock: Callable[[], float] = time.monotonic,
                 exact_durations: Optional[Callable[[Plan], Plan]] = None, restart_s: Optional[float] = None,
                 improve: Optional[Improver] = None, improve_time_s: float = 0.0):
        if not (math.isfinite(max_planning_time_s) and max_planning_time_s > 0):  # NaN compares False
            raise ValueError("max_planning_time_s must be finite and > 0")
        if restart_s is not None and not (math.isfinite(restart_s) and restart_s > 0):
            raise ValueError("restart_s must be finite and > 0 (or None: no restarts)")
        self.restart_s = restart_s
        if not (math.isfinite(improve_time_s) and 0 <= improve_time_s < max_planning_time_s):
            raise ValueError("improve_time_s must be finite, >= 0 and below max_planning_time_s")
        self.improve = improve if improve_time_s > 0 else None
        self.improve_time_s = improve_time_s if self.improve is not None else 0.0
        self.command_template = command_template
        self.validate = validate
        self.max_planning_time_s = max_planning_time_s
        self.has_seed = "SEED" in template_placeholders(command_template)
        self.workers = max(1, workers if workers is not None else (os.cpu_count() or 1)) if self.has_seed else 1
        self.seeds = seeds
        self.repair = repair
        self.on_improvement = on_improvement
        self.work_dir = work_dir
        self.minimize = minimize
        self.stop_at_metric = stop_at_metric
        self.min_run_budget_s = min_run_budget_s
        self.clock = clock
        self.exact_durations = exact_durations

    def _better(self, metric: float, best: Optional[float]) -> bool:
        if best is None:
            return True
        return metric < best - 1e-9 if self.minimize else metric > best + 1e-9

    def _good_enough(self, metric: Optional[float]) -> bool:
        if self.stop_at_metric is None or metric is None:
            return False
        return metric <= self.stop_at_metric + 1e-9 if self.minimize else metric >= self.stop_at_metric - 1e-9

    def plan(self, domain_path: str, problem_path: str, cancel_event: Optional[threading.Event] = None,
             on_improvement: Optional[ImprovementCallback] = None) -> AnytimeResult:
        """Plan for the files within the budget; never raises for planner failures (see AnytimeResult).

        Raises PlannerError for a bad command template or a missing planner binary.
        """
        callback = on_improvement or self.on_improvement
        started = self.clock()
        deadline = started + self.max_planning_time_s
        # with an improver, the planners stop this early once there is a valid plan to improve
        search_at = deadline - self.improve_time_s
        seeds: Iterator[int] = iter(self.seeds) if self.seeds is not None else itertools.count(1)
        if not self.has_seed:
            seeds = iter([None])  # type: ignore[list-item]
        events: "queue.Queue[tuple]" = queue.Queue()
        stop = threading.Event()
        active: Dict[int, threading.Thread] = {}
        runs: List[PlannerRun] = []
        errors: List[BaseException] = []
        cache: Dict[Tuple[PlannedAction, ...], Tuple[bool, str, Optional[float]]] = {}
        state = _Progress()
        run_ids = itertools.count()
        seeds_left = True

        def launch(run_id: int, seed: Optional[int], offset_s: float, budget_s: float) -> None:
            def on_plan(found_at_s: float, plan: Plan) -> None:
                events.put(("plan", seed, offset_s + found_at_s, plan))
            try:
                grace_s = 1.0 if self.restart_s is None else RESTART_GRACE_S
                run = run_planner(self.command_template, domain_path, problem_path, budget_s, seed=seed,
                                  wall_timeout_s=budget_s + grace_s, work_dir=self.work_dir, on_plan=on_plan,
                                  cancel_event=stop)
                events.put(("done", run_id, run))
            except Exception as error:  # e.g. PlannerError: re-raised in the caller's thread
                events.put(("error", run_id, error))

        cancelled = False
        searched_from: Optional[float] = None
        search_s, searched = 0.0, False

        def search() -> None:
            nonlocal searched_from, search_s, searched
            searched, searched_from, began = True, state.best_metric, self.clock()
            self._search(state, started, cache, callback)
            search_s = self.clock() - began

        while True:
            now = self.clock()
            if cancel_event is not None and cancel_event.is_set():
                cancelled = True
            stopping = stop.is_set() or now >= deadline or cancelled or \
                (self.improve is not None and now >= search_at and state.best_plan is not None)
            if stopping:
                stop.set()
                # the search starts at once: stopped planners may take a while to end on a busy machine
                if not searched and not cancelled and not errors and self.improve is not None \
                        and state.best_plan is not None:
                    search()
            while not stopping and seeds_left and len(active) < self.workers:
                remaining = deadline - now
                if remaining < self.min_run_budget_s:
                    break
                seed = next(seeds, _NO_MORE_SEEDS)
                if seed is _NO_MORE_SEEDS:
                    seeds_left = False
                    break
                run_id = next(run_ids)
                budget = remaining if self.restart_s is None else min(remaining, self.restart_s)
                thread = threading.Thread(target=launch, args=(run_id, seed, now - started, budget),
                                          name=f"planner-seed-{seed}", daemon=True)
                active[run_id] = thread
                thread.start()
            if not active:
                break
            try:
                event = events.get(timeout=0.05)
            except queue.Empty:
                continue
            if event[0] == "plan":
                _, seed, found_at_s, plan = event
                if found_at_s > self.max_planning_time_s + 0.05 or searched:
                    continue
                improved = self._consider(plan, seed, found_at_s, cache, state, callback)
                if improved and self._good_enough(state.best_metric):
                    stop.set()
            else:
                _, run_id, payload = event
                active.pop(run_id, None)
                if event[0] == "done":
                    runs.append(payload)
                else:
                    errors.append(payload)
                    stop.set()
        # plans queued by runs that ended in the same instant
        while not events.empty():
            event = events.get_nowait()
            if event[0] == "plan" and event[2] <= self.max_planning_time_s + 0.05 and not searched:
                self._consider(event[3], event[1], event[2], cache, state, callback)
            elif event[0] == "done":
                runs.append(event[2])
        if errors:
            raise errors[0]
        if not searched and self.improve is not None and state.best_plan is not None and not cancelled:
            search()  # every run ended before the deadline
        elapsed = self.clock() - started
        reason = self._reason(state, runs, elapsed)
        return AnytimeResult(
            plan=state.best_plan, metric=state.best_metric, reason=("cancelled; " + reason) if cancelled else reason,
            found_at_s=state.best_found_at_s, elapsed_s=elapsed, improvements=list(state.improvements),
            runs=runs, first_plan_at_s=state.first_plan_at_s, first_valid_at_s=state.first_valid_at_s,
            plans_total=state.total, plans_valid=state.valid, plans_repaired=state.repaired,
            plans_invalid=state.invalid, cancelled=cancelled, searched_from=searched_from, search_s=search_s,
            raw_makespan=state.best_raw_makespan)

    def _search(self, state: "_Progress", started: float,
                cache: Dict[Tuple[PlannedAction, ...], Tuple[bool, str, Optional[float]]],
                callback: Optional[ImprovementCallback]) -> None:
        """The improver on the best plan for the rest of the budget; its plan replaces the best if
        it validates and is better."""
        budget_s = min(self.improve_time_s, started + self.max_planning_time_s - self.clock())
        if budget_s <= 0 or self._good_enough(state.best_metric):
            return
        best = state.best_plan
        candidate = self.improve(best, budget_s)
        if candidate is None or candidate.actions == best.actions:
            return
        ok, _, metric = self._check(candidate, cache)
        metric = metric if metric is not None else candidate.makespan
        if not ok or not self._better(metric, state.best_metric):
            return
        found_at_s = self.clock() - started
        candidate = replace(candidate, metric=metric, planner_seed=best.planner_seed,
                            planner_makespan=best.planner_makespan, planner_cpu_time_s=best.planner_cpu_time_s)
        state.best_plan, state.best_metric, state.best_found_at_s = candidate, metric, found_at_s
        state.improvements.append(Improvement(found_at_s, metric, candidate.makespan, best.planner_seed, False))
        if callback is not None:
            callback(found_at_s, candidate, metric)

    def _check(self, plan: Plan, cache: Dict[Tuple[PlannedAction, ...], Tuple[bool, str, Optional[float]]]
               ) -> Tuple[bool, str, Optional[float]]:
        if plan.actions not in cache:
            cache[plan.actions] = _validation_outcome(self.validate, plan)
        return cache[plan.actions]

    def _consider(self, plan: Plan, seed: Optional[int], found_at_s: float,
                  cache: Dict[Tuple[PlannedAction, ...], Tuple[bool, str, Optional[float]]], state: "_Progress",
                  callback: Optional[ImprovementCallback]) -> bool:
        """Validate (and if needed repair) one plan; True if it became the best."""
        state.total += 1
        raw_makespan = plan.makespan
        if state.first_plan_at_s is None:
            state.first_plan_at_s = found_at_s
        ok, reason, metric = self._check(plan, cache)
        if ok and self.exact_durations is not None:
            exact = self.exact_durations(plan)
            exact_ok, _, exact_metric = self._check(exact, cache) if exact is not None else (False, "", None)
            if exact_ok:
                plan, metric = exact, exact_metric
        valid_found: List[Tuple[Plan, float]] = []
        repaired = False
        if ok:
            valid_found.append((plan, metric if metric is not None else plan.makespan))
            # LPG's schedules often leave slack: the repairer's rescheduled copies of a valid plan
            # (same actions, start times recomputed) are kept when they validate and are better.
            for candidate in (self.repair(plan) if self.repair is not None else []):
                candidate_ok, _, candidate_metric = self._check(candidate, cache)
                if candidate_ok:
                    valid_found.append((candidate, candidate_metric if candidate_metric is not None
                                        else candidate.makespan))
        else:
            state.first_invalid_reason = state.first_invalid_reason or reason
            for candidate in (self.repair(plan) if self.repair is not None else []):
                candidate_ok, _, candidate_metric = self._check(candidate, cache)
                if candidate_ok:
                    valid_found.append((candidate, candidate_metric if candidate_metric is not None
                                        else candidate.makespan))
            repaired = bool(valid_found)
        if not valid_found:
            state.invalid += 1
            return False
        best_plan, best_metric = min(valid_found, key=lambda item: item[1] if self.minimize else -item[1])
        if repaired:
            state.repaired += 1
        else:
            state.valid += 1
        if state.first_valid_at_s is None:
            state.first_valid_at_s = found_at_s
        if not self._better(best_metric, state.best_metric):
            return False
        best_plan = replace(best_plan, metric=best_metric,
                            planner_seed=best_plan.planner_seed if best_plan.planner_seed is not None else seed)
        state.best_plan, state.best_metric, state.best_found_at_s = best_plan, best_metric, found_at_s
        state.best_raw_makespan = raw_makespan
        state.improvements.append(Improvement(found_at_s, best_metric, best_plan.makespan, seed, repaired))
        if callback is not None:
            callback(found_at_s, best_plan, best_metric)
        return True

    def _reason(self, state: "_Progress", runs: List[PlannerRun], elapsed_s: float) -> str:
        if state.best_plan is not None:
            how = " (repaired)" if state.improvements[-1].repaired else ""
            return (f"best valid plan{how}: metric {state.best_metric:g}, makespan {state.best_plan.makespan:g}, "
                    f"found at {state.best_found_at_s:.2f} s; {state.valid} valid, {state.repaired} repaired, "
                    f"{state.invalid} invalid of {state.total} plans from {len(runs)} run(s)")
        run_text = "; ".join(run.describe() for run in runs) or "no planner run"
        if state.total:
            return (f"no valid plan within {elapsed_s:.1f} s: {state.total} plan(s), all invalid "
                    f"(first: {state.first_invalid_reason}); runs: {run_text}")
        return f"no plan found within {elapsed_s:.1f} s; runs: {run_text}"


def make_checked_planner(domain: Domain, problem: Problem, command_template: str = ANYTIME_LPG_COMMAND,
                         max_planning_time_s: float = 10.0, epsilon_s: float = 0.001, repair_plans: bool = True,
                         improvers: Sequence[PlanImprover] = (), improve_s: float = 0.0,
                         **options) -> AnytimePlanner:
    """An AnytimePlanner that validates with the project's PDDL validator and repairs LPG's plans.

    ``domain``/``problem`` must be the models of the files later passed to ``plan()``; ``options``
    go to AnytimePlanner (workers, seeds, on_improvement, stop_at_metric...). ``improve_s`` > 0 and
    an improver of ``improvers`` that recognises ``domain`` (the first such, see ``improvers.py``):
    the last that many seconds of the budget (at most half of it) go to that improver instead of
    the planners.
    """
    validate = make_validator(domain, problem, epsilon_s)
    improve_s = min(improve_s, max_planning_time_s / 2)
    improver = improver_for(improvers, domain) if improve_s > 0 else None
    improve = _bound_improver(improver, domain, problem, validate) if improver is not None else None
    return AnytimePlanner(command_template, validate=validate,
                          max_planning_time_s=max_planning_time_s,
                          repair=make_repairer(domain, problem) if repair_plans else None,
                          exact_durations=make_duration_evaluator(domain, problem), improve=improve,
                          improve_time_s=improve_s if improve is not None else 0.0, **options)


def _bound_improver(improver: PlanImprover, domain: Domain, problem: Problem, validate: Validator) -> Improver:
    def improve(plan: Plan, budget_s: float) -> Plan:
        return improver.improve(plan, domain, problem, validate, budget_s)
    return improve


@dataclass
class _Progress:
    best_plan: Optional[Plan] = None
    best_metric: Optional[float] = None
    best_found_at_s: Optional[float] = None
    best_raw_makespan: Optional[float] = None
    first_plan_at_s: Optional[float] = None
    first_valid_at_s: Optional[float] = None
    first_invalid_reason: str = ""
    improvements: List[Improvement] = field(default_factory=list)
    total: int = 0
    valid: int = 0
    repaired: int = 0
    invalid: int = 0
