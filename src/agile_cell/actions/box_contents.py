"""What lies in a shipping box, against what should (pure).

The products a box camera sees in a box are matched to the box's slots: a product of a slot's
type within ARIAC's 3 cm of the slot (and not reported faulty by quality control) fills it, one
product per slot, nearest first. Every other product is a :class:`Stray`: misplaced (its type is
ordered but it fills no slot), unwanted (no slot of its type), or faulty. A stray *blocks* the
slot whose place it occupies (the nearest slot within :data:`BLOCKING_DISTANCE_M` that it does
not fill): that slot is neither filled nor free until the stray is taken out.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Set, Tuple

from agile_cell.actions.orders import Slot
from agile_cell.cell.naming import FAULTY_KIND
from agile_cell.cell.poses import Pose, Quat, Vec3, planar_distance

#: A stray this close (xy, box frame) to a slot's position occupies its place (a part's footprint
#: radius is 0.04-0.07 m; two parts closer than this would touch).
BLOCKING_DISTANCE_M = 0.10
#: A quality-control report within this of a product (xy, box frame) is about that product.
FAULTY_MATCH_M = 0.03


@dataclass(frozen=True)
class Stray:
    """A product in a box that fills no slot.

    Attributes:
        name: the PDDL object (``stray_<i>``), stable while the product stays put.
        box: the box it lies in.
        type: its ARIAC type.
        faulty: quality control reported it (its PDDL kind is then ``faulty``).
        blocks: the slot whose place it occupies ('' for none).
        xyz, quat: its pose in the box frame, as last sensed.
    """

    name: str
    box: str
    type: str
    faulty: bool
    blocks: str
    xyz: Vec3
    quat: Quat

    @property
    def kind(self) -> str:
        """Its PDDL ptype: ``faulty`` for a faulty product, else its type."""
        return FAULTY_KIND if self.faulty else self.type
