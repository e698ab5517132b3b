"""A tighter lower bound for the cell model (``pddl/domain.pddl``) that counts the belt's travel.

``arm_work.cell_lower_bound`` (the benchmark's reference bound) counts the arm's work, its walk and one
box's check, belt move and drone flight. It leaves out that the boxes must travel to where the last
place happens, and that no place overlaps a belt move. This bound adds both, from these facts of the
domain:

* the arm's actions never overlap; between two places there is at least one pick (or take-out),
  since a place needs a held part, and only the last pick before a place puts a demanded part;
* a place, a check and a ship need ``belt_at`` over all, so none overlaps a belt move; ships
  exclude each other (``drone_ready``);
* the belt moves only toward the drone (every ``belt_can_move`` pair increases ``offset_value``;
  otherwise this bound is not computed).

Say the last place goes into box ``x`` at offset ``o``, and the belt took ``n`` moves (``B``
seconds in all) from its start to ``o``. Each belt move lies in a gap between two places (or
before the first), and so do the arm's picks and moves. So the arm's work up to the last place is at
least the places plus ``max(picks + moves, P(N - n) + B)``, where ``P(j)`` is the sum of the ``j``
cheapest demanded picks: at most ``n`` of them share a gap with a belt move. After the last place,
the belt still travels from ``o`` to the farthest ship offset of the boxes that ship after it:
``x`` if the goal ships it, and every goal box that cannot ship at ``o`` or before. That costs one
flight per such box, and ``x``'s check when it is the only one. The bound is the minimum over ``x``, ``o`` and ``n``.
It is ``None`` for other models, and for problems with held parts or strays. Pure Python.
"""
from __future__ import annotations

from typing import Dict, List, Optional, Set, Tuple

from agile_cell.domains.bounds.arm_work import (MakespanBound, _closure, _facts, _value, cell_demand, cell_lower_bound,
                                              cell_open_slots, cell_pick_options, cheapest_picks)
from agile_cell.planning.pddl.model import Problem

INF = float("inf")


def _belt_moves(problem: Problem) -> Optional[Dict[Tuple[str, str], float]]:
    """Belt move durations, or None when a move goes away from the drone or has no duration."""
    value = {ref.args[0]: v for ref, v in problem.init_fluents.items() if ref.name == "offset_value" and ref.args}
    moves: Dict[Tuple[str, str], float] = {}
    for a, b in _facts(problem, "belt_can_move"):
        duration = _value(problem, "belt_duration", a, b)
        if duration is None or a not in value or b not in value or value[b] <= value[a]:
            return None
        moves[(a, b)] = duration
    return moves


def _travel_by_moves(start: str, moves: Dict[Tuple[str, str], float], limit: int) -> List[Dict[str, float]]:
    """``best[n][o]``: the least belt time from ``start`` to ``o`` in exactly ``n`` moves."""
    best: List[Dict[str, float]] = [{start: 0.0}]
    for _ in range(limit):
        step: Dict[str, float] = {}
        for (a, b), duration in moves.items():
            if a in best[-1] and best[-1][a] + duration < step.get(b, INF):
                step[b] = best[-1][a] + duration
        if not step:
            break
        best.append(step)
    return best


def belt_aware_bound(problem: Problem) -> Optional[MakespanBound]:
    """The bound of the module docstring (its ``tail_s`` is the belt, drone and check time after the
    last place; ``belt_wait_s`` the belt time before it that picks and moves cannot hide)."""
    if _facts(problem, "holding") or _facts(problem, "stray_in"):
        return None
    base = cell_lower_bound(problem)
    moves = _belt_moves(problem)
    start = next(iter(_facts(problem, "belt_at")), (None,))[0]
    slot_box = dict(_facts(problem, "slot_of"))
    open_slots = cell_open_slots(problem)
    if moves is None or start is None or not open_slots:
        return None
    offsets = sorted({o for pair in moves for o in pair} | {start})
    belt_s = _closure(offsets, moves)
    cheapest = cheapest_picks(cell_pick_options(problem), cell_demand(problem, open_slots))
    prefix = [0.0]
    for duration in cheapest:
        prefix.append(prefix[-1] + duration)
    travel = _travel_by_moves(start, moves, len(offsets))
    boxes = {slot_box[s] for s in open_slots if s in slot_box}
    goal_boxes, ship_offsets, check, ship = shipping_facts(problem)
    picks_moves = base.picks_s + base.moves_s
    best: Optional[Tuple[float, float, float]] = None  # (arm work after places, tail, total)
    for _, x, o in sorted(set(_facts(problem, "can_place"))):
        if x not in boxes:
            continue
        arm = min((max(picks_moves, prefix[max(0, len(cheapest) - n)] + by_n[o])
                   for n, by_n in enumerate(travel) if o in by_n), default=INF)
        reach = {b: belt_s[(o, b)] for b in offsets if belt_s[(o, b)] < INF}  # the offsets ahead of o
        tail = _tail_after(x, o, goal_boxes, ship_offsets, reach, check, ship)
        if arm + tail < (best[2] if best else INF):
            best = (arm, tail, arm + tail)
    if best is None or best[2] == INF:
        return None
    arm, tail, _ = best
    value = base.places_s + arm + tail
    return MakespanBound(value, base.picks_s, base.places_s, base.moves_s, tail, "cell, belt-aware",
                         belt_wait_s=arm - picks_moves)


def shipping_facts(problem: Problem) -> Tuple[Set[str], Dict[str, List[str]], float, float]:
    """The goal's boxes not yet shipped, each box's ship offsets, the check and the flight duration."""
    shipped = {a[0] for a in _facts(problem, "shipped")}
    goal_boxes = {a.args[0] for a in problem.goal_atoms() if a.predicate == "shipped"} - shipped
    ship_offsets: Dict[str, List[str]] = {}
    for x, o in _facts(problem, "can_ship"):
        ship_offsets.setdefault(x, []).append(o)
    return goal_boxes, ship_offsets, _value(problem, "check_duration") or 0.0, _value(problem, "ship_duration") or 0.0


def _tail_after(x: str, o: str, goal_boxes, ship_offsets: Dict[str, List[str]], reach: Dict[str, float],
                check: float, ship: float) -> float:
    """Belt, flights and check after the last place (into ``x`` at ``o``); INF if impossible."""
    after = []
    for box in sorted(goal_boxes):
        offsets = ship_offsets.get(box, [])
        ahead = [reach[s] for s in offsets if s in reach]
        if box == x:  # checked after its last place, so shipped after it
            if not ahead:
                return INF
            after.append(min(ahead))
        elif ahead and 0.0 not in ahead and all(s in reach for s in offsets):
            after.append(min(ahead))  # every ship offset ahead of o: it ships after the last place
        # else it can ship at o or behind it, before the last place
    belt = max(after, default=0.0)
    flights = len(after)
    return belt + flights * ship + (check if flights == 1 and x in goal_boxes else 0.0)
