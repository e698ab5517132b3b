"""The parts a trial puts in the bins, as GEAR 2018 places and names them.

Two sections make them: ``models_over_bins`` (GEAR's grids per bin and type, plus this cell's
``extra_models`` extension: single parts placed individually) and GEAR's ``models_to_spawn``
(with ``options.spawn_extra_models``: poses in ``binN::link`` or ``world``, over a bin).

* Grid positions (``xyz_start``/``xyz_end``, an extra model's ``xyz``) are given from GEAR's
  grid origin, ``BIN_GRID_ORIGIN_XY`` = (-0.125, -0.175) from the floor centre: GEAR's
  ``gear.py`` takes the bin origin minus (bin_depth/2, bin_width/2) with its own constants
  (0.25, 0.35), not the floor's size (0.5 x 0.62), so ARIAC's trial files put their grids where
  GEAR puts them (qual1a's gears from (0, 0) to (0.3, 0.37) lie across the middle of the bin,
  not against its -x and -y walls); ``PartPlacement.xyz_in_bin`` is from the floor centre.
  A bin's ``xyz`` overrides its grid origin (world frame), moving every part of the bin.
* Names: ids per type from 1 in the order GEAR's ``gear.py`` meets the parts, walking Python 2
  dicts (top-level keys, bins, grid types, ``models_to_spawn`` frames and models), grids
  x-major, a bin's ``extra_models`` after its grids in file order. With ``random_seed`` the ids
  are drawn, unique across types, from ``range(0, 150)`` (30 per type), exactly as GEAR 2018
  draws them (:func:`~agile_cell.sim.gear_naming.gear_random_ids`), so a trial file's
  ``faulty_products`` name the parts GEAR would make faulty (qual1b's ``piston_rod_part_91`` is
  its eighth rod, bin1's second).
* ``models_to_spawn`` poses in ``binN::link`` (GEAR's bin model: the bin frame turned half a
  turn about z) or ``world`` (over a bin) become bin parts; poses in ``shipping_box_<n>::box_base``
  (the box frame) become parts in that box (:class:`~agile_cell.sim.trial_model.BoxPart`).

Each function takes the trial parser's :class:`~agile_cell.sim.trial_checks.TrialChecks`.
"""
from __future__ import annotations

import math
import re
from collections import Counter
from typing import Any, List, Mapping, NamedTuple, Optional, Sequence, Tuple

from agile_cell.cell.footprints import footprint, outside_by_m
from agile_cell.cell.layout import BIN_DEPTH_M, BIN_FRAME_RPY, BIN_NAMES, BIN_WIDTH_M, BIN_X_M, BIN_Y_M, BIN_Z_M
from agile_cell.cell.poses import Vec3
from agile_cell.sim.gear_naming import RANDOM_IDS_PER_TYPE, gear_random_ids, py2_ranks
from agile_cell.sim.trial_checks import TrialChecks, join
from agile_cell.sim.trial_model import PartPlacement

# A part's real footprint (cell.footprints) that reaches closer than this to a bin's outer edge
# lies in its wall (a warning: ARIAC runs it).
BIN_WALL_MARGIN_M = 0.02                  # the bins' wall thickness
GEAR_BIN_DEPTH_M = 0.25                   # GEAR 2018 gear.py's bin_depth and bin_width: the grid
GEAR_BIN_WIDTH_M = 0.35                   # origin only (the floor is BIN_DEPTH_M x BIN_WIDTH_M)
BIN_GRID_ORIGIN_XY: Tuple[float, float] = (-GEAR_BIN_DEPTH_M / 2.0, -GEAR_BIN_WIDTH_M / 2.0)
GEAR_BIN_DROP_M = 0.08                    # gear.py spawns bin grids this far above the bin origin

_BIN_LINK_RE = re.compile(r"^(?P<bin>bin\d+)::link$")
_BOX_BASE_RE = re.compile(r"^(?P<box>shipping_box_\d+)::box_base$")


def box_of_frame(frame: str) -> Optional[str]:
    """The box a ``models_to_spawn`` frame ``shipping_box_<n>::box_base`` names, else None."""
    match = _BOX_BASE_RE.match(frame)
    return match.group("box") if match is not None else None


class PendingPart(NamedTuple):
    """A bin (or box) part before it is named: where it lies, the key it came from and GEAR's rank
    of it in its section (the top-level key ``section``). ``bin`` is a box name for a part spawned
    in a shipping box; its ``xyz``/``rpy`` are then in the box frame."""
    bin: str
    type: str
    xyz: Vec3
    rpy: Vec3
    key: str
    rank: Tuple[int, ...]
    section: str


