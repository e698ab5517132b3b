"""The ``/rosplan_planning_loop`` node: generate, plan, parse, dispatch, and replan until the goal holds."""
from __future__ import annotations

import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any, FrozenSet, Optional

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, Trigger, TriggerResponse

from agile_cell.msg import PlanningCycle, WorldChange
from rosplan_dispatch_msgs.msg import ActionFeedback
from rosplan_knowledge_msgs.msg import StatusUpdate
from agile_cell.params import ParamError
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.plan import parse_plan_text
from agile_cell.planning.reachability import diagnose_unreachable
from agile_cell.planning.planning_loop import (CycleReport, DispatchOutcome, LoopStepError, PeerLostError,
                                               PlanningLoop, PlanOutcome, RunOutcome, node_of_service)
from agile_cell.planning.ros.kb_client import KbClient, KnowledgeBaseCallError
from agile_cell.planning.ros.planning_loop_config import PlanningLoopConfig
from agile_cell.node_init import init_rospy
from rosplan_dispatch_msgs.srv import DispatchService, ParsingService, PlanningService, ProblemService

SERVICE_PROBE_S = 0.5  # wall s: a failed call's service that does not answer within this is gone
#: wall s before that probe: a killed peer's listening socket outlives its broken connections for a
#: moment, and a probe at once could find it still answering (seen on a loaded machine)
SERVICE_PROBE_DELAY_S = 0.2


def _service(node: str, name: str) -> str:
    return rospy.resolve_name(node).rstrip("/") + "/" + name


