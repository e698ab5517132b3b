"""Lower bounds on the makespan of a problem of the cell model (``pddl/domain.pddl``) or the paper model.

Both models have one arm whose actions never overlap (each needs the arm at its station over all, a
move leaves it at start, a pick takes the gripper at start and a place returns it at end), so the
end of the last place is at least the sum of the arm's unavoidable work before it:

* one pick and one place per slot still to fill (cell: ``slot_empty`` goal slots; paper: goal
  pieces not yet in their box), each at its cheapest duration; the picks of one part type take the
  cheapest parts' durations (each part is picked once);
* the moves of a shortest walk from the arm's station through a set of stations whose bins hold
  enough parts of every type needed (each bin is reachable only from some stations), the walk's cost
  taken over the cheapest such set (move durations closed under shortest paths).

After the last place (cell model only): its box is checked (``qc_check`` needs it complete), moved
by the belt to where the drone collects it unless it can be placed there, and shipped; check, belt
move and ship exclude each other in time (all read ``belt_at`` over all or need ``checked``), so the
cheapest such tail over the boxes is added. The bound is ``None`` for other domains. It is the
reference bound the benchmark's aims are set against; ``belt_aware`` adds the belt's travel before the last place (tighter),
``walk_aware`` the arm's walk between places as well (tighter still, for problems of a few boxes).
"""
from __future__ import annotations

import itertools
from collections import Counter
from dataclasses import dataclass
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from agile_cell.planning.pddl.model import Domain, FluentRef, Problem

#: subsets of stations are enumerated up to this many candidate stations (2^n), else moves count 0
MAX_STATIONS = 12


@dataclass(frozen=True)
class MakespanBound:
    """A lower bound and its parts (seconds)."""
    value_s: float
    picks_s: float
    places_s: float
    moves_s: float
    tail_s: float
    model: str
    belt_wait_s: float = 0.0  # belt time the arm cannot hide (``belt_aware``; 0 here)

    def describe(self) -> str:
        wait = f" + belt waits {self.belt_wait_s:.2f}" if self.belt_wait_s else ""
        return (f"{self.value_s:.2f} = picks {self.picks_s:.2f} + places {self.places_s:.2f} + moves "
                f"{self.moves_s:.2f}{wait} + tail {self.tail_s:.2f} ({self.model} model)")


def _facts(problem: Problem, predicate: str) -> List[Tuple[str, ...]]:
    return [atom.args for atom in problem.init_facts if atom.predicate == predicate]


def _value(problem: Problem, name: str, *args: str) -> Optional[float]:
    return problem.init_fluents.get(FluentRef(name, tuple(args)))


def _closure(nodes: Sequence[str], cost: Mapping[Tuple[str, str], float]) -> Dict[Tuple[str, str], float]:
    """All-pairs shortest path costs (Floyd-Warshall); missing pairs are unreachable (inf)."""
    inf = float("inf")
    dist = {(a, b): (0.0 if a == b else cost.get((a, b), inf)) for a in nodes for b in nodes}
    for k in nodes:
        for a in nodes:
            for b in nodes:
                through = dist[(a, k)] + dist[(k, b)]
                if through < dist[(a, b)]:
                    dist[(a, b)] = through
    return dist


def _shortest_walk(start: str, targets: Sequence[str], dist: Mapping[Tuple[str, str], float]) -> float:
    """The cheapest walk from ``start`` through every target (any order)."""
    rest = [t for t in targets if t != start]
    best = float("inf")
    for order in itertools.permutations(rest):
        total, here = 0.0, start
        for station in order:
            total += dist[(here, station)]
            here = station
            if total >= best:
                break
        best = min(best, total)
    return best if rest else 0.0


#: subsets larger than this get a cheaper walk estimate ((n - 1) * the cheapest move) instead of permutations
MAX_EXACT_WALK = 7


def _walk_cost(start: str, visited: Sequence[str], dist: Mapping[Tuple[str, str], float]) -> float:
    if len(visited) <= MAX_EXACT_WALK:
        return _shortest_walk(start, visited, dist)
    cheapest = min((d for (a, b), d in dist.items() if a != b), default=0.0)
    return cheapest * (len([s for s in visited if s != start]))


@dataclass(frozen=True)
class PickOption:
    """Part ``part`` (of type ``kind``) can be picked from ``station`` in ``duration_s``."""
    station: str
    kind: str
    part: str
    duration_s: float


