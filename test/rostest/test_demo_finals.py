#!/usr/bin/env python3
"""rostest: the finals-style trial end to end (see demo_finals.test)."""
import unittest
from collections import Counter

import rospy
import rostest

from agile_cell.cell.naming import FAULTY_KIND
from agile_cell.planning.outcomes import ReplanCause
from test_demo_agility import population_warnings
from test_demo_default import TRIAL_TIMEOUT_S, DemoWatcher, wait_for

PKG = "agile_cell"


class TestDemoFinals(unittest.TestCase):
    def test_finals_trial_reaches_its_achievable_maximum(self):
        watcher = DemoWatcher()
        self.assertTrue(wait_for(watcher.ended, TRIAL_TIMEOUT_S),
                        f"the trial did not end; competition states {watcher.states}")
        report = watcher.wait_for_kpi()
        self.assertIsNotNone(report, f"no fresh kpi.json in {watcher.output_dir}")
        self.assertIsNone(report.get("planning_gave_up"))
        self.assertEqual(report["game_score"], watcher.expected_score, report)
        # the update (t = 30 s) and the high-priority order started a new cycle (one, when the order's
        # condition holds within the same order batch as the update)
        causes = Counter(report["replan_causes"])
        self.assertGreaterEqual(causes[ReplanCause.GOALS_CHANGED.value], 1, report["replan_causes"])
        self.assertEqual(len(report["replan_latency_s"]), len(report["replan_causes"]))
        actions = report["actions"]
        failed = Counter(a["action"] for a in actions if not a["succeeded"])
        self.assertTrue(all(n == 1 for n in failed.values()), f"a failed action was dispatched again: {failed}")
        reported = [w for w in population_warnings() if "reports a faulty product" in w]
        self.assertLessEqual(len(reported), rospy.get_param("~faulty_products"), reported)
        discards = [a["action"] for a in actions if a["kind"] == "ur_discard" and a["succeeded"]
                    and a["action"].rstrip(")").split()[-1] == FAULTY_KIND]
        self.assertEqual(len(discards), len(reported), (discards, reported))


if __name__ == "__main__":
    rospy.init_node("test_demo_finals")
    rostest.rosrun(PKG, "demo_finals", TestDemoFinals)
