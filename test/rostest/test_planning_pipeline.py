#!/usr/bin/env python3
"""rostest: the planning loop drives the paper's problem to the goal with simulated actions."""
import sys
import tempfile
import threading
import unittest
from pathlib import Path

import rospy
import rostest
from std_msgs.msg import String
from std_srvs.srv import Empty, Trigger

from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback, EsterelPlan
from agile_cell.planning.knowledge import Fact, Update, UpdateType
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.pddl.validator import validate_plan
from agile_cell.planning.plan import parse_plan_text
from rosplan_dispatch_msgs.srv import DispatchService, ParsingService, PlanningService, ProblemService
from rosplan_knowledge_msgs.srv import GetAttributeService

sys.path.insert(0, str(Path(__file__).resolve().parent))
from planning_test_support import (DISPATCHER, KB, LOOP, Recorder, cycle_recorder, describe_cycles,  # noqa: E402
                                   feedback_recorder, kb_goals_hold, push_updates, run_finished)
from rostest_support import wait_for  # noqa: E402
from agile_cell.node_init import init_rospy  # noqa: E402

RUN_TIMEOUT_S = 45.0


def action_node_lines(dot: str) -> list:
    return [line for line in dot.splitlines() if "_start\\n" in line or "_end\\n" in line]


def all_completed(dot: str) -> bool:
    lines = action_node_lines(dot)
    return bool(lines) and all("darkolivegreen" in line for line in lines)


