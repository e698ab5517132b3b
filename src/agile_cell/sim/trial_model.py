"""The parsed, frozen trial: what a trial file asks of the cell (:func:`agile_cell.sim.trial.load_trial`
makes one from ARIAC 2018 trial YAML).

Frames and conventions (metres, radians, rpy = fixed-axis X-Y-Z as in SDF):

* Order product poses (:class:`ProductSpec`) are in the shipping-box frame: origin at the centre
  of the box base, x across the belt, y along the belt, z up. As in ARIAC, z is not scored.
* Bin parts (``PartPlacement.xyz_in_bin``) are in the bin frame: origin at the centre of the
  bin floor (layout ``BIN_X_M``, ``BIN_Y_M[bin]``, ``BIN_Z_M``), x along world +x (toward the
  rail), y along world +y, z along the floor normal; the frame is pitched with the floor tilt,
  which the cell applies. ``PartPlacement.rpy`` is relative to the bin frame (ARIAC replaces the
  pitch by the tilt; here the tilt is implicit in the frame).
* Model names: ``<type>_<id>``, the ids GEAR 2018 gives the parts (:mod:`.gear_naming`), so a
  trial's ``faulty_products`` name the parts GEAR would make faulty.
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

from agile_cell.cell.part_types import PART_TYPES
from agile_cell.cell.poses import Quat, Vec3, rpy_to_quat
from agile_cell.sim.part_moves import PartMove

PRODUCT_TYPES: Tuple[str, ...] = PART_TYPES
ANNOUNCEMENT_CONDITIONS: Tuple[str, ...] = ("time", "wanted_products", "unwanted_products")
DEFAULT_TIME_LIMIT_S = 500.0
UPDATE_MARKER = "_update"


@dataclass(frozen=True)
class NamedPose:
    """A named, typed thing of the trial file at a pose (xyz, rpy) of its frame."""
    name: str
    type: str
    xyz: Vec3
    rpy: Vec3

    @property
    def quat_xyzw(self) -> Quat:
        """Orientation as a quaternion (x, y, z, w)."""
        return rpy_to_quat(*self.rpy)


@dataclass(frozen=True)
class ProductSpec(NamedPose):
    """One ordered product: its YAML name, type and target pose in the shipping-box frame."""


@dataclass(frozen=True)
class OrderSpec:
    """An order (or an order update ``<base>_update_<k>``) as written in the trial.

    ``announcement_condition_value`` is seconds after the start for ``time`` and a product count
    for ``wanted_products`` / ``unwanted_products``. All ``shipment_count`` shipments carry the
    same ``products``.
    """
    order_id: str
    announcement_condition: str
    announcement_condition_value: float
    shipment_count: int
    products: Tuple[ProductSpec, ...]

    @property
    def is_update(self) -> bool:
        """True for an update of another order (its id contains ``_update``)."""
        return UPDATE_MARKER in self.order_id

    @property
    def base_order_id(self) -> str:
        """The order this one scores as: itself, or the order an update replaces."""
        index = self.order_id.find(UPDATE_MARKER)
        return self.order_id if index < 0 else self.order_id[:index]

    @property
    def start_time_s(self) -> float:
        """Announcement time for time-based orders; ``inf`` for condition-based ones (ARIAC)."""
        if self.announcement_condition == "time":
            return self.announcement_condition_value
        return math.inf

    def shipment_types(self) -> List[str]:
        """``['<base>_shipment_0', ...]``; an update keeps the shipment types of its base order."""
        return [f"{self.base_order_id}_shipment_{index}" for index in range(self.shipment_count)]


@dataclass(frozen=True)
class PartPlacement:
    """A part that starts in a bin: model name (``disk_part_3``), type, bin and pose in the bin frame."""
    name: str
    type: str
    bin: str
    xyz_in_bin: Vec3
    rpy: Vec3

    @property
    def scoped_name(self) -> str:
        """Gazebo-style scoped name, ``bin1|disk_part_3``."""
        return f"{self.bin}|{self.name}"


@dataclass(frozen=True)
class BoxPart:
    """A product that starts in a shipping box (GEAR's ``models_to_spawn`` in the frame
    ``shipping_box_<n>::box_base``): model name, type, box and its part frame's pose in the box
    frame. GEAR's development-mode tests score such boxes without any arm work."""
    name: str
    type: str
    box: str
    xyz_in_box: Vec3
    rpy: Vec3


@dataclass(frozen=True)
class BoxStart:
    """A shipping box on the belt at the start: name (``shipping_box_0``) and logical belt position."""
    name: str
    position: str


@dataclass(frozen=True)
class DropRegion:
    """Faulty-gripper challenge: an attached part of ``product_type_to_drop`` entering the box
    [min_xyz, max_xyz] (in ``frame``) is released and teleported to the destination (same frame)."""
    name: str
    frame: str
    min_xyz: Vec3
    max_xyz: Vec3
    destination_xyz: Vec3
    destination_rpy: Vec3
    product_type_to_drop: str


@dataclass(frozen=True)
class SensorBlackout:
    """Sensors go silent for ``duration_s`` once ``product_count`` products are in boxes."""
    product_count: int
    duration_s: float


#: sensor types a trial's ``sensors`` entry may place (GEAR 2.1.7's user-placeable types)
TEAM_SENSOR_TYPES: Tuple[str, ...] = ("logical_camera", "break_beam", "proximity_sensor",
                                      "laser_profiler", "depth_camera")


@dataclass(frozen=True)
class SensorSpec(NamedPose):
    """A team sensor (GEAR's ``sensors`` entry): name, type and its frame's world pose."""


@dataclass(frozen=True)
class BeltModel:
    """An ARIAC ``belt_models`` entry (kept for completeness; this cell may not spawn them)."""
    type: str
    spawn_time_s: float
    xyz: Vec3
    rpy: Vec3


