"""The cell's RViz markers (pure): one per bin, the belt, each box, each part, sized from the cell."""
import pytest

from agile_cell.cell import layout
from agile_cell.cell.part_types import part_shape
from agile_cell.gear.markers import CUBE, CYLINDER, cell_markers

IDENTITY = (0.0, 0.0, 0.0, 1.0)


def _scene():
    bins = {name: ((layout.BIN_X_M, layout.BIN_Y_M[name], layout.BIN_Z_M), IDENTITY) for name in layout.BIN_NAMES}
    belt = ((layout.BELT_X_M, 1.0, layout.BELT_TOP_Z_M), IDENTITY)
    boxes = {"shipping_box_0": ((0.8, 0.3, 0.58), IDENTITY)}
    parts = {"disk_part_1": ("disk_part", ((0.1, 0.2, 0.77), IDENTITY)),
             "piston_rod_part_2": ("piston_rod_part", ((0.1, 0.4, 0.77), IDENTITY))}
    return cell_markers(bins, belt, boxes, parts)


def test_one_marker_per_bin_belt_box_and_part():
    markers = _scene()
    counts = {}
    for marker in markers:
        counts[marker.ns] = counts.get(marker.ns, 0) + 1
    assert counts == {"bins": 5, "belt": 1, "shipping_boxes": 1, "parts": 2}
    assert len({(m.ns, m.marker_id) for m in markers}) == len(markers)
    assert all(m.frame == "world" for m in markers)


def test_parts_are_sized_and_centred_from_the_part_table():
    parts = [m for m in _scene() if m.ns == "parts"]
    disk, rod = parts
    shape = part_shape("disk_part")
    assert disk.shape == CYLINDER and disk.scale == pytest.approx((2 * shape.radius_m, 2 * shape.radius_m,
                                                                   shape.height_m))
    assert disk.xyz[2] == pytest.approx(0.77 + shape.half_height_m)    # frame at the bottom, marker centred
    assert rod.shape == CUBE and rod.scale[:2] == part_shape("piston_rod_part").size_xy_m


def test_a_box_marker_has_the_box_outline():
    box = next(m for m in _scene() if m.ns == "shipping_boxes")
    assert box.scale == layout.SHIPPING_BOX_OUTER_M and box.marker_id == 0
