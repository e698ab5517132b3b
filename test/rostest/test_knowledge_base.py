#!/usr/bin/env python3
"""rostest: /rosplan_knowledge_base and /rosplan_problem_interface over ROS (see knowledge_base.test)."""
import os
import subprocess
import sys
import threading
import unittest
from pathlib import Path
from typing import List

import rospkg
import rospy

from rostest_support import wait_for
import rostest
from diagnostic_msgs.msg import KeyValue
from std_msgs.msg import String
from std_srvs.srv import Empty

from rosplan_knowledge_msgs.msg import DomainInequality, ExprBase, KnowledgeItem, StatusUpdate
from agile_cell.planning.knowledge import Fact, FormulaGoal, FunctionValue, Inequality
from agile_cell.planning.pddl.model import Atom, Comparison, FluentRef, Num
from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_problem
from agile_cell.planning.ros import convert
from rosplan_dispatch_msgs.srv import ProblemService
from rosplan_knowledge_msgs.srv import (
    GetAttributeService, GetDomainAttributeService, GetDomainNameService, GetDomainOperatorDetailsService, GetDomainOperatorService, GetDomainPredicateDetailsService, GetDomainTypeService, GetInstanceService, GetMetricService, KnowledgeQueryService, KnowledgeUpdateService, KnowledgeUpdateServiceArray, KnowledgeUpdateServiceArrayRequest, SetNamedBool)
from agile_cell.node_init import init_rospy

PKG = "agile_cell"
KB = "/rosplan_knowledge_base/"
SCRATCH = "/kb_scratch/"
PI = "/rosplan_problem_interface/"
TIMEOUT_S = 20.0
ADD, ADD_GOAL, REMOVE, REMOVE_GOAL = 0, 1, 2, 3




def fact_msg(predicate: str, *args: str, negative: bool = False) -> KnowledgeItem:
    return KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name=predicate,
                         is_negative=negative, values=[KeyValue("", a) for a in args])


def instance_msg(type_name: str, name: str) -> KnowledgeItem:
    return KnowledgeItem(knowledge_type=KnowledgeItem.INSTANCE, instance_type=type_name,
                         instance_name=name)