@dataclass(frozen=True)
class TrialOptions:
    """ARIAC 2018 ``options`` with gear.py's defaults (aliases as sorted (alias, type) pairs)."""
    insert_models_over_bins: bool = False
    spawn_extra_models: bool = False
    gazebo_state_logging: bool = False
    belt_population_cycles: int = 5
    unthrottled_physics_update: bool = False
    model_type_aliases: Tuple[Tuple[str, str], ...] = (
        ("belt_model_type1", "part1"), ("belt_model_type2", "part2"))
    visualize_sensor_views: bool = False
    visualize_drop_regions: bool = False
    disable_shadows: bool = False
    insert_shipping_boxes: bool = True
    start_box_at_belt_center: bool = False
    fill_demo_shipment: bool = False


DEFAULT_SHIPPING_BOXES: Tuple[BoxStart, ...] = (
    BoxStart("shipping_box_0", "bin1"), BoxStart("shipping_box_1", "bin2"))
# GEAR's start_box_at_belt_center: shipping_box_0 at the middle of the belt and shipping_box_1
# at its upstream end (the drone collects at the other end).
BELT_CENTER_SHIPPING_BOXES: Tuple[BoxStart, ...] = (
    BoxStart("shipping_box_0", "bin3"), BoxStart("shipping_box_1", "left_nomansland"))


@dataclass(frozen=True)
class Trial:
    """A validated trial. ``orders`` are sorted by announcement time, condition-based last
    (file order among equals); ``time_limit_s`` is ``inf`` for ARIAC's ``-1`` (no limit)."""
    path: str
    time_limit_s: float
    options: TrialOptions
    orders: Tuple[OrderSpec, ...]
    bin_parts: Tuple[PartPlacement, ...]
    faulty_products: Tuple[str, ...]
    drop_regions: Tuple[DropRegion, ...]
    sensor_blackout: Optional[SensorBlackout]
    shipping_boxes: Tuple[BoxStart, ...]
    random_seed: Optional[int]
    belt_models: Tuple[BeltModel, ...] = field(default=())
    warnings: Tuple[str, ...] = field(default=())
    part_moves: Tuple[PartMove, ...] = field(default=())     # agile_cell extension (sim.part_moves)
    box_parts: Tuple[BoxPart, ...] = field(default=())
    first_order_id: str = ""            # the orders mapping's first key in gear.py's walk
    #: the team's sensors; None (no ``sensors`` entry) keeps the cell's own default layout
    sensors: Optional[Tuple[SensorSpec, ...]] = None

    @property
    def has_time_limit(self) -> bool:
        return math.isfinite(self.time_limit_s)

    def order(self, order_id: str) -> OrderSpec:
        """The order (or update) with this id; KeyError if absent."""
        for spec in self.orders:
            if spec.order_id == order_id:
                return spec
        raise KeyError(order_id)

    def base_orders(self) -> Tuple[OrderSpec, ...]:
        """The orders that are not updates, in announcement order."""
        return tuple(spec for spec in self.orders if not spec.is_update)

    def order_versions(self, base_order_id: str) -> Tuple[OrderSpec, ...]:
        """An order followed by its updates, in announcement order."""
        return tuple(spec for spec in self.orders if spec.base_order_id == base_order_id)

    def is_faulty(self, model_name: str) -> bool:
        """True if the model (``disk_part_3`` or ``bin1|disk_part_3``) is listed as faulty."""
        return model_name.rsplit("|", 1)[-1] in self.faulty_products

    def demo_shipment(self) -> Tuple[ProductSpec, ...]:
        """GEAR's ``fill_demo_shipment``: the products of the order ``gear.py`` lists first (its
        Python 2 dict order, ``first_order_id``) that drop into shipping_box_0 at the start; ()
        without the option, orders or boxes."""
        if not (self.options.fill_demo_shipment and self.first_order_id and self.shipping_boxes):
            return ()
        return self.order(self.first_order_id).products

    def parts_in_bin(self, bin_name: str) -> Tuple[PartPlacement, ...]:
        return tuple(part for part in self.bin_parts if part.bin == bin_name)

    def parts_needed(self) -> Dict[str, int]:
        """Products per type the orders ask for: per base order, the largest count of each type
        over the order and its updates, times its shipment count."""
        needed: Counter = Counter()
        for base in self.base_orders():
            per_type: Counter = Counter()
            for spec in self.order_versions(base.order_id):
                for product_type, count in Counter(p.type for p in spec.products).items():
                    per_type[product_type] = max(per_type[product_type], count * spec.shipment_count)
            needed.update(per_type)
        return dict(needed)

    def parts_available(self) -> Dict[str, int]:
        """Non-faulty bin parts per type."""
        return dict(Counter(part.type for part in self.bin_parts if not self.is_faulty(part.name)))

    def shipments_needed(self) -> int:
        """Shipping boxes the base orders need (one box per shipment)."""
        return sum(max(spec.shipment_count for spec in self.order_versions(base.order_id))
                   for base in self.base_orders())

    def satisfiability_problems(self) -> List[str]:
        """Why the orders cannot all be filled from the bins and boxes (empty list: they can).
        Not an error at load time: insufficient products is an ARIAC agility challenge."""
        problems = []
        available = self.parts_available()
        for product_type, count in sorted(self.parts_needed().items()):
            if available.get(product_type, 0) < count:
                problems.append(f"orders need {count} {product_type} but the bins hold "
                                f"{available.get(product_type, 0)} good ones")
        if self.shipments_needed() > len(self.shipping_boxes):
            problems.append(f"orders need {self.shipments_needed()} shipments but only "
                            f"{len(self.shipping_boxes)} shipping boxes are on the belt")
        return problems
