# Over 600 lines: one file format, ARIAC 2018 trial YAML: its dataclasses and the check of every key.
"""ARIAC 2018 trial-configuration YAML: loading, validation and the parsed, frozen ``Trial``.

``load_trial(path)`` reads one trial file with the top-level keys of ARIAC 2018's ``gear.py``
(``time_limit``, ``options``, ``orders``, ``models_over_bins``, ``models_to_spawn``,
``belt_models``, ``faulty_products``, ``drops``, ``sensor_blackout``, ``random_seed``) plus two
documented extensions of this cell: ``shipping_boxes`` (which boxes ride the belt and at which logical belt
position each starts) and ``models_over_bins.binN.extra_models`` (single parts placed
individually, e.g. a disk a few centimetres off its grid place). ``config/trials/README.md``
documents every key.

Validation is strict where ARIAC only warned: an unknown key at any level, a wrong type, an
unknown product type, bin or belt position, a negative count, a part outside its bin or two
parts overlapping, a product outside the shipping box... raise
``agile_cell.sim.errors.TrialError(path, dotted_key, problem)``, e.g. key
``orders.order_0.products.p1.type``. YAML syntax errors and duplicate mapping keys also become
``TrialError``. Vector components (``xyz``, ``rpy``, ``xyz_start``...) may be numbers or
arithmetic strings such as ``'pi/2'`` or ``'-(pi - 0.1)'``; they are evaluated by a small safe
parser (numbers, ``pi``, ``+ - * /``, parentheses), never by ``eval``.

Frames and conventions (metres, radians, rpy = fixed-axis X-Y-Z as in SDF):

* Order product poses are in the shipping-box frame: origin at the centre of the box base,
  x across the belt (box inner half-width ``BOX_INNER_HALF_X_M``), y along the belt
  (``BOX_INNER_HALF_Y_M``), z up. As in ARIAC, z is not scored.
* Bin parts (``PartPlacement.xyz_in_bin``) are in the bin frame: origin at the centre of the
  bin floor (layout ``BIN_X_M``, ``BIN_Y_M[bin]``, ``BIN_Z_M``), x along world +x (toward the
  rail), y along world +y, z along the floor normal; the frame is pitched with the floor tilt,
  which the cell applies. ``xyz_start``/``xyz_end``/extra-model ``xyz`` are given from GEAR's
  grid origin, ``BIN_GRID_ORIGIN_XY`` = (-0.125, -0.175) from the floor centre: GEAR's
  ``gear.py`` takes the bin origin minus (bin_depth/2, bin_width/2) with its own constants
  (0.25, 0.35), not the floor's size (0.5 x 0.62), so ARIAC's trial files put their grids where
  GEAR puts them (qual1a's gears from (0, 0) to (0.3, 0.37) lie across the middle of the bin,
  not against its -x and -y walls); ``xyz_in_bin`` is re-expressed from the floor centre.
  ``PartPlacement.rpy`` is relative to the bin frame (ARIAC replaces the pitch by the tilt; here
  the tilt is implicit in the frame).
* Model names: ``<type>_<id>``, as GEAR 2018 gives them (:mod:`.gear_naming`): ids per type from
  1 in the order its ``gear.py`` meets the parts, walking Python 2 dicts (top-level keys, bins,
  grid types, ``models_to_spawn`` frames and models), grids x-major, a bin's ``extra_models`` after
  its grids in file order. With ``random_seed`` the ids are drawn, unique across types, from
  ``range(0, 150)`` (30 per type), exactly as GEAR 2018 draws them (:func:`gear_random_ids`), so a
  trial file's ``faulty_products`` name the parts GEAR would make faulty (qual1b's
  ``piston_rod_part_91`` is its eighth rod, bin1's second).
* ``models_to_spawn`` (GEAR's, with ``options.spawn_extra_models``): poses in ``binN::link`` (GEAR's
  bin model: the bin frame turned half a turn about z) or ``world`` (over a bin) become bin parts.
"""
from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Mapping, NamedTuple, Optional, Sequence, Tuple

import yaml

from agile_cell.cell.layout import (
    BELT_POSITIONS, BIN_DEPTH_M, BIN_FRAME_RPY, BIN_NAMES, BIN_WIDTH_M, BIN_X_M, BIN_Y_M, BIN_Z_M,
    SHIPPING_BOX_OUTER_M)
from agile_cell.cell.parts import PART_SHAPES, PART_TYPES
from agile_cell.cell.poses import Quat, Vec3, rpy_to_quat
from agile_cell.sim.errors import TrialError
from agile_cell.cell.footprints import footprint, outside_by_m, overlap_depth_m
from agile_cell.sim.expression import evaluate_expression
from agile_cell.sim.gear_naming import (  # noqa: F401  (GEAR_PRODUCT_ORDER, gear_random_ids: part of this API)
    GEAR_PRODUCT_ORDER, RANDOM_ID_POOL_SIZE, RANDOM_IDS_PER_TYPE, gear_random_ids, py2_ranks)
from agile_cell.sim.part_moves import PartMove, parse_part_moves

