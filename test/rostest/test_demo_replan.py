#!/usr/bin/env python3
"""rostest: a pick fails mid-lift (the test switches the suction off); the cell replans from the
sensed world and still scores full marks (see demo_replan.test)."""
import threading
import time
import unittest
from typing import List, Optional

import rospy
import rostest

from agile_cell.msg import PlanningCycle
from osrf_gear.msg import VacuumGripperState
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from osrf_gear.srv import VacuumGripperControl
from rostest_support import wait_for
from test_demo_default import TRIAL_TIMEOUT_S, DemoWatcher
from agile_cell.node_init import init_rospy

PKG = "agile_cell"
MID_LIFT_S = 0.3                 # sim s after the attach: the part is on its way up


class FailureInjector:
    """Switches the suction off during the lift of the first ur_pick and records what follows."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.pick: Optional[ActionDispatch] = None
        self.attached_at: Optional[float] = None
        self.injected_at: Optional[float] = None
        self.failed_feedback: List[ActionFeedback] = []
        self.cycles_after_failure: List[PlanningCycle] = []
        self._gripper = rospy.ServiceProxy("/ariac/gripper/control", VacuumGripperControl)
        rospy.Subscriber("/rosplan_plan_dispatcher/action_dispatch", ActionDispatch, self._on_dispatch,
                         queue_size=50)
        rospy.Subscriber("/rosplan_plan_dispatcher/action_feedback", ActionFeedback, self._on_feedback,
                         queue_size=100)
        rospy.Subscriber("/ariac/gripper/state", VacuumGripperState, self._on_gripper, queue_size=100)
        rospy.Subscriber("/rosplan_planning_loop/cycle", PlanningCycle, self._on_cycle, queue_size=50)

    def _on_dispatch(self, msg: ActionDispatch) -> None:
        with self._lock:
            if self.pick is None and msg.name == "ur_pick":
                self.pick = msg

    def _on_gripper(self, msg: VacuumGripperState) -> None:
        with self._lock:
            if self.pick is not None and self.attached_at is None and msg.attached:
                self.attached_at = rospy.get_time()

    def _on_feedback(self, msg: ActionFeedback) -> None:
        with self._lock:
            if (self.pick is not None and msg.status == ActionFeedback.ACTION_FAILED
                    and msg.action_id == self.pick.action_id and msg.plan_id == self.pick.plan_id):
                self.failed_feedback.append(msg)

    def _on_cycle(self, msg: PlanningCycle) -> None:
        with self._lock:
            if self.failed_feedback:
                self.cycles_after_failure.append(msg)

    def inject(self) -> None:
        """Wait for the attach, then switch the suction off mid-lift."""
        assert wait_for(lambda: self.attached_at is not None, TRIAL_TIMEOUT_S), "the first pick never attached"
        deadline = self.attached_at + MID_LIFT_S
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            time.sleep(0.002)
        self._gripper.wait_for_service(10.0)
        self._gripper(enable=False)
        self.injected_at = rospy.get_time()


class TestDemoReplan(unittest.TestCase):
    def test_a_failed_pick_leads_to_a_new_plan_and_full_marks(self):
        watcher = DemoWatcher()
        injector = FailureInjector()
        injector.inject()
        self.assertTrue(wait_for(lambda: injector.failed_feedback, 60.0),
                        f"{injector.pick.name} {[kv.value for kv in injector.pick.parameters]} did not fail")
        reason = "; ".join(kv.value for kv in injector.failed_feedback[0].information)
        self.assertIn("lost", reason)
        self.assertTrue(wait_for(lambda: any(c.cycle >= 1 and c.phase == "dispatching"
                                             for c in injector.cycles_after_failure), 120.0),
                        "no new plan was dispatched after the failure")
        self.assertTrue(wait_for(watcher.ended, TRIAL_TIMEOUT_S), f"the trial did not end: {watcher.states}")
        report = watcher.wait_for_kpi()
        self.assertIsNotNone(report, "no fresh kpi.json")
        self.assertGreaterEqual(report["replans"], 1)
        self.assertIsNone(report.get("planning_gave_up"), "the planning loop gave up (the supervisor then "
                          "ended the trial)")
        self.assertEqual(report["game_score"], watcher.expected_score, report)


if __name__ == "__main__":
    init_rospy("test_demo_replan")
    rostest.rosrun(PKG, "demo_replan", TestDemoReplan)
