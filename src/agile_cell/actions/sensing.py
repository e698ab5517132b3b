"""What the sensors say, in model terms: parts in bins, products in boxes, filled slots (pure).

Inputs are plain values taken from the ARIAC messages (the node converts them): a logical
camera view is the camera's world pose plus the (type, pose in the camera frame) of every model
it reports. Part frames are at the part's bottom centre and the box frame at the centre of the
base's top surface, so "lying on" a surface means a small height in that surface's frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Set, Tuple

from agile_cell.cell.poses import (Pose, compose, distance, planar_distance, relative,
                                   yaw_difference)
from agile_cell.actions.orders import Slot
from agile_cell.actions.part_registry import PartSighting
from agile_cell.cell import layout as cell_layout
from agile_cell.cell.pose_rules import DISTANCE_THRESHOLD_M, MAX_PART_TILT_RAD
from agile_cell.cell.poses import rotate_vector

SHIPPING_BOX_TYPE = cell_layout.SHIPPING_BOX_TYPE
BIN_HALF_X_M = 0.25
BIN_HALF_Y_M = 0.31
BOX_INNER_HALF_X_M = 0.24
BOX_INNER_HALF_Y_M = 0.34
MAX_RESTING_HEIGHT_M = 0.04       # a part this high above its support still lies on it
DUPLICATE_DISTANCE_M = 0.01       # two cameras reporting one part
SLOT_POSITION_TOLERANCE_M = DISTANCE_THRESHOLD_M  # ARIAC's pose tolerance
MAX_PICKABLE_TILT_RAD = MAX_PART_TILT_RAD      # the pick rule (cell.pose_rules.liftable)


@dataclass(frozen=True)
class CameraView:
    """One logical camera image: the camera's world pose and (type, pose in camera) per model."""

    camera_pose: Pose
    models: Tuple[Tuple[str, Pose], ...]

    def world_models(self) -> List[Tuple[str, Pose]]:
        """Every model with its world pose."""
        return [(model_type, compose(self.camera_pose, pose)) for model_type, pose in self.models]


@dataclass(frozen=True)
class BoxProduct:
    """A product lying in a box: type and pose in the box frame."""

    type: str
    pose: Pose


def tilt_of(quat) -> float:
    """Angle (rad) between a part's axis (its frame's z) and world up."""
    axis = rotate_vector(quat, (0.0, 0.0, 1.0))
    return math.acos(max(-1.0, min(1.0, axis[2])))


def bin_sightings(bin_name: str, view: CameraView, bin_frame: Pose,
                  max_height_m: float = MAX_RESTING_HEIGHT_M,
                  max_tilt_rad: float = MAX_PICKABLE_TILT_RAD) -> List[PartSighting]:
    """Parts the camera over ``bin_name`` sees lying on that bin's floor, right way up enough
    to be picked (held parts, and parts fallen on their side or flipped, are left out)."""
    sightings = []
    for model_type, world in view.world_models():
        if model_type == SHIPPING_BOX_TYPE or tilt_of(world[1]) > max_tilt_rad:
            continue
        local, _ = relative(bin_frame, world)
        if (abs(local[0]) <= BIN_HALF_X_M and abs(local[1]) <= BIN_HALF_Y_M
                and -max_height_m <= local[2] <= max_height_m):
            sightings.append(PartSighting(model_type, bin_name, tuple(world[0]), tuple(world[1])))
    return sightings


def world_products(views: Iterable[CameraView]) -> List[Tuple[str, Pose]]:
    """Every non-box model of several cameras in world, duplicates (seen twice) merged."""
    merged: List[Tuple[str, Pose]] = []
    for view in views:
        for model_type, world in view.world_models():
            if model_type == SHIPPING_BOX_TYPE:
                continue
            if any(t == model_type and distance(p[0], world[0]) <= DUPLICATE_DISTANCE_M
                   for t, p in merged):
                continue
            merged.append((model_type, world))
    return merged


def box_products(products: Iterable[Tuple[str, Pose]], box_frame: Pose,
                 max_height_m: float = MAX_RESTING_HEIGHT_M) -> List[BoxProduct]:
    """The products (world poses) lying on the base of the box at ``box_frame``."""
    inside = []
    for model_type, world in products:
        local = relative(box_frame, world)
        x, y, z = local[0]
        if (abs(x) <= BOX_INNER_HALF_X_M and abs(y) <= BOX_INNER_HALF_Y_M
                and -max_height_m <= z <= max_height_m):
            inside.append(BoxProduct(model_type, local))
    return inside


def filled_slots(slots: Sequence[Slot], products: Sequence[BoxProduct],
                 position_tolerance_m: float = SLOT_POSITION_TOLERANCE_M,
                 yaw_tolerance_rad: Optional[float] = None) -> Set[str]:
    """Slots holding a product of their type within tolerance (one product fills one slot).

    Pairs are taken nearest first. ``yaw_tolerance_rad`` None ignores orientation (a disk
    looks the same at any yaw; the scorer judges poses, this only says "occupied").
    """
    pairs = []
    for slot in slots:
        for index, product in enumerate(products):
            if product.type != slot.type:
                continue
            gap = planar_distance(product.pose[0], slot.xyz)
            if gap > position_tolerance_m:
                continue
            if yaw_tolerance_rad is not None and yaw_difference(product.pose[1], slot.quat) > yaw_tolerance_rad:
                continue
            pairs.append((gap, slot.name, index))
    filled: Set[str] = set()
    used: Set[int] = set()
    for _, name, index in sorted(pairs):
        if name in filled or index in used:
            continue
        filled.add(name)
        used.add(index)
    return filled
