#!/usr/bin/env python3
"""rostest: bad inputs against the wired planning system (see bad_inputs.test).

Every service call has a deadline (a hang fails the test); a refused KB update leaves every instance,
fact, function, timed literal, goal and the metric as they were.
"""
import copy
import math
import os
import subprocess
import sys
import unittest
from pathlib import Path
from typing import Any, Callable, List, Tuple

import rospkg
import rospy
import rostest

import rostest_support
from agile_cell.planning.esterel import CONDITION_EDGE, build_esterel_graph
from agile_cell.planning.knowledge import (FormulaGoal, FunctionValue, Inequality, Instance, Update,
                                           UpdateType)
from agile_cell.planning.pddl.model import BinOp, Comparison, Num
from agile_cell.planning.pddl.parser import load_domain
from agile_cell.planning.plan import parse_plan_text
from agile_cell.planning.ros import convert
from agile_cell.planning.ros.plan_msgs import esterel_plan_msg
from rosplan_dispatch_msgs.msg import EsterelPlan, EsterelPlanEdge
from rosplan_dispatch_msgs.srv import DispatchService, ParsingService, PlanningService
from rosplan_knowledge_msgs.srv import (GetAttributeService, GetInstanceService, GetMetricService,
                                        KnowledgeUpdateService, KnowledgeUpdateServiceArray)
from agile_cell.node_init import init_rospy

PKG = "agile_cell"
KB = "/rosplan_knowledge_base/"
PARSER = "/rosplan_parsing_interface/"
PLANNER = "/rosplan_planner_interface/"
BAD_DISPATCHER = "/bad_plan_dispatcher/"
BAD_PLAN_TOPIC = "/bad_inputs/complete_plan"
CALL_TIMEOUT_S = 30.0          # one service call (a hang fails)
BULK_TIMEOUT_S = 60.0          # 10^4 updates in one call, a 3000-action plan
ADD, GOAL, REMOVE = UpdateType.ADD_KNOWLEDGE, UpdateType.ADD_GOAL, UpdateType.REMOVE_KNOWLEDGE
SMALL_PLAN = "0.000: (arm_move ur bin1 bin3)  [5.000]\n5.001: (pick ur part2 bin3)  [1.500]\n"


def call(fn: Callable[[], Any], timeout_s: float = CALL_TIMEOUT_S) -> Any:
    return rostest_support.call_within(fn, timeout_s)