def parse_models_over_bins(checks: TrialChecks, value: Any) -> List[PendingPart]:
    """The parts of ``models_over_bins`` (bin1..bin5, then file order), unnamed, each with the
    rank GEAR's ``gear.py`` meets it at (:mod:`.gear_naming`: its bins and each bin's types in
    Python 2 dict order, a grid x-major; the ``extra_models`` extension after a bin's grids)."""
    bins = checks.mapping(value, "models_over_bins", allow_none=True)
    for bin_name in bins:
        if bin_name not in BIN_NAMES:
            raise checks.fail(join("models_over_bins", str(bin_name)),
                              f"unknown bin (known: {', '.join(BIN_NAMES)})")
    bin_rank = py2_ranks(bins)
    pending: List[PendingPart] = []
    for bin_name in BIN_NAMES:
        if bin_name not in bins:
            continue
        bin_key = join("models_over_bins", bin_name)
        bin_map = checks.mapping(bins[bin_name], bin_key)
        checks.check_keys(bin_map, bin_key, ("models", "extra_models", "xyz"))
        origin_key = join(bin_key, "xyz")
        shift = grid_origin_shift(checks, bin_name, bin_map.get("xyz"), origin_key)
        models_key = join(bin_key, "models")
        grids = checks.mapping(bin_map.get("models"), models_key, allow_none=True)
        type_rank = py2_ranks(grids)
        for type_name, grid in grids.items():
            type_key = join(models_key, str(type_name))
            product_type = checks.product_type(type_name, type_key)
            for index, (xyz, rpy) in enumerate(parse_grid(checks, grid, type_key)):
                pending.append(PendingPart(bin_name, product_type, shifted(checks, xyz, shift, origin_key), rpy,
                                           type_key, (bin_rank[bin_name], 0, type_rank[str(type_name)], index),
                                           "models_over_bins"))
        extras_key = join(bin_key, "extra_models")
        for index, (label, extra) in enumerate(
                checks.mapping(bin_map.get("extra_models"), extras_key, allow_none=True).items()):
            extra_key = join(extras_key, checks.name_key(label, extras_key))
            extra_map = checks.mapping(extra, extra_key)
            checks.check_keys(extra_map, extra_key, ("type", "pose"), required=("type", "pose"))
            product_type = checks.product_type(extra_map["type"], join(extra_key, "type"))
            xyz, rpy = checks.pose(extra_map["pose"], join(extra_key, "pose"))
            pending.append(PendingPart(bin_name, product_type, shifted(checks, grid_to_bin(xyz), shift, origin_key),
                                       rpy, extra_key, (bin_rank[bin_name], 1, 0, index), "models_over_bins"))
    return pending


def parse_models_to_spawn(checks: TrialChecks, value: Any) -> List[PendingPart]:
    """GEAR's ``models_to_spawn``: ``<frame>: {models: {label: {type, pose}}}``, the pose in the
    frame ``binN::link`` (GEAR's bin model: its origin is the bin's, 0.75 m up, turned half a turn
    about z, so x and y point the other way from the bin frame's) or ``world`` (then over a bin).
    Ranked as ``gear.py`` meets them: frames, then each frame's models, in Python 2 dict order."""
    frames = checks.mapping(value, "models_to_spawn", allow_none=True)
    frame_rank = py2_ranks(frames)
    pending: List[PendingPart] = []
    for frame, frame_data in frames.items():
        frame_key = join("models_to_spawn", checks.name_key(frame, "models_to_spawn"))
        frame_map = checks.mapping(frame_data, frame_key)
        checks.check_keys(frame_map, frame_key, ("models",), required=("models",))
        models_key = join(frame_key, "models")
        models = checks.mapping(frame_map["models"], models_key, allow_none=True)
        model_rank = py2_ranks(models)
        for label, model in models.items():
            model_key = join(models_key, checks.name_key(label, models_key))
            model_map = checks.mapping(model, model_key)
            checks.check_keys(model_map, model_key, ("type", "pose"), required=("type", "pose"))
            product_type = checks.product_type(model_map["type"], join(model_key, "type"))
            xyz, rpy = checks.pose(model_map["pose"], join(model_key, "pose"))
            box = box_of_frame(str(frame))
            if box is not None:
                if xyz[2] < 0.0:
                    raise checks.fail(join(model_key, "pose.xyz"), f"puts a part {-xyz[2]:.3f} m below the base of {box}")
                bin_name, xyz_in_bin, rpy_in_bin = box, xyz, rpy
            else:
                bin_name, xyz_in_bin, rpy_in_bin = spawn_frame_to_bin(checks, str(frame), xyz, rpy, frame_key)
            pending.append(PendingPart(bin_name, product_type, xyz_in_bin, rpy_in_bin, model_key,
                                       (frame_rank[str(frame)], 0, model_rank[str(label)], 0), "models_to_spawn"))
    return pending