def min_visit_cost(start: Optional[str], stations: Sequence[str], dist: Mapping[Tuple[str, str], float],
                   options: Sequence[PickOption], demand: Mapping[str, int],
                   fallback_s: Optional[float] = None) -> Tuple[float, float]:
    """(picks, moves): the cheapest walk from ``start`` through a set S of stations plus the cheapest
    picks of the demanded parts from S (a part picked once), over every S.

    A demanded part that S cannot supply costs ``fallback_s`` (None: S is infeasible). Without a
    start or with more than MAX_STATIONS stations the moves count 0 and the picks are the cheapest.
    """
    needed = {k: n for k, n in demand.items() if n > 0}
    if not needed:
        return 0.0, 0.0

    def picks_from(allowed) -> Optional[float]:
        total = 0.0
        usable = [o for o in options if allowed is None or o.station in allowed]
        for kind, count in needed.items():
            cheapest = cheapest_picks(usable, {kind: count})
            missing = count - len(cheapest)
            if missing and fallback_s is None:
                return None
            total += sum(cheapest) + missing * (fallback_s or 0.0)
        return total

    if start is None or len(stations) > MAX_STATIONS:
        return picks_from(None) or 0.0, 0.0
    candidates = sorted({o.station for o in options if o.kind in needed and o.station in stations})
    best: Optional[Tuple[float, float]] = None
    for size in range(0, len(candidates) + 1):
        for subset in itertools.combinations(candidates, size):
            visited = sorted(set(subset) | {start})
            picks = picks_from(set(visited))
            if picks is None:
                continue
            moves = _walk_cost(start, visited, dist)
            if best is None or picks + moves < sum(best):
                best = (picks, moves)
    return best if best is not None else (picks_from(None) or 0.0, 0.0)


def cell_open_slots(problem: Problem) -> List[str]:
    """The goal's slots still empty, sorted."""
    empty = {args[0] for args in _facts(problem, "slot_empty")}
    return sorted({atom.args[0] for atom in problem.goal_atoms() if atom.predicate == "filled"} & empty)


def cell_demand(problem: Problem, open_slots: Iterable[str]) -> Counter:
    """Picks needed per part type: one per open slot, less the parts already held."""
    slot_type = dict(_facts(problem, "slot_type"))
    demand: Counter = Counter(slot_type[s] for s in open_slots if s in slot_type)
    for _, kind in _facts(problem, "holding"):  # a held part fills a slot without a pick
        demand[kind] = max(0, demand[kind] - 1)
    return demand


def cell_pick_options(problem: Problem) -> List[PickOption]:
    """Every (station, part) pick the problem allows, with its duration."""
    part_type = dict(_facts(problem, "is_type"))
    can_pick = _facts(problem, "can_pick")
    return [PickOption(s, part_type[part], part, d) for part, bin_name in _facts(problem, "in_bin")
            if part in part_type for s, b in can_pick if b == bin_name
            and (d := _value(problem, "pick_duration", s, bin_name)) is not None]


def cheapest_picks(options: Sequence[PickOption], demand: Mapping[str, int]) -> List[float]:
    """The cheapest pick duration of each demanded part, the cheapest parts per type, ascending."""
    cheapest: List[float] = []
    for kind, count in demand.items():
        per_part: Dict[str, float] = {}
        for option in options:
            if option.kind == kind:
                per_part[option.part] = min(per_part.get(option.part, option.duration_s), option.duration_s)
        cheapest += sorted(per_part.values())[:max(0, count)]
    return sorted(cheapest)


def cell_lower_bound(problem: Problem) -> MakespanBound:
    """The bound for a problem of ``pddl/domain.pddl`` (see the module docstring)."""
    slot_box = dict(_facts(problem, "slot_of"))
    open_slots = cell_open_slots(problem)
    can_pick = _facts(problem, "can_pick")
    can_place = _facts(problem, "can_place")
    arm_at = _facts(problem, "arm_at")
    stations = sorted({s for s, _ in can_pick} | {a[1] for a in arm_at} | {s for s, _, _ in can_place})
    demand = cell_demand(problem, open_slots)
    options = cell_pick_options(problem)
    places = 0.0
    for slot in open_slots:
        durations = [_value(problem, "place_duration", s, x, o) for s, x, o in can_place if x == slot_box.get(slot)]
        places += min((d for d in durations if d is not None), default=0.0)
    move_cost = {(a, b): d for a in stations for b in stations
                 if a != b and (d := _value(problem, "move_duration", a, b)) is not None}
    picks, moves = min_visit_cost(arm_at[0][1] if arm_at else None, stations, _closure(stations, move_cost),
                                  options, demand)
    tail = _cell_tail(problem, {slot_box[s] for s in open_slots if s in slot_box}) if open_slots else 0.0
    return MakespanBound(picks + places + moves + tail, picks, places, moves, tail, "cell")


