"""What interrupts a run of the planning loop, and when the node cancels the dispatch (pure)."""
from __future__ import annotations

from pathlib import Path

from agile_cell.planning.planning_loop import CycleReport, cycle_line, no_plan_diagnosis, plan_makespan_s
from agile_cell.planning.run_interrupts import GoalChange, Reaction, RunInterrupts

ROOT = Path(__file__).resolve().parents[2]
OLD, NEW = frozenset({"(shipped box_0)"}), frozenset({"(shipped box_0)", "(shipped box_1)"})


def running(autostart: bool = True) -> RunInterrupts:
    interrupts = RunInterrupts(autostart)
    interrupts.start_run()
    interrupts.begin_cycle(OLD)
    return interrupts


def test_changed_goals_interrupt_the_cycle_once_and_cancel_a_running_dispatch():
    interrupts = running()
    assert interrupts.wants_goals()
    assert interrupts.on_goals(OLD) == Reaction()
    assert not interrupts.set_dispatching(True)
    assert interrupts.on_goals(NEW) == Reaction(GoalChange.DURING_CYCLE, cancel=True)
    assert interrupts.goals_changed
    assert interrupts.on_goals(NEW) == Reaction()
    assert interrupts.on_goals(None) == Reaction()


def test_a_dispatch_of_an_outdated_cycle_is_cancelled_as_it_starts():
    interrupts = running()
    assert interrupts.on_goals(NEW) == Reaction(GoalChange.DURING_CYCLE, cancel=False)
    assert interrupts.set_dispatching(True)
    interrupts.begin_cycle(NEW)
    assert not interrupts.goals_changed and not interrupts.set_dispatching(True)


def test_new_goals_after_a_run_start_another_with_autostart_only():
    for autostart in (True, False):
        interrupts = RunInterrupts(autostart)
        assert not interrupts.wants_goals()
        interrupts.last_run_goals = OLD
        assert interrupts.wants_goals() is autostart
        expected = GoalChange.NEW_RUN if autostart else GoalChange.NONE
        assert interrupts.on_goals(NEW).change is expected
        assert interrupts.on_goals(OLD).change is GoalChange.NONE
        assert interrupts.on_goals(frozenset()).change is GoalChange.NONE


def test_a_world_change_the_plan_relies_on_interrupts_a_running_cycle_once():
    idle = RunInterrupts(True)
    assert idle.on_world_change(True) is None
    interrupts = running()
    assert interrupts.on_world_change(False) is None
    interrupts.set_dispatching(True)
    assert interrupts.on_world_change(True) == Reaction(cancel=True) and interrupts.world_changed
    assert interrupts.on_world_change(True) is None
    interrupts.end_run()
    assert not interrupts.running and interrupts.cycle_goals is None


def test_the_first_action_failure_of_a_dispatch_says_why_it_failed():
    interrupts = running()
    interrupts.on_action_failure(3, "not dispatching yet")
    assert interrupts.failure == "" and not interrupts.action_failed
    interrupts.set_dispatching(True)
    interrupts.on_action_failure(4, "cancelled")
    assert not interrupts.action_failed
    interrupts.on_action_failure(5, "")
    interrupts.on_action_failure(6, "later")
    assert interrupts.failure == "action 5: failed" and interrupts.action_failed
    interrupts.set_dispatching(False)
    assert interrupts.action_failed
    interrupts.set_dispatching(True)
    assert not interrupts.action_failed


def test_cycle_lines_and_plan_texts():
    found = CycleReport(2, "parsing", plan_found=True, plan_makespan_s=40.0, planning_time_s=1.5)
    assert cycle_line(found) == "cycle 2 parsing (plan makespan 40.000 s, planned in 1.50 s)"
    assert cycle_line(CycleReport(3, "failed", message="no plan")) == "cycle 3 failed: no plan"
    assert plan_makespan_s("0.000: (move a b) [2.000]\n2.000: (pick b) [1.000]\n") == 3.0
    assert plan_makespan_s("not a plan") == 0.0


def test_no_diagnosis_without_a_domain_or_a_problem(tmp_path):
    assert no_plan_diagnosis("", tmp_path / "problem.pddl") == ""
    assert no_plan_diagnosis(str(ROOT / "pddl" / "domain.pddl"), tmp_path / "missing.pddl") == ""
    broken = tmp_path / "problem.pddl"
    broken.write_text("(define (problem p")
    assert no_plan_diagnosis(str(ROOT / "pddl" / "domain.pddl"), broken).startswith(" (no diagnosis: ")
