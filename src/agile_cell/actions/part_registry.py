"""The registry of sensed parts: stable names for camera detections, which carry only a type (pure).

The first sighting names the parts of each bin ``<type>_<bin>_<i>`` in a stable order (along
the bin's y, then x, in world coordinates rounded to a centimetre) and records their sensed
world poses. Later sightings are matched to the records of the same type: first the records
of that bin, nearest first, then records not matched anywhere (a part that fell into another
bin keeps its name); anything left over becomes a new record with the next free index.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Dict, Iterable, List, Optional, Sequence, Set, Tuple

from agile_cell.cell.naming import part_name
from agile_cell.cell.poses import Quat, Vec3


@dataclass(frozen=True)
class PartSighting:
    """A part a bin camera reports lying in a bin: type and world pose."""

    type: str
    bin: str
    xyz: Vec3
    quat: Quat


@dataclass(frozen=True)
class PartRecord:
    """A named part: where it was last sensed and whether it lies in a bin now."""

    name: str
    type: str
    bin: str
    xyz: Vec3
    quat: Quat
    in_bin: bool = True


def _order_key(sighting: PartSighting) -> Tuple[float, float, str]:
    return (round(sighting.xyz[1], 2), round(sighting.xyz[0], 2), sighting.type)


def _distance(a: Sequence[float], b: Sequence[float]) -> float:
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


class PartRegistry:
    """Names and poses of every part sensed so far."""

    def __init__(self) -> None:
        self._records: Dict[str, PartRecord] = {}
        self._next_index: Dict[Tuple[str, str], int] = {}

    @property
    def records(self) -> Dict[str, PartRecord]:
        """name -> record, in naming order."""
        return dict(self._records)

    def get(self, name: str) -> Optional[PartRecord]:
        """The record of ``name`` or None."""
        return self._records.get(name)

    def types(self) -> List[str]:
        """Every part type seen, sorted."""
        return sorted({record.type for record in self._records.values()})

    def mark_removed(self, name: str) -> None:
        """The part left its bin (picked); it stays known."""
        if name in self._records:
            self._records[name] = replace(self._records[name], in_bin=False)

    def update(self, sightings: Iterable[PartSighting],
               bins_seen: Optional[Iterable[str]] = None) -> List[str]:
        """Match a full sighting of ``bins_seen`` (default: the bins in ``sightings``).

        Every record of a seen bin not matched is marked out of its bin; matched records take
        the sensed pose (and bin). Returns the names of new records.
        """
        sightings = sorted(sightings, key=lambda s: (s.bin, _order_key(s)))
        seen_bins: Set[str] = set(bins_seen) if bins_seen is not None else {s.bin for s in sightings}
        matched: Dict[int, str] = {}
        used: Set[str] = set()
        # 1) records of the same bin and type, nearest pairs first
        self._match(sightings, matched, used, lambda s, r: r.bin == s.bin)
        # 2) any record of the type not matched yet (a part that moved to another bin), nearest first
        self._match(sightings, matched, used, lambda s, r: True)
        new_names = []
        for index, sighting in enumerate(sightings):
            if index in matched:
                continue
            key = (sighting.type, sighting.bin)
            number = self._next_index.get(key, 0)
            self._next_index[key] = number + 1
            name = part_name(sighting.type, sighting.bin, number)
            matched[index] = name
            used.add(name)
            new_names.append(name)
            self._records[name] = PartRecord(name, sighting.type, sighting.bin, sighting.xyz,
                                             sighting.quat)
        for index, name in matched.items():
            sighting = sightings[index]
            self._records[name] = PartRecord(name, sighting.type, sighting.bin, sighting.xyz,
                                             sighting.quat, in_bin=True)
        for name, record in self._records.items():
            if name not in used and record.bin in seen_bins and record.in_bin:
                self._records[name] = replace(record, in_bin=False)
        return new_names

    def _match(self, sightings: Sequence[PartSighting], matched: Dict[int, str], used: Set[str],
               eligible) -> None:
        pairs = []
        for index, sighting in enumerate(sightings):
            if index in matched:
                continue
            for name, record in self._records.items():
                if name in used or record.type != sighting.type or not eligible(sighting, record):
                    continue
                pairs.append((_distance(sighting.xyz, record.xyz), index, name))
        for _, index, name in sorted(pairs):
            if index in matched or name in used:
                continue
            matched[index] = name
            used.add(name)

    def in_bin(self) -> Dict[str, str]:
        """part -> bin for every part lying in a bin now."""
        return {name: r.bin for name, r in self._records.items() if r.in_bin}


def nearest_sighting(record: PartRecord, sightings: Iterable[PartSighting],
                     max_distance_m: float = math.inf) -> Optional[PartSighting]:
    """The sighting of ``record``'s type in its bin nearest its registered pose (or None)."""
    candidates = [s for s in sightings if s.type == record.type and s.bin == record.bin]
    if not candidates:
        return None
    best = min(candidates, key=lambda s: _distance(s.xyz, record.xyz))
    return best if _distance(best.xyz, record.xyz) <= max_distance_m else None
