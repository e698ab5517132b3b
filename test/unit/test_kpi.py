"""KPIs and duration calibration (pure): score printout parsing, kpi.json content, factor fitting."""
import json

import pytest

from agile_cell.actions.demo.replans import Replan, ReplanTimeline
from agile_cell.actions.demo.calibration import factors_from_kpi, fit_duration_model, timings_from_kpi
from agile_cell.actions.duration_model import DurationModel, load_duration_model
from agile_cell.actions.errors import ConfigError
from agile_cell.actions.demo.kpi import (ActionTiming, CycleRecord, KpiReport, ScoreSummary, duration_ratios,
                                         full_score, max_score_of_orders, parse_score_report)
from agile_cell.actions.orders import OrderSpec, ProductSpec, ShipmentSpec
from agile_cell.sim.scorer import GameScore, format_report

PAPER_BLOCK = """End of trial. Final score: 36
Score breakdown:
<game_score>
Total game score: [36]
Total process time: [176.509]
Product travel time: [61.515]
<order_score order_0>
Total order score: [18]
Time taken: [157.004]
Complete: [true]
</order_score>
</game_score>
"""


def test_the_paper_score_block_is_parsed():
    assert parse_score_report(PAPER_BLOCK) == ScoreSummary(36.0, 176.509, 61.515)


def test_the_scorers_own_printout_is_parsed():
    text = format_report(GameScore(order_scores=(), total_process_time_s=80.25, product_travel_time_s=30.5))
    assert parse_score_report(text) == ScoreSummary(0.0, 80.25, 30.5)


def test_no_score_block_gives_none():
    assert parse_score_report("nothing here") is None


def _timing(kind, planned, executed, ok=True):
    return ActionTiming(f"({kind} a b)", kind, planned, executed, ok)


def test_duration_ratios_use_successful_actions_only():
    ratios = duration_ratios([_timing("ur_pick", 4.0, 4.2), _timing("ur_pick", 4.0, 4.2),
                              _timing("ur_pick", 4.0, 9.0, ok=False), _timing("ur_move", 2.0, None, ok=False)])
    assert set(ratios) == {"ur_pick"}
    assert ratios["ur_pick"]["ratio"] == pytest.approx(1.05)
    assert ratios["ur_pick"]["samples"] == 2
    assert ratios["ur_pick"]["within_10_percent"] == 1.0


def test_kpi_report_has_the_promised_keys():
    report = KpiReport(max_score=36.0, score=ScoreSummary(36.0, 88.0, 40.0),
                       cycles=[CycleRecord(0, True, 80.0, 3.5), CycleRecord(1, True, 60.0, 2.0)],
                       timings=[_timing("ur_move", 2.0, 2.1)], wall_time_s=100.0, real_time_factor=1.0,
                       replans=1)
    data = report.as_dict()
    for key in ("game_score", "max_score", "total_process_time", "product_travel_time", "plan_makespan",
                "planning_time_s", "replans", "wall_time_s", "real_time_factor", "actions"):
        assert key in data
    assert data["replans"] == 1 and data["plan_makespan"] == 60.0 and data["planning_time_s"] == 5.5
    assert data["actions"] == [{"action": "(ur_move a b)", "kind": "ur_move", "planned_s": 2.0,
                                "executed_s": 2.1, "succeeded": True}]
    assert full_score(data)
    json.dumps(data)


def test_missing_numbers_become_null():
    data = KpiReport().as_dict()
    assert data["max_score"] is None and data["game_score"] is None and not full_score(data)


def test_max_score_counts_three_points_per_product_and_updates_replace():
    disk = ProductSpec("disk_part", (0, 0, 0), (0, 0, 0, 1))
    orders = [OrderSpec("order_0", (ShipmentSpec("order_0_shipment_0", (disk,) * 6),)),
              OrderSpec("order_1", (ShipmentSpec("order_1_shipment_0", (disk,) * 6),))]
    assert max_score_of_orders(orders) == 36
    update = OrderSpec("order_1_update_0", (ShipmentSpec("order_1_shipment_0", (disk,) * 2),))
    assert max_score_of_orders(orders + [update]) == 24


def test_fitting_makes_planned_totals_equal_executed_totals():
    previous = DurationModel({"ur_pick": 1.2, "ur_move": 1.0})
    model = fit_duration_model(previous, [_timing("ur_pick", 4.0, 5.0), _timing("ur_pick", 4.0, 4.6),
                                          _timing("shippingbox_move", 4.0, 4.0)], source="kpi.json")
    assert model.factor("ur_pick") == pytest.approx(1.2 * 9.6 / 8.0)
    assert model.factor("ur_move") == 1.0 and model.factor("shippingbox_move") == 1.0
    assert model.samples["ur_pick"] == 2


def test_duration_model_round_trips_through_yaml(tmp_path):
    path = tmp_path / "duration_model.yaml"
    path.write_text(DurationModel({"ur_pick": 1.1234}, {"ur_pick": 12}, "out/kpi.json").as_yaml())
    model = load_duration_model(str(path))
    assert model.factor("ur_pick") == pytest.approx(1.1234) and model.factor("ship_box") == 1.0
    assert model.samples["ur_pick"] == 12


def test_missing_file_means_no_calibration_and_bad_files_are_refused(tmp_path):
    assert load_duration_model(str(tmp_path / "absent.yaml")).factor("ur_move") == 1.0
    bad = tmp_path / "bad.yaml"
    bad.write_text("factors: {ur_fly: 2}\n")
    with pytest.raises(ConfigError, match="ur_fly"):
        load_duration_model(str(bad))
    bad.write_text("factors: {ur_move: 50}\n")
    with pytest.raises(ConfigError, match="outside"):
        load_duration_model(str(bad))


