"""The plan-execute-replan loop logic with scripted steps."""
from __future__ import annotations

from typing import List

import pytest

from agile_cell.planning.outcomes import ReplanCause
from agile_cell.planning.planning_loop import (DispatchOutcome, LoopStepError, PeerLostError, PlanningLoop, PlanOutcome,
                                               node_of_service,
                                               PHASE_DISPATCHING, PHASE_DONE, PHASE_FAILED, PHASE_GENERATING)


class ScriptedSteps:
    """Steps whose outcomes come from lists (one entry per call)."""

    def __init__(self, goal_holds=(False,), plans=(PlanOutcome(True, 10.0, 1.0),),
                 dispatches=(DispatchOutcome(True, True),), parse_errors=(), problems=(None,)):
        self.goal_answers = list(goal_holds)
        self.plans = list(plans)
        self.dispatches = list(dispatches)
        self.parse_errors = list(parse_errors)
        self.problems = list(problems)
        self.calls: List[str] = []

    @staticmethod
    def _next(items):
        return items.pop(0) if len(items) > 1 else items[0]

    def goal_holds(self):
        self.calls.append("goal")
        return self._next(self.goal_answers)

    def generate(self):
        self.calls.append("generate")
        return self._next(self.problems)

    def plan(self):
        self.calls.append("plan")
        return self._next(self.plans)

    def parse(self):
        self.calls.append("parse")
        if self.parse_errors and self.parse_errors.pop(0):
            raise LoopStepError("parse failed")

    def dispatch(self):
        self.calls.append("dispatch")
        outcome = self._next(self.dispatches)
        if isinstance(outcome, Exception):
            raise outcome
        return outcome


def run(steps, **kwargs):
    reports = []
    outcome = PlanningLoop(steps, report=reports.append, **kwargs).run()
    return outcome, reports


def test_one_cycle_reaches_the_goal():
    steps = ScriptedSteps()
    outcome, reports = run(steps)
    assert outcome.goal_achieved and outcome.cycles == 1 and outcome.replans == 0
    assert steps.calls == ["goal", "generate", "plan", "parse", "dispatch"]
    assert [r.phase for r in reports] == [PHASE_GENERATING, "planning", "parsing", PHASE_DISPATCHING, PHASE_DONE]
    assert reports[-1].plan_found and reports[-1].plan_makespan_s == 10.0 and reports[-1].goal_achieved


def test_a_goal_that_already_holds_needs_no_plan():
    steps = ScriptedSteps(goal_holds=(True,))
    outcome, reports = run(steps)
    assert outcome.goal_achieved and steps.calls == ["goal"] and reports[-1].phase == PHASE_DONE


def test_a_failed_dispatch_is_followed_by_a_replan():
    steps = ScriptedSteps(dispatches=(DispatchOutcome(False, False, "action 3 failed"), DispatchOutcome(True, True)))
    outcome, reports = run(steps)
    assert outcome.goal_achieved and outcome.cycles == 2 and outcome.replans == 1
    failed = [r for r in reports if r.phase == PHASE_FAILED]
    assert len(failed) == 1 and failed[0].cycle == 0 and "action 3 failed" in failed[0].message
    assert reports[-1].cycle == 1 and reports[-1].phase == PHASE_DONE


def test_no_plan_replans_until_max_replans_then_gives_up():
    steps = ScriptedSteps(plans=(PlanOutcome(False, message="unsolvable"),))
    outcome, reports = run(steps, max_replans=2)
    assert not outcome.goal_achieved and outcome.cycles == 3 and outcome.replans == 2
    assert steps.calls.count("plan") == 3 and "dispatch" not in steps.calls
    assert "giving up" in reports[-1].message and reports[-1].phase == PHASE_FAILED
    assert reports[-1].gave_up and not reports[-1].replanning
    assert [r.replanning for r in reports if r.phase == PHASE_FAILED] == [True, True, False]


def test_no_plan_is_followed_by_a_resense_before_the_replan():
    steps = ScriptedSteps(plans=(PlanOutcome(False, message="goals unreachable"), PlanOutcome(True, 10.0, 1.0)))
    resensed = []
    outcome, _ = run(steps, resense=lambda: resensed.append(len(steps.calls)))
    assert outcome.goal_achieved and outcome.replans == 1
    assert resensed == [3]                     # after goal, generate, plan; before the next cycle
    assert steps.calls[3:] == ["goal", "generate", "plan", "parse", "dispatch"]


