"""The ``/rosplan_planner_interface`` node: anytime LPG-td portfolio, every plan validated, the best published."""
from __future__ import annotations

import shlex
import shutil
import sys
import threading
import time
from dataclasses import replace
from typing import Any, Optional

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from agile_cell.msg import PlanningCycle
from agile_cell.node_init import init_rospy
from agile_cell.params import ParamError
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.plan import Plan
from agile_cell.planning.planner.command import template_placeholders
from agile_cell.planning.ros.planner_interface_config import PlannerInterfaceConfig
from agile_cell.planning.ros.planning_call import (PlanningReport, PlanningRequest, make_request, planning_budget_s,
                                                   problem_text, run_planning_call)
from rosplan_dispatch_msgs.srv import PlanningService, PlanningServiceResponse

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
          node at start, naming the parameter. Loading imports the module (importlib, no eval): as
          with ``~planner_command``, whoever sets the parameters chooses the code this node runs.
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
        return make_request(self._config, domain_path, problem_path, data_path, planner_command, use_problem_topic)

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

        def on_improvement(elapsed_s: float, plan: Plan, metric: float) -> None:
            rospy.loginfo("%s: plan improved at %.2f s: metric %g, makespan %.3f, %d actions (seed %s)",
                          rospy.get_name(), elapsed_s, metric, plan.makespan, len(plan.actions), plan.planner_seed)
            self._status("planning", plan, elapsed_s, f"improved: metric {metric:g} at {elapsed_s:.2f} s")

        return run_planning_call(request, self._config, self._improvers, self._problem_for,
                                 planning_budget_s(self._config, self._last_cycle), started, self._shutdown,
                                 on_improvement, lambda text: rospy.logwarn("%s: %s", rospy.get_name(), text))

    def _problem_for(self, request: PlanningRequest) -> str:
        with self._problem_lock:
            latest = self._problem_text
        return problem_text(request, latest, self._config.problem_topic)

    def _status(self, phase: str, plan: Optional[Plan], elapsed_s: float, message: str) -> None:
        self._status_pub.publish(PlanningCycle(
            cycle=self._calls, phase=phase, plan_found=plan is not None,
            plan_makespan_s=plan.makespan if plan is not None else 0.0, planning_time_s=elapsed_s,
            message=message))


def main() -> None:
    """Entry point (scripts/planner_interface)."""
    init_rospy("rosplan_planner_interface")
    try:
        node = PlannerInterfaceNode(PlannerInterfaceConfig.from_params(rospy.get_param))
    except (ParamError, PlanningError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not node.setup(10.0):
        sys.exit(1)
    rospy.loginfo("%s: ready (%s, %.1f s budget, %d worker(s), plan improvers: %s)", rospy.get_name(),
                  node.config.planner_command, node.config.max_planning_time_s, node.config.workers,
                  ", ".join(node.config.plan_improvers) or "none")
    rospy.spin()