PRODUCT_TYPES: Tuple[str, ...] = PART_TYPES
ANNOUNCEMENT_CONDITIONS: Tuple[str, ...] = ("time", "wanted_products", "unwanted_products")
DEFAULT_TIME_LIMIT_S = 500.0
UPDATE_MARKER = "_update"

# Validation-only footprints (``PartShape.check_radius_m``): radius of the circle (m) around
# a part's origin that its outline stays inside, seen from above.
BIN_WALL_MARGIN_M = 0.02                  # the bins' wall thickness
BOX_WALL_MARGIN_M = 0.03
BOX_INNER_HALF_X_M = SHIPPING_BOX_OUTER_M[0] / 2.0 - BOX_WALL_MARGIN_M   # 0.22
BOX_INNER_HALF_Y_M = SHIPPING_BOX_OUTER_M[1] / 2.0 - BOX_WALL_MARGIN_M   # 0.32
GEAR_BIN_DEPTH_M = 0.25                   # GEAR 2018 gear.py's bin_depth and bin_width: the grid
GEAR_BIN_WIDTH_M = 0.35                   # origin only (the floor is BIN_DEPTH_M x BIN_WIDTH_M)
BIN_GRID_ORIGIN_XY: Tuple[float, float] = (-GEAR_BIN_DEPTH_M / 2.0, -GEAR_BIN_WIDTH_M / 2.0)
GEAR_BIN_DROP_M = 0.08                    # gear.py spawns bin grids this far above the bin origin

_BOX_NAME_RE = re.compile(r"^shipping_box_\d+$")
_ORDER_ID_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_MODEL_NAME_RE = re.compile(r"^(?P<type>[a-z_]+?)_(?P<id>\d+)$")
_BIN_LINK_RE = re.compile(r"^(?P<bin>bin\d+)::link$")

#: options a trial may set to true that change nothing here (a warning says so)
_IGNORED_OPTIONS: Dict[str, str] = {
    "fill_demo_shipment": "GEAR's test aid (the first order's products dropped into shipping_box_0) "
                          "is not simulated",
    "start_box_at_belt_center": "the boxes and where they start come from shipping_boxes",
}

_UNSUPPORTED_ARIAC_KEYS: Dict[str, str] = {
    "sensors": "the cell's sensors are fixed (user sensor files are not read)",
    "joint_limited_ur10": "the UR10's joint limits are fixed by the cell",
    "arm": "the arm is always the cell's UR10",
}

# ---- dataclasses -------------------------------------------------------------------------


@dataclass(frozen=True)
class ProductSpec:
    """One ordered product: its YAML name, type and target pose in the shipping-box frame."""
    name: str
    type: str
    xyz: Vec3
    rpy: Vec3

    @property
    def quat_xyzw(self) -> Quat:
        """Target orientation as a quaternion (x, y, z, w)."""
        return rpy_to_quat(*self.rpy)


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


# ---- YAML reading ------------------------------------------------------------------------


class _DuplicateKeyError(Exception):
    def __init__(self, key: Any, line: int, column: int) -> None:
        super().__init__(key)
        self.key, self.line, self.column = key, line, column


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys in a mapping (PyYAML silently keeps the last)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> Dict[Any, Any]:
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                duplicate = key in seen
            except TypeError:
                duplicate = False
            if duplicate:
                mark = key_node.start_mark
                raise _DuplicateKeyError(key, mark.line + 1, mark.column + 1)
            try:
                seen.add(key)
            except TypeError:
                pass
        return super().construct_mapping(node, deep=deep)


def load_trial(path: str) -> Trial:
    """Read, validate and expand the trial YAML at ``path``; TrialError names file and key."""
    try:
        with open(path, "r", encoding="utf-8") as stream:
            text = stream.read()
    except OSError as error:
        raise TrialError(path, "<file>", f"cannot read the file: {error.strerror or error}") from error
    except UnicodeDecodeError:
        raise TrialError(path, "<file>", "not a text file (not UTF-8): a trial is a YAML file") from None
    if "\x00" in text:
        raise TrialError(path, "<file>", "not a text file (it holds NUL bytes): a trial is a YAML file") from None
    if all(not line.strip() or line.lstrip().startswith("#") for line in text.splitlines()):
        raise TrialError(path, "<file>", "the file is empty (no YAML document) [hint: start from "
                                         "config/trials/default.yaml]")
    return load_trial_text(text, path)


def load_trial_text(text: str, path: str = "<string>") -> Trial:
    """As ``load_trial`` for YAML text; ``path`` only names the source in errors."""
    try:
        document = yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except _DuplicateKeyError as error:
        raise TrialError(path, str(error.key),
                         f"duplicate key at line {error.line}, column {error.column}") from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None) or str(error)
        raise TrialError(path, "<file>", f"YAML syntax error{where}: {problem}") from None
    except RecursionError:
        raise TrialError(path, "<file>", "the YAML is nested too deeply") from None
    try:
        return parse_trial(document, path)
    except RecursionError:
        raise TrialError(path, "<file>", "an expression or value is nested too deeply") from None


