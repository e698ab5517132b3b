"""One call of the planner interface, without ROS: the request, its budget, the portfolio run and its report.

The node (``planner_interface_node``) wires these to its services and topics; the functions here
take what they need (the config, the problem text, callbacks for progress) as arguments.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

from agile_cell.planning.errors import PlannerError, PlanningError
from agile_cell.planning.outcomes import PlanStatus
from agile_cell.planning.pddl.parser import load_domain, parse_problem
from agile_cell.planning.plan import Plan, format_plan_text
from agile_cell.planning.planner.anytime import AnytimeResult, ImprovementCallback, make_checked_planner
from agile_cell.planning.planner.command import disallowed_reason
from agile_cell.planning.planner.improvers import PlanImprover
from agile_cell.planning.ros.planner_interface_config import PlannerInterfaceConfig, directory


@dataclass(frozen=True)
class PlanningRequest:
    """One planning call, with the node's parameters filling what the request leaves empty."""
    domain_path: str
    problem_path: str
    data_path: str
    planner_command: str
    use_problem_topic: bool


@dataclass(frozen=True)
class PlanningReport:
    """The outcome of one planning call: its status, ``plan`` (validated) or None, and why (for people)."""
    status: PlanStatus
    plan: Optional[Plan]
    message: str
    planning_time_s: float
    plan_text: str = ""

    @property
    def found(self) -> bool:
        return self.status is PlanStatus.SOLVED


def make_request(config: PlannerInterfaceConfig, domain_path: str = "", problem_path: str = "",
                 data_path: str = "", planner_command: str = "",
                 use_problem_topic: Optional[bool] = None) -> PlanningRequest:
    """A PlanningRequest: empty fields take the node's parameters."""
    data = directory(data_path.strip()) if data_path.strip() else config.data_path
    return PlanningRequest(
        domain_path=domain_path.strip() or config.domain_path,
        problem_path=problem_path.strip() or config.problem_path or data + "problem.pddl",
        data_path=data,
        planner_command=planner_command.strip() or config.planner_command,
        use_problem_topic=config.use_problem_topic if use_problem_topic is None else bool(use_problem_topic))


def planning_budget_s(config: PlannerInterfaceConfig, last_cycle: Optional[Any]) -> float:
    """A call's wall budget: ``~replan_planning_time_s`` when the planning loop's latest cycle report
    (a PlanningCycle, or None) says this is a replan (a cycle after the first, or the first one
    failed), else ``~max_planning_time_s``."""
    replan = last_cycle is not None and (last_cycle.cycle > 0 or last_cycle.phase == "failed")
    if replan and config.replan_planning_time_s > 0:
        return min(config.max_planning_time_s, config.replan_planning_time_s)
    return config.max_planning_time_s


def problem_text(request: PlanningRequest, latest_text: Optional[str], problem_topic: str) -> str:
    """The problem of ``request``: the file, or ``latest_text`` from the topic, which is then also
    written to ``request.problem_path``.

    Raises:
        PlannerError: no problem received on the topic yet.
        OSError: the file cannot be read or written.
    """
    if not request.use_problem_topic:
        return Path(request.problem_path).read_text()
    if latest_text is None:
        raise PlannerError(f"no problem received on {problem_topic} yet [hint: call "
                           f"/rosplan_problem_interface/problem_generation_server first]")
    path = Path(request.problem_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(latest_text)
    return latest_text


def run_planning_call(request: PlanningRequest, config: PlannerInterfaceConfig, improvers: Sequence[PlanImprover],
                      read_problem: Callable[[PlanningRequest], str], budget_s: float, started: float,
                      cancel_event: threading.Event, on_improvement: ImprovementCallback,
                      warn: Callable[[str], None]) -> PlanningReport:
    """Plan for ``request`` within ``budget_s`` wall seconds from ``started`` (``time.monotonic``).

    ``read_problem(request)`` gives the problem text (PlannerError or OSError when there is none);
    ``warn`` is told of a retry and of a plan file that cannot be written. A short (replan) budget
    that finds no plan plans again for the rest of ``~max_planning_time_s``: a loaded machine should
    not cost the cell a replan. Never raises for planning outcomes (see PlanningReport).
    """
    refusal = disallowed_reason(request.planner_command, config.allowed_planners)
    if refusal is not None:
        return PlanningReport(PlanStatus.REFUSED, None, refusal, 0.0)
    if not request.domain_path:
        return PlanningReport(PlanStatus.BAD_INPUT, None, "no domain [hint: set ~domain_path]", 0.0)
    try:
        domain = load_domain(request.domain_path)
        problem = parse_problem(read_problem(request), domain)
        Path(request.data_path).mkdir(parents=True, exist_ok=True)
    except (PlanningError, OSError) as error:
        return PlanningReport(PlanStatus.BAD_INPUT, None, f"cannot read the domain/problem: {error}", 0.0)
    remaining_s = budget_s - (time.monotonic() - started)
    if remaining_s <= 0:  # the budget runs from the request, reading the problem included
        return PlanningReport(PlanStatus.NO_PLAN, None, f"the {budget_s:g} s budget "
                                                        f"was spent reading the domain and problem", 0.0)
    full_budget = budget_s >= config.max_planning_time_s
    planner = make_checked_planner(domain, problem, request.planner_command, remaining_s,
                                   epsilon_s=config.epsilon_s, repair_plans=config.repair_plans,
                                   workers=config.workers, work_dir=request.data_path,
                                   on_improvement=on_improvement, restart_s=config.restart_s or None,
                                   improvers=improvers, improve_s=config.order_search_s if full_budget else 0.0)
    try:
        result: AnytimeResult = planner.plan(request.domain_path, request.problem_path, cancel_event=cancel_event)
        rest_s = config.max_planning_time_s - (time.monotonic() - started)
        if result.plan is None and result.status is PlanStatus.NO_PLAN and not full_budget and rest_s > 0 \
                and not cancel_event.is_set():
            warn(f"no plan within the replan budget of {budget_s:.1f} s: planning {rest_s:.1f} s more")
            planner.max_planning_time_s = rest_s
            result = planner.plan(request.domain_path, request.problem_path, cancel_event=cancel_event)
    except PlannerError as error:
        return PlanningReport(PlanStatus.PLANNER_ERROR, None, f"the planner cannot run: {error}", 0.0)
    if result.plan is None:
        return PlanningReport(result.status, None, result.reason, 0.0)
    text = format_plan_text(result.plan)
    try:
        Path(request.data_path, "plan.pddl").write_text(text)
    except OSError as error:
        warn(f"cannot write {request.data_path}plan.pddl: {error}")
    return PlanningReport(result.status, result.plan, result.reason, time.monotonic() - started, text)
