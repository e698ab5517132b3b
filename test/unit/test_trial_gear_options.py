"""The trial loader's GEAR options: parts spawned into boxes, aliases, box layout, demo shipment."""
from __future__ import annotations

import pytest

from agile_cell.sim.errors import TrialError
from agile_cell.sim.trial import load_trial_text
from agile_cell.sim.trial_model import BELT_CENTER_SHIPPING_BOXES, DEFAULT_SHIPPING_BOXES, BoxPart

ALIASED_ORDER = """
options:
  spawn_extra_models: true
  model_type_aliases: {order_part1: piston_rod_part, order_part2: gear_part}
orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0
    products:
      a: {type: order_part1, pose: {xyz: [0.1, -0.2, 0], rpy: [0, 0, 0]}}
      b: {type: order_part2, pose: {xyz: [0.0, 0.15, 0], rpy: [0, 0, 0]}}
"""

IN_BOX_0 = """
models_to_spawn:
  shipping_box_0::box_base:
    models:
      rod: {type: order_part1, pose: {xyz: [0.1, -0.2, 0.05], rpy: [0, 0, 0]}}
      gear: {type: order_part2, pose: {xyz: [0.0, 0.15, 0.05], rpy: [0, 0, 'pi/2']}}
"""


def test_models_to_spawn_in_a_box_frame_are_box_parts_with_the_aliased_types():
    trial = load_trial_text(ALIASED_ORDER + IN_BOX_0)
    assert [product.type for product in trial.orders[0].products] == ["piston_rod_part", "gear_part"]
    assert trial.bin_parts == ()
    assert sorted(trial.box_parts, key=lambda part: part.name) == [
        BoxPart("gear_part_1", "gear_part", "shipping_box_0", (0.0, 0.15, 0.05), (0.0, 0.0, 1.5707963267948966)),
        BoxPart("piston_rod_part_1", "piston_rod_part", "shipping_box_0", (0.1, -0.2, 0.05), (0.0, 0.0, 0.0))]


def test_box_parts_exist_only_with_spawn_extra_models():
    trial = load_trial_text(ALIASED_ORDER.replace("spawn_extra_models: true", "spawn_extra_models: false")
                            + IN_BOX_0)
    assert trial.box_parts == ()
    assert any("spawn_extra_models is false" in warning for warning in trial.warnings)


def test_a_box_part_may_be_faulty():
    trial = load_trial_text(ALIASED_ORDER + IN_BOX_0 + "faulty_products: [gear_part_1]\n")
    assert trial.faulty_products == ("gear_part_1",)
    assert not any("marks nothing" in warning for warning in trial.warnings)


@pytest.mark.parametrize("text, key", [
    (IN_BOX_0.replace("shipping_box_0", "shipping_box_7"), "models_to_spawn.shipping_box_7::box_base.models"),
    (IN_BOX_0.replace("0.05]", "-0.05]", 1), "models_to_spawn.shipping_box_0::box_base.models.rod.pose.xyz"),
    (IN_BOX_0.replace("::box_base", "::lid"), "models_to_spawn.shipping_box_0::lid"),
])
def test_a_box_part_in_no_box_or_below_the_base_is_an_error(text, key):
    with pytest.raises(TrialError) as error:
        load_trial_text(ALIASED_ORDER + text)
    assert error.value.key.startswith(key)


def test_start_box_at_belt_center_puts_box_0_mid_belt_and_box_1_upstream_without_a_warning():
    trial = load_trial_text("options: {start_box_at_belt_center: true}\n")
    assert trial.shipping_boxes == BELT_CENTER_SHIPPING_BOXES
    assert trial.warnings == ()
    assert load_trial_text("options: {start_box_at_belt_center: false}\n").shipping_boxes == DEFAULT_SHIPPING_BOXES


def test_fill_demo_shipment_takes_the_order_gear_lists_first_without_a_warning():
    text = ALIASED_ORDER + """
  order_2:
    announcement_condition: time
    announcement_condition_value: 5
    products:
      c: {type: disk_part, pose: {xyz: [0.0, 0.0, 0], rpy: [0, 0, 0]}}
"""
    trial = load_trial_text(text.replace("spawn_extra_models: true", "fill_demo_shipment: true"))
    assert trial.warnings == ()
    # Python 2 iterates {'order_0', 'order_2'} as order_2 first (its hash-table order)
    assert trial.first_order_id == "order_2"
    assert [product.type for product in trial.demo_shipment()] == ["disk_part"]
    assert load_trial_text(text).demo_shipment() == ()


def test_belt_models_take_aliases_and_may_be_shipping_boxes():
    trial = load_trial_text(ALIASED_ORDER + """
belt_models:
  order_part2:
    2.0: {pose: {xyz: [0.1, 0, 0.1], rpy: [0, 0, 0]}}
  shipping_box:
    12.0: {pose: {xyz: [0, 0, 0.2], rpy: [0, 0, 'pi/2']}}
""")
    assert sorted((model.type, model.spawn_time_s) for model in trial.belt_models) == [
        ("gear_part", 2.0), ("shipping_box", 12.0)]
