"""The ``/rosplan_planner_interface`` node: anytime LPG-td portfolio, every plan validated, the best published."""
from __future__ import annotations

import os
import shlex
import shutil
import sys
import threading
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Optional, Tuple

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from agile_cell.msg import PlanningCycle
from agile_cell.params import GetParam, ParamError, flag, integer, items, number, read_params, seconds, text
from agile_cell.planning.errors import PlannerError, PlanningError
from agile_cell.planning.outcomes import PlanStatus
from agile_cell.planning.pddl.parser import load_domain, parse_problem
from agile_cell.planning.plan import Plan, format_plan_text
from agile_cell.planning.planner.anytime import AnytimeResult, make_checked_planner
from agile_cell.planning.planner.command import disallowed_reason, template_placeholders
from agile_cell.planning.planner.improvers import ImproverLoadError, PlanImprover, load_improvers
from agile_cell.planning.planner.lpg import ANYTIME_LPG_COMMAND
from agile_cell.node_init import init_rospy
from rosplan_dispatch_msgs.srv import PlanningService, PlanningServiceResponse

MAX_WORKERS = 256
DEFAULT_PROBLEM_TOPIC = "/rosplan_problem_interface/problem_instance"
DEFAULT_DATA_PATH = "/tmp/agile_cell_planning/"


def _directory(path: str) -> str:
    """``path`` with one trailing ``/`` (ROSPlan's data_path rule)."""
    return path if path.endswith("/") else path + "/"


def _cores(workers: int) -> int:
    """``workers``, or the number of cores for 0."""
    return workers or (os.cpu_count() or 1)


@dataclass(frozen=True)
class PlannerInterfaceConfig:
    """The node's ``~`` parameters (see PlannerInterfaceNode)."""
    domain_path: str = text("")
    problem_path: str = text("")
    data_path: str = text(DEFAULT_DATA_PATH, empty_is_default=True, then=_directory)
    use_problem_topic: bool = flag(True)
    problem_topic: str = text(DEFAULT_PROBLEM_TOPIC, empty_is_default=True)
    planner_topic: str = text("planner_output", empty_is_default=True)
    planner_command: str = text(ANYTIME_LPG_COMMAND, empty_is_default=True)
    max_planning_time_s: float = seconds(10.0)
    workers: int = integer(0, ge=0, le=MAX_WORKERS, then=_cores)
    restart_s: float = seconds(0.0, positive=False)
    order_search_s: float = seconds(0.0, positive=False)
    epsilon_s: float = number(0.001, ge=0.0, le=1.0)
    repair_plans: bool = flag(True)
    allowed_planners: Tuple[str, ...] = items((), split=True)
    plan_improvers: Tuple[str, ...] = items((), split=True)
    replan_planning_time_s: float = seconds(0.0, positive=False)
    cycle_topic: str = text("")

    @classmethod
    def from_params(cls, get_param: GetParam = rospy.get_param) -> "PlannerInterfaceConfig":
        """Read and validate the parameters (ParamError: one breaks its rule, ``~planner_command``
        runs a program that ``~allowed_planners`` does not list, or a ``~plan_improvers`` spec does
        not load)."""
        config = read_params(cls, get_param)
        refusal = disallowed_reason(config.planner_command, config.allowed_planners)
        if refusal is not None:
            raise ParamError("~planner_command", config.planner_command, refusal)
        config.improvers()
        return config

    def improvers(self) -> Tuple[PlanImprover, ...]:
        """The improvers ``~plan_improvers`` names (ParamError: a spec does not load)."""
        try:
            return load_improvers(self.plan_improvers)
        except ImproverLoadError as error:
            raise ParamError("~plan_improvers", error.spec, error.reason) from None


def planning_budget_s(config: PlannerInterfaceConfig, last_cycle: Optional[Any]) -> float:
    """A call's wall budget: ``~replan_planning_time_s`` when the planning loop's latest cycle report
    (a PlanningCycle, or None) says this is a replan (a cycle after the first, or the first one
    failed), else ``~max_planning_time_s``."""
    replan = last_cycle is not None and (last_cycle.cycle > 0 or last_cycle.phase == "failed")
    if replan and config.replan_planning_time_s > 0:
        return min(config.max_planning_time_s, config.replan_planning_time_s)
    return config.max_planning_time_s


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