def test_the_same_problem_without_a_plan_after_a_resense_ends_the_run_at_once():
    resensed = []
    steps = ScriptedSteps(plans=(PlanOutcome(False, message="goal unreachable"),), problems=("(define a)",))
    outcome, reports = run(steps, max_replans=10, resense=lambda: resensed.append(1))
    assert not outcome.goal_achieved and outcome.replans == 1 and len(resensed) == 1
    assert reports[-1].gave_up and "same as the last one without a plan" in reports[-1].message


def test_a_changed_problem_after_a_resense_is_planned_again():
    steps = ScriptedSteps(plans=(PlanOutcome(False), PlanOutcome(True, 5.0, 1.0)), problems=("(define a)", "(define b)"))
    outcome, _ = run(steps, max_replans=10, resense=lambda: None)
    assert outcome.goal_achieved and outcome.replans == 1


def test_a_failed_dispatch_needs_no_resense_from_the_loop():
    """The action interfaces re-sense after a failure themselves; the loop adds no second round."""
    steps = ScriptedSteps(dispatches=(DispatchOutcome(False, False, "action 3 failed"), DispatchOutcome(True, True)))
    outcome, _ = run(steps, resense=lambda: pytest.fail("no re-sense expected"))
    assert outcome.goal_achieved


def test_a_failed_resense_does_not_end_the_run():
    def broken():
        raise LoopStepError("resense service gone")
    steps = ScriptedSteps(plans=(PlanOutcome(False), PlanOutcome(True, 10.0, 1.0)))
    outcome, _ = run(steps, resense=broken)
    assert outcome.goal_achieved and outcome.replans == 1


def test_step_errors_fail_the_cycle_not_the_loop():
    steps = ScriptedSteps(parse_errors=(True, False))
    outcome, _ = run(steps)
    assert outcome.goal_achieved and outcome.replans == 1


def test_executed_plan_without_the_goal_is_replanned():
    steps = ScriptedSteps(dispatches=(DispatchOutcome(True, False), DispatchOutcome(True, True)))
    outcome, reports = run(steps)
    assert outcome.goal_achieved and outcome.replans == 1
    assert "goal does not hold" in [r for r in reports if r.phase == PHASE_FAILED][0].message


def _changed_during_the_first_dispatch(steps: ScriptedSteps):
    """As the nodes' flags (goals changed, world changed): true from the change during the first
    dispatch until the next cycle begins."""
    return lambda: steps.calls.count("goal") == 1 and "dispatch" in steps.calls


def test_changed_goals_start_a_new_cycle_that_is_not_a_replan():
    steps = ScriptedSteps(dispatches=(DispatchOutcome(False, False), DispatchOutcome(True, True)))
    outcome, _ = run(steps, max_replans=0, goals_changed=_changed_during_the_first_dispatch(steps))
    assert outcome.goal_achieved and outcome.cycles == 2 and outcome.replans == 0


def test_stop_ends_the_run():
    outcome, _ = run(ScriptedSteps(), should_stop=lambda: True)
    assert outcome.stopped and not outcome.goal_achieved


def test_negative_max_replans_is_rejected():
    with pytest.raises(ValueError):
        PlanningLoop(ScriptedSteps(), max_replans=-1)


# ---- a peer that dies (a node behind a step's service) ----------------------------------------

class PeerDiesOnce(ScriptedSteps):
    def __init__(self, lost_at: str, **kwargs):
        super().__init__(**kwargs)
        self.lost_at = lost_at

    def plan(self):
        if self.lost_at == "plan":
            self.lost_at = ""
            self.calls.append("plan")
            raise PeerLostError("/rosplan_planner_interface/planning_server_params", "connection refused")
        return super().plan()


