"""scripts/run_trials: the achievable maximum of a trial and the table (no trial is run here)."""
import math
import os

from agile_cell.sim.run_trials import RUN_DEMO, TrialRun, achievable_score, format_table
from agile_cell.sim.trial import load_trial, load_trial_text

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


def _trial_text(name):
    with open(os.path.join(TRIALS, name), encoding="utf-8") as stream:
        return stream.read()


def test_faulty_products_do_not_count_toward_the_achievable_maximum():
    # two faulty disks of 15, 12 slots: 13 good disks suffice
    assert achievable_score(load_trial(os.path.join(TRIALS, "faulty_products.yaml"))) == 36.0
    # four faulty disks: 11 good disks, order_1 gets 5 of its 6 (5 x 2, no bonus)
    four = _trial_text("default.yaml") + ("\nfaulty_products: [disk_part_1, disk_part_2, disk_part_3, "
                                          "disk_part_4]\n")
    assert achievable_score(load_trial_text(four)) == 18.0 + 10.0


def test_drops_change_nothing_in_the_achievable_maximum():
    # a dropped product is still a good product: it can be picked again
    drop = load_trial(os.path.join(TRIALS, "drop_in_box.yaml"))
    assert drop.drop_regions
    assert achievable_score(drop) == achievable_score(load_trial(os.path.join(TRIALS, "default.yaml"))) == 36.0


def test_an_unreachable_part_counts_once_even_when_it_is_also_faulty():
    combined = load_trial(os.path.join(TRIALS, "agility_combined.yaml"))
    corner_gear = [p for p in combined.bin_parts if p.name == "gear_part_2"][0]

    def reachable(bin_name, part_type, xyz, yaw):
        del bin_name, part_type, yaw
        return tuple(xyz) != tuple(corner_gear.xyz_in_bin)

    assert achievable_score(combined) == 30.0          # every gear counted: both orders complete
    assert achievable_score(combined, reachable) == 23.0
    faulty_disk = [p for p in combined.bin_parts if combined.is_faulty(p.name)][0]

    def neither(bin_name, part_type, xyz, yaw):
        return reachable(bin_name, part_type, xyz, yaw) and tuple(xyz) != tuple(faulty_disk.xyz_in_bin)

    assert achievable_score(combined, neither) == 23.0


def test_an_update_scores_its_own_products_not_its_base_orders():
    # order_0 becomes 4 disks (12), order_1 stays 6 (18)
    assert achievable_score(load_trial(os.path.join(TRIALS, "order_update.yaml"))) == 30.0


def test_orders_announced_later_or_on_a_condition_count_in_full():
    # ARIAC announces a condition order at once when no order is in progress: it always comes
    assert achievable_score(load_trial(os.path.join(TRIALS, "priority_order.yaml"))) == 27.0
    assert achievable_score(load_trial(os.path.join(TRIALS, "condition_order.yaml"))) == 27.0


def test_a_blackout_changes_nothing_in_the_achievable_maximum():
    assert achievable_score(load_trial(os.path.join(TRIALS, "sensor_blackout.yaml"))) == 36.0


def test_every_shipment_of_an_order_counts_and_uses_its_own_parts():
    assert achievable_score(load_trial(os.path.join(TRIALS, "two_shipments.yaml"))) == 36.0
    text = TWO_SHIPMENTS_OF_FOUR_WITH_SIX_DISKS
    # shipment 0 complete (4 x 3), shipment 1 gets the 2 disks left (2 x 2, no bonus)
    assert achievable_score(load_trial_text(text)) == 16.0


TWO_SHIPMENTS_OF_FOUR_WITH_SIX_DISKS = """
options: {insert_models_over_bins: true}
models_over_bins:
  bin1:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin2:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
    shipment_count: 2
    products:
      disk_0: {type: disk_part, pose: {xyz: [-0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_1: {type: disk_part, pose: {xyz: [0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_2: {type: disk_part, pose: {xyz: [-0.09, 0.2, 0], rpy: [0, 0, 0]}}
      disk_3: {type: disk_part, pose: {xyz: [0.09, 0.2, 0], rpy: [0, 0, 0]}}
"""


def test_a_product_that_would_rest_on_two_others_does_not_count_toward_the_maximum():
    # GEAR's sample_not_enough_products: 3 rods 10 cm apart (11 cm long) and 3 disks per shipment,
    # two shipments, 4 rods: each shipment can count 2 rods, the middle one bridges the others
    rods = "\n".join(f"      r{i}: {{type: piston_rod_part, pose: {{xyz: [{x}, -0.2, 0], rpy: [0, 0, 0]}}}}"
                     for i, x in enumerate((0.1, -0.1, 0.0)))
    disks = "\n".join(f"      d{i}: {{type: disk_part, pose: {{xyz: [{x}, 0.15, 0], rpy: [0, 0, 0]}}}}"
                      for i, x in enumerate((0.15, -0.15, 0.0)))
    text = ("options: {insert_models_over_bins: true}\norders:\n  order_0:\n    announcement_condition: time\n"
            "    announcement_condition_value: 0.0\n"
            "    shipment_count: 2\n    products:\n" + rods + "\n" + disks + "\n"
            "models_over_bins:\n  bin1:\n    models:\n      disk_part:\n        xyz_start: [0.1, 0.1, 0.0]\n"
            "        xyz_end: [0.3, 0.3, 0.0]\n        rpy: [0, 0, 0]\n        num_models_x: 2\n"
            "        num_models_y: 3\n"
            "  bin5:\n    models:\n      piston_rod_part:\n        xyz_start: [0.1, 0.1, 0.0]\n"
            "        xyz_end: [0.3, 0.3, 0.0]\n        rpy: [0, 0, 0]\n        num_models_x: 2\n"
            "        num_models_y: 2\n")
    # shipment 0: 2 rods + 3 disks, shipment 1: 2 rods + 3 disks; no bonus (2 points a product)
    assert achievable_score(load_trial_text(text)) == 10 * 2.0
