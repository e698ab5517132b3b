"""ARIAC 2018 trial-configuration YAML: loading and validation into a frozen
:class:`~agile_cell.sim.trial_model.Trial`.

``load_trial(path)`` reads one trial file with the top-level keys of ARIAC 2018's ``gear.py``
(``time_limit``, ``options``, ``orders``, ``models_over_bins``, ``models_to_spawn``,
``belt_models``, ``faulty_products``, ``drops``, ``sensor_blackout``, ``random_seed``, and the
user configuration's ``sensors``, a team sensor layout) plus
documented extensions of this cell: ``shipping_boxes`` (which boxes ride the belt and at which
logical belt position each starts), ``models_over_bins.binN.extra_models`` (single parts placed
individually, e.g. a disk a few centimetres off its grid place) and ``part_moves``
(:mod:`.part_moves`). ``config/trials/README.md`` documents every key.

Validation is strict where ARIAC only warned: an unknown key at any level, a wrong type, an
unknown product type, bin or belt position, a negative count... raise
``agile_cell.sim.errors.TrialError(path, dotted_key, problem)``, e.g. key
``orders.order_0.products.p1.type``. YAML syntax errors and duplicate mapping keys also become
``TrialError``. What ARIAC runs although it looks wrong (a part reaching into a bin wall, parts
overlapping, a product outside the shipping box) is a warning in ``Trial.warnings``. Vector
components (``xyz``, ``rpy``, ``xyz_start``...) may be numbers or arithmetic strings such as
``'pi/2'`` or ``'-(pi - 0.1)'``; they are evaluated by a small safe parser (numbers, ``pi``,
``+ - * /``, parentheses), never by ``eval``.

Single values are checked by :mod:`.trial_checks`, the bin parts placed and named as GEAR does
by :mod:`.trial_bins`; :mod:`.trial_model` holds the result and the frames of its poses.
"""
from __future__ import annotations

import math
import re
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import yaml

from agile_cell.cell.footprints import footprint, outside_by_m
from agile_cell.cell.layout import BELT_POSITIONS, BIN_NAMES, SHIPPING_BOX_OUTER_M
from agile_cell.sim.errors import TrialError
from agile_cell.sim.gear_naming import py2_ranks
from agile_cell.sim.part_moves import parse_part_moves
from agile_cell.sim.trial_bins import grid_to_bin, parse_models_over_bins, parse_models_to_spawn, place_parts
from agile_cell.sim.trial_checks import DuplicateKeyError, StrictLoader, TrialChecks, describe, join
from agile_cell.sim.trial_model import (ANNOUNCEMENT_CONDITIONS, BELT_CENTER_SHIPPING_BOXES, DEFAULT_SHIPPING_BOXES,
                                        DEFAULT_TIME_LIMIT_S, PRODUCT_TYPES, BeltModel, BoxPart, BoxStart, DropRegion,
                                        OrderSpec, PartPlacement, ProductSpec, SensorBlackout, SensorSpec,
                                        TEAM_SENSOR_TYPES, Trial, TrialOptions)

# An order product's real footprint (cell.footprints) must stay this far inside the shipping box's
# outer edges (its walls; a warning otherwise: ARIAC runs it).
BOX_WALL_MARGIN_M = 0.03
BOX_INNER_HALF_X_M = SHIPPING_BOX_OUTER_M[0] / 2.0 - BOX_WALL_MARGIN_M   # 0.22
BOX_INNER_HALF_Y_M = SHIPPING_BOX_OUTER_M[1] / 2.0 - BOX_WALL_MARGIN_M   # 0.32

_BOX_NAME_RE = re.compile(r"^shipping_box_\d+$")
_ORDER_ID_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_MODEL_NAME_RE = re.compile(r"^(?P<type>[a-z_]+?)_(?P<id>\d+)$")