class TestKnowledgeBase(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_knowledge_base")
        cls.domain = load_domain(rospy.get_param("~domain_path"))
        cls.problem = load_problem(rospy.get_param("~problem_path"), cls.domain)
        cls.problem_out = rospy.get_param("~problem_out")
        services = {
            "name": (KB + "domain/name", GetDomainNameService),
            "types": (KB + "domain/types", GetDomainTypeService),
            "predicates": (KB + "domain/predicates", GetDomainAttributeService),
            "functions_decl": (KB + "domain/functions", GetDomainAttributeService),
            "operators": (KB + "domain/operators", GetDomainOperatorService),
            "operator_details": (KB + "domain/operator_details", GetDomainOperatorDetailsService),
            "predicate_details": (KB + "domain/predicate_details", GetDomainPredicateDetailsService),
            "instances": (KB + "state/instances", GetInstanceService),
            "propositions": (KB + "state/propositions", GetAttributeService),
            "functions": (KB + "state/functions", GetAttributeService),
            "timed": (KB + "state/timed_knowledge", GetAttributeService),
            "goals": (KB + "state/goals", GetAttributeService),
            "metric": (KB + "state/metric", GetMetricService),
            "update": (KB + "update", KnowledgeUpdateService),
            "update_array": (KB + "update_array", KnowledgeUpdateServiceArray),
            "query": (KB + "query_state", KnowledgeQueryService),
            "sensed": (KB + "update_sensed_predicates", SetNamedBool),
            "scratch_clear": (SCRATCH + "clear", Empty),
            "scratch_instances": (SCRATCH + "state/instances", GetInstanceService),
            "scratch_goals": (SCRATCH + "state/goals", GetAttributeService),
            "scratch_metric": (SCRATCH + "state/metric", GetMetricService),
            "generate": (PI + "problem_generation_server", Empty),
            "generate_params": (PI + "problem_generation_server_params", ProblemService),
        }
        cls.srv = {}
        for key, (name, srv_type) in services.items():
            rospy.wait_for_service(name, TIMEOUT_S)
            cls.srv[key] = rospy.ServiceProxy(name, srv_type)

    # ---- helpers ---------------------------------------------------------------------------

    def facts(self, predicate: str = "") -> List[Fact]:
        return [convert.knowledge_from_msg(k) for k in self.srv["propositions"](predicate).attributes]

    def state(self):
        return (sorted(self.srv["instances"]("", False, False).instances), sorted(map(str, self.facts())),
                sorted(str(convert.knowledge_from_msg(k)) for k in self.srv["functions"]("").attributes),
                [str(convert.knowledge_from_msg(k, as_goal=True))
                 for k in self.srv["goals"]("").attributes])

    def update(self, update_type: int, item: KnowledgeItem) -> bool:
        return self.srv["update"](update_type=update_type, knowledge=item).success

    def distance(self, a: str, b: str) -> float:
        values = {tuple(v.value for v in k.values): k.function_value
                  for k in self.srv["functions"]("distance").attributes}
        return values[(a, b)]

    # ---- domain ----------------------------------------------------------------------------

    def test_domain_name_types_predicates_functions_operators(self):
        self.assertEqual(self.srv["name"]().domain_name, "kb_test")
        types = self.srv["types"]()
        self.assertEqual(dict(zip(types.types, types.super_types)),
                         {"location": "object", "robot": "object", "part": "object",
                          "bin": "location", "box": "location"})
        predicates = {p.name: [(kv.key, kv.value) for kv in p.typed_parameters]
                      for p in self.srv["predicates"]().items}
        self.assertEqual(predicates["robot_at"], [("r", "robot"), ("l", "location")])
        self.assertEqual(len(predicates), 5)
        self.assertEqual(sorted(f.name for f in self.srv["functions_decl"]().items),
                         ["distance", "parts_in", "total_moves"])
        self.assertEqual(sorted(o.name for o in self.srv["operators"]().operators),
                         ["go_home", "move", "pick", "place"])

    def test_operator_details_case_insensitive_and_unknown_name_answers_empty(self):
        op = self.srv["operator_details"]("PLACE").op
        self.assertEqual(op.formula.name, "place")
        self.assertEqual([f.name for f in op.over_all_simple_condition], ["robot_at"])
        self.assertEqual(op.at_start_comparison[0].comparison_type, DomainInequality.LESS)
        self.assertEqual([a.LHS.name for a in op.at_end_assign_effects], ["parts_in"])
        plain = self.srv["operator_details"]("go_home").op
        self.assertEqual([f.name for f in plain.at_start_add_effects], ["robot_at"])
        self.assertEqual(self.srv["operator_details"]("fly").op.formula.name, "")

    def test_predicate_details_and_sensed_predicates(self):
        details = self.srv["predicate_details"]("Part_At")
        self.assertEqual(details.predicate.name, "part_at")
        self.assertFalse(details.is_sensed)
        self.assertTrue(self.srv["sensed"]("part_at", True).success)
        self.addCleanup(self.srv["sensed"], "part_at", False)
        self.assertTrue(self.srv["predicate_details"]("part_at").is_sensed)
        self.assertFalse(self.srv["sensed"]("flying", True).success)

    # ---- state -----------------------------------------------------------------------------

    def test_state_instances_propositions_functions_goals_metric(self):
        self.assertEqual(list(self.srv["instances"]("bin", False, False).instances), ["bin1", "bin2"])
        self.assertEqual(sorted(self.srv["instances"]("location", True, True).instances),
                         ["bin1", "bin2", "box1", "home"])
        self.assertEqual(sorted(map(str, self.facts("part_at"))),
                         ["(part_at p1 bin1)", "(part_at p2 bin2)"])
        self.assertEqual(len(self.srv["functions"]("distance").attributes), 9)
        goals = [convert.knowledge_from_msg(k, as_goal=True) for k in self.srv["goals"]("").attributes]
        self.assertEqual(goals, [Fact("part_at", ("p1", "box1")), Fact("part_at", ("p2", "box1")),
                                 Fact("holding", ("ur10", "p1"), True),
                                 Inequality(Comparison(">=", FluentRef("parts_in", ("box1",)), Num(2)))])
        metric = self.srv["metric"]().metric
        self.assertEqual((metric.knowledge_type, metric.optimization),
                         (KnowledgeItem.EXPRESSION, "minimize"))
        self.assertEqual([t.special_type for t in metric.expr.tokens], [ExprBase.TOTAL_TIME])

    def test_timed_knowledge_from_the_problem_is_pending_then_applied_by_the_timer(self):
        timed = [convert.timed_from_msg(k) for k in self.srv["timed"]("free").attributes]
        self.assertEqual([t.item for t in timed], [Fact("free", ("ur10",), True)])
        self.assertGreater(timed[0].time_s, rospy.get_time() + 1000)
        # (at 2 (open box1)) of the problem file becomes true 2 s after the KB started
        self.assertTrue(wait_for(lambda: Fact("open", ("box1",)) in self.facts("open"), TIMEOUT_S))
        self.assertEqual(self.srv["timed"]("open").attributes, [])

    def test_timed_literal_added_by_update_is_applied_when_due(self):
        item = fact_msg("holding", "ur10", "p2")
        item.initial_time = rospy.Time.now() + rospy.Duration(0.3)
        self.assertTrue(self.update(ADD, item))
        self.addCleanup(self.update, REMOVE, fact_msg("holding", "ur10", "p2"))
        self.assertTrue(wait_for(lambda: Fact("holding", ("ur10", "p2")) in self.facts("holding"), TIMEOUT_S))

    # ---- updates ---------------------------------------------------------------------------

    def test_single_update_publishes_status_update(self):
        received = threading.Event()
        clients: List[str] = []

        def on_status(msg: StatusUpdate) -> None:
            clients.append(msg.last_update_client)
            received.set()
        subscriber = rospy.Subscriber(KB + "status/update", StatusUpdate, on_status)
        self.addCleanup(subscriber.unregister)
        self.assertTrue(wait_for(lambda: subscriber.get_num_connections() > 0, TIMEOUT_S))
        self.assertTrue(self.update(ADD, instance_msg("robot", "Martin")))
        self.addCleanup(self.update, REMOVE, instance_msg("robot", "martin"))
        self.assertTrue(received.wait(TIMEOUT_S))
        self.assertIn(rospy.get_name(), clients)
        self.assertIn("martin", self.srv["instances"]("robot", False, False).instances)

    def test_bad_update_answers_false_and_leaves_the_state_unchanged(self):
        before = self.state()
        self.assertFalse(self.update(ADD, fact_msg("flying", "ur10")))
        self.assertFalse(self.update(ADD, fact_msg("free", "ur10", "p1")))  # arity
        self.assertFalse(self.update(ADD, fact_msg("free", "p1")))  # wrong type
        self.assertFalse(self.update(ADD, fact_msg("free", "nobody")))  # unknown instance
        self.assertFalse(self.update(ADD_GOAL, fact_msg("part_at", "p1")))
        request = KnowledgeUpdateServiceArrayRequest(
            update_type=[ADD, ADD],
            knowledge=[instance_msg("part", "p7"), fact_msg("part_at", "p7", "mars")])
        self.assertFalse(self.srv["update_array"](request).success)  # atomic: p7 not added
        self.assertEqual(self.state(), before)

    def test_update_array_applies_everything(self):
        request = KnowledgeUpdateServiceArrayRequest(
            update_type=[ADD, ADD],
            knowledge=[instance_msg("part", "p8"), fact_msg("part_at", "p8", "bin1")])
        self.assertTrue(self.srv["update_array"](request).success)
        self.addCleanup(self.update, REMOVE, instance_msg("part", "p8"))
        self.assertIn(Fact("part_at", ("p8", "bin1")), self.facts("part_at"))

    def test_scale_up_multiplies_and_scale_down_divides(self):
        item = convert.knowledge_to_msg(FunctionValue("distance", ("bin1", "bin2"), 3.0, "scale-up"))
        self.assertTrue(self.update(ADD, item))
        self.assertEqual(self.distance("bin1", "bin2"), 3.0)
        item.assign_op = KnowledgeItem.AP_SCALE_DOWN
        self.assertTrue(self.update(ADD, item))
        self.assertEqual(self.distance("bin1", "bin2"), 1.0)

    def test_query_state_instances_are_case_insensitive(self):
        response = self.srv["query"]([instance_msg("", "UR10"), instance_msg("location", "Home"),
                                      instance_msg("", "Jonas")])
        self.assertEqual(list(response.results), [True, True, False])
        self.assertFalse(response.all_true)
        self.assertEqual([k.instance_name for k in response.false_knowledge], ["Jonas"])

    def test_query_state_facts_functions_and_inequalities(self):
        items = [fact_msg("ROBOT_AT", "ur10", "HOME"),
                 fact_msg("robot_at", "ur10", "bin1", negative=True),
                 convert.knowledge_to_msg(FunctionValue("distance", ("home", "bin1"), 2.0)),
                 convert.knowledge_to_msg(FunctionValue("distance", ("home", "bin1"), 7.0)),
                 convert.knowledge_to_msg(Inequality(Comparison(
                     "<", FluentRef("parts_in", ("box1",)), Num(4))))]
        self.assertEqual(list(self.srv["query"](items).results), [True, True, True, False, True])

    def test_clear_empties_the_knowledge_base(self):
        self.srv["scratch_clear"]()
        self.assertEqual(list(self.srv["scratch_instances"]("", False, False).instances), [])
        self.assertEqual(self.srv["scratch_goals"]("").attributes, [])
        self.assertNotEqual(self.srv["scratch_metric"]().metric.knowledge_type,
                            KnowledgeItem.EXPRESSION)
        self.assertEqual(list(self.srv["scratch_instances"]("", True, False).instances), ["home"])

    # ---- problem interface -----------------------------------------------------------------

    def test_generated_problem_reparses_to_the_same_objects_facts_and_goals(self):
        self.assertTrue(wait_for(lambda: Fact("open", ("box1",)) in self.facts("open"), TIMEOUT_S))
        response = self.srv["generate_params"](problem_path="", problem_string_response=True)
        self.assertTrue(response.problem_generated)
        problem = parse_problem(response.problem_string, self.domain)
        self.assertEqual(sorted(problem.objects), sorted(self.problem.objects))
        self.assertEqual(set(problem.init_facts),
                         set(self.problem.init_facts) | {Atom("open", ("box1",))})
        self.assertEqual(problem.init_fluents, self.problem.init_fluents)
        self.assertEqual(problem.goal, self.problem.goal)
        self.assertEqual(problem.metric, self.problem.metric)
        published = rospy.wait_for_message(PI + "problem_instance", String, TIMEOUT_S)
        self.assertEqual(published.data, response.problem_string)

    def test_formula_goal_reaches_the_generated_problem(self):
        goal = convert.knowledge_to_msg(FormulaGoal("(or (free ur10) (holding ur10 p2))"))
        self.assertTrue(self.update(ADD_GOAL, goal))
        self.addCleanup(self.update, REMOVE_GOAL, goal)
        response = self.srv["generate_params"](problem_path="", problem_string_response=True)
        self.assertIn("    (or (free ur10) (holding ur10 p2))\n))", response.problem_string)

    def test_problem_generation_server_writes_the_problem_path(self):
        out = Path(self.problem_out)
        if out.exists():
            out.unlink()
        self.srv["generate"]()
        self.assertTrue(out.exists())
        problem = parse_problem(out.read_text(), self.domain)
        self.assertEqual(problem.name, "task")
        self.assertEqual(sorted(problem.objects), sorted(self.problem.objects))

    # ---- startup failures ------------------------------------------------------------------

    def run_kb(self, *args: str) -> subprocess.CompletedProcess:
        script = os.path.join(rospkg.RosPack().get_path(PKG), "scripts", "knowledge_base")
        return subprocess.run([sys.executable, script, *args], capture_output=True, text=True,
                              timeout=TIMEOUT_S)

    def test_missing_or_unparsable_domain_is_fatal_with_exit_code_1(self):
        missing = self.run_kb("__name:=kb_without_domain")
        self.assertEqual(missing.returncode, 1)
        self.assertIn("parameter ~domain_path = '': is required", missing.stdout + missing.stderr)
        self.assertNotIn("Traceback", missing.stdout + missing.stderr)
        broken = self.run_kb("__name:=kb_broken_domain", "_domain_path:=/nonexistent/domain.pddl")
        self.assertEqual(broken.returncode, 1)
        self.assertIn("/nonexistent/domain.pddl", broken.stdout + broken.stderr)
        self.assertNotIn("Traceback", broken.stdout + broken.stderr)


if __name__ == "__main__":
    rostest.rosrun(PKG, "test_knowledge_base", TestKnowledgeBase)
