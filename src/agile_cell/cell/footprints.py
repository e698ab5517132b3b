"""Parts' real footprints on a floor (bin or shipping box): oriented outlines from the part table.

A cylinder's footprint is its circle (a 24-gon here), a box-shaped part's (piston rod, gasket) its
rectangle turned by the part's yaw. The trial loader uses them to say whether a part lies inside a
bin or a box and whether two parts overlap; the knowledge population, which order slots are
physically in each other's way. Pure python.
"""
from __future__ import annotations

import math
from typing import List, Sequence, Tuple

from agile_cell.cell.part_types import part_shape

Point = Tuple[float, float]
CIRCLE_SIDES = 24


def footprint(part_type: str, x_m: float, y_m: float, yaw_rad: float) -> List[Point]:
    """The outline (convex polygon, counter-clockwise) of ``part_type`` at (x, y) turned by ``yaw``."""
    shape = part_shape(part_type)
    if shape.radius_m is not None:
        r = shape.radius_m
        return [(x_m + r * math.cos(2 * math.pi * k / CIRCLE_SIDES), y_m + r * math.sin(2 * math.pi * k / CIRCLE_SIDES))
                for k in range(CIRCLE_SIDES)]
    half_x, half_y = shape.size_xy_m[0] / 2.0, shape.size_xy_m[1] / 2.0
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return [(x_m + c * dx - s * dy, y_m + s * dx + c * dy)
            for dx, dy in ((half_x, half_y), (-half_x, half_y), (-half_x, -half_y), (half_x, -half_y))]


def _axes(polygon: Sequence[Point]) -> List[Point]:
    axes = []
    for (x1, y1), (x2, y2) in zip(polygon, list(polygon[1:]) + [polygon[0]]):
        length = math.hypot(x2 - x1, y2 - y1)
        if length > 0:
            axes.append(((y1 - y2) / length, (x2 - x1) / length))
    return axes


def overlap_depth_m(a: Sequence[Point], b: Sequence[Point]) -> float:
    """How far two convex outlines overlap (separating-axis test): <= 0 when they do not."""
    depth = math.inf
    for nx, ny in _axes(a) + _axes(b):
        pa = [nx * x + ny * y for x, y in a]
        pb = [nx * x + ny * y for x, y in b]
        depth = min(depth, min(max(pa), max(pb)) - max(min(pa), min(pb)))
        if depth <= 0:
            return depth
    return depth


def outside_by_m(polygon: Sequence[Point], half_x_m: float, half_y_m: float) -> float:
    """How far ``polygon`` reaches past the rectangle |x| <= half_x, |y| <= half_y (<= 0: inside)."""
    return max(max(abs(x) - half_x_m, abs(y) - half_y_m) for x, y in polygon)


#: a part whose footprint overlaps those of at least this many others on its floor (each by more
#: than :data:`OVERLAP_TOLERANCE_M`) rests on them and touches no floor: in a shipping box it does
#: not count (ARIAC, and the cell's box contents)
BRIDGING_OVERLAPS = 2
OVERLAP_TOLERANCE_M = 0.002
#: (part type, x m, y m, yaw rad) of a part lying flat on a floor
Placement = Tuple[str, float, float, float]


def bridging(placements: Sequence[Placement]) -> List[int]:
    """Indices of the ``placements`` (all on one floor) whose part would lie on the parts of two or
    more of the others (:data:`BRIDGING_OVERLAPS`). GEAR's sample_not_enough_products puts three 11 cm
    piston rods 10 cm apart in a box: the middle one bridges the other two."""
    outlines = [footprint(*placement) for placement in placements]
    return [index for index, outline in enumerate(outlines)
            if sum(1 for other_index, other in enumerate(outlines)
                   if other_index != index and overlap_depth_m(outline, other) > OVERLAP_TOLERANCE_M)
            >= BRIDGING_OVERLAPS]
