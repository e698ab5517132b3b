"""The demo supervisor's view of a trial (pure): console lines and the KPI report they feed."""
from __future__ import annotations

import math
from types import SimpleNamespace

from agile_cell.actions.demo.kpi import KpiReport
from agile_cell.actions.demo.progress import TrialProgress, summary_lines
from agile_cell.actions.orders import OrderSpec, ProductSpec, ShipmentSpec
from agile_cell.planning.dispatch import ACTION_FAILED, ACTION_SUCCEEDED_TO_GOAL_STATE

UPRIGHT = (0.0, 0.0, 0.0, 1.0)


def cycle(phase, number=1, **fields):
    values = dict(cycle=number, phase=phase, plan_found=False, plan_makespan_s=0.0, planning_time_s=0.0,
                  message="", replanning=False, gave_up=False, cause="")
    values.update(fields)
    return SimpleNamespace(**values)


def order(order_id):
    products = (ProductSpec("gear_part", (0.0, 0.0, 0.0), UPRIGHT), ProductSpec("disk_part", (0.1, 0.0, 0.0), UPRIGHT))
    return OrderSpec(order_id, (ShipmentSpec(f"{order_id}_shipment_0", products),))


def test_the_competition_going_is_noted_once_with_its_sim_time():
    progress = TrialProgress(KpiReport())
    assert progress.on_state("init", 1.0) == ("competition state: init", False)
    assert progress.on_state("init", 2.0) == (None, False)
    assert progress.on_state("go", 3.0) == ("competition state: go", True) and progress.go_time_s == 3.0
    assert not progress.ended
    progress.on_state("done", 9.0)
    assert progress.ended


def test_an_order_announced_again_is_shown_once():
    progress = TrialProgress(KpiReport())
    assert progress.on_order(order("order_0"), 1.0) == \
        "order order_0: order_0_shipment_0 (2 products: disk_part, gear_part)"
    assert progress.on_order(order("order_0"), 1.5) is None


def test_actions_are_timed_from_dispatch_to_their_end():
    report = KpiReport()
    progress = TrialProgress(report)
    assert progress.on_dispatch("ur_move", ["ur10", "a", "b"], 1, 0, 2.0, 10.0, since_launch_s=4.25) == \
        "dispatch #0 (ur_move ur10 a b) [2.00 s]"
    assert progress.on_dispatch("ur_pick", ["ur10"], 1, 1, 3.0, 11.0, since_launch_s=9.0) is not None
    assert report.startup_s == 4.25
    assert progress.on_dispatch("cancel_action", [], 1, 1, 0.0, 12.0, 9.0) is None
    done = progress.on_feedback(1, 0, ACTION_SUCCEEDED_TO_GOAL_STATE, "", 12.5)
    assert done.startswith("done     #0 ur_move in 2.50 s")
    assert progress.on_feedback(1, 1, ACTION_FAILED, "", 13.0) == "FAILED   #1 ur_pick after 2.00 s: no reason given"
    assert progress.on_feedback(1, 1, ACTION_FAILED, "", 13.0) is None
    assert [(t.kind, t.succeeded) for t in report.timings] == [("ur_move", True), ("ur_pick", False)]


def test_cycles_record_plans_replans_and_a_loop_that_gives_up():
    report = KpiReport()
    progress = TrialProgress(report)
    progress.on_cycle(cycle("generating"), 1.0)
    assert progress.on_cycle(cycle("planning"), 1.0) == "planning (cycle 1) ..."
    assert progress.on_cycle(cycle("parsing", plan_makespan_s=40.0, planning_time_s=2.5), 3.5) == \
        "plan found (cycle 1): makespan 40.00 s, planned in 2.50 s"
    line = progress.on_cycle(cycle("failed", 2, planning_time_s=1.0, replanning=True, gave_up=True,
                                   message="no plan", cause="no_plan"), 9.0)
    assert line == "cycle 2 ended: no plan"
    assert report.replans == 1 and report.planning_gave_up == "no plan" and progress.gave_up.is_set()
    assert [(c.cycle, c.plan_found) for c in report.cycles] == [(1, True), (2, False)]
    progress.on_order(order("order_0"), 0.0)
    progress.finish()
    assert report.max_score > 0 and not math.isnan(report.max_score)


def test_the_summary_names_score_times_and_ratios():
    data = {"game_score": 36, "max_score": 36, "total_process_time": 95.2, "product_travel_time": 44.0,
            "replans": 0, "planning_time_s": 3.0, "wall_time_s": 44.0, "startup_s": 9.9,
            "duration_ratios": {"ur_pick": {"ratio": 1.1, "samples": 4, "within_10_percent": 0.5}}}
    lines = summary_lines(data)
    assert lines[0].startswith("game score 36 / 36, total process time 95.2 s")
    assert lines[1] == "  ur_pick: executed/planned 1.100 over 4 (50 % within 10 %)"
