"""The tightest lower bound the project computes for the cell model (``pddl/domain.pddl``): the arm's
walk between places, the belt between them and which bin each part comes from, by dynamic programming.

``belt_bound`` counts the belt's travel that picks cannot hide, but not where the arm has to be: a
pick happens at a station that reaches a bin, a place at one that reaches the box where the belt
has it then. This bound follows the goal's places in time order. For problems without held parts
or strays these facts of the domain hold:

* every place fills an empty slot, and a filled slot is never emptied (only strays are taken out),
  so the goal's open slots are filled by exactly one place each;
* a place needs a held part of the slot's type (``holding`` at start) and a pick the free gripper
  (at start; a place frees it at end), so between the end of one place (or time 0) and the start
  of the next goal place the arm picks that place's part: a part of its type from a bin, each part
  once;
* the arm's actions never overlap (each needs ``arm_at`` over all, a move deletes it at start), so
  that interval holds the walk from the last place's station to a station that picks from the bin
  and on to the next place's station (move durations closed under shortest paths) and the pick;
* a place needs ``belt_at`` over all and a belt move deletes it at start: the belt's moves from
  one place's offset to the next one's (the cheapest sequence of moves, toward the drone only)
  lie in the same interval.

So the end of the last goal place is at least the sum over the places of
``max(walk + pick, belt travel) + place``, minimised over every order of the places, the box,
offset and station of each and the bin of each pick: a shortest path over the states (arm
station, belt offset, slots filled per box and part type, parts taken per bin and part type),
one layer per place. After the last place (into ``x`` at ``o``) ``belt_bound``'s tail is added
(``x``'s check, the belt to the drone and the flights). The bound is ``None`` for other models,
for problems with held parts or strays, belt moves away from the drone, or when a layer would
hold more than ``max_states`` states (the larger generated problems). Checks, the drone's
exclusion of belt moves while it collects and the belt's end limit are left out (which only
makes the bound lower), as are the dispatcher's separations between actions. Pure Python.
"""
from __future__ import annotations

from typing import Dict, List, Optional, Tuple

from agile_cell.planning.pddl.model import Problem
from agile_cell.planning.planner.belt_bound import _belt_moves, _tail_after
from agile_cell.planning.planner.bound import MakespanBound, _closure, _facts, _value, cell_open_slots

INF = float("inf")
#: no bound (None) when the states could number more than this (stations x offsets x the fill and
#: take counts; the default trial's problem: 1.8 million, of which under 10,000 are reached in one
#: layer, 0.5 s) or a layer reaches more than ``max_states`` of them
MAX_STATE_SPACE = 3_000_000
MAX_STATES = 200_000


def walk_aware_bound(problem: Problem, max_states: int = MAX_STATES) -> Optional[MakespanBound]:
    """The bound of the module docstring, split as on its best path: picks, places, moves, the belt
    waits (``belt_wait_s``: belt travel between two places beyond the arm's walk and pick) and the
    tail after the last place."""
    if _facts(problem, "holding") or _facts(problem, "stray_in"):
        return None
    moves = _belt_moves(problem)
    arm_at = _facts(problem, "arm_at")
    belt_at = _facts(problem, "belt_at")
    open_slots = cell_open_slots(problem)
    if moves is None or len(arm_at) != 1 or len(belt_at) != 1 or not open_slots:
        return None
    model = _Model(problem, moves, arm_at[0][1], belt_at[0][0], open_slots)
    if not model.feasible or model.state_space() > MAX_STATE_SPACE:
        return None
    return model.solve(max_states)


