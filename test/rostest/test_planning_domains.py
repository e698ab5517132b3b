#!/usr/bin/env python3
"""rostest: the planning pipeline reaches the goal on several temporal domains, problems given via the KB."""
import sys
import unittest
from pathlib import Path

import roslaunch
import roslaunch.parent
import roslaunch.rlutil
import rospy
import rostest

from agile_cell.planning.pddl.parser import load_domain, load_problem

sys.path.insert(0, str(Path(__file__).resolve().parent))
from planning_test_support import (KB, LOOP, cycle_recorder, describe_cycles, kb_goal_count,  # noqa: E402
                                   kb_goals_hold, problem_updates, push_updates, run_finished)
from rostest_support import wait_for  # noqa: E402
from agile_cell.node_init import init_rospy  # noqa: E402

TIME_SCALE = 50
PLANNING_TIME_S = 1.0
RUN_TIMEOUT_S = 30.0


class TestPlanningDomains(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_planning_domains")
        cls.data_root = Path(rospy.get_param("~data_root"))
        ipc_root = str(rospy.get_param("~ipc_root", "")).strip()
        cls.ipc_root = Path(ipc_root) if ipc_root else None
        cls.work_dir = Path(rospy.get_param("~work_dir"))
        cls.run_id = rospy.get_param("/run_id")
        roslaunch.configure_logging(cls.run_id)
        cls.launch_file = roslaunch.rlutil.resolve_launch_arguments(["agile_cell", "planning.launch"])[0]

    def run_pipeline(self, name: str, domain_path: Path, problem_path: Path) -> None:
        domain = load_domain(domain_path)
        problem = load_problem(problem_path, domain)
        args = [f"domain_path:={domain_path}", f"time_scale:={TIME_SCALE}",
                f"max_planning_time_s:={PLANNING_TIME_S}", f"data_path:={self.work_dir / name}/"]
        parent = roslaunch.parent.ROSLaunchParent(self.run_id, [(self.launch_file, args)], is_core=False,
                                                  sigint_timeout=3.0, sigterm_timeout=1.0)
        cycles = cycle_recorder()
        parent.start()
        try:
            rospy.wait_for_service(KB + "update_array", 20.0)
            rospy.wait_for_service(LOOP + "start", 20.0)
            self.assertEqual(kb_goal_count(), 0)
            self.assertTrue(push_updates(problem_updates(problem, domain), domain), f"{name}: KB rejected the problem")
            finished = wait_for(lambda: run_finished(cycles) is not None, RUN_TIMEOUT_S)
            self.assertTrue(finished, f"{name}: no end of run: {describe_cycles(cycles)}")
            final = run_finished(cycles)
            self.assertEqual(final.phase, "done", f"{name}: {describe_cycles(cycles)}")
            self.assertTrue(final.goal_achieved and final.plan_found, f"{name}: {describe_cycles(cycles)}")
            self.assertTrue(kb_goals_hold(), name)
        finally:
            cycles.close()
            parent.shutdown()

    def test_satellite_like(self):
        self.run_pipeline("satellite_like", self.data_root / "satellite_like" / "domain.pddl",
                          self.data_root / "satellite_like" / "problem.pddl")

    def test_rovers_like(self):
        self.run_pipeline("rovers_like", self.data_root / "rovers_like" / "domain.pddl",
                          self.data_root / "rovers_like" / "problem.pddl")

    def test_depots_like(self):
        self.run_pipeline("depots_like", self.data_root / "depots_like" / "domain.pddl",
                          self.data_root / "depots_like" / "problem.pddl")

    def run_ipc(self, name: str) -> None:
        if self.ipc_root is None:
            self.skipTest("IPC data not configured: AGILE_CELL_IPC_DATA is unset and ../shared/data/ipc is absent")
        folder = self.ipc_root / name
        self.assertTrue((folder / "domain.pddl").is_file(),
                        f"AGILE_CELL_IPC_DATA={self.ipc_root} but {folder}/domain.pddl is missing")
        self.run_pipeline(f"ipc_{name}", folder / "domain.pddl", folder / "p01.pddl")

    def test_ipc_satellite_p01(self):
        self.run_ipc("satellite")

    def test_ipc_rovers_p01(self):
        self.run_ipc("rovers")

    def test_ipc_depots_p01(self):
        self.run_ipc("depots")


if __name__ == "__main__":
    rostest.rosrun("agile_cell", "test_planning_domains", TestPlanningDomains, sys.argv)
