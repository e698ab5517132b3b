"""scripts/run_trials: the achievable maximum of a trial and the table (no trial is run here)."""
import math
import os

from agile_cell.sim.run_trials import RUN_DEMO, TrialRun, achievable_score, format_table
from agile_cell.sim.trial import load_trial

TRIALS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                      "config", "trials")


def test_the_achievable_maximum_is_the_full_score_when_the_bins_suffice():
    assert achievable_score(load_trial(os.path.join(TRIALS, "default.yaml"))) == 36.0
    assert achievable_score(load_trial(os.path.join(TRIALS, "three_orders.yaml"))) == 33.0


def test_insufficient_products_score_the_parts_left_without_the_bonus():
    # order_0 complete (6 x 3), order_1 gets the 4 disks left (4 x 2, no all-products bonus)
    assert achievable_score(load_trial(os.path.join(TRIALS, "insufficient_products.yaml"))) == 26.0


def test_the_table_has_one_row_per_trial_and_the_runner_exists():
    table = format_table([TrialRun("default", 36.0, 36.0, 89.4, 0.0, 101.0, 0),
                          TrialRun("broken", math.nan, 18.0, math.nan, math.nan, 3.0, 1)])
    lines = table.splitlines()
    assert lines[2] == "| default | 36 / 36 | 89.4 | 0 | 101 |"
    assert lines[3].startswith("| broken | nan / 18 (exit 1) |")
    assert RUN_DEMO.is_file()