def spawn_frame_to_bin(checks: TrialChecks, frame: str, xyz: Vec3, rpy: Vec3,
                       key: str) -> Tuple[str, Vec3, Vec3]:
    """A ``models_to_spawn`` pose as (bin, bin-frame position, rpy relative to the bin frame)."""
    match = _BIN_LINK_RE.match(frame)
    if match is not None and match.group("bin") in BIN_NAMES:
        bin_name = match.group("bin")
        # GEAR's link frame is the bin frame turned half a turn about its z (BIN_RPY's yaw)
        moved = (-xyz[0], -xyz[1], xyz[2])
        turned = (rpy[0], rpy[1], math.atan2(math.sin(rpy[2] - math.pi), math.cos(rpy[2] - math.pi)))
    elif frame in ("world", ""):
        over = [b for b in BIN_NAMES if abs(xyz[0] - BIN_X_M) <= BIN_DEPTH_M / 2.0
                and abs(xyz[1] - BIN_Y_M[b]) <= BIN_WIDTH_M / 2.0]
        if not over:
            raise checks.fail(key, f"({xyz[0]:g}, {xyz[1]:g}) lies over no bin: this cell spawns models in bins")
        bin_name = over[0]
        moved = world_to_bin(bin_name, xyz)
        turned = rpy        # yaw about the world's z is yaw about the floor's normal to 2 %; the part falls
    else:
        raise checks.fail(key, f"frame '{frame}': this cell spawns models in binN::link (bin1..bin5), "
                               f"shipping_box_<n>::box_base or world")
    if moved[2] < 0.0:
        raise checks.fail(key, f"puts a part {-moved[2]:.3f} m below the floor of {bin_name}")
    return bin_name, (round(moved[0], 12), round(moved[1], 12), round(moved[2], 12)), turned


def world_to_bin(bin_name: str, xyz: Vec3) -> Vec3:
    """A world position in ``bin_name``'s frame (its floor tilted by ``BIN_FRAME_RPY``'s pitch)."""
    dx, dy, dz = xyz[0] - BIN_X_M, xyz[1] - BIN_Y_M[bin_name], xyz[2] - BIN_Z_M
    pitch = BIN_FRAME_RPY[1]
    return (math.cos(pitch) * dx - math.sin(pitch) * dz, dy, math.sin(pitch) * dx + math.cos(pitch) * dz)


def place_parts(checks: TrialChecks, pending: Sequence[PendingPart], section_rank: Mapping[str, int],
                random_seed: Optional[int]) -> List[PartPlacement]:
    """Name ``pending`` in GEAR's order: its sections (top-level keys) by ``section_rank``
    (Python 2 dict order), then each entry's rank; returns the parts in ``pending``'s order, checked."""
    order = sorted(range(len(pending)), key=lambda i: (section_rank.get(pending[i].section, 0), pending[i].rank))
    names = model_names(checks, [pending[i].type for i in order], random_seed)
    named = dict(zip(order, names))
    parts = []
    for index, entry in enumerate(pending):
        if entry.bin in BIN_NAMES:
            check_in_bin(checks, named[index], entry.type, entry.xyz, entry.rpy, entry.key)
        parts.append(PartPlacement(named[index], entry.type, entry.bin, entry.xyz, entry.rpy))
    for bin_name in BIN_NAMES:
        checks.check_no_overlap([(p.name, p.type, p.xyz_in_bin, p.rpy) for p in parts if p.bin == bin_name],
                                join("models_over_bins", bin_name), f"in {bin_name}")
    return parts


def grid_origin_shift(checks: TrialChecks, bin_name: str, value: Any, key: str) -> Vec3:
    """How far a bin's ``xyz`` (GEAR's override of its grid origin, world frame) moves its parts.

    GEAR's default grid origin is the bin origin minus (bin_depth/2, bin_width/2), 8 cm up; an
    override replaces it, so every part of the bin moves by the difference (z: the height at
    which the parts are let go above the floor). None (no override): no shift.
    """
    if value is None:
        return (0.0, 0.0, 0.0)
    xyz = checks.vec3(value, key)
    default = (BIN_X_M + BIN_GRID_ORIGIN_XY[0], BIN_Y_M[bin_name] + BIN_GRID_ORIGIN_XY[1],
               BIN_Z_M + GEAR_BIN_DROP_M)
    return (round(xyz[0] - default[0], 12), round(xyz[1] - default[1], 12), round(xyz[2] - default[2], 12))


