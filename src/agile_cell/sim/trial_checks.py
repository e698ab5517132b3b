"""The checks every trial key goes through: strict YAML, then typed values with the dotted key
of any problem (``agile_cell.sim.errors.TrialError(path, dotted_key, problem)``).

:class:`TrialChecks` holds the generic checks (a mapping with known keys, a number, an integer,
a vector whose components may be arithmetic strings such as ``'pi/2'``, a product type through
the trial's aliases, a pose, footprints that overlap) and collects the warnings of things ARIAC
runs although they look wrong. The trial's parser (:mod:`agile_cell.sim.trial`) and the readers
of its sections (:mod:`.trial_bins`, :mod:`.part_moves`) build on them.
"""
from __future__ import annotations

import math
from typing import Any, Dict, Iterable, List, Mapping, Sequence, Tuple

import yaml

from agile_cell.cell.footprints import footprint, overlap_depth_m
from agile_cell.cell.poses import Vec3
from agile_cell.sim.errors import TrialError
from agile_cell.sim.expression import evaluate_expression
from agile_cell.sim.trial_model import PRODUCT_TYPES


class DuplicateKeyError(Exception):
    """A mapping holds ``key`` twice (its second occurrence at ``line``, ``column``, from 1)."""

    def __init__(self, key: Any, line: int, column: int) -> None:
        super().__init__(key)
        self.key, self.line, self.column = key, line, column


class StrictLoader(yaml.SafeLoader):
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
                raise DuplicateKeyError(key, mark.line + 1, mark.column + 1)
            try:
                seen.add(key)
            except TypeError:
                pass
        return super().construct_mapping(node, deep=deep)


class TrialChecks:
    """Typed checks of a trial document's values; every failure is a TrialError naming the key."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.aliases: Dict[str, str] = {}
        self.warnings: List[str] = []

    def warn(self, key: str, problem: str) -> None:
        """Something ARIAC runs although it looks wrong (a layout): noted, not refused."""
        self.warnings.append(f"{key}: {problem}")

    def fail(self, key: str, problem: str) -> TrialError:
        return TrialError(self.path, key, problem)

    def mapping(self, value: Any, key: str, allow_none: bool = False) -> Dict[Any, Any]:
        if value is None and allow_none:
            return {}
        if not isinstance(value, dict):
            raise self.fail(key, f"expected a mapping, got {describe(value)}")
        return value

    def check_keys(self, value: Mapping[Any, Any], key: str, allowed: Iterable[str],
                   required: Iterable[str] = ()) -> None:
        allowed = tuple(allowed)
        for name in value:
            if name not in allowed:
                raise self.fail(join(key, name), f"unknown key (allowed: {', '.join(allowed)})")
        for name in required:
            if name not in value:
                raise self.fail(join(key, name), "required key is missing")

    def name_key(self, name: Any, key: str) -> str:
        if not isinstance(name, str) or not name:
            raise self.fail(join(key, str(name)), f"names must be non-empty strings, got {describe(name)}")
        return name

    def number(self, value: Any, key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, f"expected a number, got {describe(value)}")
        if not math.isfinite(value):
            raise self.fail(key, "must be finite")
        return float(value)

    def integer(self, value: Any, key: str, minimum: int = 0) -> int:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(key, f"expected an integer, got {describe(value)}")
        if value < minimum:
            raise self.fail(key, f"must be >= {minimum}, got {value}")
        return value

    def boolean(self, value: Any, key: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(key, f"expected true or false, got {describe(value)}")
        return value

    def string(self, value: Any, key: str) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(key, f"expected a non-empty string, got {describe(value)}")
        return value

    def vec3(self, value: Any, key: str) -> Vec3:
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            raise self.fail(key, f"expected a list of 3 numbers, got {describe(value)}")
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
        xyz = self.vec3(pose["xyz"], join(key, "xyz")) if "xyz" in pose else (0.0, 0.0, 0.0)
        rpy = self.vec3(pose["rpy"], join(key, "rpy")) if "rpy" in pose else (0.0, 0.0, 0.0)
        return xyz, rpy

    def check_no_overlap(self, items: Sequence[Tuple[str, str, Vec3, Vec3]], key: str, where: str) -> None:
        """Parts whose real footprints overlap: a warning (ARIAC runs it; the physics separates them)."""
        outlines = [(name, footprint(kind, xyz[0], xyz[1], rpy[2])) for name, kind, xyz, rpy in items]
        for index, (name_a, outline_a) in enumerate(outlines):
            for name_b, outline_b in outlines[index + 1:]:
                depth = overlap_depth_m(outline_a, outline_b)
                if depth > 1e-9:
                    self.warn(key, f"{name_a} and {name_b} overlap {where} by {depth:.3f} m")


def join(prefix: str, name: Any) -> str:
    """The dotted key of ``name`` under ``prefix`` (``orders.order_0``)."""
    return f"{prefix}.{name}" if prefix else str(name)


def describe(value: Any) -> str:
    """A short description of a wrong value for an error message: its type and (cut) repr."""
    if value is None:
        return "nothing (null)"
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) <= 40 else text[:37] + '...'}"