class _ServiceSteps:
    """The loop's steps as calls of the ROSPlan services (see PlanningLoopNode)."""

    def __init__(self, node: "PlanningLoopNode") -> None:
        self.node = node
        config = node.config
        self.data_dir = Path(config.data_path or tempfile.mkdtemp(prefix="agile_cell_loop_"))
        self.problem_path = self.data_dir / "problem.pddl"
        self.plan_path = self.data_dir / "plan.pddl"
        self.generate_srv = rospy.ServiceProxy(_service(config.problem_interface, "problem_generation_server_params"),
                                               ProblemService)
        self.plan_params_srv = rospy.ServiceProxy(_service(config.planner_interface, "planning_server_params"),
                                                  PlanningService)
        self.plan_srv = rospy.ServiceProxy(_service(config.planner_interface, "planning_server"), Empty)
        self.parse_file_srv = rospy.ServiceProxy(_service(config.parsing_interface, "parse_plan_from_file"),
                                                 ParsingService)
        self.parse_srv = rospy.ServiceProxy(_service(config.parsing_interface, "parse_plan"), Empty)
        self.dispatch_srv = rospy.ServiceProxy(_service(config.plan_dispatcher, "dispatch_plan"), DispatchService)
        self.cancel_srv = rospy.ServiceProxy(_service(config.plan_dispatcher, "cancel_dispatch"), Empty)
        self.services = [self.generate_srv, self.plan_params_srv, self.plan_srv, self.parse_file_srv,
                         self.parse_srv, self.dispatch_srv, self.cancel_srv]
        self.resense_srv = rospy.ServiceProxy(config.resense_service, Trigger) if config.resense_service else None

    @staticmethod
    def _call(proxy: rospy.ServiceProxy, **kwargs: Any) -> Any:
        """Call a peer's service; PeerLostError when the service is gone (its node died), LoopStepError
        for any other failure. Which one is decided by probing the service, never by the text."""
        try:
            return proxy(**kwargs)
        except (rospy.ServiceException, rospy.ROSException) as error:
            time.sleep(SERVICE_PROBE_DELAY_S)
            try:
                proxy.wait_for_service(SERVICE_PROBE_S)
            except rospy.ROSException:
                raise PeerLostError(proxy.resolved_name, f"{proxy.resolved_name} is gone: {error}") from error
            raise LoopStepError(f"{proxy.resolved_name}: {error}") from error

    def wait_for_peer(self, service: str) -> bool:
        """After a peer was lost: True once every step's service answers again (within ~peer_wait_s)."""
        node = node_of_service(service)
        rospy.logwarn("%s: %s is gone; waiting up to %.0f s for it to come back", rospy.get_name(), node,
                      self.node.config.peer_wait_s)
        deadline = time.monotonic() + self.node.config.peer_wait_s
        for proxy in self.services:
            try:
                proxy.wait_for_service(max(0.1, deadline - time.monotonic()))
            except rospy.ROSException:
                rospy.logerr("%s: %s did not come back within %.0f s", rospy.get_name(),
                             node_of_service(proxy.resolved_name), self.node.config.peer_wait_s)
                return False
        rospy.loginfo("%s: %s is back", rospy.get_name(), node)
        return True

    def goal_holds(self) -> bool:
        self.node.begin_cycle()
        try:
            achieved, _ = self.node.kb.goals_achieved()
        except KnowledgeBaseCallError as error:
            raise LoopStepError(str(error)) from error
        return achieved

    def generate(self) -> Optional[str]:
        self.data_dir.mkdir(parents=True, exist_ok=True)
        response = self._call(self.generate_srv, problem_path=str(self.problem_path), problem_string_response=True)
        if not response.problem_generated:
            raise LoopStepError("problem generation failed (see /rosplan_problem_interface's log)")
        self.node.save_output("problem.pddl", response.problem_string)
        return response.problem_string or None

    def plan(self) -> PlanOutcome:
        started = time.monotonic()
        if self.node.config.use_planning_params:
            found = self._call(self.plan_params_srv, domain_path="", problem_path=str(self.problem_path),
                               data_path=str(self.data_dir) + "/", planner_command="",
                               use_problem_topic=False).plan_found
            text = self.plan_path.read_text() if found and self.plan_path.is_file() else ""
        else:
            seen = self.node.plan_texts_received()
            self._call(self.plan_srv)
            text = self.node.wait_plan_text(seen)
            found = text is not None
        elapsed = time.monotonic() - started
        if not found:
            return PlanOutcome(False, planning_time_s=elapsed,
                               message="the planner found no valid plan" + self._diagnosis())
        self.node.save_output("plan.pddl", text or "")
        try:
            makespan = parse_plan_text(text or "").makespan
        except PlanningError:
            makespan = 0.0
        return PlanOutcome(True, makespan, elapsed)

    def _diagnosis(self) -> str:
        """Which goals the problem cannot reach and the facts behind them ("" without ~domain_path)."""
        if not self.node.config.domain_path or not self.problem_path.is_file():
            return ""
        try:
            domain = load_domain(self.node.config.domain_path)
            diagnosis = diagnose_unreachable(domain, load_problem(self.problem_path, domain))
        except (PlanningError, OSError) as error:
            return f" (no diagnosis: {error})"
        return f" ({diagnosis.message})"

    def resense(self) -> None:
        """Ask ~resense_service to make the KB say what the sensors say (before a replan)."""
        if self.resense_srv is None:
            return
        rospy.loginfo("%s: no plan: re-sensing through %s before the replan", rospy.get_name(),
                      self.resense_srv.resolved_name)
        try:
            self.resense_srv.wait_for_service(10.0)
        except rospy.ROSException as error:
            raise LoopStepError(f"{self.resense_srv.resolved_name}: {error}") from error
        response = self._call(self.resense_srv)
        if not response.success:
            raise LoopStepError(f"{self.resense_srv.resolved_name}: {response.message}")

    def parse(self) -> None:
        if self.node.config.use_planning_params:
            if not self._call(self.parse_file_srv, plan_path=str(self.plan_path)).plan_parsed:
                raise LoopStepError(f"the plan {self.plan_path} could not be parsed (see the parsing interface's log)")
        else:
            self._call(self.parse_srv)

    def dispatch(self) -> DispatchOutcome:
        self.node.set_dispatching(True)
        try:
            response = self._call(self.dispatch_srv)
        finally:
            self.node.set_dispatching(False)
        return DispatchOutcome(response.success, response.goal_achieved,
                               "" if response.success else self.node.dispatch_failure(),
                               action_failed=not response.success and self.node.dispatch_action_failed())

    def cancel_dispatch(self) -> None:
        try:
            self.cancel_srv()
        except (rospy.ServiceException, rospy.ROSException) as error:
            rospy.logwarn("%s: cancel_dispatch failed: %s", rospy.get_name(), error)