def shifted(checks: TrialChecks, xyz_in_bin: Vec3, shift: Vec3, key: str) -> Vec3:
    """A bin-frame position moved by a grid-origin override; an override that puts a part below the
    bin floor is an error. Without an override the file's own position is kept unchecked: ARIAC
    loads it, and the error would name an ``xyz`` key the file does not have."""
    if shift == (0.0, 0.0, 0.0):
        return xyz_in_bin
    moved = (round(xyz_in_bin[0] + shift[0], 12), round(xyz_in_bin[1] + shift[1], 12),
             round(xyz_in_bin[2] + shift[2], 12))
    if moved[2] < 0.0:
        raise checks.fail(key, f"this grid origin puts a part {-moved[2]:.3f} m below the bin floor "
                               f"(GEAR's default is {BIN_Z_M + GEAR_BIN_DROP_M:g} m up)")
    return moved


def parse_grid(checks: TrialChecks, value: Any, key: str) -> List[Tuple[Vec3, Vec3]]:
    """A GEAR grid's parts, x-major: (bin-frame position, rpy)."""
    grid = checks.mapping(value, key)
    fields = ("xyz_start", "xyz_end", "rpy", "num_models_x", "num_models_y")
    checks.check_keys(grid, key, fields, required=fields)
    start = checks.vec3(grid["xyz_start"], join(key, "xyz_start"))
    end = checks.vec3(grid["xyz_end"], join(key, "xyz_end"))
    rpy = checks.vec3(grid["rpy"], join(key, "rpy"))
    count_x = checks.integer(grid["num_models_x"], join(key, "num_models_x"))
    count_y = checks.integer(grid["num_models_y"], join(key, "num_models_y"))
    step_x = (end[0] - start[0]) / max(1, count_x - 1)
    step_y = (end[1] - start[1]) / max(1, count_y - 1)
    return [(grid_to_bin((start[0] + ix * step_x, start[1] + iy * step_y, start[2])), rpy)
            for ix in range(count_x) for iy in range(count_y)]


def model_names(checks: TrialChecks, types: Sequence[str], random_seed: Optional[int]) -> List[str]:
    """GEAR's names of parts of these types, in this order (ids per type from 1, or drawn)."""
    counts: Counter = Counter()
    ids_by_type = gear_random_ids(random_seed) if random_seed is not None else {}
    names = []
    for product_type in types:
        index = counts[product_type]
        counts[product_type] += 1
        if random_seed is None:
            names.append(f"{product_type}_{index + 1}")
        elif index >= RANDOM_IDS_PER_TYPE:
            raise checks.fail("models_over_bins", f"with random_seed at most {RANDOM_IDS_PER_TYPE} "
                                                  f"models per type are allowed ({product_type})")
        else:
            names.append(f"{product_type}_{ids_by_type[product_type][index]}")
    return names


def check_in_bin(checks: TrialChecks, name: str, product_type: str, xyz: Vec3, rpy: Vec3, key: str) -> None:
    """A part whose real footprint reaches past the bin's inner walls: a warning (ARIAC runs it)."""
    half_x = BIN_DEPTH_M / 2.0 - BIN_WALL_MARGIN_M
    half_y = BIN_WIDTH_M / 2.0 - BIN_WALL_MARGIN_M
    past = outside_by_m(footprint(product_type, xyz[0], xyz[1], rpy[2]), half_x, half_y)
    if past > 1e-9:
        grid_x, grid_y = xyz[0] - BIN_GRID_ORIGIN_XY[0], xyz[1] - BIN_GRID_ORIGIN_XY[1]
        checks.warn(key, f"{name} ({product_type}) at ({grid_x:g}, {grid_y:g}) from the grid origin "
                         f"reaches {past:.3f} m into the bin's wall")


def grid_to_bin(xyz_in_grid: Vec3) -> Vec3:
    """Grid-origin (GEAR's) coordinates to bin-frame (floor centre) ones, rounded to 1e-12 m."""
    return (round(xyz_in_grid[0] + BIN_GRID_ORIGIN_XY[0], 12),
            round(xyz_in_grid[1] + BIN_GRID_ORIGIN_XY[1], 12), xyz_in_grid[2])
