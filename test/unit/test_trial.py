"""Trial YAML loader: the shipped trials, ARIAC semantics, extensions and error reporting."""
from __future__ import annotations

import glob
import math
import os
import textwrap

import pytest

from agile_cell.sim.errors import SimError, TrialError
from agile_cell.sim.expression import evaluate_expression
from agile_cell.sim.gear_naming import GEAR_PRODUCT_ORDER, gear_random_ids, py2_dict_order
from agile_cell.sim.trial import load_trial, load_trial_text
from agile_cell.sim.trial_model import (
    DEFAULT_SHIPPING_BOXES, PRODUCT_TYPES, BoxStart, OrderSpec, PartPlacement, ProductSpec, Trial)

REPO_ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TRIALS_DIR = os.path.join(REPO_ROOT, "config", "trials")
TRIAL_FILES = sorted(glob.glob(os.path.join(TRIALS_DIR, "*.yaml")))

GRID_ROW = ("{xyz_start: [0.125, -0.005, 0], xyz_end: [0.125, 0.355, 0], rpy: [0, 0, 0], "
            "num_models_x: 1, num_models_y: 3}")
MINIMAL = textwrap.dedent(f"""\
    options: {{insert_models_over_bins: true}}
    models_over_bins:
      bin1: {{models: {{disk_part: {GRID_ROW}}}}}
    orders:
      order_0:
        announcement_condition: time
        announcement_condition_value: 0
        products:
          p1: {{type: disk_part, pose: {{xyz: [0.0, 0.0, 0], rpy: [0, 0, 'pi/2']}}}}
    """)


def load(text: str) -> Trial:
    return load_trial_text(textwrap.dedent(text), "trial.yaml")


# ---- the shipped trials ------------------------------------------------------------------

def test_the_four_required_trials_exist():
    names = {os.path.basename(path) for path in TRIAL_FILES}
    assert {"default.yaml", "mixed_types.yaml", "three_orders.yaml", "offset_part.yaml"} <= names


@pytest.mark.parametrize("path", TRIAL_FILES, ids=os.path.basename)
def test_every_shipped_trial_loads_and_is_satisfiable(path):
    trial = load_trial(path)
    assert trial.orders, "a shipped trial should have orders"
    if os.path.basename(path) == "insufficient_products.yaml":
        assert trial.satisfiability_problems() != []   # the case it exercises: too few good parts
    else:
        assert trial.satisfiability_problems() == []
    assert len(trial.bin_parts) <= 15
    assert sum(len(o.products) * o.shipment_count for o in trial.base_orders()) <= 12


def test_default_trial_is_the_papers_cell():
    trial = load_trial(os.path.join(TRIALS_DIR, "default.yaml"))
    assert trial.time_limit_s == 500
    assert len(trial.bin_parts) == 15
    assert {part.type for part in trial.bin_parts} == {"disk_part"}
    for bin_name in ("bin1", "bin2", "bin3", "bin4", "bin5"):
        assert len(trial.parts_in_bin(bin_name)) == 3
    # GEAR's order (gear.py meets the bins in Python 2 dict order): bin5, bin4, bin1, bin3, bin2
    assert [p.name for p in trial.parts_in_bin("bin5")] == ["disk_part_1", "disk_part_2", "disk_part_3"]
    assert [p.name for p in trial.parts_in_bin("bin2")] == ["disk_part_13", "disk_part_14", "disk_part_15"]
    assert sorted(p.name for p in trial.bin_parts) == sorted(f"disk_part_{i}" for i in range(1, 16))
    assert trial.shipping_boxes == (BoxStart("shipping_box_0", "bin1"), BoxStart("shipping_box_1", "bin2"))
    assert [o.order_id for o in trial.orders] == ["order_0", "order_1"]
    for order in trial.orders:
        assert order.shipment_types() == [f"{order.order_id}_shipment_0"]
        assert len(order.products) == 6
        assert {p.type for p in order.products} == {"disk_part"}


def test_offset_part_trial_moves_one_disk_a_few_centimetres():
    default = load_trial(os.path.join(TRIALS_DIR, "default.yaml"))
    offset = load_trial(os.path.join(TRIALS_DIR, "offset_part.yaml"))
    nominal = {p.xyz_in_bin for p in default.parts_in_bin("bin3")}
    moved = [p for p in offset.parts_in_bin("bin3") if p.xyz_in_bin not in nominal]
    assert len(moved) == 1
    usual = min(nominal, key=lambda xyz: math.dist(xyz, moved[0].xyz_in_bin))
    assert 0.02 <= math.dist(usual, moved[0].xyz_in_bin) <= 0.08
    assert len(offset.bin_parts) == len(default.bin_parts)