class PlannerInterfaceNode:
    """ROSPlan's planner interface, running LPG-td 1.4 as an anytime, validating portfolio.

    Each call writes the current problem (the latest ``problem_instance`` text when
    ``use_problem_topic``, else the file ``problem_path``), parses it with the domain, and runs
    ``planner_command`` for ``~max_planning_time_s`` wall seconds: with a SEED placeholder, up to
    ``~workers`` runs with different seeds in parallel (a run that ends early is replaced by the next
    seed). Every plan is validated against the domain and this problem (PDDL 2.1 semantics); an
    invalid one (LPG's stale durations) is repaired by rescheduling when possible; the best valid
    plan (metric, else makespan) is kept and every improvement logged. A plan that does not validate
    is never published. The best plan goes to ``~planner_output`` in ROSPlan's text format
    (lowercase, sorted by start time) and to ``<data_path>plan.pddl``.

    ``planner_command`` placeholders (run without a shell): DOMAIN, PROBLEM, TIMEOUT (remaining budget,
    s), SEED, OUTPUT (plan file; LPG's ``-out`` is forced last). Default:
    ``lpg -o DOMAIN -f PROBLEM -n 1000 -cputime TIMEOUT -seed SEED -out OUTPUT``.

    ROS Parameters:
        * **~domain_path** (str, ""): PDDL domain (a request may give another).
        * **~problem_path** (str, ""): problem file read (or, with a problem topic, written); "" =
          ``<data_path>problem.pddl``.
        * **~data_path** (str, "/tmp/agile_cell_planning/"): folder of plan.pddl and the planner runs.
        * **~use_problem_topic** (bool, true): plan for the latest text on ``~problem_topic``.
        * **~problem_topic** (str, "/rosplan_problem_interface/problem_instance")
        * **~planner_topic** (str, "planner_output"): name of the plan topic.
        * **~planner_command** (str, LPG anytime, see above).
        * **~max_planning_time_s** (float, 10): wall-clock budget of one planning call, from the request
          (reading and parsing the domain and problem included) to the answer.
        * **~workers** (int, number of cores): parallel planner runs.
        * **~restart_s** (float, 0): with a SEED placeholder, each run gets at most this budget and the
          next seed starts after it (restarts); 0: every run gets the remaining budget.
        * **~plan_improvers** (list of str, or a comma-separated string; [] = none): the plan
          improvers to load, each ``package.module:attribute`` naming a ``PlanImprover``
          (``planner/improvers.py``) that says which domains it recognises. The first that
          recognises a call's domain improves the best plan in the last ``~order_search_s`` of the
          budget. None by default, as ROSPlan; the agile_cell launch files load the cell's and the
          seed paper's order searches (``agile_cell.domains``). A spec that does not load stops the
          node at start, naming the parameter.
        * **~order_search_s** (float, 0 = off): the improvers' share of the budget: once there is a
          valid plan, the planners stop this long before the end of the budget (at most half of it)
          and the improver that recognises the domain works on the best plan for that time; its
          plan is published only if the validator accepts it and it is shorter. Only on a
          full-budget plan: a replan's shorter budget (``~replan_planning_time_s``) is the
          planners' alone, since half of it leaves the planners too little time for a plan worth
          improving.
        * **~epsilon_s** (float, 0.001): validator tolerance; **~repair_plans** (bool, true).
        * **~replan_planning_time_s** (float, 0 = as ``~max_planning_time_s``), **~cycle_topic** (str, "":
          none): the budget of a replan, told by the planning loop's cycle reports on ``~cycle_topic``
          (agile_cell/PlanningCycle; the demo: ``/rosplan_planning_loop/cycle``, 1.5 s): a cycle after
          the first. A replan's plan is for the work left, and the cell waits for it. When it finds no
          plan in that time, the planners run again for the rest of ``~max_planning_time_s``.
        * **~allowed_planners** (list of str, or a comma-separated string; [] = any): program basenames
          a planner command (the parameter's or a request's) may run, e.g. ``[lpg]``. Empty, the
          default, runs any program, as ROSPlan does (whoever can call ``planning_server_params`` or
          set ``~planner_command`` can run any program as this node's user). When set, a command
          whose program is not listed is refused: logged with the reason, ``plan_found: false``.
          The check is on the basename only (``/any/dir/lpg`` passes for ``lpg``).

    ROS Subscribers:
        * **<problem_topic>** (std_msgs/String): problem texts (the latest is kept).

    ROS Publishers:
        * **~planner_output** (std_msgs/String, latched): the best valid plan, published on success only.
        * **~planning_status** (agile_cell/PlanningCycle): phase ``planning`` at the start and on every
          improvement (plan_found, plan_makespan_s, planning_time_s = elapsed), then ``done``/``failed``.

    ROS Services:
        * **~planning_server** (std_srvs/Empty): plan with the parameters. No plan is not a service
          error: the call returns and the reason is logged (and sent on ~planning_status).
        * **~planning_server_params** (rosplan_dispatch_msgs/PlanningService): plan with the request's fields (an
          empty field takes the parameter) and answer ``plan_found``.
    """

    def __init__(self, config: PlannerInterfaceConfig) -> None:
        self._config = config
        self._improvers = config.improvers()
        self._planning_lock = threading.Lock()
        self._problem_lock = threading.Lock()
        self._problem_text: Optional[str] = None
        self._shutdown = threading.Event()
        self._calls = 0
        self._plan_pub = rospy.Publisher("~" + config.planner_topic, String, queue_size=1, latch=True)
        self._status_pub = rospy.Publisher("~planning_status", PlanningCycle, queue_size=20)
        self._problem_sub = rospy.Subscriber(config.problem_topic, String, self._on_problem, queue_size=1)
        self._last_cycle: Optional[PlanningCycle] = None
        self._cycle_sub = (rospy.Subscriber(config.cycle_topic, PlanningCycle, self._on_cycle, queue_size=20)
                           if config.cycle_topic else None)
        self._services = [
            rospy.Service("~planning_server", Empty, self._plan_default),
            rospy.Service("~planning_server_params", PlanningService, self._plan_with_params),
        ]
        rospy.on_shutdown(self.shutdown)

    @property
    def config(self) -> PlannerInterfaceConfig:
        return self._config

    def setup(self, timeout_s: float) -> bool:
        """Check that the planner program exists (nothing to wait for); False if it cannot run."""
        try:
            program = shlex.split(self._config.planner_command)[0]
        except (ValueError, IndexError):
            rospy.logerr("%s: ~planner_command %r cannot be split", rospy.get_name(), self._config.planner_command)
            return False
        if shutil.which(program) is None:
            rospy.logerr("%s: planner program '%s' not found [hint: source setup.bash puts lpg on PATH]",
                         rospy.get_name(), program)
            return False
        if "SEED" not in template_placeholders(self._config.planner_command):
            rospy.logwarn("%s: ~planner_command has no SEED placeholder: one planner run per call",
                          rospy.get_name())
        return True

    def shutdown(self) -> None:
        self._shutdown.set()

    # ---- callbacks -----------------------------------------------------------------------

    def _on_problem(self, msg: String) -> None:
        with self._problem_lock:
            self._problem_text = msg.data

    def _on_cycle(self, msg: PlanningCycle) -> None:
        self._last_cycle = msg

    def _plan_default(self, _req: Any) -> EmptyResponse:
        self.plan(self.request())
        return EmptyResponse()

    def _plan_with_params(self, req: Any) -> PlanningServiceResponse:
        request = self.request(domain_path=req.domain_path, problem_path=req.problem_path,
                               data_path=req.data_path, planner_command=req.planner_command,
                               use_problem_topic=req.use_problem_topic)
        return PlanningServiceResponse(plan_found=self.plan(request).found)

    # ---- planning ------------------------------------------------------------------------

    def request(self, domain_path: str = "", problem_path: str = "", data_path: str = "",
                planner_command: str = "", use_problem_topic: Optional[bool] = None) -> PlanningRequest:
        """A PlanningRequest: empty fields take the node's parameters."""
        config = self._config
        data = _directory(data_path.strip()) if data_path.strip() else config.data_path
        return PlanningRequest(
            domain_path=domain_path.strip() or config.domain_path,
            problem_path=problem_path.strip() or config.problem_path or data + "problem.pddl",
            data_path=data,
            planner_command=planner_command.strip() or config.planner_command,
            use_problem_topic=config.use_problem_topic if use_problem_topic is None else bool(use_problem_topic))

    def plan(self, request: PlanningRequest) -> PlanningReport:
        """Plan for ``request`` (serialised: one call at a time); publishes and logs the outcome."""
        with self._planning_lock:
            self._calls += 1
            started = time.monotonic()
            report = self._plan(request, started)
            report = replace(report, planning_time_s=time.monotonic() - started)
            if report.found:
                self._plan_pub.publish(String(data=report.plan_text))
                rospy.loginfo("%s: %s\n%s", rospy.get_name(), report.message, report.plan_text.rstrip())
            else:
                message = report.message if len(report.message) <= 600 else report.message[:600] + " ..."
                rospy.logerr("%s: no plan: %s", rospy.get_name(), message)
            self._status("done" if report.found else "failed", report.plan, report.planning_time_s, report.message)
            return report

    def _plan(self, request: PlanningRequest, started: float) -> PlanningReport:
        self._status("planning", None, 0.0, f"planning with {request.planner_command}")
        refusal = disallowed_reason(request.planner_command, self._config.allowed_planners)
        if refusal is not None:
            return PlanningReport(PlanStatus.REFUSED, None, refusal, 0.0)
        if not request.domain_path:
            return PlanningReport(PlanStatus.BAD_INPUT, None, "no domain [hint: set ~domain_path]", 0.0)
        try:
            domain = load_domain(request.domain_path)
            problem_text = self._problem_for(request)
            problem = parse_problem(problem_text, domain)
            Path(request.data_path).mkdir(parents=True, exist_ok=True)
        except (PlanningError, OSError) as error:
            return PlanningReport(PlanStatus.BAD_INPUT, None, f"cannot read the domain/problem: {error}", 0.0)

        def on_improvement(elapsed_s: float, plan: Plan, metric: float) -> None:
            rospy.loginfo("%s: plan improved at %.2f s: metric %g, makespan %.3f, %d actions (seed %s)",
                          rospy.get_name(), elapsed_s, metric, plan.makespan, len(plan.actions), plan.planner_seed)
            self._status("planning", plan, elapsed_s, f"improved: metric {metric:g} at {elapsed_s:.2f} s")

        budget_s = planning_budget_s(self._config, self._last_cycle)
        remaining_s = budget_s - (time.monotonic() - started)
        if remaining_s <= 0:  # the budget runs from the request, reading the problem included
            return PlanningReport(PlanStatus.NO_PLAN, None, f"the {budget_s:g} s budget "
                                                            f"was spent reading the domain and problem", 0.0)
        planner = make_checked_planner(domain, problem, request.planner_command, remaining_s,
                                       epsilon_s=self._config.epsilon_s, repair_plans=self._config.repair_plans,
                                       workers=self._config.workers, work_dir=request.data_path,
                                       on_improvement=on_improvement, restart_s=self._config.restart_s or None,
                                       improvers=self._improvers, improve_s=self._config.order_search_s
                                       if budget_s >= self._config.max_planning_time_s else 0.0)
        try:
            result: AnytimeResult = planner.plan(request.domain_path, request.problem_path,
                                                 cancel_event=self._shutdown)
            rest_s = self._config.max_planning_time_s - (time.monotonic() - started)
            short = budget_s < self._config.max_planning_time_s
            if result.plan is None and result.status is PlanStatus.NO_PLAN and short and rest_s > 0 \
                    and not self._shutdown.is_set():
                # a replan's short budget found nothing (a loaded machine): the rest of the full budget
                rospy.logwarn("%s: no plan within the replan budget of %.1f s: planning %.1f s more",
                              rospy.get_name(), budget_s, rest_s)
                planner.max_planning_time_s = rest_s
                result = planner.plan(request.domain_path, request.problem_path, cancel_event=self._shutdown)
        except PlannerError as error:
            return PlanningReport(PlanStatus.PLANNER_ERROR, None, f"the planner cannot run: {error}", 0.0)
        if result.plan is None:
            return PlanningReport(result.status, None, result.reason, 0.0)
        text = format_plan_text(result.plan)
        try:
            Path(request.data_path, "plan.pddl").write_text(text)
        except OSError as error:
            rospy.logwarn("%s: cannot write %splan.pddl: %s", rospy.get_name(), request.data_path, error)
        return PlanningReport(result.status, result.plan, result.reason, time.monotonic() - started, text)

    def _problem_for(self, request: PlanningRequest) -> str:
        """The problem text; with the topic it is also written to ``request.problem_path``.

        Raises:
            PlannerError: no problem received on the topic yet.
            OSError: the file cannot be read or written.
        """
        if not request.use_problem_topic:
            return Path(request.problem_path).read_text()
        with self._problem_lock:
            text = self._problem_text
        if text is None:
            raise PlannerError(f"no problem received on {self._config.problem_topic} yet [hint: call "
                               f"/rosplan_problem_interface/problem_generation_server first]")
        path = Path(request.problem_path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        return text

    def _status(self, phase: str, plan: Optional[Plan], elapsed_s: float, message: str) -> None:
        self._status_pub.publish(PlanningCycle(
            cycle=self._calls, phase=phase, plan_found=plan is not None,
            plan_makespan_s=plan.makespan if plan is not None else 0.0, planning_time_s=elapsed_s,
            message=message))


def main() -> None:
    """Entry point (scripts/planner_interface)."""
    init_rospy("rosplan_planner_interface")
    try:
        node = PlannerInterfaceNode(PlannerInterfaceConfig.from_params())
    except (ParamError, PlanningError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not node.setup(10.0):
        sys.exit(1)
    rospy.loginfo("%s: ready (%s, %.1f s budget, %d worker(s))", rospy.get_name(), node.config.planner_command,
                  node.config.max_planning_time_s, node.config.workers)
    rospy.spin()
