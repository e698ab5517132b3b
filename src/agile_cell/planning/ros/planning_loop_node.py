"""The ``/rosplan_planning_loop`` node: generate, plan, parse, dispatch, and replan until the goal holds."""
from __future__ import annotations

import sys
import threading
from pathlib import Path
from typing import Any, FrozenSet, Optional

import rospy
from std_msgs.msg import String
from std_srvs.srv import Trigger, TriggerResponse

from agile_cell.msg import PlanningCycle, WorldChange
from rosplan_dispatch_msgs.msg import ActionFeedback
from rosplan_knowledge_msgs.msg import StatusUpdate
from agile_cell.params import ParamError
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.planning_loop import PHASE_FAILED, CycleReport, PlanningLoop, RunOutcome, cycle_line
from agile_cell.planning.ros.kb_client import KbClient, KnowledgeBaseCallError
from agile_cell.planning.ros.planning_loop_config import PlanningLoopConfig
from agile_cell.planning.ros.planning_loop_steps import ServiceSteps, service_name
from agile_cell.planning.run_interrupts import GoalChange, RunInterrupts
from agile_cell.node_init import init_rospy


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
        self._steps = ServiceSteps(self)
        self.interrupts = RunInterrupts(config.autostart)
        self._lock = threading.Lock()
        self._trigger = threading.Event()
        self._kb_changed = threading.Event()
        self._stop = threading.Event()
        self._plan_condition = threading.Condition()
        self._plan_texts = 0
        self._plan_text: Optional[str] = None
        self._cycle_pub = rospy.Publisher("~cycle", PlanningCycle, queue_size=50, latch=True)
        self._status_sub = rospy.Subscriber(self.kb.prefix + "status/update", StatusUpdate, self._on_kb_update,
                                            queue_size=100)
        self._plan_sub = rospy.Subscriber(service_name(config.planner_interface, "planner_output"), String,
                                          self._on_plan_text, queue_size=5)
        self._feedback_sub = rospy.Subscriber(service_name(config.plan_dispatcher, "action_feedback"),
                                              ActionFeedback, self._on_feedback, queue_size=1000)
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
            if self.interrupts.running or self._trigger.is_set():
                return TriggerResponse(success=False, message="a run is already in progress")
            self._trigger.set()
        return TriggerResponse(success=True, message="planning loop started")

    def _on_plan_text(self, msg: String) -> None:
        with self._plan_condition:
            self._plan_text = msg.data
            self._plan_texts += 1
            self._plan_condition.notify_all()

    def _on_feedback(self, msg: ActionFeedback) -> None:
        if msg.status in (ActionFeedback.ACTION_FAILED, ActionFeedback.ACTION_PRECONDITION_FALSE):
            self.interrupts.on_action_failure(msg.action_id,
                                              "; ".join(kv.value for kv in msg.information if kv.key == "message"))

    def dispatch_failure(self) -> str:
        """Why the last dispatch failed, from the action feedback seen during it ("" if unknown)."""
        return self.interrupts.failure

    def dispatch_action_failed(self) -> bool:
        """True if an action reported ACTION_FAILED / PRECONDITION_FALSE (not a cancel) in the last dispatch."""
        return self.interrupts.action_failed

    def _on_kb_update(self, _msg: StatusUpdate) -> None:
        self._kb_changed.set()
        if not self.interrupts.wants_goals():
            return
        reaction = self.interrupts.on_goals(self._goal_set())
        if reaction.change is GoalChange.DURING_CYCLE:
            rospy.loginfo("%s: the goals changed during the cycle", rospy.get_name())
        elif reaction.change is GoalChange.NEW_RUN:
            rospy.loginfo("%s: new goals: starting a run", rospy.get_name())
            self._trigger.set()
        if reaction.cancel:
            self._steps.cancel_dispatch()

    def _on_world_change(self, msg: WorldChange) -> None:
        reaction = self.interrupts.on_world_change(msg.replan)
        if reaction is None:
            return
        rospy.loginfo("%s: the sensed world changed where the plan relies on it (%s %s): new cycle",
                      rospy.get_name(), msg.kind, msg.subject)
        if reaction.cancel:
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
        self.interrupts.begin_cycle(self._goal_set())

    def set_dispatching(self, dispatching: bool) -> None:
        if self.interrupts.set_dispatching(dispatching):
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
        log = rospy.logwarn if report.phase == PHASE_FAILED and not stopping else rospy.loginfo
        log("%s: %s", rospy.get_name(), cycle_line(report))

    # ---- the worker ----------------------------------------------------------------------

    def _wait_for_goals(self) -> bool:
        """Block until the KB has goals; False if the node stops first."""
        announced = False
        while not self._stop.is_set() and not rospy.is_shutdown():
            if self._goal_set():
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
                self.interrupts.start_run()
                self._trigger.clear()
            try:
                outcome = self.run_once()
            finally:
                self.interrupts.end_run()
            self.interrupts.last_run_goals = self._goal_set() or frozenset()
            log = rospy.loginfo if outcome.goal_achieved or outcome.stopped else rospy.logwarn
            log("%s: run ended after %d cycle(s), %d replan(s): %s", rospy.get_name(), outcome.cycles,
                outcome.replans, "goal achieved" if outcome.goal_achieved else outcome.message)

    def run_once(self) -> RunOutcome:
        """One run of the loop (blocking)."""
        loop = PlanningLoop(self._steps, self.config.max_replans, report=self._report,
                            goals_changed=lambda: self.interrupts.goals_changed,
                            world_changed=lambda: self.interrupts.world_changed,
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
