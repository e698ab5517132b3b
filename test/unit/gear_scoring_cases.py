"""GEAR 2.1.7's scoring test situations, for ``test_gear_scoring_cases.py``.

Each case is one of GEAR's ``test_ariac/test_scoring`` tests: a base order file, a file that
spawns products into the boxes (``models_to_spawn`` in ``shipping_box_N::box_base``), and a user
configuration, concatenated as GEAR's ``gear.py -f`` does (a later top-level key replaces an
earlier one); then ``/ariac/submit_shipment`` of box 0 as ``order_0_shipment_0`` and box 1 as
``order_1_shipment_0`` (in the test's order), and ``/ariac/current_score`` must equal the score
the GEAR test expects. The data here is written for these tests from the situations GEAR's
files describe.
"""
from __future__ import annotations

from typing import Dict, Sequence, Tuple


ROD, GEAR, GASKET, DISK = "order_part1", "order_part2", "order_part3", "order_part4"
# the five places of the base order in the box frame: two rods at the -y end, three gears at +y
FIVE_PLACES = ((0.1, -0.2), (-0.1, -0.2), (0.15, 0.15), (-0.15, 0.15), (0.0, 0.15))
FIVE_TYPES = (ROD, ROD, GEAR, GEAR, GEAR)
FOUR_TYPES = (GASKET, GASKET, DISK, DISK)      # the interrupting order: gaskets, then disks


def products(types: Sequence[str], places: Sequence[Tuple[float, float]],
             rpys: Sequence[Sequence[object]] = (), z: float = 0.0) -> Dict[str, dict]:
    """``part_<k>`` entries of an order or a box (rpy zero unless given)."""
    entries = {}
    for index, (product_type, (x, y)) in enumerate(zip(types, places)):
        rpy = list(rpys[index]) if rpys else [0, 0, 0]
        entries[f"part_{index}"] = {"type": product_type, "pose": {"xyz": [x, y, z], "rpy": rpy}}
    return entries


def order(types, places, rpys=(), shipments: int = 1, condition: str = "time", value: float = 0.0) -> dict:
    return {"announcement_condition": condition, "announcement_condition_value": value,
            "shipment_count": shipments, "products": products(types, places, rpys)}


def options(aliases: Dict[str, str], at_center: bool = False) -> dict:
    chosen = {"fill_demo_shipment": False, "insert_models_over_bins": True, "spawn_extra_models": True,
              "model_type_aliases": aliases}
    if at_center:
        chosen["start_box_at_belt_center"] = True
    return chosen


ROD_GEAR = {ROD: "piston_rod_part", GEAR: "gear_part"}
ALL_FOUR = dict(ROD_GEAR, **{GASKET: "gasket_part", DISK: "disk_part"})
FLIPPED_TARGETS = (["pi", 0, 0], [0, "pi", 0], [0, 0, "pi"], [0, "-pi", "pi"], ["pi", 0, 0.3])

BASE = {"options": options(ROD_GEAR, at_center=True),
        "orders": {"order_0": order(FIVE_TYPES, FIVE_PLACES, shipments=2)}}
BASE_FLIPPED = {"options": options({ROD: "gear_part", GEAR: "piston_rod_part"}),
                "orders": {"order_0": order(FIVE_TYPES, FIVE_PLACES, FLIPPED_TARGETS, shipments=2)}}
BASE_INTERRUPTED = {"options": options(ALL_FOUR), "orders": {
    "order_0": order(FIVE_TYPES, FIVE_PLACES),
    "order_1": order(FOUR_TYPES, FIVE_PLACES[:4], condition="unwanted_products", value=2)}}
UPDATED_TYPES = (ROD, GEAR, ROD, GEAR, GEAR)   # the update swaps the second rod and the first gear
BASE_UPDATED = {"options": options(ALL_FOUR), "orders": {
    "order_0": order(FIVE_TYPES, FIVE_PLACES, shipments=2),
    "order_0_update_0": order(UPDATED_TYPES, FIVE_PLACES, shipments=2, condition="wanted_products", value=5)}}
# GEAR's sample user configuration has only team sensors (ignored here, with a warning)
USER = {"sensors": {"break_beam_1": {"type": "break_beam", "pose": {"xyz": [0.97, 0.61, 0.62], "rpy": [0, 0, 0]}}}}


def spawn(boxes: Dict[int, Dict[str, dict]], **top_level) -> dict:
    document = {"models_to_spawn": {f"shipping_box_{index}::box_base": {"models": models}
                                    for index, models in boxes.items()}}
    document.update(top_level)
    return document