_UNSUPPORTED_ARIAC_KEYS: Dict[str, str] = {
    "joint_limited_ur10": "the UR10's joint limits are fixed by the cell",
    "arm": "the arm is always the cell's UR10",
}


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
        document = yaml.load(text, Loader=StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except DuplicateKeyError as error:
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


class _TrialParser(TrialChecks):
    """Walks the document section by section; every check raises TrialError with the dotted key path."""

    TOP_LEVEL_KEYS = ("time_limit", "options", "orders", "models_over_bins", "models_to_spawn", "belt_models",
                      "faulty_products", "drops", "sensor_blackout", "random_seed",
                      "shipping_boxes", "part_moves", "sensors")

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
        pending = parse_models_over_bins(self, root.get("models_over_bins")) + \
            parse_models_to_spawn(self, root.get("models_to_spawn"))
        if root.get("models_to_spawn") and not options.spawn_extra_models:
            self.warn("models_to_spawn", "not spawned: options.spawn_extra_models is false (as in ARIAC)")
        # ids are taken whether or not the parts are inserted (as gear.py does); ARIAC inserts
        # models_over_bins only with insert_models_over_bins, models_to_spawn with spawn_extra_models
        inserted = {"models_over_bins": options.insert_models_over_bins,
                    "models_to_spawn": options.spawn_extra_models}
        placed = [(part, entry) for part, entry in zip(place_parts(self, pending, top_rank, random_seed), pending)
                  if inserted[entry.section]]
        bin_parts = tuple(part for part, _ in placed if part.bin in BIN_NAMES)
        shipping_boxes = self.parse_shipping_boxes(root, options)
        box_parts = self.box_parts([(part, entry.key) for part, entry in placed if part.bin not in BIN_NAMES],
                                   shipping_boxes)
        belt_models = self.parse_belt_models(root.get("belt_models"))
        faulty = self.parse_faulty_products(root.get("faulty_products"),
                                            [part.name for part in bin_parts + box_parts], belt_models,
                                            options.insert_models_over_bins or options.spawn_extra_models)
        sensors = self.parse_sensors(root.get("sensors"))
        orders_map = root.get("orders") or {}
        first_rank = py2_ranks(orders_map)
        first_order_id = min(first_rank, key=first_rank.get) if first_rank else ""
        return Trial(
            path=self.path,
            time_limit_s=self.parse_time_limit(root.get("time_limit", DEFAULT_TIME_LIMIT_S)),
            options=options,
            orders=orders,
            bin_parts=bin_parts,
            faulty_products=faulty,
            drop_regions=self.parse_drops(root.get("drops")),
            sensor_blackout=self.parse_sensor_blackout(root.get("sensor_blackout")),
            shipping_boxes=shipping_boxes,
            random_seed=random_seed,
            belt_models=belt_models,
            warnings=tuple(self.warnings),
            part_moves=parse_part_moves(self, root.get("part_moves"), [part.name for part in bin_parts],
                                        BIN_NAMES, grid_to_bin),
            box_parts=box_parts,
            first_order_id=first_order_id,
            sensors=sensors,
        )

    def box_parts(self, placed: Sequence[Tuple[PartPlacement, str]],
                  boxes: Sequence[BoxStart]) -> Tuple[BoxPart, ...]:
        """The named parts spawned in shipping boxes; the box must start on the belt."""
        names = {box.name for box in boxes}
        parts = []
        for part, key in placed:
            if part.bin not in names:
                raise self.fail(key, f"spawns in {part.bin}, which is not on the belt "
                                     f"(boxes: {', '.join(sorted(names)) or 'none'})")
            parts.append(BoxPart(part.name, part.type, part.bin, part.xyz_in_bin, part.rpy))
        return tuple(parts)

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
            key = join("options", name)
            if name == "belt_population_cycles":
                chosen[name] = self.integer(option_value, key, minimum=0)
            elif name == "model_type_aliases":
                aliases = dict(defaults.model_type_aliases)
                for alias, target in self.mapping(option_value, key, allow_none=True).items():
                    alias_key = join(key, self.name_key(alias, key))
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
            key = join("orders", spec.order_id)
            if not _ORDER_ID_RE.match(spec.order_id):
                raise self.fail(key, "order ids must be letters, digits and '_', starting with a letter")
            if spec.is_update and spec.base_order_id not in ids:
                raise self.fail(key, f"update of unknown order '{spec.base_order_id}'")
        return tuple(sorted(orders, key=lambda spec: spec.start_time_s))   # stable: file order ties

    def parse_order(self, order_id: str, value: Any) -> OrderSpec:
        key = join("orders", order_id)
        order = self.mapping(value, key)
        self.check_keys(order, key, ("announcement_condition", "announcement_condition_value",
                                     "shipment_count", "products"),
                        required=("announcement_condition", "announcement_condition_value",
                                  "products"))
        condition_key = join(key, "announcement_condition")
        condition = self.string(order["announcement_condition"], condition_key)
        if condition not in ANNOUNCEMENT_CONDITIONS:
            raise self.fail(condition_key, f"unknown condition '{condition}' "
                                           f"(known: {', '.join(ANNOUNCEMENT_CONDITIONS)})")
        value_key = join(key, "announcement_condition_value")
        if condition == "time":
            condition_value = self.number(order["announcement_condition_value"], value_key)
            if condition_value < 0:
                raise self.fail(value_key, f"announcement time must be >= 0, got {condition_value}")
        else:
            condition_value = float(self.integer(order["announcement_condition_value"], value_key))
        shipment_count = self.integer(order.get("shipment_count", 1),
                                      join(key, "shipment_count"), minimum=1)
        products_key = join(key, "products")
        products_map = self.mapping(order["products"], products_key)
        if not products_map:
            raise self.fail(products_key, "an order needs at least one product")
        products = tuple(self.parse_product(self.name_key(name, products_key), product, products_key)
                         for name, product in products_map.items())
        self.check_no_overlap([(p.name, p.type, p.xyz, p.rpy) for p in products], products_key,
                              "in the shipping box")
        return OrderSpec(order_id, condition, condition_value, shipment_count, products)

    def parse_product(self, name: str, value: Any, products_key: str) -> ProductSpec:
        key = join(products_key, name)
        product = self.mapping(value, key)
        self.check_keys(product, key, ("type", "pose"), required=("type", "pose"))
        product_type = self.product_type(product["type"], join(key, "type"))
        xyz, rpy = self.pose(product["pose"], join(key, "pose"))
        outline = footprint(product_type, xyz[0], xyz[1], rpy[2])
        past = outside_by_m(outline, BOX_INNER_HALF_X_M, BOX_INNER_HALF_Y_M)
        if past > 1e-9:
            self.warn(join(key, "pose.xyz"), (
                f"a {product_type} at ({xyz[0]:g}, {xyz[1]:g}) reaches {past:.3f} m past the box's inner "
                f"area |x| <= {BOX_INNER_HALF_X_M:g}, |y| <= {BOX_INNER_HALF_Y_M:g}"))
        return ProductSpec(name, product_type, xyz, rpy)

    def parse_belt_models(self, value: Any) -> Tuple[BeltModel, ...]:
        belt = self.mapping(value, "belt_models", allow_none=True)
        models = []
        for type_name, spawns in belt.items():
            type_key = join("belt_models", str(type_name))
            if type_name == "shipping_box":
                model_type = "shipping_box"
            else:
                model_type = self.product_type(type_name, type_key)
            for spawn_time, spawn in self.mapping(spawns, type_key).items():
                spawn_key = join(type_key, str(spawn_time))
                time_s = self.number(spawn_time, spawn_key)
                if time_s < 0:
                    raise self.fail(spawn_key, "spawn time must be >= 0")
                spawn_map = self.mapping(spawn, spawn_key)
                self.check_keys(spawn_map, spawn_key, ("pose",), required=("pose",))
                xyz, rpy = self.pose(spawn_map["pose"], join(spawn_key, "pose"))
                models.append(BeltModel(model_type, time_s, xyz, rpy))
        return tuple(models)

    def parse_faulty_products(self, value: Any, part_names: Sequence[str],
                              belt_models: Sequence[BeltModel], bins_inserted: bool) -> Tuple[str, ...]:
        if value is None:
            return ()
        if not isinstance(value, list):
            raise self.fail("faulty_products", f"expected a list of model names, got {describe(value)}")
        bin_names = set(part_names)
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
                self.warn(key, f"'{name}' names no part in the bins or boxes (it marks nothing)")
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
            key = join(regions_key, self.name_key(name, regions_key))
            region_map = self.mapping(region, key)
            self.check_keys(region_map, key, ("frame", "min", "max", "destination", "product_type_to_drop"),
                            required=("min", "max", "destination", "product_type_to_drop"))
            frame = self.string(region_map.get("frame", "world"), join(key, "frame"))
            corners = []
            for corner in ("min", "max"):
                corner_key = join(key, corner)
                corner_map = self.mapping(region_map[corner], corner_key)
                self.check_keys(corner_map, corner_key, ("xyz",), required=("xyz",))
                corners.append(self.vec3(corner_map["xyz"], join(corner_key, "xyz")))
            if any(low > high for low, high in zip(*corners)):
                raise self.fail(join(key, "max"), "each max coordinate must be >= the min one")
            destination_xyz, destination_rpy = self.pose(region_map["destination"], join(key, "destination"))
            product_type = self.product_type(region_map["product_type_to_drop"],
                                             join(key, "product_type_to_drop"))
            regions.append(DropRegion(name, frame, corners[0], corners[1], destination_xyz,
                                      destination_rpy, product_type))
        return tuple(regions)

    def parse_sensors(self, value: Any) -> Optional[Tuple[SensorSpec, ...]]:
        """GEAR's ``sensors``: ``<name>: {type, pose: {xyz, rpy}}`` in world. ARIAC's
        quality-control sensors are the cell's (as in GEAR a user file cannot place them), so such
        an entry is ignored with a warning; so is a plain ``camera`` (no images are simulated)."""
        if value is None:
            return None
        sensors = self.mapping(value, "sensors", allow_none=True)
        specs: List[SensorSpec] = []
        for name, entry in sensors.items():
            key = join("sensors", name)
            if not isinstance(name, str) or not re.match(r"^[A-Za-z_][A-Za-z0-9_]*$", name):
                raise self.fail(key, "a sensor name is a ROS name: letters, digits and '_'")
            entry = self.mapping(entry, key)
            for required in ("type", "pose"):
                if required not in entry:
                    raise self.fail(join(key, required), f"'{name}' needs a '{required}' entry")
            for extra in entry:
                if extra not in ("type", "pose"):
                    self.warn(join(key, extra), "unknown entry ignored (as in GEAR)")
            kind = self.string(entry["type"], join(key, "type"))
            if kind == "quality_control" or name.startswith("quality_control_sensor"):
                self.warn(key, "ignored: the quality-control sensors are ARIAC's, not the team's")
                continue
            if kind == "camera":
                self.warn(key, "ignored: this cell simulates no camera images")
                continue
            if kind not in TEAM_SENSOR_TYPES:
                raise self.fail(join(key, "type"), f"unknown sensor type '{kind}' "
                                                   f"(known: {', '.join(TEAM_SENSOR_TYPES)})")
            xyz, rpy = self.pose(entry["pose"], join(key, "pose"))
            specs.append(SensorSpec(name, kind, xyz, rpy))
        return tuple(specs)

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
            if not options.insert_shipping_boxes:
                return ()
            return BELT_CENTER_SHIPPING_BOXES if options.start_box_at_belt_center else DEFAULT_SHIPPING_BOXES
        value = root["shipping_boxes"]
        if not options.insert_shipping_boxes:
            raise self.fail("shipping_boxes", "given while options.insert_shipping_boxes is false")
        entries: List[Tuple[str, Any, Any]] = []   # (key, name, position)
        if isinstance(value, dict):
            entries = [(join("shipping_boxes", str(name)), name, position) for name, position in value.items()]
        elif isinstance(value, list):
            for index, entry in enumerate(value):
                key = f"shipping_boxes[{index}]"
                entry_map = self.mapping(entry, key)
                self.check_keys(entry_map, key, ("name", "position"), required=("name", "position"))
                entries.append((key, entry_map["name"], entry_map["position"]))
        elif value is not None:
            raise self.fail("shipping_boxes", f"expected a list of {{name, position}} or a mapping "
                                              f"name: position, got {describe(value)}")
        boxes: List[BoxStart] = []
        for key, name, position in entries:
            name = self.string(name, key if isinstance(value, dict) else join(key, "name"))
            position_key = key if isinstance(value, dict) else join(key, "position")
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

