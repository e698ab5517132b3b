"""Parts' real footprints: a piston rod is long and thin, not a 0.08 m disc."""
import math

from agile_cell.cell.footprints import footprint, outside_by_m, overlap_depth_m


def test_parallel_piston_rods_5_cm_apart_do_not_overlap_crossed_ones_do():
    a = footprint("piston_rod_part", 0.0, 0.0, 0.0)
    b = footprint("piston_rod_part", 0.0, 0.05, 0.0)          # side by side (0.03 m wide)
    assert overlap_depth_m(a, b) <= 0
    crossed = footprint("piston_rod_part", 0.0, 0.05, math.pi / 2)   # 0.11 m long across the other
    assert overlap_depth_m(a, crossed) > 0


def test_discs_overlap_by_the_sum_of_radii_minus_the_distance():
    a = footprint("disk_part", 0.0, 0.0, 0.0)
    b = footprint("disk_part", 0.1, 0.0, 0.0)
    assert abs(overlap_depth_m(a, b) - (0.126 - 0.1)) < 0.003     # 24-gon: within a few mm


def test_a_turned_rod_fits_where_a_straight_one_does_not():
    straight = footprint("piston_rod_part", 0.0, 0.0, 0.0)        # 0.11 along x
    turned = footprint("piston_rod_part", 0.0, 0.0, math.pi / 2)  # 0.11 along y
    assert outside_by_m(straight, 0.05, 0.2) > 0 and outside_by_m(turned, 0.05, 0.2) <= 0
