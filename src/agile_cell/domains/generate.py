"""A cell problem of any size for ``pddl/domain.pddl``, shaped like the default trial's (for benchmarks).

The default trial's layout and calibrated durations: ``bins`` bins, each beside its own station on
the rail (``station_binN`` picks from ``binN``), belt positions 0..bins-1 reachable from those
stations, quality-control sensors at positions 2 and 4, the drone at position ``bins``. The boxes
ride the belt one position apart, the leading one (the first order's) at position 1, so the
belt's offsets run from -1 (the leading box at station 1) to boxes + bins - 2 (the last at the drone); the parts are spread over the bins with a
quarter spare; the slots cycle over ``types`` part types.

    python -m agile_cell.domains.generate --parts 24 --boxes 4 > /tmp/cell24.pddl
"""
from __future__ import annotations

import argparse
import math
import sys
from typing import List, Optional, Sequence

TYPES = ("disk_part", "gear_part", "piston_rod_part", "gasket_part", "pulley_part")
PICK_S, PLACE_S, TAKE_S, DISCARD_S = 2.718671478, 3.061018602, 3.194068379, 4.613143667
MOVE_FIRST_S, MOVE_NEXT_S = 1.27325, 0.91674      # one station apart, each further station
BELT_FIRST_S, BELT_NEXT_S = 4.263435, 3.969405    # one offset, each further offset
SHIP_S, CHECK_S = 10.53648, 0.3
QC_POSITIONS = (2, 4)


def _offset(k: int) -> str:
    return f"belt_offset_m{-k}" if k < 0 else f"belt_offset_{k}"


def cell_problem_text(parts: int, boxes: int, bins: int = 5, types: int = 1, spare: float = 0.25) -> str:
    """The problem's PDDL text; ``parts`` slots split evenly over ``boxes`` (ValueError if not even)."""
    if parts <= 0 or boxes <= 0 or parts % boxes:
        raise ValueError("parts must be a positive multiple of boxes")
    if not 1 <= types <= len(TYPES) or bins < 3:
        raise ValueError(f"types must be 1..{len(TYPES)} and bins >= 3")
    kinds = TYPES[:types]
    per_bin = math.ceil(parts * (1 + spare) / bins)
    stations = [f"station_bin{b}" for b in range(1, bins + 1)]
    bin_names = [f"bin{b}" for b in range(1, bins + 1)]
    part_names = {(b, i): f"{kinds[(b - 1) % types]}_bin{b}_{i}" for b in range(1, bins + 1) for i in range(per_bin)}
    box_names = [f"shipping_box_{i}" for i in range(boxes)]
    lead = boxes - 1  # box i is at position offset + i - boxes + 2: the leading box at 1 at offset 0
    start_offset = 0
    drone = bins
    offsets = list(range(-1, drone + boxes - 1))  # the leading box at station 1 .. the last at the drone
    slots = {box: [f"order_{lead - i}_shipment_0_p{j}" for j in range(parts // boxes)]
             for i, box in enumerate(box_names)}
    init: List[str] = [f"(can_pick {s} {b})" for s, b in zip(stations, bin_names)]
    fluents: List[str] = [f"(= (pick_duration {s} {b}) {PICK_S})" for s, b in zip(stations, bin_names)]
    for i, box in enumerate(box_names):
        for k in offsets:
            position = k + i - boxes + 2
            if 0 <= position < bins:
                station = stations[position]
                init.append(f"(can_place {station} {box} {_offset(k)})")
                fluents.append(f"(= (place_duration {station} {box} {_offset(k)}) {PLACE_S})")
                fluents.append(f"(= (take_duration {station} {box} {_offset(k)}) {TAKE_S})")
            if position in QC_POSITIONS:
                init.append(f"(can_check {box} {_offset(k)})")
            if position == drone:
                init.append(f"(can_ship {box} {_offset(k)})")
        fluents.append(f"(= (ship_gain {box}) {0 if i == 0 else 1})")
    for a in range(bins):
        for b in range(bins):
            if a != b:
                fluents.append(f"(= (move_duration {stations[a]} {stations[b]}) "
                               f"{MOVE_FIRST_S + MOVE_NEXT_S * (abs(a - b) - 1):.5f})")
    init += [f"(can_discard {s})" for s in stations]
    fluents += [f"(= (discard_duration {s}) {DISCARD_S})" for s in stations]
    for k in offsets:
        fluents.append(f"(= (offset_value {_offset(k)}) {k})")
        for j in offsets:
            if j > k:
                init.append(f"(belt_can_move {_offset(k)} {_offset(j)})")
            if j != k:
                fluents.append(f"(= (belt_duration {_offset(k)} {_offset(j)}) "
                               f"{BELT_FIRST_S + BELT_NEXT_S * (abs(j - k) - 1):.6f})")
    init += [f"(is_type {name} {kinds[(b - 1) % types]})" for (b, _), name in part_names.items()]
    init += [f"(in_bin {name} bin{b})" for (b, _), name in part_names.items()]
    init += ["(arm_at ur10 station_bin3)", f"(belt_at {_offset(start_offset)})", "(belt_idle)", "(drone_ready)",
             "(gripper_free ur10)"]
    goals: List[str] = []
    for i, box in enumerate(box_names):
        init += [f"(box_on_belt {box})", f"(checked {box})"]
        for j, slot in enumerate(slots[box]):
            kind = kinds[(j + i) % types]
            init += [f"(slot_of {slot} {box})", f"(slot_type {slot} {kind})", f"(slot_empty {slot})"]
            goals.append(f"(filled {slot})")
        fluents += [f"(= (unfilled {box}) {len(slots[box])})", f"(= (strays {box}) 0)"]
    goals += [f"(shipped {box})" for box in reversed(box_names)]
    fluents += [f"(= (ship_duration) {SHIP_S})", f"(= (check_duration) {CHECK_S})",
                f"(= (belt_max_offset) {drone - 1})"]
    all_slots = [s for box in box_names for s in slots[box]]
    objects = [
        "ur10 - arm", " ".join(part_names.values()) + " - part", " ".join(kinds + ("faulty",)) + " - ptype",
        " ".join(stations) + " - station", " ".join(bin_names) + " - bin", " ".join(box_names) + " - shippingbox",
        " ".join(_offset(k) for k in offsets) + " - offset", " ".join(all_slots) + " - slot"]
    lines = [f"(define (problem cell_{parts}_parts_{boxes}_boxes)", "(:domain agile_cell)", "(:objects"]
    lines += [f"    {o}" for o in objects] + [")", "(:init"] + [f"    {f}" for f in init + fluents] + [")"]
    lines += ["(:goal (and"] + [f"    {g}" for g in goals] + ["))", "(:metric minimize (total-time))", ")"]
    return "\n".join(lines) + "\n"


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--parts", type=int, default=24)
    parser.add_argument("--boxes", type=int, default=4)
    parser.add_argument("--bins", type=int, default=5)
    parser.add_argument("--types", type=int, default=1)
    parser.add_argument("--output", "-o", default=None, help="file to write (default: stdout)")
    args = parser.parse_args(argv)
    try:
        text = cell_problem_text(args.parts, args.boxes, args.bins, args.types)
    except ValueError as error:
        print(f"generate: {error}", file=sys.stderr)
        return 2
    if args.output:
        with open(args.output, "w", encoding="utf-8") as handle:
            handle.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