class _Model:
    """The problem's facts in the shape the shortest path reads them."""

    def __init__(self, problem: Problem, moves: Dict[Tuple[str, str], float], station: str, offset: str,
                 open_slots: List[str]) -> None:
        self.start = (station, offset)
        slot_box, slot_type = dict(_facts(problem, "slot_of")), dict(_facts(problem, "slot_type"))
        demand: Dict[Tuple[str, str], int] = {}
        for slot in open_slots:
            if slot in slot_box and slot in slot_type:
                key = (slot_box[slot], slot_type[slot])
                demand[key] = demand.get(key, 0) + 1
        self.keys = sorted(demand)
        self.demand = tuple(demand[k] for k in self.keys)
        self.count = sum(self.demand)
        part_type = dict(_facts(problem, "is_type"))
        supply: Dict[Tuple[str, str], int] = {}
        for part, bin_name in _facts(problem, "in_bin"):
            if part in part_type:
                supply[(bin_name, part_type[part])] = supply.get((bin_name, part_type[part]), 0) + 1
        self.sources = sorted(supply)
        self.supply = tuple(supply[s] for s in self.sources)
        can_pick = _facts(problem, "can_pick")
        can_place = _facts(problem, "can_place")
        move_cost = {tuple(ref.args): v for ref, v in problem.init_fluents.items()
                     if ref.name == "move_duration" and len(ref.args) == 2 and ref.args[0] != ref.args[1]}
        # every station a move names too: a walk through one that picks or places nothing is a walk
        stations = sorted({s for s, _ in can_pick} | {s for s, _, _ in can_place} | {station}
                          | {s for pair in move_cost for s in pair})
        dist = _closure(stations, move_cost)
        offsets = sorted({o for pair in moves for o in pair} | {offset})
        self.belt = _closure(offsets, moves)
        pick_at: Dict[str, List[Tuple[str, float]]] = {}
        for s, b in can_pick:
            duration = _value(problem, "pick_duration", s, b)
            if duration is not None:
                pick_at.setdefault(b, []).append((s, duration))
        bins = sorted({b for b, _ in self.sources})
        #: walk[(from, to)][bin]: (moves + pick, pick) of the cheapest way from ``from`` via a station
        #: picking from ``bin`` to ``to``
        self.walk: Dict[Tuple[str, str], Dict[str, Tuple[float, float]]] = {
            (a, c): {b: min(((dist[(a, s)] + d + dist[(s, c)], d) for s, d in pick_at.get(b, [])), default=(INF, 0.0))
                     for b in bins} for a in stations for c in stations}
        #: places[box]: (offset, station, duration) of every place into it
        self.places: Dict[str, List[Tuple[str, str, float]]] = {}
        for s, x, o in can_place:
            duration = _value(problem, "place_duration", s, x, o)
            if duration is not None and o in offsets:
                self.places.setdefault(x, []).append((o, s, duration))
        shipped = {a[0] for a in _facts(problem, "shipped")}
        goal_boxes = {a.args[0] for a in problem.goal_atoms() if a.predicate == "shipped"} - shipped
        ship_offsets: Dict[str, List[str]] = {}
        for x, o in _facts(problem, "can_ship"):
            ship_offsets.setdefault(x, []).append(o)
        check = _value(problem, "check_duration") or 0.0
        ship = _value(problem, "ship_duration") or 0.0
        self.tail = {(x, o): _tail_after(x, o, goal_boxes, ship_offsets,
                                         {b: self.belt[(o, b)] for b in offsets if self.belt[(o, b)] < INF},
                                         check, ship)
                     for x in self.places for o in offsets}
        self.feasible = all(sum(n for (_, k), n in supply.items() if k == kind) >=
                            sum(n for (_, k2), n in demand.items() if k2 == kind) for _, kind in self.keys)

    def state_space(self) -> int:
        """How many states there could be."""
        size = len({s for s, _ in self.walk}) * len({o for o, _ in self.belt})
        for n in self.demand + self.supply:
            size *= n + 1
        return size

    def solve(self, max_states: int) -> Optional[MakespanBound]:
        """The shortest path, layer by layer; None past ``max_states`` or if no path fills the goal."""
        State = Tuple[str, str, Tuple[int, ...], Tuple[int, ...]]
        sources_of = {kind: [(j, b) for j, (b, k) in enumerate(self.sources) if k == kind] for _, kind in self.keys}
        Path = Tuple[float, float, float, float]  # end of the last place; places, picks, moves in it
        layer: Dict[State, Path] = {
            (self.start[0], self.start[1], (0,) * len(self.keys), (0,) * len(self.sources)): (0.0, 0.0, 0.0, 0.0)}
        best: Optional[Tuple[float, float, Path]] = None  # (total, tail, path)
        for depth in range(self.count):
            last = depth == self.count - 1
            following: Dict[State, Path] = {}
            for (station, offset, fills, used), (end_s, places_s, picks_s, moves_s) in layer.items():
                for i, (box, kind) in enumerate(self.keys):
                    if fills[i] >= self.demand[i]:
                        continue
                    next_fills = fills[:i] + (fills[i] + 1,) + fills[i + 1:]
                    for to_offset, to_station, place_s in self.places.get(box, ()):
                        belt_s = self.belt[(offset, to_offset)]
                        if belt_s == INF:
                            continue
                        walks = self.walk[(station, to_station)]
                        for j, bin_name in sources_of[kind]:
                            if used[j] >= self.supply[j]:
                                continue
                            walk_s, pick_s = walks[bin_name]
                            if walk_s == INF:
                                continue
                            end = end_s + (walk_s if walk_s > belt_s else belt_s) + place_s
                            path = (end, places_s + place_s, picks_s + pick_s, moves_s + walk_s - pick_s)
                            if last:
                                tail_s = self.tail[(box, to_offset)]
                                if best is None or end + tail_s < best[0]:
                                    best = (end + tail_s, tail_s, path)
                                continue
                            key = (to_station, to_offset, next_fills, used[:j] + (used[j] + 1,) + used[j + 1:])
                            known = following.get(key)
                            if known is None or end < known[0]:
                                following[key] = path
                if len(following) > max_states:
                    return None
            layer = following
        if best is None or best[0] == INF:
            return None
        total, tail_s, (end_s, places_s, picks_s, moves_s) = best
        return MakespanBound(total, picks_s, places_s, moves_s, tail_s, "cell, walk-aware",
                             belt_wait_s=end_s - places_s - picks_s - moves_s)
