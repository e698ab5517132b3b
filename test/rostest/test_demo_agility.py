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
from test_demo_default import DemoWatcher, finished_report
from agile_cell.node_init import init_rospy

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


def check_no_failed_action_repeated(test: unittest.TestCase, actions: List[dict]) -> None:
    """No action that failed was dispatched again identically (the loop learns from failure)."""
    failed = Counter(a["action"] for a in actions if not a["succeeded"])
    test.assertTrue(all(n == 1 for n in failed.values()), f"a failed action was dispatched again: {failed}")


def check_faulty_discards(test: unittest.TestCase, actions: List[dict], warnings: List[str]) -> None:
    """No part is discarded as faulty but the faulty products quality control reports in a box (at
    most ``~faulty_products``) and the held parts the population called faulty because no place
    reached them, each at most once. (That each of them left its box is the full score's part: a
    faulty product shipped scores nothing. A discard that completed just as a goal change cancelled
    it is reported failed, "cancelled after it completed", so the successful ones may be fewer.
    Whether the plan picks the trial's faulty disk at all depends on the plan: a good spare may do.)"""
    reported = [w for w in warnings if "reports a faulty product" in w]
    test.assertLessEqual(len(reported), rospy.get_param("~faulty_products"), reported)
    stuck = [w for w in warnings if "calls it faulty" in w]
    discards = [a["action"] for a in actions if a["kind"] == "ur_discard" and a["succeeded"]
                and a["action"].rstrip(")").split()[-1] == FAULTY_KIND]
    test.assertLessEqual(len(discards), len(reported) + len(stuck), (discards, reported, stuck))


class TestDemoAgility(unittest.TestCase):
    def test_combined_agility_trial_reaches_its_achievable_maximum(self):
        report = finished_report(self, DemoWatcher())
        warnings = population_warnings()
        unreachable = [w for w in warnings if "cannot be picked by any grasp" in w]
        self.assertEqual(len(unreachable), 1, unreachable)
        given_up = [w for w in warnings if "insufficient products" in w]
        self.assertEqual(len(given_up), 1, given_up)
        actions = report["actions"]
        check_no_failed_action_repeated(self, actions)
        check_faulty_discards(self, actions, warnings)
        # the disk dropped half on its slot is taken off it
        cleared = [a["action"] for a in actions if a["kind"] == "ur_clear_slot" and a["succeeded"]]
        self.assertGreaterEqual(len(cleared), 1, [a["action"] for a in actions])


if __name__ == "__main__":
    init_rospy("test_demo_agility")
    rostest.rosrun(PKG, "demo_agility", TestDemoAgility)
