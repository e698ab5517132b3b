"""The ``/rosplan_plan_dispatcher`` node: executes esterel (or simple) plans through the action interfaces."""
from __future__ import annotations

import sys
import threading
import time
from typing import Any, Optional, Tuple

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback, CompletePlan, EsterelPlan
from agile_cell.params import ParamError
from agile_cell.planning.dispatch import ACTION_FAILED, ACTION_SUCCEEDED_TO_GOAL_STATE, DispatchResult
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.plan import PlannedAction
from agile_cell.planning.ros.kb_client import KbClient, KnowledgeBaseCallError, describe_items
from agile_cell.planning.ros.operator_grounding import (GroundingError, bind_arguments, describe_knowledge,
                                                        dispatch_conditions, ground_operator)
from agile_cell.planning.ros.plan_dispatch import (ActiveDispatch, PlanMailbox, false_conditions, feedback_text,
                                                   make_dispatcher, own_failure_feedback, read_plan, wait_until)
from agile_cell.planning.ros.plan_dispatcher_config import PlanDispatcherConfig
from agile_cell.planning.ros.plan_msgs import cancel_msg
from agile_cell.node_init import init_rospy
from rosplan_dispatch_msgs.srv import DispatchService, DispatchServiceResponse

class PlanDispatcherNode:
    """ROSPlan's plan dispatcher (esterel by default, or simple), with ROSPlan's bugs fixed.

    ``~dispatch_plan`` executes the latest plan received on ``plan_topic``: an esterel plan fires every
    action whose incoming edges are satisfied (and, with ``~wait_for_planned_start``, whose planned start
    has come), several in the same tick; a simple plan runs one action at a time in time order. Before
    dispatching, the action's at-start and over-all conditions (positive, negative and numeric
    comparisons, grounded with its parameters) are checked with the KB's ``query_state``; a condition
    still false after ``~precondition_wait_s`` ends the dispatch with success false (ROSPlan waits forever,
    ROSPlan#224). ACTION_FAILED feedback ends it with success false (ROSPlan's esterel dispatcher ignores
    it, ROSPlan#313). With ``~timeout_actions`` (default true) an action running longer than ``factor x planned
    duration + margin`` ends it too. When a dispatch ends early, running actions get a ``cancel_action``
    dispatch and the answer waits (``~cancel_wait_s``) for their feedback. ``goal_achieved`` is the KB's
    goals checked with query_state (no goals: true).

    Times: the dispatcher's clock is ROS time (sim time with /use_sim_time) multiplied by ``~time_scale``;
    ``~time_scale`` 20 runs a plan 20 times faster than planned (give the simulated actions the same scale).
    ``~action_timeout_margin_s`` and ``~precondition_wait_s`` are in unscaled seconds.

    Feedback is matched by ``plan_id`` (the parsing interface numbers plans; action interfaces echo it),
    so late feedback of a previous plan is ignored. The dispatcher ignores its own feedback messages.

    ROS Parameters:
        * **~knowledge_base** (str, "rosplan_knowledge_base")
        * **~plan_topic** (str, "/rosplan_parsing_interface/complete_plan"); **~plan_type** (str, "esterel"
          for rosplan_dispatch_msgs/EsterelPlan, "simple" for rosplan_dispatch_msgs/CompletePlan)
        * **~action_dispatch_topic** (str, "action_dispatch"), **~action_feedback_topic** (str,
          "action_feedback"), **~plan_graph_topic** (str, "plan_graph"): private names.
        * **~timeout_actions** (bool, true); **~action_timeout_factor** (float, 2) or
          **~action_timeout_fraction** (float: factor = 1 + fraction); **~action_timeout_margin_s** (float, 5)
        * **~action_timeout_extra_s** (list of "operator:seconds", empty): more margin for operators that may
          wait on the world (the demo gives its quality-control check a sensor blackout's length: a check
          waits for the sensors to come back).
        * **~precondition_wait_s** (float, 2); **~check_over_all** (bool, true)
        * **~wait_for_planned_start** (bool, true); **~time_scale** (float, 1); **~dispatch_rate** (Hz, 20)
        * **~wait_for_plan_s** (float, 2): when the latest plan was already dispatched, wait this long for
          a newer one (the parser's topic may lag behind its service answer) before dispatching it again.
        * **~cancel_wait_s** (float, 2); **~subscriber_wait_s** (float, 5): wait for an action interface to
          subscribe to action_dispatch before the first dispatch; **~display_edge_type** (bool, false).

    ROS Publishers:
        * **~action_dispatch** (rosplan_dispatch_msgs/ActionDispatch): actions, and ``cancel_action`` for running ones.
        * **~action_feedback** (rosplan_dispatch_msgs/ActionFeedback): the dispatcher's own events
          (PRECONDITION_FALSE, FAILED on timeout).
        * **~plan_graph** (std_msgs/String, latched): the esterel graph as DOT, nodes coloured by state,
          republished on every change.

    ROS Subscribers: **<plan_topic>** (per ~plan_type); **~action_feedback** (rosplan_dispatch_msgs/ActionFeedback).

    ROS Services:
        * **~dispatch_plan** (rosplan_dispatch_msgs/DispatchService): blocking; ``success``, ``goal_achieved``. Busy
          (a dispatch is running), no plan or a malformed plan (a cycle, a NaN or negative duration or
          bound): ``success=false``, not a service error. With ``~timeout_actions`` the call has a deadline
          (``dispatch.dispatch_deadline_s``: latest start + every action's timeout and precondition wait).
        * **~cancel_dispatch** (std_srvs/Empty): stop the running dispatch (running actions are cancelled).
    """

    def __init__(self, config: PlanDispatcherConfig) -> None:
        self.config = config
        self._kb = KbClient(config.knowledge_base)
        self._busy = threading.Lock()
        self._plans = PlanMailbox()
        self._active: Optional[ActiveDispatch] = None
        self._wake = threading.Event()
        self._dispatch_pub = rospy.Publisher("~" + config.action_dispatch_topic, ActionDispatch, queue_size=100)
        self._feedback_pub = rospy.Publisher("~" + config.action_feedback_topic, ActionFeedback, queue_size=100)
        self._graph_pub = rospy.Publisher("~" + config.plan_graph_topic, String, queue_size=1, latch=True)
        self._feedback_sub = rospy.Subscriber("~" + config.action_feedback_topic, ActionFeedback,
                                              self._on_feedback, queue_size=1000)
        plan_class = EsterelPlan if config.plan_type == "esterel" else CompletePlan
        self._plan_sub = rospy.Subscriber(config.plan_topic, plan_class, self._plans.put, queue_size=5)
        self._services = [rospy.Service("~dispatch_plan", DispatchService, self._dispatch_plan),
                          rospy.Service("~cancel_dispatch", Empty, self._cancel_dispatch)]
        rospy.on_shutdown(self.shutdown)

    def setup(self, timeout_s: float) -> bool:
        """Wait for the knowledge base's services; False if they do not come up."""
        ok, missing = self._kb.wait(timeout_s)
        if not ok:
            rospy.logerr("%s: knowledge-base service %s not available after %.0f s", rospy.get_name(), missing,
                         timeout_s)
        return ok

    def shutdown(self) -> None:
        active = self._active
        if active is not None:
            active.dispatcher.cancel("node shutdown")
        self._wake.set()

    # ---- callbacks -----------------------------------------------------------------------

    def _on_feedback(self, msg: ActionFeedback) -> None:
        header = getattr(msg, "_connection_header", None) or {}
        if header.get("callerid") == rospy.get_name():
            return
        active = self._active
        if active is None or msg.plan_id != active.plan_id:
            return
        if msg.status in (ACTION_SUCCEEDED_TO_GOAL_STATE, ACTION_FAILED):
            active.ended.add(msg.action_id)
        active.dispatcher.on_feedback(msg.action_id, msg.status, feedback_text(msg.information))
        self._wake.set()

    def _cancel_dispatch(self, _req: Any) -> EmptyResponse:
        active = self._active
        if active is None:
            rospy.loginfo("%s: cancel_dispatch: nothing is being dispatched", rospy.get_name())
        else:
            rospy.loginfo("%s: cancel_dispatch: stopping plan %d", rospy.get_name(), active.plan_id)
            active.dispatcher.cancel("cancelled by cancel_dispatch")
            self._wake.set()
        return EmptyResponse()

    def _dispatch_plan(self, _req: Any) -> DispatchServiceResponse:
        if not self._busy.acquire(blocking=False):
            rospy.logwarn("%s: dispatch_plan: a plan is already being dispatched (answered success false)",
                          rospy.get_name())
            return DispatchServiceResponse(success=False, goal_achieved=False)
        try:
            result = self.dispatch_latest()
            goal_achieved = self.goal_achieved()
            return DispatchServiceResponse(success=result is not None and result.success,
                                           goal_achieved=goal_achieved)
        except rospy.ROSException:
            if not rospy.is_shutdown():
                raise
            # the node is shutting down mid-dispatch (its topics are closed): an answer, no traceback
            return DispatchServiceResponse(success=False, goal_achieved=False)
        finally:
            self._busy.release()

    # ---- dispatching ---------------------------------------------------------------------

    def dispatch_latest(self) -> Optional[DispatchResult]:
        """Dispatch the latest plan; None (logged) if there is none or it is malformed.

        A malformed plan (unreadable message, a cycle, a NaN or negative duration or bound) is refused,
        and stays the latest plan: an older plan would no longer fit the knowledge base.
        """
        msg, again = self._plans.take(self.config.wait_for_plan_s)
        if again:
            rospy.logwarn("%s: no new plan on %s: dispatching the last plan again", rospy.get_name(),
                          self.config.plan_topic)
        if msg is None:
            rospy.logerr("%s: dispatch_plan: no plan received on %s [hint: call "
                         "/rosplan_parsing_interface/parse_plan first]", rospy.get_name(), self.config.plan_topic)
            return None
        plan = read_plan(msg)
        if plan.defect is not None:
            rospy.logerr("%s: dispatch_plan: malformed plan refused: %s", rospy.get_name(), plan.defect)
            return None
        dispatcher = make_dispatcher(self.config, plan, rospy.get_time, self._dispatch_action,
                                     self._check_conditions, self._cancel_action)
        active = ActiveDispatch(dispatcher, plan.plan_id, plan.dispatches, plan.graph)
        rospy.loginfo("%s: dispatching plan %d: %d actions", rospy.get_name(), plan.plan_id, len(plan.dispatches))
        self._kb.clear_cache()
        self._wait_for_subscriber()
        self._active = active
        try:
            result = self._run(active)
            self._report_own_failure(active, result)
            self._stop_running_actions(active)
        finally:
            self._active = None
        log = rospy.loginfo if result.success else rospy.logwarn
        log("%s: plan %d %s: %s (%.2f s)", rospy.get_name(), plan.plan_id,
            "succeeded" if result.success else "failed", result.reason, result.elapsed_s / self.config.time_scale)
        return result

    def _run(self, active: ActiveDispatch) -> DispatchResult:
        period_s = 1.0 / self.config.dispatch_rate_hz
        while True:
            result = active.dispatcher.tick()
            self._publish_graph(active)
            if result is not None:
                return result
            if rospy.is_shutdown():
                active.dispatcher.cancel("node shutdown")
                continue
            self._wake.wait(period_s)
            self._wake.clear()

    def _stop_running_actions(self, active: ActiveDispatch) -> None:
        """Cancel every dispatched action that has not ended and wait for their feedback (bounded)."""
        for action in active.still_running():
            self._cancel_action(action, active)

        def pause() -> None:
            self._wake.wait(0.02)
            self._wake.clear()
        if not wait_until(lambda: not active.cancel_sent - active.ended or rospy.is_shutdown(),
                          self.config.cancel_wait_s, pause):
            rospy.logwarn("%s: no feedback from cancelled action(s) %s within %.1f s", rospy.get_name(),
                          sorted(active.cancel_sent - active.ended), self.config.cancel_wait_s)

    def _wait_for_subscriber(self) -> None:
        if not wait_until(lambda: self._dispatch_pub.get_num_connections() > 0, self.config.subscriber_wait_s,
                          lambda: time.sleep(0.02)):
            rospy.logwarn("%s: no action interface subscribes to %s", rospy.get_name(),
                          self._dispatch_pub.resolved_name)

    def _publish_graph(self, active: ActiveDispatch) -> None:
        dot = active.new_dot(self.config.display_edge_type)
        if dot is not None:
            self._graph_pub.publish(String(data=dot))

    # ---- dispatcher callbacks (called with the dispatcher's lock held) --------------------

    def _dispatch_action(self, action: PlannedAction) -> None:
        active = self._active
        msg = active.dispatches[action.action_id]
        rospy.loginfo("%s: dispatch %d %s [%.3f] (planned at %.3f)", rospy.get_name(), action.action_id,
                      action.signature(), action.duration_s, action.start_s)
        self._dispatch_pub.publish(msg)

    def _cancel_action(self, action: PlannedAction, active: Optional[ActiveDispatch] = None) -> None:
        active = active or self._active
        if active is None or not active.claim_cancel(action.action_id):
            return
        rospy.loginfo("%s: cancel_action %d %s", rospy.get_name(), action.action_id, action.signature())
        self._dispatch_pub.publish(cancel_msg(active.dispatches[action.action_id]))

    def _check_conditions(self, action: PlannedAction) -> Tuple[bool, str]:
        active = self._active
        msg = active.dispatches[action.action_id]
        try:
            op = self._kb.operator(msg.name)
            if op is None:
                return False, f"the domain has no operator '{msg.name}'"
            items = dispatch_conditions(ground_operator(op, bind_arguments(op, msg.parameters)),
                                        include_over_all=self.config.check_over_all)
            all_true, results = self._kb.query_items(items)
        except (GroundingError, KnowledgeBaseCallError) as error:
            return False, str(error)
        if all_true:
            return True, ""
        reason = false_conditions([describe_knowledge(item) for item in items], results)
        if active.dispatcher.runs[action.action_id].false_since is None:
            rospy.loginfo("%s: action %d %s waits: %s", rospy.get_name(), action.action_id, action.signature(), reason)
        return False, reason

    def goal_achieved(self) -> bool:
        """ROSPlan's goalAchieved: every KB goal holds (no goals: true); False if the KB cannot tell."""
        try:
            achieved, false_items = self._kb.goals_achieved()
        except KnowledgeBaseCallError as error:
            rospy.logerr("%s: cannot check the goals: %s", rospy.get_name(), error)
            return False
        if not achieved:
            rospy.loginfo("%s: goals not achieved: %s", rospy.get_name(), describe_items(false_items))
        return achieved

    def _report_own_failure(self, active: ActiveDispatch, result: DispatchResult) -> None:
        """Publish PRECONDITION_FALSE / FAILED (timeout) for an action the dispatcher itself failed."""
        feedback = own_failure_feedback(result, active)
        if feedback is not None:
            self._feedback_pub.publish(feedback)


def main() -> None:
    """Entry point (scripts/plan_dispatcher)."""
    init_rospy("rosplan_plan_dispatcher")
    try:
        node = PlanDispatcherNode(PlanDispatcherConfig.from_params(rospy.get_param))
    except (ParamError, PlanningError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not node.setup(30.0):
        sys.exit(1)
    rospy.loginfo("%s: ready (%s plans, time scale %g)", rospy.get_name(), node.config.plan_type,
                  node.config.time_scale)
    rospy.spin()
