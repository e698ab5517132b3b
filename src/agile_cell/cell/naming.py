"""The naming rules of the cell's PDDL objects.

Objects: arm ``ur10``; stations ``station_bin1``..``station_bin5`` (rail stops beside each
bin); bins ``bin1``..``bin5``; boxes ``shipping_box_<n>`` (ARIAC's names); belt offsets
``belt_offset_m2``, ``belt_offset_m1``, ``belt_offset_0``, ``belt_offset_1``, ... (how many
logical belt positions every box has moved toward +y since the start); part types are ARIAC
type names; sensed parts ``<type>_<bin>_<i>``; slots ``<shipment_type>_p<i>`` (the i-th
product of a shipment, as the Order message lists them; the message carries no product
names); strays (products in a box that fill no slot) ``stray_<i>``; ``faulty`` is the ptype of
a product quality control found faulty.
"""
from __future__ import annotations

import re
from typing import Optional

ARM = "ur10"
#: The ptype of a product known to be faulty (quality control saw it): no slot takes it, so a
#: held faulty product can only be discarded.
FAULTY_KIND = "faulty"
STRAY_PREFIX = "stray_"
STATION_PREFIX = "station_"
OFFSET_PREFIX = "belt_offset_"

_OFFSET = re.compile(r"belt_offset_(m?)(\d+)")
_PART = re.compile(r"(.+)_(bin\d+)_(\d+)")
_SANITIZE = re.compile(r"[^a-z0-9_]+")


def station_name(bin_name: str) -> str:
    """``station_bin3`` for ``bin3``."""
    return STATION_PREFIX + bin_name


def station_bin(station: str) -> str:
    """The bin a station stands beside: ``station_bin3`` -> ``bin3``."""
    if not station.startswith(STATION_PREFIX):
        raise ValueError(f"'{station}' is not a station name (station_<bin>)")
    return station[len(STATION_PREFIX):]


def offset_name(offset: int) -> str:
    """``belt_offset_m2`` for -2, ``belt_offset_0`` for 0, ``belt_offset_3`` for 3."""
    return f"{OFFSET_PREFIX}m{-offset}" if offset < 0 else f"{OFFSET_PREFIX}{offset}"


def offset_value(name: str) -> int:
    """The inverse of :func:`offset_name`; raises ValueError for anything else."""
    match = _OFFSET.fullmatch(name.strip().lower())
    if match is None:
        raise ValueError(f"'{name}' is not a belt offset name (belt_offset_<k> or belt_offset_m<k>)")
    value = int(match.group(2))
    return -value if match.group(1) else value


def part_name(part_type: str, bin_name: str, index: int) -> str:
    """``disk_part_bin1_0``: the ``index``-th sensed part of ``part_type`` in ``bin_name``."""
    return f"{part_type}_{bin_name}_{index}"


def part_type_of(part: str) -> Optional[str]:
    """The type in a part name (``disk_part_bin1_0`` -> ``disk_part``), None if not one."""
    match = _PART.fullmatch(part)
    return match.group(1) if match else None


def slot_name(shipment_type: str, product_index: int) -> str:
    """``order_0_shipment_0_p3``: the ``product_index``-th product of a shipment, lowercased."""
    return pddl_name(f"{shipment_type}_p{product_index}")


def stray_name(index: int) -> str:
    """``stray_3``: the ``index``-th product sensed in a box that fills no slot (misplaced,
    unwanted or faulty)."""
    return f"{STRAY_PREFIX}{index}"


def pddl_name(text: str) -> str:
    """``text`` lowercased with anything but ``[a-z0-9_]`` replaced by ``_`` (a PDDL name)."""
    name = _SANITIZE.sub("_", text.strip().lower())
    if not name or not name[0].isalpha():
        name = "x_" + name
    return name