def test_a_lost_peer_that_comes_back_costs_no_replan():
    steps = PeerDiesOnce("plan")
    waited, resensed = [], []
    outcome, reports = run(steps, max_replans=0, wait_for_peer=lambda s: waited.append(s) or True,
                           resense=lambda: resensed.append(1))
    assert outcome.goal_achieved and outcome.replans == 0 and outcome.cycles == 2
    assert waited == ["/rosplan_planner_interface/planning_server_params"] and resensed == [1]
    failed = [r for r in reports if r.phase == PHASE_FAILED]
    assert len(failed) == 1 and not failed[0].replanning and not failed[0].gave_up
    assert "/rosplan_planner_interface is back" in failed[0].message


def test_a_lost_peer_that_does_not_come_back_ends_the_run_naming_the_node():
    steps = PeerDiesOnce("plan")
    outcome, reports = run(steps, max_replans=10, wait_for_peer=lambda s: False)
    assert not outcome.goal_achieved and outcome.replans == 0
    assert reports[-1].gave_up and "/rosplan_planner_interface did not come back" in reports[-1].message


def test_a_peer_lost_again_and_again_ends_the_run():
    class AlwaysLost(ScriptedSteps):
        def dispatch(self):
            raise PeerLostError("/rosplan_plan_dispatcher/dispatch_plan", "gone")
    outcome, reports = run(AlwaysLost(), max_replans=10, wait_for_peer=lambda s: True, max_peer_losses=3)
    assert not outcome.goal_achieved and outcome.cycles == 4
    assert reports[-1].gave_up and "lost too often" in reports[-1].message


def test_the_node_of_a_service_follows_rosplans_naming():
    assert node_of_service("/rosplan_planner_interface/planning_server") == "/rosplan_planner_interface"
    assert node_of_service("/a/b/c") == "/a/b"


# ---- the typed cause of each replan (PlanningCycle.cause, kpi.json replan_causes) ---------------

def failed_causes(reports):
    return [r.cause for r in reports if r.phase == PHASE_FAILED]


@pytest.mark.parametrize("dispatch, cause", [
    (DispatchOutcome(False, False, "action 3: not attached", action_failed=True), ReplanCause.ACTION_FAILED),
    (DispatchOutcome(False, False, "timed out"), ReplanCause.DISPATCH_FAILED),
    (DispatchOutcome(True, False), ReplanCause.GOAL_NOT_ACHIEVED),
])
def test_a_replan_after_a_dispatch_names_its_cause(dispatch, cause):
    outcome, reports = run(ScriptedSteps(dispatches=(dispatch, DispatchOutcome(True, True))))
    assert outcome.goal_achieved and failed_causes(reports) == [cause]


def test_a_replan_after_no_plan_names_it():
    _, reports = run(ScriptedSteps(plans=(PlanOutcome(False), PlanOutcome(True, 5.0, 0.5)), problems=("a", "b")))
    assert failed_causes(reports) == [ReplanCause.NO_PLAN]


def test_a_failed_parse_is_a_step_failure():
    _, reports = run(ScriptedSteps(parse_errors=(True, False)))
    assert failed_causes(reports) == [ReplanCause.STEP_FAILED]


def test_changed_goals_override_the_dispatch_failure_they_caused():
    steps = ScriptedSteps(dispatches=(DispatchOutcome(False, False, action_failed=True), DispatchOutcome(True, True)))
    _, reports = run(steps, goals_changed=_changed_during_the_first_dispatch(steps))
    assert failed_causes(reports) == [ReplanCause.GOALS_CHANGED]


def test_a_change_of_the_sensed_world_the_plan_relies_on_starts_a_new_cycle_not_a_replan():
    steps = ScriptedSteps(dispatches=(DispatchOutcome(False, False), DispatchOutcome(True, True)))
    outcome, reports = run(steps, max_replans=0, world_changed=_changed_during_the_first_dispatch(steps))
    assert outcome.goal_achieved and outcome.cycles == 2 and outcome.replans == 0
    assert failed_causes(reports) == [ReplanCause.WORLD_CHANGED]


def test_a_lost_peer_is_its_own_cause():
    _, reports = run(PeerDiesOnce("plan"), wait_for_peer=lambda s: True)
    assert failed_causes(reports) == [ReplanCause.PEER_LOST]


def test_reports_of_a_cycle_that_succeeds_carry_no_cause():
    _, reports = run(ScriptedSteps())
    assert all(r.cause is None for r in reports)
