#!/usr/bin/env python3
"""rostest: ROSPlan's tutorial flow with `rosservice call` (the commands of the README)."""
import subprocess
import sys
import unittest
from pathlib import Path

import rospy
import rostest
import yaml
from std_msgs.msg import String

from rosplan_dispatch_msgs.msg import EsterelPlan
from rosplan_dispatch_msgs.srv import ParsingService, PlanningService

sys.path.insert(0, str(Path(__file__).resolve().parent))
from planning_test_support import Recorder, kb_goals_hold  # noqa: E402
from rostest_support import wait_for  # noqa: E402
from agile_cell.node_init import init_rospy  # noqa: E402

# What a user types (ROSPlan's YAML; KnowledgeItem INSTANCE=0, FACT=1; update_type ADD_KNOWLEDGE=0, ADD_GOAL=1).
ADD_PART = ("/rosplan_knowledge_base/update",
            "{update_type: 0, knowledge: {knowledge_type: 0, instance_type: 'part', instance_name: 'part3'}}")
ADD_FACT = ("/rosplan_knowledge_base/update",
            "{update_type: 0, knowledge: {knowledge_type: 1, attribute_name: 'part_at', "
            "values: [{key: 'p', value: 'part3'}, {key: 'l', value: 'bin2'}]}}")
ADD_GOAL = ("/rosplan_knowledge_base/update",
            "{update_type: 1, knowledge: {knowledge_type: 1, attribute_name: 'part_at', "
            "values: [{key: 'p', value: 'part3'}, {key: 'l', value: 'box1'}]}}")
UNREACHABLE_GOAL = "{knowledge_type: 1, attribute_name: 'part_at', values: [{key: 'p', value: 'part1'}, " \
                   "{key: 'l', value: 'bin2'}]}"
GENERATE = ("/rosplan_problem_interface/problem_generation_server", None)
PLAN = ("/rosplan_planner_interface/planning_server", None)
PARSE = ("/rosplan_parsing_interface/parse_plan", None)
DISPATCH = ("/rosplan_plan_dispatcher/dispatch_plan", None)


def rosservice_call(service: str, request: str = None) -> dict:
    """``rosservice call <service> "<request>"``; the YAML answer as a dict ({} for Empty)."""
    argv = ["rosservice", "call", "--wait", service] + ([request] if request is not None else [])
    done = subprocess.run(argv, capture_output=True, text=True, timeout=30)
    if done.returncode != 0:
        raise AssertionError(f"{' '.join(argv)} failed ({done.returncode}): {done.stderr or done.stdout}")
    return yaml.safe_load(done.stdout) or {}


class TestPlanningCli(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_planning_cli")
        cls.plans = Recorder("/rosplan_parsing_interface/complete_plan", EsterelPlan)
        cls.outputs = Recorder("/rosplan_planner_interface/planner_output", String)

    def test_1_tutorial_flow_reaches_the_new_goal(self):
        for service, request in (ADD_PART, ADD_FACT, ADD_GOAL):
            self.assertEqual(rosservice_call(service, request), {"success": True})
        for service, request in (GENERATE, PLAN, PARSE):
            self.assertEqual(rosservice_call(service, request), {})
        self.assertTrue(wait_for(lambda: self.plans.last() is not None, 10.0), "no plan on complete_plan")
        plan = self.plans.last()
        actions = [n.action for n in plan.nodes if n.node_type == n.ACTION_START]
        self.assertTrue(any(a.name == "place" and [p.value for p in a.parameters][1] == "part3" for a in actions))
        self.assertTrue(all(p.key for a in actions for p in a.parameters))  # keys: the operator's labels
        self.assertEqual(rosservice_call(*DISPATCH), {"success": True, "goal_achieved": True})
        self.assertTrue(kb_goals_hold())

    def test_2_no_plan_is_an_answer_not_a_service_error(self):
        before = len(self.outputs.messages)
        request = "{update_type: 1, knowledge: " + UNREACHABLE_GOAL + "}"
        self.assertEqual(rosservice_call("/rosplan_knowledge_base/update", request), {"success": True})
        try:
            self.assertEqual(rosservice_call(*GENERATE), {})
            self.assertEqual(rosservice_call(*PLAN), {})  # Empty answers even without a plan
            self.assertEqual(len(self.outputs.messages), before)  # and nothing is published
            planning = rospy.ServiceProxy("/rosplan_planner_interface/planning_server_params", PlanningService)
            self.assertFalse(planning(domain_path="", problem_path=rospy.get_param("~unsolvable_problem"),
                                      data_path="", planner_command="", use_problem_topic=False).plan_found)
        finally:
            request = "{update_type: 3, knowledge: " + UNREACHABLE_GOAL + "}"
            self.assertEqual(rosservice_call("/rosplan_knowledge_base/update", request), {"success": True})

    def test_3_parse_plan_from_file_reports_bad_files(self):
        parse = rospy.ServiceProxy("/rosplan_parsing_interface/parse_plan_from_file", ParsingService)
        data = Path(rospy.get_param("~data_path"))
        data.mkdir(parents=True, exist_ok=True)
        self.assertFalse(parse(plan_path=str(data / "no_such_plan.pddl")).plan_parsed)
        bad = data / "bad_plan.pddl"
        bad.write_text("0.000: (teleport ur bin1)  [1.000]\n")
        self.assertFalse(parse(plan_path=str(bad)).plan_parsed)
        good = data / "good_plan.pddl"
        good.write_text("; a plan\n0.000: (ARM_MOVE ur bin1 bin2)  [2.000]\n")
        self.assertTrue(parse(plan_path=str(good)).plan_parsed)


if __name__ == "__main__":
    rostest.rosrun("agile_cell", "test_planning_cli", TestPlanningCli, sys.argv)
