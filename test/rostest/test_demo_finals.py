#!/usr/bin/env python3
"""rostest: the finals-style trial end to end (see demo_finals.test)."""
import unittest
from collections import Counter

import rospy
import rostest

from agile_cell.planning.outcomes import ReplanCause
from test_demo_agility import check_faulty_discards, check_no_failed_action_repeated, population_warnings
from test_demo_default import DemoWatcher, finished_report
from agile_cell.node_init import init_rospy

PKG = "agile_cell"


class TestDemoFinals(unittest.TestCase):
    def test_finals_trial_reaches_its_achievable_maximum(self):
        report = finished_report(self, DemoWatcher())
        # the update (t = 30 s) and the high-priority order started a new cycle (one, when the order's
        # condition holds within the same order batch as the update)
        causes = Counter(report["replan_causes"])
        self.assertGreaterEqual(causes[ReplanCause.GOALS_CHANGED.value], 1, report["replan_causes"])
        self.assertEqual(len(report["replan_latency_s"]), len(report["replan_causes"]))
        check_no_failed_action_repeated(self, report["actions"])
        check_faulty_discards(self, report["actions"], population_warnings())


if __name__ == "__main__":
    init_rospy("test_demo_finals")
    rostest.rosrun(PKG, "demo_finals", TestDemoFinals)