def test_kpi_json_feeds_the_calibration():
    data = KpiReport(timings=[_timing("ur_place", 3.0, 3.3)], duration_factors={"ur_place": 1.5}).as_dict()
    data = json.loads(json.dumps(data))
    timings = timings_from_kpi(data)
    assert timings == [_timing("ur_place", 3.0, 3.3)]
    base = factors_from_kpi(data)
    assert fit_duration_model(base, timings).factor("ur_place") == pytest.approx(1.65)


# ---- replans: typed causes and the latency from the event to the next plan's first dispatch ----

def test_an_action_failure_is_timed_from_its_feedback_to_the_next_plans_first_dispatch():
    timeline = ReplanTimeline()
    timeline.on_cycle_start(0.0)
    timeline.on_dispatch(1.0, plan_id=1)
    timeline.on_action_failed(20.0)
    timeline.on_action_failed(20.4)                       # a halted action reporting after it
    timeline.on_cycle_failed(20.5, cycle=0, cause="action_failed", gave_up=False)
    timeline.on_cycle_start(20.5)
    timeline.on_dispatch(21.7, plan_id=2)
    timeline.on_dispatch(25.0, plan_id=2)                 # not the first action of the plan
    assert timeline.finish() == [Replan(0, "action_failed", 20.0, pytest.approx(1.7))]


def test_a_goal_change_is_timed_from_the_order_that_caused_it():
    timeline = ReplanTimeline()
    timeline.on_order(0.0)
    timeline.on_cycle_start(0.1)
    timeline.on_dispatch(1.0, plan_id=1)
    timeline.on_order(15.0)
    timeline.on_cycle_failed(15.8, cycle=0, cause="goals_changed", gave_up=False)
    timeline.on_dispatch(17.0, plan_id=2)
    [replan] = timeline.finish()
    assert replan.cause == "goals_changed" and replan.event_s == 15.0 and replan.latency_s == pytest.approx(2.0)



def test_a_later_goal_change_without_an_order_is_not_timed_from_an_old_order():
    timeline = ReplanTimeline()
    timeline.on_order(0.0)
    timeline.on_cycle_start(0.1)
    timeline.on_order(20.0)
    timeline.on_cycle_failed(21.0, cycle=0, cause="goals_changed", gave_up=False)
    timeline.on_cycle_start(21.0)
    timeline.on_dispatch(23.0, plan_id=1)
    timeline.on_cycle_failed(128.9, cycle=1, cause="goals_changed", gave_up=False)   # a slot given up
    timeline.on_dispatch(130.0, plan_id=2)
    assert [(r.event_s, r.latency_s) for r in timeline.finish()] == [(20.0, pytest.approx(3.0)),
                                                                     (128.9, pytest.approx(1.1))]

def test_a_chain_of_failed_cycles_gives_one_replan_each_timed_to_the_plan_that_ran():
    timeline = ReplanTimeline()
    timeline.on_dispatch(1.0, plan_id=1)
    timeline.on_action_failed(10.0)
    timeline.on_cycle_failed(10.2, cycle=0, cause="action_failed", gave_up=False)
    timeline.on_cycle_failed(12.0, cycle=1, cause="no_plan", gave_up=False)
    timeline.on_dispatch(13.0, plan_id=2)
    replans = timeline.finish()
    assert [(r.cause, r.latency_s) for r in replans] == [("action_failed", pytest.approx(3.0)),
                                                         ("no_plan", pytest.approx(1.0))]


def test_a_run_that_gives_up_is_no_replan_and_a_replan_without_a_plan_has_no_latency():
    timeline = ReplanTimeline()
    timeline.on_dispatch(1.0, plan_id=1)
    timeline.on_cycle_failed(5.0, cycle=0, cause="no_plan", gave_up=False)
    timeline.on_cycle_failed(6.0, cycle=1, cause="no_plan", gave_up=True)
    assert timeline.finish() == [Replan(0, "no_plan", 5.0, None)]


def test_an_order_after_a_finished_run_counts_as_a_goal_change():
    timeline = ReplanTimeline()
    timeline.on_dispatch(1.0, plan_id=1)
    timeline.on_run_done()
    timeline.on_order(40.0)
    timeline.on_dispatch(41.5, plan_id=2)
    assert [(r.cause, r.latency_s) for r in timeline.finish()] == [("goals_changed", pytest.approx(1.5))]


def test_kpi_json_lists_replan_latencies_causes_and_their_median():
    report = KpiReport(replan_events=[Replan(0, "action_failed", 20.0, 1.2), Replan(1, "no_plan", 30.0, None),
                                      Replan(2, "goals_changed", 40.0, 0.8), Replan(3, "action_failed", 50.0, 3.0)])
    data = json.loads(json.dumps(report.as_dict()))
    assert data["replan_latency_s"] == [1.2, 0.8, 3.0] and data["replan_latency_median_s"] == 1.2
    assert data["replan_causes"] == ["action_failed", "no_plan", "goals_changed", "action_failed"]
    assert data["replan_details"][1] == {"cycle": 1, "cause": "no_plan", "event_s": 30.0, "latency_s": None}


def test_kpi_json_without_replans_has_empty_lists():
    data = KpiReport().as_dict()
    assert data["replan_latency_s"] == [] and data["replan_causes"] == [] and data["replan_latency_median_s"] is None