def _cell_tail(problem: Problem, boxes: Iterable[str]) -> float:
    """The cheapest check + belt move + ship after the last place, over the boxes that get one."""
    check = _value(problem, "check_duration") or 0.0
    ship = _value(problem, "ship_duration") or 0.0
    places = _facts(problem, "can_place")
    ships = _facts(problem, "can_ship")
    best = float("inf")
    for box in boxes:
        place_offsets = {o for _, x, o in places if x == box}
        ship_offsets = {o for x, o in ships if x == box}
        belt = min((0.0 if a == b else (_value(problem, "belt_duration", a, b) or float("inf"))
                    for a in place_offsets for b in ship_offsets), default=float("inf"))
        best = min(best, check + belt + ship)
    return 0.0 if best == float("inf") else best


#: the paper's pick/place duration is (dx^2 + dy^2 + 1) * PAPER_ARM_FACTOR
PAPER_ARM_FACTOR = 1.5


def paper_lower_bound(problem: Problem) -> MakespanBound:
    """The bound for a problem of ``pddl/paper/domain.pddl``.

    A pick or place takes (dx^2 + dy^2 + 1) * 1.5 from the arm's location to the piece's; a move
    dx^2 + dy^2 + 1. A piece is picked cheapest (1.5) standing at its yellow box, else (from a
    shipping box, a row away: dy >= 1) at least 3.0; a place at least (dy_min^2 + 1) * 1.5 with
    the arm in the other row, or 3.0 from the other shipping box. Moves: the walk over yellow boxes.
    """
    def positions(name: str) -> Dict[str, float]:
        return {ref.args[0]: value for ref, value in problem.init_fluents.items() if ref.name == name and ref.args}
    x, y = positions("abs_x_position"), positions("abs_y_position")
    yellow = sorted(n for n, t in problem.objects if t == "yellowbox" and n in x and n in y)
    where = {args[0]: args[1] for args in _facts(problem, "is_in")}
    goals = [a for a in problem.goal_atoms() if a.predicate == "is_in" and where.get(a.args[0]) != a.args[1]]
    reach = set(_facts(problem, "is_reachable"))
    options = [PickOption(a, piece, piece, (dx * dx + (y[a] - y[loc]) ** 2 + 1) * PAPER_ARM_FACTOR)
               for piece, loc in where.items() if loc in x and loc in y
               for a in yellow if (a, loc) in reach for dx in [x[a] - x[loc]]]
    other_row = min((abs(y[a] - y[b]) for a in yellow for b in y if b not in yellow), default=0.0)
    place_s = min((other_row ** 2 + 1) * PAPER_ARM_FACTOR, 2 * PAPER_ARM_FACTOR)
    places = place_s * len(goals)
    ur_at = _facts(problem, "ur_at")
    move_cost = {(a, b): (x[a] - x[b]) ** 2 + (y[a] - y[b]) ** 2 + 1 for a in yellow for b in yellow if a != b}
    demand = {g.args[0]: 1 for g in goals if g.args[0] in where}  # the goal names each piece
    picks, moves = min_visit_cost(ur_at[0][1] if ur_at else None, yellow, _closure(yellow, move_cost), options,
                                  demand, fallback_s=2 * PAPER_ARM_FACTOR)
    return MakespanBound(picks + places + moves, picks, places, moves, 0.0, "paper")


def lower_bound(domain: Domain, problem: Problem) -> Optional[MakespanBound]:
    """The bound for the project's cell domain or the paper's domain, else None."""
    names = {a.name for a in domain.actions}
    if {"ur_pick", "ur_place", "ship_box"} <= names and domain.function("pick_duration") is not None:
        return cell_lower_bound(problem)
    if {"ur_pick", "ur_place", "shippingbox_move"} <= names and domain.function("abs_x_position") is not None:
        return paper_lower_bound(problem)
    return None
