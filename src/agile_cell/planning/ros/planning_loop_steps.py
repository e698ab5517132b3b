"""The planning loop's steps as calls of the ROSPlan services (ROS glue for the planning loop node).

Each step of :class:`~agile_cell.planning.planning_loop.LoopSteps` is a service call of a peer; a call
whose service is gone raises PeerLostError (the peer died), any other failure LoopStepError.
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any, Optional

import rospy
from std_srvs.srv import Empty, Trigger

from agile_cell.planning.planning_loop import (DispatchOutcome, LoopStepError, PeerLostError, PlanOutcome,
                                               no_plan_diagnosis, node_of_service, plan_makespan_s)
from agile_cell.planning.ros.kb_client import KnowledgeBaseCallError
from rosplan_dispatch_msgs.srv import DispatchService, ParsingService, PlanningService, ProblemService

SERVICE_PROBE_S = 0.5  # wall s: a failed call's service that does not answer within this is gone
#: wall s before that probe: a killed peer's listening socket outlives its broken connections for a
#: moment, and a probe at once could find it still answering (seen on a loaded machine)
SERVICE_PROBE_DELAY_S = 0.2


def service_name(node: str, name: str) -> str:
    """``/<node>/<name>``, the ROSPlan naming rule, with ``node`` resolved."""
    return rospy.resolve_name(node).rstrip("/") + "/" + name


class ServiceSteps:
    """The loop's steps as calls of the ROSPlan services; ``node`` (a PlanningLoopNode) gives the config,
    the KB client, the plan texts heard and the dispatch's failure."""

    def __init__(self, node: Any) -> None:
        self.node = node
        config = node.config
        self.data_dir = Path(config.data_path or tempfile.mkdtemp(prefix="agile_cell_loop_"))
        self.problem_path = self.data_dir / "problem.pddl"
        self.plan_path = self.data_dir / "plan.pddl"
        self.generate_srv = rospy.ServiceProxy(
            service_name(config.problem_interface, "problem_generation_server_params"), ProblemService)
        self.plan_params_srv = rospy.ServiceProxy(service_name(config.planner_interface, "planning_server_params"),
                                                  PlanningService)
        self.plan_srv = rospy.ServiceProxy(service_name(config.planner_interface, "planning_server"), Empty)
        self.parse_file_srv = rospy.ServiceProxy(service_name(config.parsing_interface, "parse_plan_from_file"),
                                                 ParsingService)
        self.parse_srv = rospy.ServiceProxy(service_name(config.parsing_interface, "parse_plan"), Empty)
        self.dispatch_srv = rospy.ServiceProxy(service_name(config.plan_dispatcher, "dispatch_plan"), DispatchService)
        self.cancel_srv = rospy.ServiceProxy(service_name(config.plan_dispatcher, "cancel_dispatch"), Empty)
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
                               message="the planner found no valid plan"
                               + no_plan_diagnosis(self.node.config.domain_path, self.problem_path))
        self.node.save_output("plan.pddl", text or "")
        return PlanOutcome(True, plan_makespan_s(text or ""), elapsed)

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