class TestBadInputs(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_bad_inputs")
        cls.domain = load_domain(rospy.get_param("~domain_path"))
        cls.data = Path(rospy.get_param("~data_path"))
        cls.data.mkdir(parents=True, exist_ok=True)
        for name in ("update", "update_array", "state/instances", "state/goals"):
            rospy.wait_for_service(KB + name, timeout=60.0)
        rospy.wait_for_service(PARSER + "parse_plan_from_file", timeout=60.0)
        rospy.wait_for_service(BAD_DISPATCHER + "dispatch_plan", timeout=60.0)
        rospy.wait_for_service(PLANNER + "planning_server_params", timeout=60.0)
        cls.plan_srv = rospy.ServiceProxy(PLANNER + "planning_server_params", PlanningService)
        cls.update_srv = rospy.ServiceProxy(KB + "update", KnowledgeUpdateService)
        cls.update_array_srv = rospy.ServiceProxy(KB + "update_array", KnowledgeUpdateServiceArray)
        cls.instances_srv = rospy.ServiceProxy(KB + "state/instances", GetInstanceService)
        cls.attribute_srvs = [rospy.ServiceProxy(KB + "state/" + name, GetAttributeService)
                              for name in ("propositions", "functions", "timed_knowledge", "goals")]
        cls.metric_srv = rospy.ServiceProxy(KB + "state/metric", GetMetricService)
        cls.parse_file_srv = rospy.ServiceProxy(PARSER + "parse_plan_from_file", ParsingService)
        cls.dispatch_srv = rospy.ServiceProxy(BAD_DISPATCHER + "dispatch_plan", DispatchService)
        cls.plan_pub = rospy.Publisher(BAD_PLAN_TOPIC, EsterelPlan, queue_size=10)

    # ---- helpers -------------------------------------------------------------------------

    def digest(self) -> Tuple:
        """Everything the KB's state services say, as comparable text."""
        parts: List[Any] = [tuple(sorted(call(lambda: self.instances_srv(type_name="", include_constants=True,
                                                                          include_subtypes=True)).instances))]
        for srv in self.attribute_srvs:
            parts.append(tuple(sorted(str(item) for item in call(lambda: srv(predicate_name="")).attributes)))
        parts.append(str(call(lambda: self.metric_srv()).metric))
        return tuple(parts)

    def update(self, update: Update) -> bool:
        request = convert.update_to_request(update, self.domain)
        return call(lambda: self.update_srv(update_type=request.update_type, knowledge=request.knowledge)).success

    def update_array(self, updates: List[Update], timeout_s: float = CALL_TIMEOUT_S) -> bool:
        request = convert.updates_to_array_request(updates, self.domain)
        return call(lambda: self.update_array_srv(update_type=request.update_type,
                                                  knowledge=request.knowledge).success, timeout_s)

    def assert_refused_and_unchanged(self, update: Update) -> None:
        before = self.digest()
        self.assertFalse(self.update(update), f"accepted: {update}")
        self.assertEqual(self.digest(), before, f"the KB changed after refusing {update}")
        self.assertFalse(self.update_array([update]), f"update_array accepted: {update}")
        self.assertEqual(self.digest(), before, f"the KB changed after update_array refused {update}")

    def write(self, name: str, content: bytes) -> str:
        path = self.data / name
        path.write_bytes(content)
        return str(path)

    def esterel_msg(self) -> EsterelPlan:
        graph = build_esterel_graph(parse_plan_text(SMALL_PLAN), self.domain)
        return esterel_plan_msg(graph, lambda name: [convert.label(p) for p, _ in self.domain.action(name).params],
                                plan_id=900)

    def dispatch_published(self, msg: EsterelPlan) -> bool:
        self.assertTrue(rostest_support.wait_for(lambda: self.plan_pub.get_num_connections() > 0, CALL_TIMEOUT_S),
                        "the second dispatcher does not subscribe to " + BAD_PLAN_TOPIC)
        self.plan_pub.publish(msg)
        return call(lambda: self.dispatch_srv()).success

    # ---- knowledge base ------------------------------------------------------------------

    def test_kb_refuses_keyword_and_overlong_names_huge_numbers_and_bad_goals(self):
        bad = [Update(ADD, Instance("part", keyword)) for keyword in ("and", "not", "either", "at")]
        bad += [Update(ADD, Instance("part", "p" * 5000)),
                Update(ADD, FunctionValue("x_position", ("bin1",), 1e300)),
                Update(GOAL, FormulaGoal("(flying pigs)")),
                Update(GOAL, Inequality(Comparison(">", BinOp("/", Num(1), Num(0)), Num(0))))]
        for update in bad:
            with self.subTest(update=str(update)[:80]):
                self.assert_refused_and_unchanged(update)

    def test_kb_bulk_adds_and_removes_answer_in_bounded_time(self):
        before = self.digest()
        instances = [Instance("part", f"bulk_part_{i}") for i in range(10000)]
        self.assertTrue(self.update_array([Update(ADD, item) for item in instances], BULK_TIMEOUT_S))
        self.assertTrue(self.update_array([Update(REMOVE, item) for item in instances], BULK_TIMEOUT_S))
        self.assertEqual(self.digest(), before)

    # ---- parsing interface ---------------------------------------------------------------

    def test_parse_plan_from_file_refuses_binary_and_planless_text(self):
        binary = self.write("binary.plan", bytes(range(256)) * 8)
        self.assertFalse(call(lambda: self.parse_file_srv(plan_path=binary)).plan_parsed)
        planless = self.write("planless.plan", b"LPG-td 1.4\nno solution found\n; search time 2.0\n")
        self.assertFalse(call(lambda: self.parse_file_srv(plan_path=planless)).plan_parsed)

    def test_parse_plan_from_file_answers_a_3000_action_plan_in_bounded_time(self):
        lines = []
        for i in range(3000):
            source, target = ("bin1", "bin2") if i % 2 == 0 else ("bin2", "bin1")
            lines.append(f"{2.001 * i:.3f}: (arm_move ur {source} {target})  [2.000]")
        path = self.write("long.plan", ("\n".join(lines) + "\n").encode())
        # every action touches (arm_at ur ...): ~n^2 interference edges, past ~max_graph_edges
        self.assertFalse(call(lambda: self.parse_file_srv(plan_path=path), BULK_TIMEOUT_S).plan_parsed)
        self.assertTrue(call(lambda: self.parse_file_srv(plan_path=self.write("small.plan", SMALL_PLAN.encode())))
                        .plan_parsed, "the parsing interface no longer answers after the large plan")

    # ---- dispatcher ----------------------------------------------------------------------

    def test_dispatcher_refuses_a_plan_with_a_cycle(self):
        msg = self.esterel_msg()
        last, first_start = len(msg.nodes) - 1, 1
        back = EsterelPlanEdge(edge_type=CONDITION_EDGE, edge_id=len(msg.edges), edge_name="back",
                               source_ids=[last], sink_ids=[first_start], duration_lower_bound=0.0,
                               duration_upper_bound=sys.float_info.max)
        msg.edges.append(back)
        msg.nodes[last].edges_out.append(back.edge_id)
        msg.nodes[first_start].edges_in.append(back.edge_id)
        self.assertFalse(self.dispatch_published(msg))

    def test_dispatcher_refuses_a_plan_with_a_nan_duration(self):
        msg = copy.deepcopy(self.esterel_msg())
        for node in msg.nodes:
            if node.action.action_id == 1 and node.action.name:
                node.action.duration = math.nan
        self.assertFalse(self.dispatch_published(msg))

    # ---- planner interface ---------------------------------------------------------------

    def test_a_planner_command_outside_allowed_planners_is_refused(self):
        marker = self.data / "ran"
        response = call(lambda: self.plan_srv(domain_path="", problem_path="", data_path="",
                                              planner_command=f"touch {marker} DOMAIN PROBLEM",
                                              use_problem_topic=True))
        self.assertFalse(response.plan_found)
        self.assertFalse(marker.exists(), "the refused program ran")

    # ---- node parameters -----------------------------------------------------------------

    def test_a_nan_numeric_parameter_is_one_fatal_line_and_exit_1(self):
        cases = [("planner_interface", "max_planning_time_s"), ("plan_dispatcher", "time_scale"),
                 ("plan_dispatcher", "action_timeout_factor"), ("knowledge_base", "kb_rate")]
        for script, param in cases:
            with self.subTest(script=script, param=param):
                path = os.path.join(rospkg.RosPack().get_path(PKG), "scripts", script)
                args = [f"__name:=bad_{script}_{param}", f"_{param}:=nan"]
                if script == "knowledge_base":
                    args.append("_domain_path:=" + rospy.get_param("~domain_path"))
                done = subprocess.run([sys.executable, path, *args], capture_output=True, text=True,
                                      timeout=CALL_TIMEOUT_S)
                output = done.stdout + done.stderr
                self.assertEqual(done.returncode, 1, output)
                fatal = [line for line in output.splitlines() if "FATAL" in line]
                self.assertEqual(len(fatal), 1, output)
                self.assertIn(f"~{param}", fatal[0])
                self.assertNotIn("Traceback", output)


if __name__ == "__main__":
    rostest.rosrun(PKG, "test_bad_inputs", TestBadInputs)