PERFECT = spawn({0: products(FIVE_TYPES, FIVE_PLACES, z=0.05)})
PERFECT_BOTH = spawn({0: products(FIVE_TYPES, FIVE_PLACES, z=0.05),
                      1: products(FOUR_TYPES, FIVE_PLACES[:4], z=0.05)})
PARTIAL_BOTH = spawn({0: products(FIVE_TYPES[:1], FIVE_PLACES[:1], z=0.05),
                      1: {"part_2": {"type": DISK, "pose": {"xyz": [0.15, 0.15, 0.05]}},
                          "part_3": {"type": DISK, "pose": {"xyz": [-0.15, 0.15, 0.05]}}}})
# every product 5 cm off its place, or (the last gear) in place but turned 0.5 rad
WRONG_POSES = spawn({0: products(FIVE_TYPES, ((0.15, -0.2), (-0.1, -0.25), (0.15, 0.1), (-0.1, 0.15), (0.0, 0.15)),
                                 rpys=([0, 0, 0],) * 4 + ([0, 0, 0.5],), z=0.05)})
NOT_FLIPPED = spawn({0: products(FIVE_TYPES, FIVE_PLACES,
                                 rpys=([0, 0, 0], ["pi", 0, 0], [0, 0, 0.2], [0, "pi", 3.0], ["pi", 0, 0.5]), z=0.1)})
FLIPPED = spawn({0: products(FIVE_TYPES, FIVE_PLACES, rpys=FLIPPED_TARGETS[:4] + ([3.1, 0, 0.3],), z=0.1)})
EXTRA_GEARS = ((-0.2, 0.15), (0.2, 0.2))
PLUS_UNWANTED = spawn({0: products(FIVE_TYPES + (GEAR,), FIVE_PLACES + EXTRA_GEARS[:1], z=0.05)})
PLUS_FAULTY = spawn({0: products(FIVE_TYPES + (GEAR, GEAR), FIVE_PLACES + EXTRA_GEARS, z=0.05)},
                    faulty_products=["gear_part_4", "gear_part_5"])
FAULTY = spawn({0: products(FIVE_TYPES, FIVE_PLACES, z=0.05)}, faulty_products=["gear_part_2", "piston_rod_part_1"])
FAULTY_RANDOM = spawn({0: products(FIVE_TYPES, FIVE_PLACES, z=0.05)}, random_seed=5,
                      faulty_products=["gear_part_75", "piston_rod_part_145"])
MISSING = spawn({0: products(FIVE_TYPES[:4], FIVE_PLACES[:4], z=0.05)})

BOX_0_FIRST = (("shipping_box_0", "order_0_shipment_0"), ("shipping_box_1", "order_1_shipment_0"))
BOX_1_FIRST = tuple(reversed(BOX_0_FIRST))

# (GEAR test, files in gear.py's -f order, submissions, the score the GEAR test expects)
CASES = [
    ("perfect_shipment", (BASE, PERFECT), BOX_0_FIRST, 15),
    ("after_waiting", (BASE, PERFECT), BOX_0_FIRST[:1], 15),
    ("after_waiting_with_state_logging", (BASE, PERFECT), BOX_0_FIRST[:1], 15),
    ("correct_parts_incorrect_poses", (BASE, WRONG_POSES), BOX_0_FIRST, 10),
    ("correct_parts_not_flipped", (BASE_FLIPPED, NOT_FLIPPED), BOX_0_FIRST, 10),
    ("correct_parts_plus_faulty", (BASE, PLUS_FAULTY), BOX_0_FIRST, 10),
    ("correct_parts_plus_unwanted", (BASE, PLUS_UNWANTED), BOX_0_FIRST, 10),
    ("faulty_parts", (BASE, FAULTY), BOX_0_FIRST, 6),
    ("faulty_parts_randomized", (BASE, FAULTY_RANDOM), BOX_0_FIRST, 6),
    ("interrupted", (BASE_INTERRUPTED, PERFECT_BOTH), BOX_1_FIRST, 27),
    ("low_priority_order", (BASE_INTERRUPTED, PERFECT_BOTH), BOX_0_FIRST, 27),
    ("missing_parts", (BASE, MISSING), BOX_0_FIRST, 8),
    ("not_interrupted", (BASE_INTERRUPTED, PARTIAL_BOTH), BOX_0_FIRST, 6),
    ("perfect_shipment_flipped", (BASE_FLIPPED, FLIPPED), BOX_0_FIRST, 15),
    ("updated_order", (BASE_UPDATED, PERFECT), BOX_0_FIRST, 13),
]


def concatenate(documents: Sequence[dict]) -> dict:
    """gear.py's ``-f A B C``: one mapping, a later file's top-level key replacing an earlier one."""
    merged: dict = {}
    for document in documents + (USER,):
        merged.update(document)
    return merged
