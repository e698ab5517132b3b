#!/usr/bin/env python3
"""rostest: a failing action makes the loop replan from the current KB and still reach the goal."""
import sys
import unittest
from pathlib import Path

import rospy
import rostest
from std_srvs.srv import Trigger

from rosplan_dispatch_msgs.msg import ActionFeedback

sys.path.insert(0, str(Path(__file__).resolve().parent))
from planning_test_support import (LOOP, cycle_recorder, describe_cycles, feedback_recorder,  # noqa: E402
                                   kb_goals_hold, run_finished)
from rostest_support import wait_for  # noqa: E402
from agile_cell.node_init import init_rospy  # noqa: E402

RUN_TIMEOUT_S = 50.0


class TestPlanningReplan(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_planning_replan")
        cls.feedback = feedback_recorder()
        cls.cycles = cycle_recorder()
        rospy.wait_for_service(LOOP + "start", 30.0)
        cls.started = rospy.ServiceProxy(LOOP + "start", Trigger)()
        cls.finished = wait_for(lambda: run_finished(cls.cycles) is not None, RUN_TIMEOUT_S)

    def test_the_loop_replans_and_reaches_the_goal(self):
        self.assertTrue(self.finished, "no end of run: " + describe_cycles(self.cycles))
        final = run_finished(self.cycles)
        self.assertEqual(final.phase, "done", describe_cycles(self.cycles))
        self.assertTrue(final.goal_achieved)
        self.assertGreaterEqual(final.cycle + 1, 2, "cycles: " + describe_cycles(self.cycles))
        self.assertTrue(kb_goals_hold())

    def test_the_first_cycle_failed_because_the_action_failed(self):
        self.assertTrue(self.started.success, self.started.message)
        self.assertTrue(self.finished)
        failed = [m for m in self.cycles.messages if m.phase == "failed"]
        self.assertTrue(failed, describe_cycles(self.cycles))
        self.assertEqual(failed[0].cycle, 0)
        self.assertIn("dispatch failed", failed[0].message)
        self.assertTrue(failed[0].plan_found and not failed[0].dispatch_success)
        failures = [m for m in self.feedback.messages if m.status == ActionFeedback.ACTION_FAILED
                    and any("simulated failure" in kv.value for kv in m.information)]
        self.assertEqual(len(failures), 1)  # the injected failure happens once; the replan succeeds

if __name__ == "__main__":
    rostest.rosrun("agile_cell", "test_planning_replan", TestPlanningReplan, sys.argv)
