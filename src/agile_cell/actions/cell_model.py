"""The cell as the planning model sees it: stations, bins, belt positions, offsets, durations (pure).

The belt is one object (domain deviation 2): every box rides it, so its state is one *belt
offset* k, the number of logical positions every box has moved toward +y since the start. A
box that started at position index i is at index i + k. The offsets that exist are those at
which the leftmost box is still at a logical position (k >= -min i) up to the one that brings
the leftmost box to the drone (k <= last index - min i). Offsets beyond "the rightmost box
still on the belt reaches the drone" are only allowed once that box has been shipped (the
belt's +y end holds loads, the cell's belt never drops them): the domain's
``(belt_max_offset)`` fluent is the current limit and ``(ship_gain ?x)`` how much shipping
box ``?x`` raises it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, FrozenSet, List, Mapping, Optional, Sequence, Tuple

from agile_cell.actions.errors import PopulationError
from agile_cell.cell import layout as cell_layout

StationBin = Tuple[str, str]


@dataclass(frozen=True)
class CellLayout:
    """The fixed geometry the model needs.

    Attributes:
        bins: bin names (``bin1``..).
        stations: station name -> rail position (m), in rail order.
        belt_positions: logical belt positions left (-y) to right (+y).
        belt_position_y_m: world y of each position.
        can_pick: (station, bin) pairs from which the arm reaches into the bin.
        can_place: (station, belt position) pairs from which the arm reaches a box there.
        drone_position: the belt position where the drone collects.
        quality_control_positions: the belt positions under a quality-control sensor.
    """

    bins: Tuple[str, ...]
    stations: Mapping[str, float]
    belt_positions: Tuple[str, ...]
    belt_position_y_m: Mapping[str, float]
    can_pick: FrozenSet[StationBin]
    can_place: FrozenSet[StationBin]
    drone_position: str = "right_nomansland"
    quality_control_positions: Tuple[str, ...] = cell_layout.QUALITY_CONTROL_POSITIONS

    def __post_init__(self) -> None:
        if self.drone_position not in self.belt_positions:
            raise PopulationError(f"drone position '{self.drone_position}' is not a belt position")
        for station, place in self.can_place:
            if station not in self.stations or place not in self.belt_positions:
                raise PopulationError(f"can_place ({station}, {place}): unknown station or position")
        for position in self.quality_control_positions:
            if position not in self.belt_positions:
                raise PopulationError(f"quality-control position '{position}' is not a belt position")
        for station, bin_name in self.can_pick:
            if station not in self.stations or bin_name not in self.bins:
                raise PopulationError(f"can_pick ({station}, {bin_name}): unknown station or bin")

    @property
    def last_index(self) -> int:
        """Index of the rightmost belt position."""
        return len(self.belt_positions) - 1

    @property
    def drone_index(self) -> int:
        """Index of the drone's position."""
        return self.belt_positions.index(self.drone_position)

    def nearest_position_index(self, y_m: float) -> int:
        """Index of the belt position nearest world ``y_m``."""
        return min(range(len(self.belt_positions)),
                   key=lambda i: abs(self.belt_position_y_m[self.belt_positions[i]] - y_m))

    def nearest_station(self, rail_m: float) -> str:
        """The station whose rail position is nearest ``rail_m``."""
        return min(self.stations, key=lambda name: abs(self.stations[name] - rail_m))


@dataclass(frozen=True)
class Durations:
    """Planned action durations (s), already multiplied by the calibrated factors.

    Attributes:
        move_s: (from station, to station) -> s (missing pairs: no ur_move between them).
        pick_s: (station, bin) -> s.
        place_s: (station, belt position of the box) -> s.
        belt_s: number of positions moved (1, 2, ...) -> s.
        ship_s: the drone's whole cycle (call, collect, return) in s.
        take_s: (station, belt position of the box) -> s to take a product out of a box there
            (``ur_take_out`` / ``ur_clear_slot``); every can_place pair needs one.
        discard_s: station -> s to drop the held part at that station's discard point.
        check_s: s for a quality-control reading of a box at rest under a sensor.
    """

    move_s: Mapping[Tuple[str, str], float]
    pick_s: Mapping[StationBin, float]
    place_s: Mapping[StationBin, float]
    belt_s: Mapping[int, float]
    ship_s: float
    take_s: Mapping[StationBin, float] = field(default_factory=dict)
    discard_s: Mapping[str, float] = field(default_factory=dict)
    check_s: float = 1.0


@dataclass(frozen=True)
class BeltModel:
    """Where each box started and which offsets exist (see the module docstring)."""

    layout: CellLayout
    box_start_index: Mapping[str, int]
    offsets: Tuple[int, ...] = field(init=False)

    def __post_init__(self) -> None:
        if not self.box_start_index:
            raise PopulationError("no shipping box on the belt: nothing to plan for")
        indices = list(self.box_start_index.values())
        if len(set(indices)) != len(indices):
            raise PopulationError(f"two boxes at one belt position: {dict(self.box_start_index)}")
        for box, index in self.box_start_index.items():
            if not 0 <= index <= self.layout.last_index:
                raise PopulationError(f"box {box}: belt position index {index} out of range")
        low = min(indices)
        object.__setattr__(self, "offsets", tuple(range(-low, self.layout.last_index - low + 1)))

    @classmethod
    def from_box_positions(cls, layout: CellLayout, box_y_m: Mapping[str, float]) -> "BeltModel":
        """The model of boxes sensed at world ``y`` positions (each at its nearest position)."""
        return cls(layout, {box: layout.nearest_position_index(y) for box, y in box_y_m.items()})

    def boxes_right_to_left(self) -> List[str]:
        """Boxes in the order the drone can take them (rightmost first)."""
        return sorted(self.box_start_index, key=lambda box: -self.box_start_index[box])

    def position_at(self, box: str, offset: int) -> Optional[str]:
        """The belt position of ``box`` at ``offset`` (None if that is off the positions)."""
        index = self.box_start_index[box] + offset
        if 0 <= index <= self.layout.last_index:
            return self.layout.belt_positions[index]
        return None

    def ship_offset(self, box: str) -> int:
        """The offset at which ``box`` waits at the drone."""
        return self.layout.drone_index - self.box_start_index[box]

    def max_offset(self, boxes_on_belt: Sequence[str]) -> int:
        """The largest offset allowed while ``boxes_on_belt`` are still on the belt."""
        if not boxes_on_belt:
            return self.offsets[-1]
        return min(self.ship_offset(box) for box in boxes_on_belt)

    def ship_gain(self, box: str) -> int:
        """How much shipping ``box`` raises the offset limit (0 for the leftmost box)."""
        order = self.boxes_right_to_left()
        position = order.index(box)
        if position + 1 >= len(order):
            return self.offsets[-1] - self.ship_offset(box)
        return self.box_start_index[box] - self.box_start_index[order[position + 1]]

    def sensed_offset(self, box_y_m: Mapping[str, float]) -> Optional[int]:
        """The offset the boxes at world ``y`` are nearest to (None without a known box).

        Every box votes for ``nearest index - start index``; the boxes ride one belt, so the
        votes agree unless a box was moved by hand; the majority (then the smallest) wins.
        """
        votes: Dict[int, int] = {}
        for box, y in box_y_m.items():
            if box not in self.box_start_index:
                continue
            offset = self.layout.nearest_position_index(y) - self.box_start_index[box]
            votes[offset] = votes.get(offset, 0) + 1
        if not votes:
            return None
        offset = max(sorted(votes), key=lambda k: votes[k])
        return max(self.offsets[0], min(self.offsets[-1], offset))
