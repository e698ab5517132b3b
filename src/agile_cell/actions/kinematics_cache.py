"""The kinematics' planning facts (reachability, duration estimates) kept on disk between runs.

:func:`agile_cell.actions.model_source.build_cell_model` needs, for every station, what the arm
reaches (:func:`agile_cell.kinematics.reach.reachable_places`) and how long its motions take
(:func:`~agile_cell.kinematics.durations.estimate_durations`). Computing them plans some hundred
collision-checked motions, seconds of CPU that every launch of the knowledge population
would pay before the competition could start. They depend on nothing but the code of
``agile_cell.kinematics`` and ``agile_cell.cell`` (the one description of the cell) and the part
type, so they are stored in a JSON file named by a SHA-256 of exactly those source files: any
change to the geometry, the kinematics or the motion rules names another file, and a stale
result is never read. A missing, unreadable or malformed file is recomputed (and rewritten
atomically); the cache can only save time, never change a result.

Pure: no rospy; stdlib and the kinematics only.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import dataclass
from types import ModuleType
from typing import Dict, List, Optional, Sequence, Tuple

import agile_cell.cell as cell_package
import agile_cell.kinematics as kinematics_package
from agile_cell.kinematics.arm_poses import ARM_STATIONS
from agile_cell.kinematics.durations import DurationEstimates, estimate_durations
from agile_cell.kinematics.reach import StationReach, reachable_places

FORMAT_VERSION = 1
FILE_PREFIX = "kinematics_facts-"


@dataclass(frozen=True)
class KinematicFacts:
    """What the planning model takes from the kinematics: per station reach, and the estimates."""

    reach: Dict[str, StationReach]
    estimates: DurationEstimates


SOURCE_PACKAGES = (cell_package, kinematics_package)


def source_key(part_type: str, packages: Sequence[ModuleType] = SOURCE_PACKAGES) -> str:
    """SHA-256 (hex) of the format, the part type and every source file of ``packages`` (the
    facts depend on nothing else)."""
    digest = hashlib.sha256(f"{FORMAT_VERSION}\n{part_type}\n".encode())
    for package in packages:
        folder = os.path.dirname(os.path.abspath(package.__file__))
        for name in sorted(n for n in os.listdir(folder) if n.endswith(".py")):
            with open(os.path.join(folder, name), "rb") as stream:
                digest.update(f"{package.__name__}/{name}\n".encode())
                digest.update(stream.read())
    return digest.hexdigest()


def compute(part_type: str) -> KinematicFacts:
    """The facts from the kinematics (seconds of motion planning)."""
    reach = {station: reachable_places(station) for station in ARM_STATIONS}
    return KinematicFacts(reach, estimate_durations(part_type))


def _pairs(mapping: Dict[Tuple[str, str], float]) -> List[list]:
    return [[a, b, value] for (a, b), value in sorted(mapping.items())]


def _unpairs(rows: list) -> Dict[Tuple[str, str], float]:
    return {(str(a), str(b)): float(value) for a, b, value in rows}


def to_json(facts: KinematicFacts) -> dict:
    """A JSON-ready dict of ``facts``."""
    e = facts.estimates
    return {
        "format": FORMAT_VERSION,
        "reach": {s: {"bins": list(r.bins), "belt_positions": list(r.belt_positions),
                      "bin_coverage": r.bin_coverage, "belt_coverage": r.belt_coverage}
                  for s, r in sorted(facts.reach.items())},
        "estimates": {"move_s": _pairs(e.move_s), "pick_s": _pairs(e.pick_s), "place_s": _pairs(e.place_s),
                      "take_s": _pairs(e.take_s), "discard_s": dict(sorted(e.discard_s.items()))},
    }


def from_json(data: dict) -> KinematicFacts:
    """The facts of :func:`to_json`'s dict (ValueError / KeyError / TypeError if malformed)."""
    if data.get("format") != FORMAT_VERSION:
        raise ValueError(f"format {data.get('format')!r}, not {FORMAT_VERSION}")
    reach = {str(s): StationReach(str(s), tuple(map(str, r["bins"])), tuple(map(str, r["belt_positions"])),
                                  {str(k): float(v) for k, v in r["bin_coverage"].items()},
                                  {str(k): float(v) for k, v in r["belt_coverage"].items()})
             for s, r in data["reach"].items()}
    e = data["estimates"]
    estimates = DurationEstimates(_unpairs(e["move_s"]), _unpairs(e["pick_s"]), _unpairs(e["place_s"]),
                                  _unpairs(e["take_s"]),
                                  {str(k): float(v) for k, v in e["discard_s"].items()})
    if set(reach) != set(ARM_STATIONS):
        raise ValueError(f"stations {sorted(reach)}, not {sorted(ARM_STATIONS)}")
    return KinematicFacts(reach, estimates)


def cache_path(cache_dir: str, part_type: str) -> str:
    """The file that holds the facts of the current source and ``part_type`` in ``cache_dir``."""
    return os.path.join(cache_dir, f"{FILE_PREFIX}{source_key(part_type)[:32]}.json")


def _read(path: str) -> Optional[KinematicFacts]:
    try:
        with open(path, encoding="utf-8") as stream:
            return from_json(json.load(stream))
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None          # unreadable or malformed (another version, a torn copy): recompute


def _write(path: str, facts: KinematicFacts) -> Optional[str]:
    """Write atomically (a temporary file renamed); the reason it failed, or None."""
    folder = os.path.dirname(path)
    try:
        os.makedirs(folder, exist_ok=True)
        handle, temporary = tempfile.mkstemp(prefix=".tmp-", suffix=".json", dir=folder)
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            json.dump(to_json(facts), stream)
        os.replace(temporary, path)
    except OSError as error:
        return str(error)
    return None


@dataclass(frozen=True)
class CacheOutcome:
    """How :func:`kinematic_facts` got the facts: ``hit`` (read from ``path``), else computed;
    ``write_error`` says why a computed result could not be stored (None: stored or no cache)."""

    hit: bool
    path: Optional[str]
    write_error: Optional[str] = None


def kinematic_facts(part_type: str, cache_dir: Optional[str]) -> Tuple[KinematicFacts, CacheOutcome]:
    """The facts for ``part_type``: from ``cache_dir`` when it holds them for this source, else
    computed (and stored there). ``cache_dir`` None or "": always computed, nothing written."""
    if not cache_dir:
        return compute(part_type), CacheOutcome(False, None)
    path = cache_path(cache_dir, part_type)
    facts = _read(path)
    if facts is not None:
        return facts, CacheOutcome(True, path)
    facts = compute(part_type)
    return facts, CacheOutcome(False, path, _write(path, facts))
