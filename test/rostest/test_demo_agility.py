#!/usr/bin/env python3
"""rostest: the combined agility trial end to end (see demo_agility.test)."""
import glob
import os
import unittest
from collections import Counter
from typing import List

import rospkg
import rospy
import rostest

from agile_cell.cell.naming import FAULTY_KIND
from test_demo_default import TRIAL_TIMEOUT_S, DemoWatcher, wait_for

PKG = "agile_cell"


def population_warnings() -> List[str]:
    """The knowledge population's warnings of this run (its rospy log file)."""
    run_dir = os.path.join(rospkg.get_log_dir(), str(rospy.get_param("/run_id")))
    lines: List[str] = []
    for path in glob.glob(os.path.join(run_dir, "knowledge_population-*.log")):
        if path.endswith("-stdout.log"):
            continue
        with open(path, encoding="utf-8", errors="replace") as stream:
            lines += [line for line in stream if "WARN" in line]
    return lines


class TestDemoAgility(unittest.TestCase):
    def test_combined_agility_trial_reaches_its_achievable_maximum(self):
        watcher = DemoWatcher()
        self.assertTrue(wait_for(watcher.ended, TRIAL_TIMEOUT_S),
                        f"the trial did not end; competition states {watcher.states}")
        report = watcher.wait_for_kpi()
        self.assertIsNotNone(report, f"no fresh kpi.json in {watcher.output_dir}")
        self.assertIsNone(report.get("planning_gave_up"))
        self.assertEqual(report["game_score"], watcher.expected_score, report)
        warnings = population_warnings()
        unreachable = [w for w in warnings if "cannot be picked by any grasp" in w]
        self.assertEqual(len(unreachable), 1, unreachable)
        given_up = [w for w in warnings if "insufficient products" in w]
        self.assertEqual(len(given_up), 1, given_up)
        actions = report["actions"]
        failed = Counter(a["action"] for a in actions if not a["succeeded"])
        self.assertTrue(all(n == 1 for n in failed.values()), f"a failed action was dispatched again: {failed}")
        # every faulty product quality control reports in a box is discarded once, no more (whether
        # the plan picks the trial's faulty disk at all depends on the plan: a good spare may do)
        reported = [w for w in warnings if "reports a faulty product" in w]
        self.assertLessEqual(len(reported), rospy.get_param("~faulty_products"), reported)
        discards = [a["action"] for a in actions if a["kind"] == "ur_discard" and a["succeeded"]
                    and a["action"].rstrip(")").split()[-1] == FAULTY_KIND]
        self.assertEqual(len(discards), len(reported), (discards, reported))
        # the disk dropped half on its slot is taken off it
        cleared = [a["action"] for a in actions if a["kind"] == "ur_clear_slot" and a["succeeded"]]
        self.assertGreaterEqual(len(cleared), 1, [a["action"] for a in actions])


if __name__ == "__main__":
    rospy.init_node("test_demo_agility")
    rostest.rosrun(PKG, "demo_agility", TestDemoAgility)