class TestPlanningPipeline(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_planning_pipeline")
        cls.domain = load_domain(rospy.get_param("~domain_path"))
        cls.problem = load_problem(rospy.get_param("~problem_path"), cls.domain)
        cls.output_dir = Path(rospy.get_param("~output_dir"))
        cls.cycles = cycle_recorder()
        cls.feedback = feedback_recorder()
        cls.plans = Recorder("/rosplan_parsing_interface/complete_plan", EsterelPlan)
        cls.graphs = Recorder("/rosplan_plan_dispatcher/plan_graph", String)
        rospy.wait_for_service(LOOP + "start", 30.0)
        start = rospy.ServiceProxy(LOOP + "start", Trigger)
        cls.dispatches = Recorder(DISPATCHER + "action_dispatch", ActionDispatch)
        cls.first_start = start()
        cls.second_start = start()
        cls.busy_answer = None
        # the loop's own dispatch_plan is running once the dispatcher has sent an action (the phase
        # "dispatching" is reported just before the loop calls it: probing then could win the race)
        if wait_for(lambda: bool(cls.dispatches.messages), RUN_TIMEOUT_S):
            cls.busy_answer = rospy.ServiceProxy(DISPATCHER + "dispatch_plan", DispatchService)()
        cls.finished = wait_for(lambda: run_finished(cls.cycles) is not None, RUN_TIMEOUT_S)
        cls.goals_held = cls.finished and kb_goals_hold()
        wait_for(lambda: cls.plans.last() is not None and cls.graphs.last() is not None
                 and all_completed(cls.graphs.last().data), 5.0)
        cls.run_plan, cls.run_graph, cls.run_graph_count = cls.plans.last(), cls.graphs.last(), len(cls.graphs.messages)
        cls.cancel = cls.cancel_a_dispatch() if cls.finished else None

    @classmethod
    def cancel_a_dispatch(cls) -> dict:
        """New goals, the four services by hand, then cancel_dispatch while the first action runs."""
        work = Path(tempfile.mkdtemp(prefix="agile_cell_cancel_"))
        goals = [Update(UpdateType.ADD_GOAL, Fact("is_in", (disk, "shippingbox1"))) for disk in ("disk13", "disk14")]
        push_updates(goals)
        rospy.ServiceProxy("/rosplan_problem_interface/problem_generation_server_params", ProblemService)(
            problem_path=str(work / "problem.pddl"), problem_string_response=False)
        found = rospy.ServiceProxy("/rosplan_planner_interface/planning_server_params", PlanningService)(
            domain_path="", problem_path=str(work / "problem.pddl"), data_path=str(work) + "/", planner_command="",
            use_problem_topic=False).plan_found
        before = len(cls.plans.messages)
        parsed = found and rospy.ServiceProxy("/rosplan_parsing_interface/parse_plan_from_file", ParsingService)(
            plan_path=str(work / "plan.pddl")).plan_parsed
        outcome = {"found": found, "parsed": parsed, "response": None}
        if not parsed:
            return outcome
        wait_for(lambda: len(cls.plans.messages) > before, 5.0)
        plan_id = cls.plans.last().nodes[-1].action.plan_id
        outcome["plan_id"] = plan_id

        def dispatch() -> None:
            outcome["response"] = rospy.ServiceProxy(DISPATCHER + "dispatch_plan", DispatchService)()
        thread = threading.Thread(target=dispatch)
        thread.start()
        outcome["enabled"] = wait_for(lambda: any(m.plan_id == plan_id and m.status == ActionFeedback.ACTION_ENABLED
                                                  for m in cls.feedback.messages), 10.0)
        rospy.ServiceProxy(DISPATCHER + "cancel_dispatch", Empty)()
        thread.join(15.0)
        return outcome

    def test_the_loop_reaches_the_goal_in_one_cycle(self):
        self.assertTrue(self.first_start.success, self.first_start.message)
        self.assertFalse(self.second_start.success)
        self.assertTrue(self.finished, "no end of run: " + describe_cycles(self.cycles))
        final = run_finished(self.cycles)
        self.assertEqual(final.phase, "done", describe_cycles(self.cycles))
        self.assertTrue(final.goal_achieved and final.dispatch_success and final.plan_found)
        self.assertEqual(final.cycle, 0, describe_cycles(self.cycles))
        self.assertGreater(final.plan_makespan_s, 0.0)
        phases = [m.phase for m in self.cycles.messages]
        self.assertEqual(phases[:4], ["generating", "planning", "parsing", "dispatching"])

    def test_dispatch_plan_while_dispatching_answers_busy(self):
        self.assertIsNotNone(self.busy_answer)
        self.assertFalse(self.busy_answer.success)

    def test_cancel_dispatch_cancels_the_running_actions(self):
        self.assertTrue(self.cancel and self.cancel["parsed"], self.cancel)
        self.assertTrue(self.cancel["enabled"])
        response = self.cancel["response"]
        self.assertIsNotNone(response, "dispatch_plan did not return after cancel_dispatch")
        self.assertFalse(response.success or response.goal_achieved)
        plan_id = self.cancel["plan_id"]
        cancels = [m for m in self.dispatches.messages if m.name == "cancel_action" and m.plan_id == plan_id]
        self.assertTrue(cancels)
        acknowledged = {m.action_id for m in self.feedback.messages if m.plan_id == plan_id
                        and m.status == ActionFeedback.ACTION_FAILED
                        and [kv.value for kv in m.information] == ["cancelled"]}
        self.assertEqual(acknowledged, {m.action_id for m in cancels})
        # the simulated actions undo a cancelled action's start effects: the arm is at exactly one place
        ur_at = rospy.ServiceProxy(KB + "state/propositions", GetAttributeService)(predicate_name="ur_at").attributes
        self.assertEqual(len([f for f in ur_at if not f.is_negative]), 1)

    def test_the_kb_held_the_goals_after_the_run(self):
        self.assertTrue(self.finished)
        self.assertTrue(self.goals_held)

    def test_every_planned_action_was_enabled_then_succeeded(self):
        self.assertTrue(self.finished)
        plan = self.run_plan
        self.assertIsNotNone(plan)
        action_ids = {n.action.action_id for n in plan.nodes if n.node_type != n.PLAN_START}
        plan_id = plan.nodes[-1].action.plan_id
        self.assertGreater(len(action_ids), 10)
        ours = [m for m in self.feedback.messages if m.plan_id == plan_id]
        succeeded = {m.action_id for m in ours if m.status == ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE}
        enabled = {m.action_id for m in ours if m.status == ActionFeedback.ACTION_ENABLED}
        self.assertEqual(succeeded, action_ids)
        self.assertEqual(enabled, action_ids)
        self.assertFalse([m for m in ours if m.status == ActionFeedback.ACTION_FAILED])

    def test_the_plan_graph_shows_every_node_completed(self):
        self.assertTrue(self.finished)
        self.assertIsNotNone(self.run_graph)
        self.assertTrue(all_completed(self.run_graph.data), self.run_graph.data[:500])
        self.assertGreater(self.run_graph_count, 2)  # republished on state changes

    def test_the_saved_plan_is_valid_for_the_problem(self):
        self.assertTrue(self.finished)
        self.assertTrue((self.output_dir / "problem.pddl").is_file())
        plan = parse_plan_text((self.output_dir / "plan.pddl").read_text())
        steps = [(a.start_s, a.name, a.args, a.duration_s) for a in plan.actions]
        result = validate_plan(self.domain, self.problem, steps, epsilon_s=0.001)
        self.assertTrue(result.valid, result.reason)
        self.assertAlmostEqual(plan.makespan, run_finished(self.cycles).plan_makespan_s, places=3)


if __name__ == "__main__":
    rostest.rosrun("agile_cell", "test_planning_pipeline", TestPlanningPipeline, sys.argv)
