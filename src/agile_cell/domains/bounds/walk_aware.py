"""The tightest lower bound the project computes for the cell model (``pddl/domain.pddl``): the arm's
walk between places, the belt between them and which bin each part comes from, by dynamic programming.

``belt_aware`` counts the belt's travel that picks cannot hide, but not where the arm has to be: a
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
  lie in the same interval;
* a goal box that can ship at one offset only ships while the belt rests there (``ship_box`` needs
  ``belt_at`` over all; flights exclude each other): the belt leaves that offset no earlier than
  its arrival (at least the end of the place before plus the travel) plus the flights, and never
  passes it without that rest.

So the end of the last goal place is at least the sum over the places of
``max(walk + pick, belt wait and travel) + place``, minimised over every order of the places, the
box, offset and station of each and the bin of each pick: a shortest path over the states (arm
station, belt offset, slots filled per box and part type, parts taken per bin and part type), one
layer per place, each state keeping the paths no other beats in both the end of the last place and
the earliest time the belt may leave. After the last place (into ``x`` at ``o``) ``belt_aware``'s
tail is added (``x``'s check, the belt to the drone and the flights), and no earlier than the belt
may leave ``o`` (less the check) when another box's flight holds it there. The bound is ``None``
for other models, for problems with held parts or strays, belt moves away from the drone, or when
the states could be too many (the larger generated problems). Checks other than the last box's,
the belt's end limit and the dispatcher's separations between actions are left out (which only
makes the bound lower).

The best path is also a plan: ``order_search.walk_plan`` decodes its places (a valid plan, the
bound plus the separations), a start the order search can take (``improve_from_both``'s
``walk_share``; a beam of the best states per layer finds the same path on small problems in a
fraction of the exact search's time). Pure Python.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Tuple

from agile_cell.domains.bounds.arm_work import MakespanBound, _closure, _facts, _value, cell_open_slots
from agile_cell.domains.bounds.belt_aware import _belt_moves, _tail_after, shipping_facts
from agile_cell.planning.pddl.model import Problem

INF = float("inf")
#: no bound (None) when the states could number more than this (stations x offsets x the fill and
#: take counts; a problem of a few boxes stays below it, and only a small share of the space is
#: reached in one layer) or a layer reaches more than ``max_states`` of them
MAX_STATE_SPACE = 3_000_000
MAX_STATES = 200_000


@dataclass(frozen=True)
class WalkStep:
    """One place of the bound's best path: into ``box`` (a slot of ``kind``) at belt ``offset`` from
    ``station``, the part picked from ``bin_name`` before it."""
    box: str
    kind: str
    offset: str
    station: str
    bin_name: str


_State = Tuple[str, str, Tuple[int, ...], Tuple[int, ...]]  # arm station, belt offset, fills, parts taken
#: end of the last place; the earliest the belt may leave its offset (0: any time); places, picks,
#: moves up to it; (the state before it, the path's index there) and its place (``WalkStep``'s fields)
_Path = Tuple[float, float, float, float, float, Optional[Tuple[_State, int]], Optional[tuple]]


def walk_aware_path(problem: Problem, max_states: int = MAX_STATES, deadline_s: Optional[float] = None,
                    clock: Callable[[], float] = time.monotonic, upper_s: Optional[float] = None,
                    beam: Optional[int] = None) -> Optional[Tuple[MakespanBound, List[WalkStep]]]:
    """The bound and its best path's places in order (a plan to build on: ``order_search``), or None
    where the bound is not computed or ``clock()`` passes ``deadline_s`` first. ``upper_s`` (a known
    plan's makespan): paths that cannot end below it are not followed (faster, the more the closer
    ``upper_s`` is to the bound); the result is then the bound only if it lies below ``upper_s``.
    ``beam``: only the best ``beam`` states of each layer are followed, a heuristic path (no bound;
    much faster, and on small problems a wide enough beam keeps the exact path)."""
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
    return model.solve(max_states, deadline_s, clock, upper_s, beam)


def walk_aware_bound(problem: Problem, max_states: int = MAX_STATES) -> Optional[MakespanBound]:
    """The bound of the module docstring, split as on its best path: picks, places, moves, the belt
    waits (``belt_wait_s``: belt travel between two places beyond the arm's walk and pick) and the
    tail after the last place."""
    found = walk_aware_path(problem, max_states)
    return found[0] if found is not None else None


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
        goal_boxes, ship_offsets, check, ship = shipping_facts(problem)
        self.check_s = check
        # a goal box that ships at one offset only: the belt rests there for its flight (ship_box
        # needs belt_at over all, flights exclude each other), so it may not pass that offset
        self.must_ship: Dict[str, List[str]] = {}
        for x in sorted(goal_boxes):
            if len(set(ship_offsets.get(x, []))) == 1:
                self.must_ship.setdefault(ship_offsets[x][0], []).append(x)
        value = {ref.args[0]: v for ref, v in problem.init_fluents.items() if ref.name == "offset_value" and ref.args}
        self.dwell = {o: ship * len(boxes) for o, boxes in self.must_ship.items()}
        #: travel[(a, b)]: the belt from a to b, resting at every offset between them where a box must ship
        self.travel: Dict[Tuple[str, str], float] = {}
        for a in offsets:
            for c in offsets:
                stops = sorted((o for o in self.dwell if value.get(a, 0.0) < value.get(o, 0.0) < value.get(c, 0.0)),
                               key=lambda o: value.get(o, 0.0))
                legs = list(zip([a] + stops, stops + [c]))
                self.travel[(a, c)] = sum(self.belt[leg] for leg in legs) + sum(self.dwell[o] for o in stops)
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

    def solve(self, max_states: int, deadline_s: Optional[float] = None, clock: Callable[[], float] = time.monotonic,
              upper_s: Optional[float] = None, beam: Optional[int] = None
              ) -> Optional[Tuple[MakespanBound, List[WalkStep]]]:
        """The shortest path, layer by layer, and its places; None past ``max_states`` or
        ``deadline_s``, or if no path fills the goal. Each state keeps its paths that no other beats in
        both the end of the last place and the earliest time the belt may leave (a flight there)."""
        sources_of = {kind: [(j, b) for j, (b, k) in enumerate(self.sources) if k == kind] for _, kind in self.keys}
        start: _State = (self.start[0], self.start[1], (0,) * len(self.keys), (0,) * len(self.sources))
        first: _Path = (0.0, self.dwell.get(self.start[1], 0.0), 0.0, 0.0, 0.0, None, None)
        layers: List[Dict[_State, List[_Path]]] = [{start: [first]}]
        best: Optional[Tuple[float, float, _Path]] = None  # (total, tail, the path's last place)
        unit_s = min((w[1] for walks in self.walk.values() for w in walks.values()), default=0.0) + \
            min((d for options in self.places.values() for _, _, d in options), default=0.0)
        least_tail_s = min(self.tail.values(), default=0.0)
        taken: Dict[Tuple[Tuple[int, ...], int], Tuple[int, ...]] = {}  # (used, j) -> used with one more from j
        for depth in range(self.count):
            last = depth == self.count - 1
            # a place ending after this cannot lead below upper_s (each later place needs a pick and a place)
            cutoff = INF if upper_s is None else upper_s - least_tail_s - (self.count - depth - 1) * unit_s
            following: Dict[_State, List[_Path]] = {}
            for count, (state, paths) in enumerate(layers[-1].items()):
                if deadline_s is not None and count % 256 == 0 and clock() > deadline_s:
                    return None
                station, offset, fills, used = state
                for index, (end_s, leave_s, places_s, picks_s, moves_s, _, _) in enumerate(paths):
                    for i, (box, kind) in enumerate(self.keys):
                        if fills[i] >= self.demand[i]:
                            continue
                        next_fills = fills[:i] + (fills[i] + 1,) + fills[i + 1:]
                        for to_offset, to_station, place_s in self.places.get(box, ()):
                            if to_offset == offset:
                                belt_s, next_leave = 0.0, leave_s
                            else:
                                travel_s = self.travel[(offset, to_offset)]
                                if travel_s == INF:
                                    continue
                                belt_s = max(0.0, leave_s - end_s) + travel_s
                                next_leave = end_s + belt_s + self.dwell[to_offset] if to_offset in self.dwell else 0.0
                            walks = self.walk[(station, to_station)]
                            for j, bin_name in sources_of[kind]:
                                if used[j] >= self.supply[j]:
                                    continue
                                walk_s, pick_s = walks[bin_name]
                                if walk_s == INF:
                                    continue
                                end = end_s + (walk_s if walk_s > belt_s else belt_s) + place_s
                                if end >= cutoff:
                                    continue
                                path = (end, next_leave, places_s + place_s, picks_s + pick_s,
                                        moves_s + walk_s - pick_s, (state, index),
                                        (box, kind, to_offset, to_station, bin_name))
                                if last:
                                    tail_s = self.tail[(box, to_offset)]
                                    total = end + tail_s
                                    if box not in self.must_ship.get(to_offset, ()):  # another box's flight first
                                        total = max(total, next_leave + tail_s - self.check_s)
                                    if best is None or total < best[0]:
                                        best = (total, tail_s, path)
                                    continue
                                next_used = taken.get((used, j))
                                if next_used is None:
                                    next_used = taken[(used, j)] = used[:j] + (used[j] + 1,) + used[j + 1:]
                                key = (to_station, to_offset, next_fills, next_used)
                                known = following.get(key)
                                if known is None:
                                    following[key] = [path]
                                elif len(known) > 1 or known[0][0] > end or known[0][1] > next_leave:
                                    _keep(known, path)
                    if len(following) > max_states:
                        return None
            if beam is not None and len(following) > beam:  # a heuristic path: the best ``beam`` states
                kept = sorted(following, key=lambda k: min(p[0] for p in following[k]))[:beam]
                following = {k: following[k] for k in kept}
            layers.append(following)
        if best is None or best[0] == INF:
            return None
        total, tail_s, (end_s, _, places_s, picks_s, moves_s, parent, step) = best
        steps = [WalkStep(*step)]
        for layer in reversed(layers[1:-1]):
            state, index = parent
            _, _, _, _, _, parent, step = layer[state][index]
            steps.append(WalkStep(*step))
        bound = MakespanBound(total, picks_s, places_s, moves_s, tail_s, "cell, walk-aware",
                              belt_wait_s=total - tail_s - places_s - picks_s - moves_s)
        return bound, steps[::-1]


def _keep(paths: List[_Path], path: _Path) -> None:
    """Add ``path`` unless one of ``paths`` ends no later and lets the belt go no later; drop the ones
    it beats so."""
    end, leave = path[0], path[1]
    for other in paths:
        if other[0] <= end and other[1] <= leave:
            return
    paths[:] = [p for p in paths if not (end <= p[0] and leave <= p[1])]
    paths.append(path)
