#!/usr/bin/env python3
"""rostest: the default trial end to end (see demo_default.test): full score, outputs written."""
import json
import os
import threading
import time
import unittest
from typing import List

import rospy
import rostest
from rostest_support import wait_for
from std_msgs.msg import Float32, String
from agile_cell.node_init import init_rospy

PKG = "agile_cell"
TRIAL_TIMEOUT_S = 800.0          # wall s for the whole trial (setup, planning, execution)
OUTPUT_TIMEOUT_S = 60.0



class DemoWatcher:
    """Follows the competition state and score; reads the supervisor's kpi.json."""

    def __init__(self) -> None:
        self.output_dir = rospy.get_param("~output_dir")
        self.expected_score = float(rospy.get_param("~expected_score", 36))
        self.started_wall = time.time()
        self.states: List[str] = []
        self.score = None
        self._lock = threading.Lock()
        rospy.Subscriber("/ariac/competition_state", String, self._on_state, queue_size=10)
        rospy.Subscriber("/ariac/current_score", Float32, self._on_score, queue_size=10)

    def _on_state(self, msg: String) -> None:
        with self._lock:
            if not self.states or self.states[-1] != msg.data:
                self.states.append(msg.data)

    def _on_score(self, msg: Float32) -> None:
        self.score = float(msg.data)

    def ended(self) -> bool:
        with self._lock:
            return bool(self.states) and self.states[-1] in ("end_game", "done")

    def kpi(self):
        path = os.path.join(self.output_dir, "kpi.json")
        if not os.path.isfile(path) or os.path.getmtime(path) < self.started_wall:
            return None
        try:
            with open(path, encoding="utf-8") as stream:
                return json.load(stream)
        except ValueError:
            return None                      # being written

    def wait_for_kpi(self):
        kpi = []
        wait_for(lambda: kpi.append(self.kpi()) or kpi[-1] is not None, OUTPUT_TIMEOUT_S)
        return kpi[-1]


def finished_report(test: unittest.TestCase, watcher: DemoWatcher) -> dict:
    """Wait for the trial's end and its fresh kpi.json; assert the loop did not give up and the score
    is the expected one. Returns the report."""
    test.assertTrue(wait_for(watcher.ended, TRIAL_TIMEOUT_S),
                    f"the trial did not end; competition states {watcher.states}")
    report = watcher.wait_for_kpi()
    test.assertIsNotNone(report, f"no fresh kpi.json in {watcher.output_dir}")
    test.assertIsNone(report.get("planning_gave_up"))
    test.assertEqual(report["game_score"], watcher.expected_score, report)
    return report


class TestDemoDefault(unittest.TestCase):
    def test_default_trial_scores_full_marks(self):
        watcher = DemoWatcher()
        self.assertTrue(wait_for(watcher.ended, TRIAL_TIMEOUT_S),
                        f"the trial did not end; competition states {watcher.states}")
        report = watcher.wait_for_kpi()
        self.assertIsNotNone(report, f"no fresh kpi.json in {watcher.output_dir}")
        self.assertIsNone(report.get("planning_gave_up"), "the planning loop gave up (the supervisor then "
                          "ended the trial)")
        self.assertEqual(report["game_score"], watcher.expected_score, report)
        self.assertEqual(report["max_score"], watcher.expected_score)
        self.assertGreater(len(report["actions"]), 24)         # 12 picks and 12 places at least
        for name in ("score.log", "problem.pddl", "plan.pddl"):
            self.assertTrue(os.path.isfile(os.path.join(watcher.output_dir, name)), name)
        with open(os.path.join(watcher.output_dir, "score.log"), encoding="utf-8") as stream:
            self.assertIn(f"Total game score: [{watcher.expected_score:g}]", stream.read())


if __name__ == "__main__":
    init_rospy("test_demo_default")
    rostest.rosrun(PKG, "demo_default", TestDemoDefault)
