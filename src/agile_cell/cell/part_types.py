"""The one part table: the five ARIAC 2018 product types, their sizes and colours.

Frame convention: a part's *frame* is the centre of its bottom face, z along the part's axis
(up when it lies as spawned); its top face is ``height_m`` along that z. A part resting on a
surface has frame z = surface z, so an order pose ``xyz: [x, y, 0]`` in the box frame means
"lying on the box base at x, y".

The simulator builds its bodies from this table (``sim.part_bodies``), the motion planner its grasps
and clearance spheres (``kinematics.grasp``) and the trial loader its checks (``sim.trial``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional, Tuple

Rgba = Tuple[float, float, float, float]


class UnknownPartType(ValueError):
    """A product type the cell does not know."""


@dataclass(frozen=True)
class PartShape:
    """One product type: a cylinder (``radius_m``) or a box (``size_xy_m``), ``height_m`` tall.

    ``check_radius_m`` is the radius around the part's origin the trial loader uses to reject
    overlapping or out-of-bin parts: exact for the cylinders, a generous estimate for the
    piston rod (off-centre origin in ARIAC) and the gasket (a mesh in ARIAC).
    """

    type: str
    height_m: float
    check_radius_m: float
    radius_m: Optional[float] = None
    size_xy_m: Optional[Tuple[float, float]] = None
    rgba: Rgba = (0.6, 0.6, 0.6, 1.0)

    @property
    def half_height_m(self) -> float:
        """Distance from the part frame (bottom centre) to the centre of mass."""
        return self.height_m / 2.0

    @property
    def mark_offset_x_m(self) -> float:
        """Where the orientation mark sits on the top face, along the part's +x."""
        reach = self.radius_m if self.radius_m is not None else self.size_xy_m[0] / 2.0
        return 0.6 * reach


# ARIAC's order (trial model ids are drawn per type in this order).
PART_SHAPES: Dict[str, PartShape] = {
    "gear_part": PartShape("gear_part", 0.012, 0.039, radius_m=0.039, rgba=(0.3, 0.7, 0.3, 1.0)),
    "disk_part": PartShape("disk_part", 0.023, 0.063, radius_m=0.063, rgba=(0.35, 0.45, 0.75, 1.0)),
    "pulley_part": PartShape("pulley_part", 0.07, 0.1125, radius_m=0.1125, rgba=(0.75, 0.45, 0.3, 1.0)),
    "piston_rod_part": PartShape("piston_rod_part", 0.0075, 0.08, size_xy_m=(0.11, 0.03),
                                 rgba=(0.7, 0.7, 0.75, 1.0)),
    "gasket_part": PartShape("gasket_part", 0.02, 0.065, size_xy_m=(0.1, 0.07),
                             rgba=(0.8, 0.3, 0.6, 1.0)),
}

PART_TYPES: Tuple[str, ...] = tuple(PART_SHAPES)


def part_shape(part_type: str) -> PartShape:
    """The shape of ``part_type``; raises UnknownPartType for an unknown type."""
    try:
        return PART_SHAPES[part_type]
    except KeyError:
        raise UnknownPartType(f"unknown part type '{part_type}' (known: {', '.join(PART_TYPES)})") from None