def test_three_orders_trial_has_one_box_per_shipment():
    trial = load_trial(os.path.join(TRIALS_DIR, "three_orders.yaml"))
    assert len(trial.orders) == 3
    assert len(trial.shipping_boxes) == trial.shipments_needed() == 3
    assert trial.shipping_boxes != DEFAULT_SHIPPING_BOXES


# ---- ARIAC semantics ---------------------------------------------------------------------

def test_minimal_trial_defaults_and_pose_expressions():
    trial = load(MINIMAL)
    assert trial.time_limit_s == 500
    assert trial.shipping_boxes == DEFAULT_SHIPPING_BOXES
    assert trial.random_seed is None and trial.sensor_blackout is None
    product = trial.orders[0].products[0]
    assert product == ProductSpec("p1", "disk_part", (0.0, 0.0, 0.0), (0.0, 0.0, math.pi / 2))
    assert product.quat_xyzw == pytest.approx((0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)))


def test_grid_expands_like_ariac_from_gears_grid_origin():
    trial = load(MINIMAL)
    assert trial.bin_parts == (
        PartPlacement("disk_part_1", "disk_part", "bin1", (0.0, -0.18, 0.0), (0.0, 0.0, 0.0)),
        PartPlacement("disk_part_2", "disk_part", "bin1", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
        PartPlacement("disk_part_3", "disk_part", "bin1", (0.0, 0.18, 0.0), (0.0, 0.0, 0.0)))
    assert trial.bin_parts[0].scoped_name == "bin1|disk_part_1"


def test_ariac_trial_files_grids_lie_where_gear_puts_them_inside_the_bin():
    """GEAR 2018's qual1a and sample grids (their numbers): from GEAR's grid origin, 0.125 m and
    0.175 m from the floor centre, they lie across the middle of the bin, clear of its walls."""
    trial = load("""\
        options: {insert_models_over_bins: true}
        models_over_bins:
          bin1:
            models:
              gear_part: {xyz_start: [0.0, 0.0, 0.0], xyz_end: [0.3, 0.37, 0.0], rpy: [0, 0, 0],
                          num_models_x: 3, num_models_y: 5}
          bin2:
            models:
              piston_rod_part: {xyz_start: [0.0, 0.0, 0.0], xyz_end: [0.25, 0.35, 0.0], rpy: [0, 0, 0],
                                num_models_x: 2, num_models_y: 2}
        """)
    assert trial.warnings == ()
    first = trial.bin_parts[0]
    assert (first.name, first.xyz_in_bin) == ("gear_part_1", (-0.125, -0.175, 0.0))
    rods = [p.xyz_in_bin[:2] for p in trial.bin_parts if p.type == "piston_rod_part"]
    assert rods == [(-0.125, -0.175), (-0.125, 0.175), (0.125, -0.175), (0.125, 0.175)]


GRID_OVER_BIN2 = """\
    options: {insert_models_over_bins: true}
    models_over_bins:
      bin2:
        %s
        models:
          disk_part: {xyz_start: [0.1, 0.1, 0.0], xyz_end: [0.1, 0.2, 0.0], rpy: [0, 0, 0],
                      num_models_x: 1, num_models_y: 2}
        extra_models:
          loose: {type: gear_part, pose: {xyz: [0.3, 0.3, 0.0]}}
    """


def test_a_bins_xyz_moves_its_grid_origin_as_gear_does():
    """GEAR's ``xyz`` of a bin replaces its grid origin (world frame; default: bin2's origin
    (-0.775, 0.32, 0.75) minus (0.125, 0.175), 8 cm up): every part of the bin moves with it."""
    plain = load(GRID_OVER_BIN2 % "")
    assert load(GRID_OVER_BIN2 % "xyz: [-0.9, 0.145, 0.83]").bin_parts == plain.bin_parts
    moved = load(GRID_OVER_BIN2 % "xyz: [-0.85, 0.125, 0.85]")
    assert [p.name for p in moved.bin_parts] == [p.name for p in plain.bin_parts]
    for before, after in zip(plain.bin_parts, moved.bin_parts):
        assert after.xyz_in_bin == pytest.approx(
            (before.xyz_in_bin[0] + 0.05, before.xyz_in_bin[1] - 0.02, before.xyz_in_bin[2] + 0.02))
        assert after.rpy == before.rpy


def test_names_count_per_type_in_bin_order_grid_x_major_then_extras():
    trial = load("""\
        options: {insert_models_over_bins: true}
        models_over_bins:
          bin2:
            models:
              gear_part: {xyz_start: [-0.025, -0.035, 0], xyz_end: [0.175, 0.165, 0], rpy: [0, 0, 0],
                          num_models_x: 2, num_models_y: 2}
            extra_models:
              lone: {type: disk_part, pose: {xyz: [0.275, 0.365, 0]}}
          bin1:
            models:
              gear_part: {xyz_start: [0.125, 0.175, 0], xyz_end: [0.125, 0.175, 0], rpy: [0, 0, 0],
                          num_models_x: 1, num_models_y: 1}
              disk_part: {xyz_start: [0.125, -0.035, 0], xyz_end: [0.125, -0.035, 0], rpy: [0, 0, 0],
                          num_models_x: 1, num_models_y: 1}
        """)
    names = [(p.bin, p.name, p.xyz_in_bin[:2]) for p in trial.bin_parts]
    assert names == [
        ("bin1", "gear_part_1", (0.0, 0.0)),
        ("bin1", "disk_part_1", (0.0, -0.21)),
        ("bin2", "gear_part_2", (-0.15, -0.21)),
        ("bin2", "gear_part_3", (-0.15, -0.01)),
        ("bin2", "gear_part_4", (0.05, -0.21)),
        ("bin2", "gear_part_5", (0.05, -0.01)),
        ("bin2", "disk_part_2", (0.15, 0.19)),
    ]


def test_models_over_bins_need_the_insert_option_as_in_ariac():
    trial = load(MINIMAL.replace("insert_models_over_bins: true", "insert_models_over_bins: false"))
    assert trial.bin_parts == ()
    assert trial.satisfiability_problems() == ["orders need 1 disk_part but the bins hold 0 good ones"]


def test_random_seed_draws_unique_ids_deterministically():
    text = MINIMAL + "random_seed: 7\n"
    first, second = load(text), load(text)
    names = [p.name for p in first.bin_parts]
    assert names == [p.name for p in second.bin_parts]
    assert names != ["disk_part_1", "disk_part_2", "disk_part_3"] and len(set(names)) == 3
    assert all(0 <= int(name.rsplit("_", 1)[1]) < 150 for name in names)


def test_random_seed_gives_gears_own_ids_so_its_faulty_products_name_bin_parts():
    """GEAR 2018's qual1b (seed 4) makes piston_rod_part_91, gear_part_104 and gear_part_77 faulty,
    its sample_not_enough_products and example_custom_config (seed 1) disk_part_126, disk_part_72,
    piston_rod_part_57 and piston_rod_part_45: with GEAR's draw each is among the first parts of its
    type, i.e. one of the parts the file puts in the bins."""
    assert set(GEAR_PRODUCT_ORDER) == set(PRODUCT_TYPES)
    four, one = gear_random_ids(4), gear_random_ids(1)
    assert [four["piston_rod_part"][7], four["gear_part"][0], four["gear_part"][4]] == [91, 104, 77]
    assert [one["disk_part"][1], one["disk_part"][4], one["piston_rod_part"][0], one["piston_rod_part"][2]] == [
        126, 72, 57, 45]
    assert sorted(i for ids in four.values() for i in ids) == list(range(150))


def test_python_2_dicts_iterate_as_gear_met_their_keys():
    """Python 2.7's well-known orders: {'a', 'b', 'c'} iterates a, c, b; a-h inserted in turn
    (one table rebuild) a, c, b, e, d, g, f, h; 'one', 'two', 'three' as three, two, one."""
    assert py2_dict_order(["a", "b", "c"]) == ["a", "c", "b"]
    assert py2_dict_order(list("abcdefgh")) == list("acbedgfh")
    assert py2_dict_order(["one", "two", "three"]) == ["three", "two", "one"]
    assert py2_dict_order(["bin1", "bin2", "bin3", "bin4", "bin5"]) == ["bin5", "bin4", "bin1", "bin3", "bin2"]


def test_ids_follow_gears_walk_of_the_bins_so_qual1bs_faulty_rods_are_its_own():
    """qual1b (seed 4) puts 6 rods in bin5 and 2 in bin1 and makes piston_rod_part_91, _113 and _54
    faulty: gear.py meets bin5 first, so 91 is bin1's second rod and 113 and 54 lie in bin5."""
    rods = "piston_rod_part: {xyz_start: [0, 0, 0], xyz_end: [0.25, %s, 0], rpy: [0, 0, 0], " \
           "num_models_x: %d, num_models_y: 2}"
    trial = load(f"""\
        options: {{insert_models_over_bins: true}}
        random_seed: 4
        models_over_bins:
          bin5: {{models: {{{rods % ("0.35", 3)}}}}}
          bin1: {{models: {{{rods % ("0.35", 1)}}}}}
        """)
    assert [p.name for p in trial.parts_in_bin("bin1")] == ["piston_rod_part_2", "piston_rod_part_91"]
    assert [p.name for p in trial.parts_in_bin("bin5")][1:4:2] == ["piston_rod_part_113", "piston_rod_part_54"]


SPAWN = """\
    options: {insert_models_over_bins: true, spawn_extra_models: %s}
    time_limit: 500
    random_seed: 1
    faulty_products: [piston_rod_part_57]
    models_over_bins:
      bin5:
        models:
          piston_rod_part: {xyz_start: [0, 0, 0], xyz_end: [0.25, 0.35, 0], rpy: [0, 0, 0],
                            num_models_x: 1, num_models_y: 2}
    models_to_spawn:
      bin2::link:
        models:
          piston_rod_part_1: {type: piston_rod_part, pose: {xyz: [0.1, 0.1, 0.25], rpy: [0, 0, '-pi/2']}}
      world:
        models:
          over_bin4: {type: gear_part, pose: {xyz: [-0.775, 1.99, 0.9]}}
    """


def test_models_to_spawn_are_placed_in_their_bins_named_as_gear_names_them():
    """GEAR's example_custom_config: a rod spawned 0.25 m up in ``bin2::link`` (GEAR's bin model is
    the bin frame turned half a turn about z), and with that file's top-level keys gear.py meets
    models_to_spawn before models_over_bins, so the spawned rod is piston_rod_part_57, the one it
    makes faulty (without ``time_limit`` the order is the other way round)."""
    trial = load(SPAWN % "true")
    (rod,) = trial.parts_in_bin("bin2")
    assert (rod.name, rod.type) == ("piston_rod_part_57", "piston_rod_part")
    assert rod.xyz_in_bin == pytest.approx((-0.1, -0.1, 0.25))
    assert rod.rpy == pytest.approx((0.0, 0.0, math.pi / 2))
    assert trial.faulty_products == ("piston_rod_part_57",) and trial.is_faulty(rod.name)
    assert [p.name for p in trial.parts_in_bin("bin5")] == ["piston_rod_part_136", "piston_rod_part_45"]
    (gear,) = trial.parts_in_bin("bin4")
    assert gear.xyz_in_bin[1] == pytest.approx(0.05) and gear.xyz_in_bin[2] == pytest.approx(0.15, abs=0.01)
    # without spawn_extra_models GEAR spawns none of them, but their ids are taken all the same
    unspawned = load(SPAWN % "false")
    assert [p.name for p in unspawned.bin_parts] == ["piston_rod_part_136", "piston_rod_part_45"]
    assert any(w.startswith("models_to_spawn:") for w in unspawned.warnings)


@pytest.mark.parametrize("frame, pose, problem", [
    ("conveyor_belt::conveyor_belt_fixed", "{xyz: [0, 0, 0.1]}", "binN::link"),
    ("world", "{xyz: [0.5, 0.0, 1.0]}", "over no bin"),
    ("bin3::link", "{xyz: [0, 0, -0.1]}", "below the floor"),
])
def test_models_to_spawn_elsewhere_than_over_a_bin_are_refused(frame, pose, problem):
    text = f"models_to_spawn: {{'{frame}': {{models: {{m: {{type: disk_part, pose: {pose}}}}}}}}}\n"
    with pytest.raises(TrialError, match=problem) as caught:
        load(text)
    assert caught.value.key.startswith("models_to_spawn.")


def test_orders_sorted_by_time_condition_based_last_and_updates_keep_shipment_types():
    trial = load("""\
        orders:
          order_0_update_0:
            announcement_condition: wanted_products
            announcement_condition_value: 2
            shipment_count: 2
            products: {a: {type: gear_part, pose: {xyz: [0.1, 0, 0]}}}
          order_1:
            announcement_condition: time
            announcement_condition_value: 30
            products: {a: {type: gear_part, pose: {}}}
          order_0:
            announcement_condition: time
            announcement_condition_value: 0
            shipment_count: 2
            products: {a: {type: gear_part, pose: {xyz: [0, 0, 0]}}}
        """)
    assert [o.order_id for o in trial.orders] == ["order_0", "order_1", "order_0_update_0"]
    update = trial.order("order_0_update_0")
    assert update.is_update and update.base_order_id == "order_0"
    assert update.start_time_s == math.inf
    assert update.shipment_types() == ["order_0_shipment_0", "order_0_shipment_1"]
    assert trial.base_orders() == (trial.order("order_0"), trial.order("order_1"))
    assert trial.shipments_needed() == 3


def test_agility_keys_are_parsed():
    trial = load(MINIMAL + textwrap.dedent("""\
        time_limit: -1
        faulty_products: [disk_part_2]
        sensor_blackout: {product_count: 2, duration: 40}
        drops:
          drop_regions:
            over_box:
              frame: shipping_box_0::box_base
              min: {xyz: [-0.3, -0.3, 0]}
              max: {xyz: [0.3, 0.3, 0.5]}
              destination: {xyz: [0.1, 0.2, 0.1], rpy: [0, 0, 0.3]}
              product_type_to_drop: disk_part
        belt_models:
          shipping_box: {12.0: {pose: {xyz: [0, 0, 0.1], rpy: [0, 0, 'pi/2']}}}
        """))
    assert trial.time_limit_s == math.inf and not trial.has_time_limit
    assert trial.faulty_products == ("disk_part_2",)
    assert trial.is_faulty("bin1|disk_part_2") and not trial.is_faulty("disk_part_1")
    assert trial.parts_available() == {"disk_part": 2}
    assert trial.sensor_blackout.product_count == 2 and trial.sensor_blackout.duration_s == 40
    region = trial.drop_regions[0]
    assert (region.name, region.frame, region.product_type_to_drop) == (
        "over_box", "shipping_box_0::box_base", "disk_part")
    assert region.min_xyz == (-0.3, -0.3, 0.0) and region.destination_rpy == (0.0, 0.0, 0.3)
    assert trial.belt_models[0].type == "shipping_box" and trial.belt_models[0].spawn_time_s == 12.0


def test_model_type_aliases_are_resolved():
    trial = load(MINIMAL.replace("options: {insert_models_over_bins: true}",
                                 "options: {insert_models_over_bins: true, "
                                 "model_type_aliases: {order_part1: disk_part}}")
                 .replace("type: disk_part", "type: order_part1"))
    assert trial.orders[0].products[0].type == "disk_part"
    assert ("order_part1", "disk_part") in trial.options.model_type_aliases


def test_shipping_boxes_mapping_form_and_no_boxes_option():
    trial = load(MINIMAL + "shipping_boxes: {shipping_box_0: left_nomansland, shipping_box_1: bin5}\n")
    assert trial.shipping_boxes == (BoxStart("shipping_box_0", "left_nomansland"),
                                    BoxStart("shipping_box_1", "bin5"))
    no_boxes = load(MINIMAL.replace("insert_models_over_bins: true",
                                    "insert_models_over_bins: true, insert_shipping_boxes: false"))
    assert no_boxes.shipping_boxes == ()
    assert "shipping boxes" in no_boxes.satisfiability_problems()[0]


def test_empty_file_is_an_empty_trial():
    trial = load("")
    assert trial.orders == () and trial.bin_parts == () and trial.shipping_boxes == DEFAULT_SHIPPING_BOXES


# ---- safe expressions --------------------------------------------------------------------

@pytest.mark.parametrize("text, value", [
    ("pi/2", math.pi / 2), ("-pi", -math.pi), ("2*(pi - 0.1)", 2 * (math.pi - 0.1)),
    (" -(1+2)*3 ", -9.0), ("1e-3", 0.001), ("+.5", 0.5), ("pi/2/2", math.pi / 4), ("3-2-1", 0.0),
    ("--1", 1.0)])
def test_expressions_evaluate(text, value):
    assert evaluate_expression(text) == pytest.approx(value)


@pytest.mark.parametrize("text", [
    "__import__('os')", "sin(1)", "2**3", "1/0", "", "pi pi", "(1", "1)", "e", "1 +", "3 % 2"])
def test_expressions_refuse_anything_else(text):
    with pytest.raises(ValueError):
        evaluate_expression(text)


# ---- errors name the file and the key ----------------------------------------------------

ORDER_HEAD = ("orders:\n"
              "  order_0:\n"
              "    announcement_condition: time\n"
              "    announcement_condition_value: 0\n")


@pytest.mark.parametrize("text, key", [
    ("colour: red\n", "colour"),
    (ORDER_HEAD + "    products: {p1: {type: gear_part, pose: {xyz: [0, 0]}}}\n",
     "orders.order_0.products.p1.pose.xyz"),
    (ORDER_HEAD + "    products: {}\n", "orders.order_0.products"),
    ("time_limit: 0\n", "time_limit"),
    ("time_limit: fast\n", "time_limit"),
    ("random_seed: -1\n", "random_seed"),
    ("options: {insert_models_over_bins: 1}\n", "options.insert_models_over_bins"),
    ("options: {teleport_parts: true}\n", "options.teleport_parts"),
    (ORDER_HEAD + "    products: {p1: {type: sprocket_part, pose: {}}}\n", "orders.order_0.products.p1.type"),
    (ORDER_HEAD + "    products: {p1: {type: gear_part, pose: {rpy: [0, 0, 'pi/x']}}}\n",
     "orders.order_0.products.p1.pose.rpy[2]"),
    (ORDER_HEAD + "    shipment_count: -2\n    products: {p1: {type: gear_part, pose: {}}}\n",
     "orders.order_0.shipment_count"),
    (ORDER_HEAD + "    colour: red\n    products: {p1: {type: gear_part, pose: {}}}\n", "orders.order_0.colour"),
    (ORDER_HEAD.replace("time\n", "eventually\n") + "    products: {p1: {type: gear_part, pose: {}}}\n",
     "orders.order_0.announcement_condition"),
    ("orders: {order_0: {announcement_condition: time, products: {p: {type: gear_part, pose: {}}}}}\n",
     "orders.order_0.announcement_condition_value"),
    ("orders: {order_7_update_0: {announcement_condition: time, announcement_condition_value: 1,"
     " products: {p: {type: gear_part, pose: {}}}}}\n", "orders.order_7_update_0"),
    ("models_over_bins: {bin9: {models: {}}}\n", "models_over_bins.bin9"),
    ("models_over_bins: {bin1: {models: {disk_part: {xyz_start: [0.125, -0.005, 0], xyz_end: [0.125, 0.355, 0],"
     " rpy: [0, 0, 0], num_models_x: -1, num_models_y: 3}}}}\n",
     "models_over_bins.bin1.models.disk_part.num_models_x"),
    ("models_over_bins: {bin1: {models: {disk_part: {xyz_start: [0.125, -0.005, 0], xyz_end: [0.125, 0.355, 0],"
     " rpy: [0, 0, 0], num_models_y: 3}}}}\n", "models_over_bins.bin1.models.disk_part.num_models_x"),
    ("models_over_bins: {bin1: {xyz: [-0.9, -0.665, 0.5], models: {disk_part: {xyz_start: [0.125, 0.1, 0],"
     " xyz_end: [0.125, 0.1, 0], rpy: [0, 0, 0], num_models_x: 1, num_models_y: 1}}}}\n", "models_over_bins.bin1.xyz"),
    ("models_over_bins: {bin1: {xyz: [0, 0], models: {}}}\n", "models_over_bins.bin1.xyz"),
    ("shipping_boxes: [{name: shipping_box_0, position: bin1}, {name: shipping_box_1, position: bin8}]\n",
     "shipping_boxes[1].position"),
    ("shipping_boxes: [{name: shipping_box_0, position: bin1}, {name: shipping_box_1, position: bin1}]\n",
     "shipping_boxes[1].position"),
    ("shipping_boxes: [{name: crate, position: bin1}]\n", "shipping_boxes[0]"),
    ("shipping_boxes: 2\n", "shipping_boxes"),
    ("faulty_products: disk_part_1\n", "faulty_products"),
    (MINIMAL + "faulty_products: [widget_3]\n", "faulty_products[0]"),
    ("sensor_blackout: {product_count: 0, duration: 10}\n", "sensor_blackout.product_count"),
    ("sensor_blackout: {product_count: 1}\n", "sensor_blackout.duration"),
    ("drops: {drop_regions: {d: {min: {xyz: [0, 0, 1]}, max: {xyz: [1, 1, 0]}, destination: {},"
     " product_type_to_drop: gear_part}}}\n", "drops.drop_regions.d.max"),
    ("belt_models: {gear_part: {-1: {pose: {}}}}\n", "belt_models.gear_part.-1"),
])
def test_invalid_trials_raise_trial_error_with_the_dotted_key(text, key):
    with pytest.raises(TrialError) as caught:
        load(text)
    assert caught.value.key == key
    assert caught.value.path == "trial.yaml"
    assert str(caught.value).startswith(f"trial.yaml: key '{key}': ")

# ARIAC runs these (it never rejects a layout or a key it knows): loaded, with a warning naming the key.
@pytest.mark.parametrize("text, key", [
    ("models_to_spawn: {bin2::link: {models: {r: {type: piston_rod_part, pose: {xyz: [0, 0, 0.1]}}}}}\n",
     "models_to_spawn"),
    (ORDER_HEAD + "    products: {p1: {type: gear_part, pose: {xyz: [0.3, 0, 0]}}}\n",
     "orders.order_0.products.p1.pose.xyz"),
    (ORDER_HEAD + "    products: {p1: {type: gear_part, pose: {}}, p2: {type: gear_part, pose: {}}}\n",
     "orders.order_0.products"),
    ("models_over_bins: {bin1: {models: {disk_part: {xyz_start: [0.125, -0.005, 0], xyz_end: [0.125, 0.055, 0],"
     " rpy: [0, 0, 0], num_models_x: 1, num_models_y: 2}}}}\n", "models_over_bins.bin1"),
    ("models_over_bins: {bin1: {models: {disk_part: {xyz_start: [-0.105, -0.005, 0], xyz_end: [-0.105, -0.005, 0],"
     " rpy: [0, 0, 0], num_models_x: 1, num_models_y: 1}}}}\n", "models_over_bins.bin1.models.disk_part"),
    ("models_over_bins: {bin1: {extra_models: {x: {type: disk_part, pose: {xyz: [0.125, 0.565, 0]}}}}}\n",
     "models_over_bins.bin1.extra_models.x"),
    (MINIMAL + "faulty_products: [disk_part_9]\n", "faulty_products[0]"),
])
def test_layouts_ariac_runs_load_with_a_warning_naming_the_key(text, key):
    trial = load_trial_text(text, "t.yaml")
    assert any(warning.startswith(key + ":") for warning in trial.warnings), trial.warnings



def test_yaml_syntax_error_is_a_trial_error_with_the_line():
    with pytest.raises(TrialError) as caught:
        load("orders:\n  order_0: {announcement_condition: time\n")
    assert "YAML syntax error at line" in caught.value.problem


def test_duplicate_yaml_keys_are_refused():
    with pytest.raises(TrialError) as caught:
        load(ORDER_HEAD + "    products:\n      p1: {type: gear_part, pose: {}}\n"
                          "      p1: {type: disk_part, pose: {}}\n")
    assert caught.value.key == "p1" and "duplicate key at line 7" in caught.value.problem


def test_missing_file_is_a_trial_error_and_a_sim_error(tmp_path):
    missing = str(tmp_path / "nope.yaml")
    with pytest.raises(SimError) as caught:
        load_trial(missing)
    assert isinstance(caught.value, TrialError) and caught.value.path == missing


def test_errors_from_a_file_name_that_file(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(ORDER_HEAD + "    products: {p1: {type: cog, pose: {}}}\n")
    with pytest.raises(TrialError) as caught:
        load_trial(str(path))
    assert caught.value.path == str(path) and caught.value.key == "orders.order_0.products.p1.type"
    assert str(path) in str(caught.value)


def test_order_spec_shipment_types_for_a_plain_order():
    order = OrderSpec("order_3", "time", 0.0, 3, ())
    assert not order.is_update
    assert order.shipment_types() == ["order_3_shipment_0", "order_3_shipment_1", "order_3_shipment_2"]
