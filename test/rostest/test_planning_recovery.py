#!/usr/bin/env python3
"""rostest: a planner interface killed mid-planning is respawned; the run reaches the goal, no replan used."""
import os
import signal
import sys
import unittest
import xmlrpc.client
from pathlib import Path

import rosgraph
import rospy
import rostest
from std_srvs.srv import Trigger

sys.path.insert(0, str(Path(__file__).resolve().parent))
from planning_test_support import LOOP, cycle_recorder, describe_cycles, kb_goals_hold, run_finished  # noqa: E402
from rostest_support import wait_for  # noqa: E402
from agile_cell.node_init import init_rospy  # noqa: E402

PLANNER = "/rosplan_planner_interface"
RUN_TIMEOUT_S = 90.0


def pid_of(node: str) -> int:
    """The process id of a running node (its XML-RPC getPid)."""
    uri = rosgraph.Master("/test_planning_recovery").lookupNode(node)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/test_planning_recovery")
    if code != 1:
        raise RuntimeError(f"getPid of {node} failed")
    return int(pid)


class TestPlanningRecovery(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_planning_recovery")
        cls.cycles = cycle_recorder()
        rospy.wait_for_service(LOOP + "start", 30.0)
        cls.killed_pid = None
        cls.started = rospy.ServiceProxy(LOOP + "start", Trigger)()
        if wait_for(lambda: any(m.phase == "planning" for m in cls.cycles.messages), 30.0):
            cls.killed_pid = pid_of(PLANNER)
            os.kill(cls.killed_pid, signal.SIGKILL)
        cls.finished = wait_for(lambda: run_finished(cls.cycles) is not None, RUN_TIMEOUT_S)

    def test_the_run_reaches_the_goal_after_the_planner_is_respawned(self):
        self.assertTrue(self.started.success, self.started.message)
        self.assertIsNotNone(self.killed_pid, "the loop never started planning: " + describe_cycles(self.cycles))
        self.assertTrue(self.finished, "no end of run: " + describe_cycles(self.cycles))
        final = run_finished(self.cycles)
        self.assertEqual(final.phase, "done", describe_cycles(self.cycles))
        self.assertTrue(final.goal_achieved and kb_goals_hold())
        self.assertNotEqual(pid_of(PLANNER), self.killed_pid, "the planner interface was not respawned")

    def test_the_lost_planner_used_no_replan(self):
        self.assertTrue(self.finished, describe_cycles(self.cycles))
        failed = [m for m in self.cycles.messages if m.phase == "failed"]
        self.assertTrue(failed, "the kill went unnoticed: " + describe_cycles(self.cycles))
        self.assertTrue(all(not m.replanning and not m.gave_up for m in failed), describe_cycles(self.cycles))
        self.assertTrue(any(PLANNER + " is back" in m.message for m in failed), describe_cycles(self.cycles))


if __name__ == "__main__":
    rostest.rosrun("agile_cell", "test_planning_recovery", TestPlanningRecovery, sys.argv)