class PlanningLoopNode:
    """The planning loop ROSPlan leaves to user scripts (ROSPlan#270), as a node.

    A run repeats cycles until the KB's goals hold: ``problem_generation_server_params`` (to
    ``<data_path>/problem.pddl``), ``planning_server_params`` (with that problem, ``use_problem_topic``
    false), ``parse_plan_from_file`` (the planner's ``<data_path>/plan.pddl``) and ``dispatch_plan``;
    with ``~use_planning_params`` false it calls ``planning_server`` and ``parse_plan`` instead, as the
    ROSPlan tutorials do. On no plan, a failed dispatch, or a plan executed without reaching the goal,
    it replans from the current KB, at most ``~max_replans`` times. If the goals change during a cycle
    (``status/update`` + ``state/goals``), the running dispatch is cancelled and a new cycle starts (not
    counted as a replan). After a run the node stays idle; with ``~autostart`` a change of the goals
    starts a new run.

    ROS Parameters:
        * **~knowledge_base**, **~problem_interface**, **~planner_interface**, **~parsing_interface**,
          **~plan_dispatcher** (str): node names (ROSPlan's defaults).
        * **~autostart** (bool, true): run once the peers are up (and again when the goals change);
          false: runs start with ``~start``.
        * **~max_replans** (int, 10); **~wait_for_goals** (bool, true): wait until the KB has goals.
        * **~output_dir** (str, ""): if set, the last problem and plan are saved there (problem.pddl,
          plan.pddl).
        * **~data_path** (str, "": a fresh temporary folder): where problem and plan files are exchanged.
        * **~use_planning_params** (bool, true); **~setup_timeout_s** (float, 60); **~goal_poll_s** (1).
        * **~resense_service** (str, ""): a std_srvs/Trigger called before the replan that follows a
          cycle without a plan (the demo: ``/knowledge_population/resense``).
        * **~domain_path** (str, ""): the domain, to diagnose a problem without a plan (which goal,
          which missing fact) in the cycle's message.
        * **~peer_wait_s** (float, 20): when a peer's service is gone (its node died), wall s to wait
          for it to come back (respawned) before the run gives up naming the node; a lost peer
          costs no replan. **~max_peer_losses** (int, 5): losses per run before giving up.
        * **~world_change_topic** (str, "": none): agile_cell/WorldChange messages of continuous sensing
          (the demo: ``/knowledge_population/world_changed``); one with ``replan`` during a run stops the
          dispatch and starts a new cycle (cause ``world_changed``; not counted as a replan).

    ROS Publishers:
        * **~cycle** (agile_cell/PlanningCycle, latched): at every phase of every cycle (generating,
          planning, parsing, dispatching, then done or failed; a failed one says ``replanning`` or
          ``gave_up`` and its typed ``cause``, a ``planning.outcomes.ReplanCause`` value), also logged.

    ROS Subscribers:
        * **/<knowledge_base>/status/update** (rosplan_knowledge_msgs/StatusUpdate): goal changes.
        * **/<planner_interface>/planner_output** (std_msgs/String): plan texts (``~use_planning_params``
          false).
        * **/<plan_dispatcher>/action_feedback** (rosplan_dispatch_msgs/ActionFeedback): why a dispatch failed.

    ROS Services:
        * **~start** (std_srvs/Trigger): start a run; ``success=false`` if one is running.
    """

    def __init__(self, config: PlanningLoopConfig) -> None:
        self.config = config
        self.kb = KbClient(config.knowledge_base)
        self._steps = _ServiceSteps(self)
        self._lock = threading.Lock()
        self._trigger = threading.Event()
        self._kb_changed = threading.Event()
        self._stop = threading.Event()
        self._running = False
        self._dispatching = False
        self._goals_changed = False
        self._world_changed = False
        self._cycle_goals: Optional[FrozenSet] = None
        self._last_run_goals: Optional[FrozenSet] = None
        self._plan_condition = threading.Condition()
        self._plan_texts = 0
        self._plan_text: Optional[str] = None
        self._cycle_pub = rospy.Publisher("~cycle", PlanningCycle, queue_size=50, latch=True)
        self._status_sub = rospy.Subscriber(self.kb.prefix + "status/update", StatusUpdate, self._on_kb_update,
                                            queue_size=100)
        self._plan_sub = rospy.Subscriber(_service(config.planner_interface, "planner_output"), String,
                                          self._on_plan_text, queue_size=5)
        self._failure: Optional[str] = None
        self._feedback_sub = rospy.Subscriber(_service(config.plan_dispatcher, "action_feedback"), ActionFeedback,
                                              self._on_feedback, queue_size=1000)
        self._world_sub = (rospy.Subscriber(config.world_change_topic, WorldChange, self._on_world_change,
                                            queue_size=20) if config.world_change_topic else None)
        self._start_srv = rospy.Service("~start", Trigger, self._on_start)
        self._worker = threading.Thread(target=self._work, name="planning-loop", daemon=True)
        rospy.on_shutdown(self.shutdown)

    # ---- lifecycle -----------------------------------------------------------------------

    def setup(self, timeout_s: float) -> bool:
        """Wait for the KB and the four interfaces; start the worker (and a run with ~autostart)."""
        ok, missing = self.kb.wait(timeout_s, ["state/goals", "query_state"])
        if not ok:
            rospy.logerr("%s: knowledge-base service %s not available", rospy.get_name(), missing)
            return False
        for proxy in self._steps.services:
            try:
                proxy.wait_for_service(timeout_s)
            except rospy.ROSException:
                rospy.logerr("%s: service %s not available after %.0f s", rospy.get_name(), proxy.resolved_name,
                             timeout_s)
                return False
        self._worker.start()
        if self.config.autostart:
            self._trigger.set()
        rospy.loginfo("%s: ready (%s); files in %s", rospy.get_name(),
                      "autostart" if self.config.autostart else "waiting for ~start", self._steps.data_dir)
        return True

    def shutdown(self) -> None:
        self._stop.set()
        self._trigger.set()
        self._kb_changed.set()

    # ---- callbacks -----------------------------------------------------------------------

    def _on_start(self, _req: Any) -> TriggerResponse:
        with self._lock:
            if self._running or self._trigger.is_set():
                return TriggerResponse(success=False, message="a run is already in progress")
            self._trigger.set()
        return TriggerResponse(success=True, message="planning loop started")

    def _on_plan_text(self, msg: String) -> None:
        with self._plan_condition:
            self._plan_text = msg.data
            self._plan_texts += 1
            self._plan_condition.notify_all()

    def _on_feedback(self, msg: ActionFeedback) -> None:
        if msg.status not in (ActionFeedback.ACTION_FAILED, ActionFeedback.ACTION_PRECONDITION_FALSE):
            return
        text = "; ".join(kv.value for kv in msg.information if kv.key == "message")
        with self._lock:
            if self._dispatching and self._failure is None and text != "cancelled":
                self._failure = f"action {msg.action_id}: {text or 'failed'}"

    def dispatch_failure(self) -> str:
        """Why the last dispatch failed, from the action feedback seen during it ("" if unknown)."""
        with self._lock:
            return self._failure or ""

    def dispatch_action_failed(self) -> bool:
        """True if an action reported ACTION_FAILED / PRECONDITION_FALSE (not a cancel) in the last dispatch."""
        with self._lock:
            return self._failure is not None

    def _on_kb_update(self, _msg: StatusUpdate) -> None:
        self._kb_changed.set()
        with self._lock:
            running, dispatching, cycle_goals = self._running, self._dispatching, self._cycle_goals
        if running and cycle_goals is not None:
            goals = self._goal_set()
            if goals is not None and goals != cycle_goals and not self._goals_changed:
                rospy.loginfo("%s: the goals changed during the cycle", rospy.get_name())
                self._goals_changed = True
                if dispatching:
                    self._steps.cancel_dispatch()
        elif not running and self.config.autostart and self._last_run_goals is not None:
            goals = self._goal_set()
            if goals and goals != self._last_run_goals:
                rospy.loginfo("%s: new goals: starting a run", rospy.get_name())
                self._trigger.set()

    def _on_world_change(self, msg: WorldChange) -> None:
        if not msg.replan:
            return
        with self._lock:
            running, dispatching = self._running, self._dispatching
            if not running or self._world_changed:
                return
            self._world_changed = True
        rospy.loginfo("%s: the sensed world changed where the plan relies on it (%s %s): new cycle",
                      rospy.get_name(), msg.kind, msg.subject)
        if dispatching:
            self._steps.cancel_dispatch()

    # ---- helpers for the steps -----------------------------------------------------------

    def _goal_set(self) -> Optional[FrozenSet]:
        try:
            return frozenset(self.kb.goal_items())
        except KnowledgeBaseCallError as error:
            if not (self._stop.is_set() or rospy.is_shutdown()):
                rospy.logwarn("%s: cannot read the goals: %s", rospy.get_name(), error)
            return None

    def begin_cycle(self) -> None:
        """Remember the goals a cycle plans for (called by the first step of every cycle)."""
        goals = self._goal_set()
        with self._lock:
            self._cycle_goals = goals
            self._goals_changed = False
            self._world_changed = False

    def set_dispatching(self, dispatching: bool) -> None:
        with self._lock:
            self._dispatching = dispatching
            if dispatching:
                self._failure = None
        if dispatching and (self._goals_changed or self._world_changed):
            self._steps.cancel_dispatch()

    def plan_texts_received(self) -> int:
        with self._plan_condition:
            return self._plan_texts

    def wait_plan_text(self, seen: int) -> Optional[str]:
        """The planner output published after ``seen`` texts, None if none comes in time."""
        with self._plan_condition:
            if self._plan_condition.wait_for(lambda: self._plan_texts > seen, self.config.plan_topic_wait_s):
                return self._plan_text
        return None

    def save_output(self, name: str, text: str) -> None:
        if not self.config.output_dir:
            return
        try:
            folder = Path(self.config.output_dir)
            folder.mkdir(parents=True, exist_ok=True)
            (folder / name).write_text(text)
        except OSError as error:
            rospy.logwarn("%s: cannot save %s in %s: %s", rospy.get_name(), name, self.config.output_dir, error)

    def _report(self, report: CycleReport) -> None:
        self._cycle_pub.publish(PlanningCycle(
            cycle=report.cycle, phase=report.phase, plan_found=report.plan_found,
            plan_makespan_s=report.plan_makespan_s, planning_time_s=report.planning_time_s,
            dispatch_success=report.dispatch_success, goal_achieved=report.goal_achieved, message=report.message,
            replanning=report.replanning, gave_up=report.gave_up,
            cause=report.cause.value if report.cause is not None else ""))
        stopping = self._stop.is_set() or rospy.is_shutdown()
        log = rospy.logwarn if report.phase == "failed" and not stopping else rospy.loginfo
        details = ""
        if report.plan_found:
            details = f" (plan makespan {report.plan_makespan_s:.3f} s, planned in {report.planning_time_s:.2f} s)"
        log("%s: cycle %d %s%s%s", rospy.get_name(), report.cycle, report.phase, details,
            f": {report.message}" if report.message else "")

    # ---- the worker ----------------------------------------------------------------------

    def _wait_for_goals(self) -> bool:
        """Block until the KB has goals; False if the node stops first."""
        announced = False
        while not self._stop.is_set() and not rospy.is_shutdown():
            goals = self._goal_set()
            if goals:
                return True
            if not announced:
                rospy.loginfo("%s: waiting for goals in the knowledge base", rospy.get_name())
                announced = True
            self._kb_changed.wait(self.config.goal_poll_s)
            self._kb_changed.clear()
        return False

    def _work(self) -> None:
        while not self._stop.is_set():
            self._trigger.wait()
            if self._stop.is_set():
                return
            if self.config.wait_for_goals and not self._wait_for_goals():
                return
            with self._lock:
                self._running = True
                self._trigger.clear()
            try:
                outcome = self.run_once()
            finally:
                with self._lock:
                    self._running = False
                    self._cycle_goals = None
            self._last_run_goals = self._goal_set() or frozenset()
            log = rospy.loginfo if outcome.goal_achieved or outcome.stopped else rospy.logwarn
            log("%s: run ended after %d cycle(s), %d replan(s): %s", rospy.get_name(), outcome.cycles,
                outcome.replans, "goal achieved" if outcome.goal_achieved else outcome.message)

    def run_once(self) -> RunOutcome:
        """One run of the loop (blocking)."""
        loop = PlanningLoop(self._steps, self.config.max_replans, report=self._report,
                            goals_changed=lambda: self._goals_changed,
                            world_changed=lambda: self._world_changed,
                            should_stop=lambda: self._stop.is_set() or rospy.is_shutdown(),
                            resense=self._steps.resense if self._steps.resense_srv is not None else None,
                            wait_for_peer=self._steps.wait_for_peer, max_peer_losses=self.config.max_peer_losses)
        return loop.run()


def main() -> None:
    """Entry point (scripts/planning_loop)."""
    init_rospy("rosplan_planning_loop")
    try:
        node = PlanningLoopNode(PlanningLoopConfig.from_params(rospy.get_param))
    except (ParamError, PlanningError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not node.setup(node.config.setup_timeout_s):
        sys.exit(1)
    rospy.spin()
