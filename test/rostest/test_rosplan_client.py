#!/usr/bin/env python3
"""rostest: a ROSPlan-style action interface (no agile_cell import) drives a plan to the goal.

Written as ROSPlan users write theirs (RPActionInterface): subscribe
/rosplan_plan_dispatcher/action_dispatch, ask /rosplan_knowledge_base/domain/operator_details for
the operator, apply its at-start effects, report ACTION_ENABLED, apply the at-end effects, report
ACTION_SUCCEEDED_TO_GOAL_STATE. The test then runs ROSPlan's tutorial flow of service calls.
"""
import sys
import threading
import time
import unittest
from typing import Dict, List

import rospy
import rostest
from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from rosplan_dispatch_msgs.srv import DispatchService
from rosplan_knowledge_msgs.msg import KnowledgeItem
from rosplan_knowledge_msgs.srv import (GetDomainOperatorDetailsService, KnowledgeUpdateServiceArray,
                                        KnowledgeUpdateServiceArrayRequest)
from std_srvs.srv import Empty
from agile_cell.node_init import init_rospy

KB = "/rosplan_knowledge_base/"
CALL_TIMEOUT_S = 30.0


class RosplanStyleActionInterface:
    """Every operator of the domain, the way ROSPlan's action interfaces do it."""

    def __init__(self) -> None:
        rospy.wait_for_service(KB + "domain/operator_details", CALL_TIMEOUT_S)
        self.details = rospy.ServiceProxy(KB + "domain/operator_details", GetDomainOperatorDetailsService)
        self.update = rospy.ServiceProxy(KB + "update_array", KnowledgeUpdateServiceArray)
        self.feedback = rospy.Publisher("/rosplan_plan_dispatcher/action_feedback", ActionFeedback,
                                        queue_size=100)
        self.executed: List[str] = []
        self.errors: List[str] = []
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber("/rosplan_plan_dispatcher/action_dispatch", ActionDispatch, self.on_dispatch,
                                    queue_size=100)

    def _report(self, msg: ActionDispatch, status: int) -> None:
        self.feedback.publish(ActionFeedback(action_id=msg.action_id, plan_id=msg.plan_id, status=status,
                                             information=[KeyValue("action_name", msg.name)]))

    @staticmethod
    def _facts(formulas, bindings: Dict[str, str]) -> List[KnowledgeItem]:
        return [KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name=f.name,
                              values=[KeyValue(p.key, bindings.get(p.key, p.value)) for p in f.typed_parameters])
                for f in formulas]

    def _apply(self, adds, dels, bindings: Dict[str, str]) -> bool:
        removes, additions = self._facts(dels, bindings), self._facts(adds, bindings)
        if not removes and not additions:
            return True
        types = [KnowledgeUpdateServiceArrayRequest.REMOVE_KNOWLEDGE] * len(removes) + \
            [KnowledgeUpdateServiceArrayRequest.ADD_KNOWLEDGE] * len(additions)
        request = KnowledgeUpdateServiceArrayRequest(update_type=bytes(types), knowledge=removes + additions)
        return self.update(request).success

    def on_dispatch(self, msg: ActionDispatch) -> None:
        if msg.name == "cancel_action":
            return
        threading.Thread(target=self.execute, args=(msg,), daemon=True).start()

    def execute(self, msg: ActionDispatch) -> None:
        try:
            self._execute(msg)
        except (rospy.ServiceException, rospy.ROSException) as error:
            rospy.logerr("test_rosplan_client: %s failed: %s", msg.name, error)
            with self.lock:
                self.errors.append(f"{msg.name}: {error}")
            self._report(msg, ActionFeedback.ACTION_FAILED)

    def _execute(self, msg: ActionDispatch) -> None:
        op = self.details(msg.name).op
        # the operator's parameter names, in order, bound to the dispatched values, in order
        bindings = {p.key: v.value for p, v in zip(op.formula.typed_parameters, msg.parameters)}
        ok = self._apply(op.at_start_add_effects, op.at_start_del_effects, bindings)
        self._report(msg, ActionFeedback.ACTION_ENABLED)
        ok = ok and self._apply(op.at_end_add_effects, op.at_end_del_effects, bindings)
        with self.lock:
            self.executed.append(msg.name)
        self._report(msg, ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE if ok else ActionFeedback.ACTION_FAILED)


class TestRosplanClient(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_rosplan_client")
        cls.interface = RosplanStyleActionInterface()
        deadline = time.monotonic() + CALL_TIMEOUT_S
        while cls.interface.sub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)   # wait for the dispatcher's publisher to connect (a condition, bounded)

    def call(self, name: str, srv_type=Empty):
        rospy.wait_for_service(name, CALL_TIMEOUT_S)
        return rospy.ServiceProxy(name, srv_type)()

    def test_the_tutorial_flow_reaches_the_goal_through_a_rosplan_style_interface(self):
        self.call("/rosplan_problem_interface/problem_generation_server")
        self.call("/rosplan_planner_interface/planning_server")
        self.call("/rosplan_parsing_interface/parse_plan")
        answer = self.call("/rosplan_plan_dispatcher/dispatch_plan", DispatchService)
        self.assertTrue(answer.success, f"dispatch failed; executed {self.interface.executed}, errors {self.interface.errors}")
        self.assertTrue(answer.goal_achieved, f"goal not achieved; executed {self.interface.executed}")
        with self.interface.lock:
            executed = list(self.interface.executed)
        self.assertEqual(executed.count("pick"), 2, executed)
        self.assertEqual(executed.count("place"), 2, executed)


if __name__ == "__main__":
    rostest.rosrun("agile_cell", "test_rosplan_client", TestRosplanClient, sys.argv)