def parse_trial(document: Any, path: str = "<string>") -> Trial:
    """Validate an already-parsed YAML document (None counts as an empty trial)."""
    return _TrialParser(path).parse(document)


class _Pending(NamedTuple):
    """A bin part before it is named: where it lies, the key it came from and GEAR's rank of it in
    its section (the top-level key ``section``)."""
    bin: str
    type: str
    xyz: Vec3
    rpy: Vec3
    key: str
    rank: Tuple[int, ...]
    section: str


class _TrialParser:
    """Walks the document; every check raises TrialError with the dotted key path."""

    TOP_LEVEL_KEYS = ("time_limit", "options", "orders", "models_over_bins", "models_to_spawn", "belt_models",
                      "faulty_products", "drops", "sensor_blackout", "random_seed",
                      "shipping_boxes", "part_moves")

    def __init__(self, path: str) -> None:
        self.path = path
        self.aliases: Dict[str, str] = {}
        self.warnings: List[str] = []

    def warn(self, key: str, problem: str) -> None:
        """Something ARIAC runs although it looks wrong (a layout): noted, not refused."""
        self.warnings.append(f"{key}: {problem}")

    # -- generic checks --

    def fail(self, key: str, problem: str) -> TrialError:
        return TrialError(self.path, key, problem)

    def mapping(self, value: Any, key: str, allow_none: bool = False) -> Dict[Any, Any]:
        if value is None and allow_none:
            return {}
        if not isinstance(value, dict):
            raise self.fail(key, f"expected a mapping, got {_describe(value)}")
        return value

    def check_keys(self, value: Mapping[Any, Any], key: str, allowed: Iterable[str],
                   required: Iterable[str] = ()) -> None:
        allowed = tuple(allowed)
        for name in value:
            if name not in allowed:
                raise self.fail(_join(key, name), f"unknown key (allowed: {', '.join(allowed)})")
        for name in required:
            if name not in value:
                raise self.fail(_join(key, name), "required key is missing")

    def name_key(self, name: Any, key: str) -> str:
        if not isinstance(name, str) or not name:
            raise self.fail(_join(key, str(name)), f"names must be non-empty strings, got {_describe(name)}")
        return name

    def number(self, value: Any, key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, f"expected a number, got {_describe(value)}")
        if not math.isfinite(value):
            raise self.fail(key, "must be finite")
        return float(value)

    def integer(self, value: Any, key: str, minimum: int = 0) -> int:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(key, f"expected an integer, got {_describe(value)}")
        if value < minimum:
            raise self.fail(key, f"must be >= {minimum}, got {value}")
        return value

    def boolean(self, value: Any, key: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(key, f"expected true or false, got {_describe(value)}")
        return value

    def string(self, value: Any, key: str) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(key, f"expected a non-empty string, got {_describe(value)}")
        return value

    def vec3(self, value: Any, key: str) -> Vec3:
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            raise self.fail(key, f"expected a list of 3 numbers, got {_describe(value)}")
        components = []
        for index, component in enumerate(value):
            component_key = f"{key}[{index}]"
            if isinstance(component, str):
                try:
                    components.append(evaluate_expression(component))
                except ValueError as error:
                    raise self.fail(component_key, f"bad expression: {error}") from None
            else:
                components.append(self.number(component, component_key))
        return (components[0], components[1], components[2])

    def product_type(self, value: Any, key: str) -> str:
        name = self.string(value, key)
        resolved = self.aliases.get(name, name)
        if resolved not in PRODUCT_TYPES:
            shown = name if resolved == name else f"{name} (alias of {resolved})"
            raise self.fail(key, f"unknown product type '{shown}' (known: {', '.join(PRODUCT_TYPES)})")
        return resolved

    def pose(self, value: Any, key: str) -> Tuple[Vec3, Vec3]:
        pose = self.mapping(value, key)
        self.check_keys(pose, key, ("xyz", "rpy"))
        xyz = self.vec3(pose["xyz"], _join(key, "xyz")) if "xyz" in pose else (0.0, 0.0, 0.0)
        rpy = self.vec3(pose["rpy"], _join(key, "rpy")) if "rpy" in pose else (0.0, 0.0, 0.0)
        return xyz, rpy

    # -- sections --

    def parse(self, document: Any) -> Trial:
        root = self.mapping(document, "<root>", allow_none=True)
        top_rank = py2_ranks(root)   # gear.py walks the top-level keys in this order
        for name in list(root):
            if name in _UNSUPPORTED_ARIAC_KEYS:
                self.warn(str(name), "ARIAC key ignored by this cell: " + _UNSUPPORTED_ARIAC_KEYS[name])
        root = {name: value for name, value in root.items() if name not in _UNSUPPORTED_ARIAC_KEYS}
        self.check_keys(root, "", self.TOP_LEVEL_KEYS)
        options = self.parse_options(root.get("options"))
        self.aliases = dict(options.model_type_aliases)
        orders = self.parse_orders(root.get("orders"))
        random_seed = self.parse_random_seed(root.get("random_seed"))
        pending = self.parse_models_over_bins(root.get("models_over_bins")) + \
            self.parse_models_to_spawn(root.get("models_to_spawn"))
        for name, what in _IGNORED_OPTIONS.items():
            if getattr(options, name):
                self.warn(_join("options", name), f"ignored by this cell: {what}")
        if root.get("models_to_spawn") and not options.spawn_extra_models:
            self.warn("models_to_spawn", "not spawned: options.spawn_extra_models is false (as in ARIAC)")
        # ids are taken whether or not the parts are inserted (as gear.py does); ARIAC inserts
        # models_over_bins only with insert_models_over_bins, models_to_spawn with spawn_extra_models
        inserted = {"models_over_bins": options.insert_models_over_bins,
                    "models_to_spawn": options.spawn_extra_models}
        bin_parts = tuple(part for part, entry in zip(self.place_parts(pending, top_rank, random_seed), pending)
                          if inserted[entry.section])
        belt_models = self.parse_belt_models(root.get("belt_models"))
        faulty = self.parse_faulty_products(root.get("faulty_products"), bin_parts, belt_models,
                                            options.insert_models_over_bins or options.spawn_extra_models)
        return Trial(
            path=self.path,
            time_limit_s=self.parse_time_limit(root.get("time_limit", DEFAULT_TIME_LIMIT_S)),
            options=options,
            orders=orders,
            bin_parts=bin_parts,
            faulty_products=faulty,
            drop_regions=self.parse_drops(root.get("drops")),
            sensor_blackout=self.parse_sensor_blackout(root.get("sensor_blackout")),
            shipping_boxes=self.parse_shipping_boxes(root, options),
            random_seed=random_seed,
            belt_models=belt_models,
            warnings=tuple(self.warnings),
            part_moves=parse_part_moves(self, root.get("part_moves"), [part.name for part in bin_parts],
                                        BIN_NAMES, _grid_to_bin),
        )

    def parse_time_limit(self, value: Any) -> float:
        limit = self.number(value, "time_limit")
        if limit == -1:
            return math.inf
        if limit <= 0:
            raise self.fail("time_limit", f"must be > 0 seconds, or -1 for no limit; got {value}")
        return limit

    def parse_random_seed(self, value: Any) -> Optional[int]:
        if value is None:
            return None
        return self.integer(value, "random_seed", minimum=0)

    def parse_options(self, value: Any) -> TrialOptions:
        options = self.mapping(value, "options", allow_none=True)
        defaults = TrialOptions()
        self.check_keys(options, "options", defaults.__dataclass_fields__.keys())
        chosen: Dict[str, Any] = {}
        for name, option_value in options.items():
            key = _join("options", name)
            if name == "belt_population_cycles":
                chosen[name] = self.integer(option_value, key, minimum=0)
            elif name == "model_type_aliases":
                aliases = dict(defaults.model_type_aliases)
                for alias, target in self.mapping(option_value, key, allow_none=True).items():
                    alias_key = _join(key, self.name_key(alias, key))
                    aliases[alias] = self.string(target, alias_key)
                chosen[name] = tuple(sorted(aliases.items()))
            else:
                chosen[name] = self.boolean(option_value, key)
        return TrialOptions(**chosen)

    def parse_orders(self, value: Any) -> Tuple[OrderSpec, ...]:
        orders_map = self.mapping(value, "orders", allow_none=True)
        orders = [self.parse_order(self.name_key(order_id, "orders"), order_value)
                  for order_id, order_value in orders_map.items()]
        ids = {spec.order_id for spec in orders}
        for spec in orders:
            key = _join("orders", spec.order_id)
            if not _ORDER_ID_RE.match(spec.order_id):
                raise self.fail(key, "order ids must be letters, digits and '_', starting with a letter")
            if spec.is_update and spec.base_order_id not in ids:
                raise self.fail(key, f"update of unknown order '{spec.base_order_id}'")
        return tuple(sorted(orders, key=lambda spec: spec.start_time_s))   # stable: file order ties

    def parse_order(self, order_id: str, value: Any) -> OrderSpec:
        key = _join("orders", order_id)
        order = self.mapping(value, key)
        self.check_keys(order, key, ("announcement_condition", "announcement_condition_value",
                                     "shipment_count", "products"),
                        required=("announcement_condition", "announcement_condition_value",
                                  "products"))
        condition_key = _join(key, "announcement_condition")
        condition = self.string(order["announcement_condition"], condition_key)
        if condition not in ANNOUNCEMENT_CONDITIONS:
            raise self.fail(condition_key, f"unknown condition '{condition}' "
                                           f"(known: {', '.join(ANNOUNCEMENT_CONDITIONS)})")
        value_key = _join(key, "announcement_condition_value")
        if condition == "time":
            condition_value = self.number(order["announcement_condition_value"], value_key)
            if condition_value < 0:
                raise self.fail(value_key, f"announcement time must be >= 0, got {condition_value}")
        else:
            condition_value = float(self.integer(order["announcement_condition_value"], value_key))
        shipment_count = self.integer(order.get("shipment_count", 1),
                                      _join(key, "shipment_count"), minimum=1)
        products_key = _join(key, "products")
        products_map = self.mapping(order["products"], products_key)
        if not products_map:
            raise self.fail(products_key, "an order needs at least one product")
        products = tuple(self.parse_product(self.name_key(name, products_key), product, products_key)
                         for name, product in products_map.items())
        self.check_no_overlap([(p.name, p.type, p.xyz, p.rpy) for p in products], products_key,
                              "in the shipping box")
        return OrderSpec(order_id, condition, condition_value, shipment_count, products)

    def parse_product(self, name: str, value: Any, products_key: str) -> ProductSpec:
        key = _join(products_key, name)
        product = self.mapping(value, key)
        self.check_keys(product, key, ("type", "pose"), required=("type", "pose"))
        product_type = self.product_type(product["type"], _join(key, "type"))
        xyz, rpy = self.pose(product["pose"], _join(key, "pose"))
        outline = footprint(product_type, xyz[0], xyz[1], rpy[2])
        past = outside_by_m(outline, BOX_INNER_HALF_X_M, BOX_INNER_HALF_Y_M)
        if past > 1e-9:
            self.warn(_join(key, "pose.xyz"), (
                f"a {product_type} at ({xyz[0]:g}, {xyz[1]:g}) reaches {past:.3f} m past the box's inner "
                f"area |x| <= {BOX_INNER_HALF_X_M:g}, |y| <= {BOX_INNER_HALF_Y_M:g}"))
        return ProductSpec(name, product_type, xyz, rpy)

    def parse_models_over_bins(self, value: Any) -> List[_Pending]:
        """The parts of ``models_over_bins`` (bin1..bin5, then file order), unnamed, each with the
        rank GEAR's ``gear.py`` meets it at (:mod:`.gear_naming`: its bins and each bin's types in
        Python 2 dict order, a grid x-major; the ``extra_models`` extension after a bin's grids)."""
        bins = self.mapping(value, "models_over_bins", allow_none=True)
        for bin_name in bins:
            if bin_name not in BIN_NAMES:
                raise self.fail(_join("models_over_bins", str(bin_name)),
                                f"unknown bin (known: {', '.join(BIN_NAMES)})")
        bin_rank = py2_ranks(bins)
        pending: List[_Pending] = []
        for bin_name in BIN_NAMES:
            if bin_name not in bins:
                continue
            bin_key = _join("models_over_bins", bin_name)
            bin_map = self.mapping(bins[bin_name], bin_key)
            self.check_keys(bin_map, bin_key, ("models", "extra_models", "xyz"))
            origin_key = _join(bin_key, "xyz")
            shift = self.grid_origin_shift(bin_name, bin_map.get("xyz"), origin_key)
            models_key = _join(bin_key, "models")
            grids = self.mapping(bin_map.get("models"), models_key, allow_none=True)
            type_rank = py2_ranks(grids)
            for type_name, grid in grids.items():
                type_key = _join(models_key, str(type_name))
                product_type = self.product_type(type_name, type_key)
                for index, (xyz, rpy) in enumerate(self.parse_grid(grid, type_key)):
                    pending.append(_Pending(bin_name, product_type, self.shifted(xyz, shift, origin_key), rpy,
                                            type_key, (bin_rank[bin_name], 0, type_rank[str(type_name)], index),
                                            "models_over_bins"))
            extras_key = _join(bin_key, "extra_models")
            for index, (label, extra) in enumerate(
                    self.mapping(bin_map.get("extra_models"), extras_key, allow_none=True).items()):
                extra_key = _join(extras_key, self.name_key(label, extras_key))
                extra_map = self.mapping(extra, extra_key)
                self.check_keys(extra_map, extra_key, ("type", "pose"), required=("type", "pose"))
                product_type = self.product_type(extra_map["type"], _join(extra_key, "type"))
                xyz, rpy = self.pose(extra_map["pose"], _join(extra_key, "pose"))
                pending.append(_Pending(bin_name, product_type, self.shifted(_grid_to_bin(xyz), shift, origin_key),
                                        rpy, extra_key, (bin_rank[bin_name], 1, 0, index), "models_over_bins"))
        return pending

    def parse_models_to_spawn(self, value: Any) -> List[_Pending]:
        """GEAR's ``models_to_spawn``: ``<frame>: {models: {label: {type, pose}}}``, the pose in the
        frame ``binN::link`` (GEAR's bin model: its origin is the bin's, 0.75 m up, turned half a turn
        about z, so x and y point the other way from the bin frame's) or ``world`` (then over a bin).
        Ranked as ``gear.py`` meets them: frames, then each frame's models, in Python 2 dict order."""
        frames = self.mapping(value, "models_to_spawn", allow_none=True)
        frame_rank = py2_ranks(frames)
        pending: List[_Pending] = []
        for frame, frame_data in frames.items():
            frame_key = _join("models_to_spawn", self.name_key(frame, "models_to_spawn"))
            frame_map = self.mapping(frame_data, frame_key)
            self.check_keys(frame_map, frame_key, ("models",), required=("models",))
            models_key = _join(frame_key, "models")
            models = self.mapping(frame_map["models"], models_key, allow_none=True)
            model_rank = py2_ranks(models)
            for label, model in models.items():
                model_key = _join(models_key, self.name_key(label, models_key))
                model_map = self.mapping(model, model_key)
                self.check_keys(model_map, model_key, ("type", "pose"), required=("type", "pose"))
                product_type = self.product_type(model_map["type"], _join(model_key, "type"))
                xyz, rpy = self.pose(model_map["pose"], _join(model_key, "pose"))
                bin_name, xyz_in_bin, rpy_in_bin = self.spawn_frame_to_bin(str(frame), xyz, rpy, frame_key)
                pending.append(_Pending(bin_name, product_type, xyz_in_bin, rpy_in_bin, model_key,
                                        (frame_rank[str(frame)], 0, model_rank[str(label)], 0), "models_to_spawn"))
        return pending

    def spawn_frame_to_bin(self, frame: str, xyz: Vec3, rpy: Vec3, key: str) -> Tuple[str, Vec3, Vec3]:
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
                raise self.fail(key, f"({xyz[0]:g}, {xyz[1]:g}) lies over no bin: this cell spawns models in bins")
            bin_name = over[0]
            moved = self.world_to_bin(bin_name, xyz)
            turned = rpy        # yaw about the world's z is yaw about the floor's normal to 2 %; the part falls
        else:
            raise self.fail(key, f"frame '{frame}': this cell spawns models in binN::link (bin1..bin5) or world")
        if moved[2] < 0.0:
            raise self.fail(key, f"puts a part {-moved[2]:.3f} m below the floor of {bin_name}")
        return bin_name, (round(moved[0], 12), round(moved[1], 12), round(moved[2], 12)), turned

    @staticmethod
    def world_to_bin(bin_name: str, xyz: Vec3) -> Vec3:
        """A world position in ``bin_name``'s frame (its floor tilted by ``BIN_FRAME_RPY``'s pitch)."""
        dx, dy, dz = xyz[0] - BIN_X_M, xyz[1] - BIN_Y_M[bin_name], xyz[2] - BIN_Z_M
        pitch = BIN_FRAME_RPY[1]
        return (math.cos(pitch) * dx - math.sin(pitch) * dz, dy, math.sin(pitch) * dx + math.cos(pitch) * dz)

    def place_parts(self, pending: Sequence[_Pending], section_rank: Mapping[str, int],
                    random_seed: Optional[int]) -> List[PartPlacement]:
        """Name ``pending`` in GEAR's order: its sections (top-level keys) by ``section_rank``
        (Python 2 dict order), then each entry's rank; returns the parts in ``pending``'s order, checked."""
        order = sorted(range(len(pending)), key=lambda i: (section_rank.get(pending[i].section, 0), pending[i].rank))
        names = self.model_names([pending[i].type for i in order], random_seed)
        named = dict(zip(order, names))
        parts = []
        for index, entry in enumerate(pending):
            self.check_in_bin(named[index], entry.type, entry.xyz, entry.rpy, entry.key)
            parts.append(PartPlacement(named[index], entry.type, entry.bin, entry.xyz, entry.rpy))
        for bin_name in BIN_NAMES:
            self.check_no_overlap([(p.name, p.type, p.xyz_in_bin, p.rpy) for p in parts if p.bin == bin_name],
                                  _join("models_over_bins", bin_name), f"in {bin_name}")
        return parts

    def grid_origin_shift(self, bin_name: str, value: Any, key: str) -> Vec3:
        """How far a bin's ``xyz`` (GEAR's override of its grid origin, world frame) moves its parts.

        GEAR's default grid origin is the bin origin minus (bin_depth/2, bin_width/2), 8 cm up; an
        override replaces it, so every part of the bin moves by the difference (z: the height at
        which the parts are let go above the floor). None (no override): no shift.
        """
        if value is None:
            return (0.0, 0.0, 0.0)
        xyz = self.vec3(value, key)
        default = (BIN_X_M + BIN_GRID_ORIGIN_XY[0], BIN_Y_M[bin_name] + BIN_GRID_ORIGIN_XY[1],
                   BIN_Z_M + GEAR_BIN_DROP_M)
        return (round(xyz[0] - default[0], 12), round(xyz[1] - default[1], 12), round(xyz[2] - default[2], 12))

    def shifted(self, xyz_in_bin: Vec3, shift: Vec3, key: str) -> Vec3:
        """A bin-frame position moved by a grid-origin override; below the bin floor is an error
        (without an override the position is the file's, as before)."""
        if shift == (0.0, 0.0, 0.0):
            return xyz_in_bin
        moved = (round(xyz_in_bin[0] + shift[0], 12), round(xyz_in_bin[1] + shift[1], 12),
                 round(xyz_in_bin[2] + shift[2], 12))
        if moved[2] < 0.0:
            raise self.fail(key, f"this grid origin puts a part {-moved[2]:.3f} m below the bin floor "
                                 f"(GEAR's default is {BIN_Z_M + GEAR_BIN_DROP_M:g} m up)")
        return moved

    def parse_grid(self, value: Any, key: str) -> List[Tuple[Vec3, Vec3]]:
        grid = self.mapping(value, key)
        fields = ("xyz_start", "xyz_end", "rpy", "num_models_x", "num_models_y")
        self.check_keys(grid, key, fields, required=fields)
        start = self.vec3(grid["xyz_start"], _join(key, "xyz_start"))
        end = self.vec3(grid["xyz_end"], _join(key, "xyz_end"))
        rpy = self.vec3(grid["rpy"], _join(key, "rpy"))
        count_x = self.integer(grid["num_models_x"], _join(key, "num_models_x"))
        count_y = self.integer(grid["num_models_y"], _join(key, "num_models_y"))
        step_x = (end[0] - start[0]) / max(1, count_x - 1)
        step_y = (end[1] - start[1]) / max(1, count_y - 1)
        return [(_grid_to_bin((start[0] + ix * step_x, start[1] + iy * step_y, start[2])), rpy)
                for ix in range(count_x) for iy in range(count_y)]

    def model_names(self, types: Sequence[str], random_seed: Optional[int]) -> List[str]:
        counts: Counter = Counter()
        ids_by_type = gear_random_ids(random_seed) if random_seed is not None else {}
        names = []
        for product_type in types:
            index = counts[product_type]
            counts[product_type] += 1
            if random_seed is None:
                names.append(f"{product_type}_{index + 1}")
            elif index >= RANDOM_IDS_PER_TYPE:
                raise self.fail("models_over_bins", f"with random_seed at most {RANDOM_IDS_PER_TYPE} "
                                                    f"models per type are allowed ({product_type})")
            else:
                names.append(f"{product_type}_{ids_by_type[product_type][index]}")
        return names

    def check_in_bin(self, name: str, product_type: str, xyz: Vec3, rpy: Vec3, key: str) -> None:
        """A part whose real footprint reaches past the bin's inner walls: a warning (ARIAC runs it)."""
        half_x = BIN_DEPTH_M / 2.0 - BIN_WALL_MARGIN_M
        half_y = BIN_WIDTH_M / 2.0 - BIN_WALL_MARGIN_M
        past = outside_by_m(footprint(product_type, xyz[0], xyz[1], rpy[2]), half_x, half_y)
        if past > 1e-9:
            grid_x, grid_y = xyz[0] - BIN_GRID_ORIGIN_XY[0], xyz[1] - BIN_GRID_ORIGIN_XY[1]
            self.warn(key, f"{name} ({product_type}) at ({grid_x:g}, {grid_y:g}) from the grid origin "
                           f"reaches {past:.3f} m into the bin's wall")

    def check_no_overlap(self, items: Sequence[Tuple[str, str, Vec3, Vec3]], key: str, where: str) -> None:
        """Parts whose real footprints overlap: a warning (ARIAC runs it; the physics separates them)."""
        outlines = [(name, footprint(kind, xyz[0], xyz[1], rpy[2])) for name, kind, xyz, rpy in items]
        for index, (name_a, outline_a) in enumerate(outlines):
            for name_b, outline_b in outlines[index + 1:]:
                depth = overlap_depth_m(outline_a, outline_b)
                if depth > 1e-9:
                    self.warn(key, f"{name_a} and {name_b} overlap {where} by {depth:.3f} m")

    def parse_belt_models(self, value: Any) -> Tuple[BeltModel, ...]:
        belt = self.mapping(value, "belt_models", allow_none=True)
        models = []
        for type_name, spawns in belt.items():
            type_key = _join("belt_models", str(type_name))
            if type_name == "shipping_box":
                model_type = "shipping_box"
            else:
                model_type = self.product_type(type_name, type_key)
            for spawn_time, spawn in self.mapping(spawns, type_key).items():
                spawn_key = _join(type_key, str(spawn_time))
                time_s = self.number(spawn_time, spawn_key)
                if time_s < 0:
                    raise self.fail(spawn_key, "spawn time must be >= 0")
                spawn_map = self.mapping(spawn, spawn_key)
                self.check_keys(spawn_map, spawn_key, ("pose",), required=("pose",))
                xyz, rpy = self.pose(spawn_map["pose"], _join(spawn_key, "pose"))
                models.append(BeltModel(model_type, time_s, xyz, rpy))
        return tuple(models)

    def parse_faulty_products(self, value: Any, bin_parts: Sequence[PartPlacement],
                              belt_models: Sequence[BeltModel], bins_inserted: bool) -> Tuple[str, ...]:
        if value is None:
            return ()
        if not isinstance(value, list):
            raise self.fail("faulty_products", f"expected a list of model names, got {_describe(value)}")
        bin_names = {part.name for part in bin_parts}
        belt_types = {model.type for model in belt_models}
        names: List[str] = []
        for index, name in enumerate(value):
            key = f"faulty_products[{index}]"
            name = self.string(name, key)
            match = _MODEL_NAME_RE.match(name)
            if match is None or match.group("type") not in PRODUCT_TYPES:
                raise self.fail(key, f"'{name}' is not a model name like disk_part_3 "
                                     f"(a product type, '_', an id)")
            if bins_inserted and name not in bin_names and match.group("type") not in belt_types:
                # ARIAC runs it: a faulty name that matches no spawned part simply marks nothing
                self.warn(key, f"'{name}' names no part in the bins (it marks nothing)")
            if name in names:
                raise self.fail(key, f"'{name}' is listed twice")
            names.append(name)
        return tuple(names)

    def parse_drops(self, value: Any) -> Tuple[DropRegion, ...]:
        if value is None:
            return ()
        drops = self.mapping(value, "drops")
        self.check_keys(drops, "drops", ("drop_regions",), required=("drop_regions",))
        regions_key = "drops.drop_regions"
        regions = []
        for name, region in self.mapping(drops["drop_regions"], regions_key, allow_none=True).items():
            key = _join(regions_key, self.name_key(name, regions_key))
            region_map = self.mapping(region, key)
            self.check_keys(region_map, key, ("frame", "min", "max", "destination", "product_type_to_drop"),
                            required=("min", "max", "destination", "product_type_to_drop"))
            frame = self.string(region_map.get("frame", "world"), _join(key, "frame"))
            corners = []
            for corner in ("min", "max"):
                corner_key = _join(key, corner)
                corner_map = self.mapping(region_map[corner], corner_key)
                self.check_keys(corner_map, corner_key, ("xyz",), required=("xyz",))
                corners.append(self.vec3(corner_map["xyz"], _join(corner_key, "xyz")))
            if any(low > high for low, high in zip(*corners)):
                raise self.fail(_join(key, "max"), "each max coordinate must be >= the min one")
            destination_xyz, destination_rpy = self.pose(region_map["destination"], _join(key, "destination"))
            product_type = self.product_type(region_map["product_type_to_drop"],
                                             _join(key, "product_type_to_drop"))
            regions.append(DropRegion(name, frame, corners[0], corners[1], destination_xyz,
                                      destination_rpy, product_type))
        return tuple(regions)

    def parse_sensor_blackout(self, value: Any) -> Optional[SensorBlackout]:
        if value is None:
            return None
        blackout = self.mapping(value, "sensor_blackout")
        self.check_keys(blackout, "sensor_blackout", ("product_count", "duration"),
                        required=("product_count", "duration"))
        count = self.integer(blackout["product_count"], "sensor_blackout.product_count", minimum=1)
        duration = self.number(blackout["duration"], "sensor_blackout.duration")
        if duration <= 0:
            raise self.fail("sensor_blackout.duration", f"must be > 0 seconds, got {duration:g}")
        return SensorBlackout(count, duration)

    def parse_shipping_boxes(self, root: Mapping[str, Any], options: TrialOptions) -> Tuple[BoxStart, ...]:
        if "shipping_boxes" not in root:
            return DEFAULT_SHIPPING_BOXES if options.insert_shipping_boxes else ()
        value = root["shipping_boxes"]
        if not options.insert_shipping_boxes:
            raise self.fail("shipping_boxes", "given while options.insert_shipping_boxes is false")
        entries: List[Tuple[str, Any, Any]] = []   # (key, name, position)
        if isinstance(value, dict):
            entries = [(_join("shipping_boxes", str(name)), name, position) for name, position in value.items()]
        elif isinstance(value, list):
            for index, entry in enumerate(value):
                key = f"shipping_boxes[{index}]"
                entry_map = self.mapping(entry, key)
                self.check_keys(entry_map, key, ("name", "position"), required=("name", "position"))
                entries.append((key, entry_map["name"], entry_map["position"]))
        elif value is not None:
            raise self.fail("shipping_boxes", f"expected a list of {{name, position}} or a mapping "
                                              f"name: position, got {_describe(value)}")
        boxes: List[BoxStart] = []
        for key, name, position in entries:
            name = self.string(name, key if isinstance(value, dict) else _join(key, "name"))
            position_key = key if isinstance(value, dict) else _join(key, "position")
            position = self.string(position, position_key)
            if not _BOX_NAME_RE.match(name):
                raise self.fail(key, f"box names must be shipping_box_<n>, got '{name}'")
            if position not in BELT_POSITIONS:
                raise self.fail(position_key, f"unknown belt position '{position}' "
                                              f"(known: {', '.join(BELT_POSITIONS)})")
            for other in boxes:
                if other.name == name:
                    raise self.fail(key, f"box '{name}' is listed twice")
                if other.position == position:
                    raise self.fail(position_key, f"{other.name} already starts at {position}")
            boxes.append(BoxStart(name, position))
        return tuple(boxes)


def _grid_to_bin(xyz_in_grid: Vec3) -> Vec3:
    """Grid-origin (GEAR's) coordinates to bin-frame (floor centre) ones, rounded to 1e-12 m."""
    return (round(xyz_in_grid[0] + BIN_GRID_ORIGIN_XY[0], 12),
            round(xyz_in_grid[1] + BIN_GRID_ORIGIN_XY[1], 12), xyz_in_grid[2])


def _join(prefix: str, name: Any) -> str:
    return f"{prefix}.{name}" if prefix else str(name)


def _describe(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) <= 40 else text[:37] + '...'}"
