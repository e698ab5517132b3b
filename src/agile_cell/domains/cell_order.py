"""The order search's decoder for the cell model (``pddl/domain.pddl``): tokens, decoding, moves.

A valid plan is abstracted to a sequence of *tokens*: its picks, places, take-outs, clears,
discards and belt moves in start order (moves of the arm, quality checks and shipments are left
out). :class:`CellDecoder` turns a token sequence back into a plan: the arm moves to the nearest
station that can do the next token (the place's station is the one that reaches its box at the
belt's offset then), a box is checked as soon as it is complete and resting under a
quality-control sensor and shipped as soon as it is checked at the drone, and the boxes still to
ship are moved there at the end. Each ground action then starts as early as the earlier actions it
interferes with allow (list scheduling, ``repair`` "interference" semantics) with the model's
durations (static in the cell domain; ``list_schedule``).

:meth:`CellDecoder.neighbour` gives the search's moves: relocate or swap an arm unit (a pick with
its place, a take-out with its discard...) or a belt move, swap the parts of two picks or pick an
unused part instead, retarget, drop or add a belt move. :func:`constructive_tokens` is the
decomposition by order and :func:`walk_tokens` the walk-aware bound's path as tokens;
``order_search`` runs the search. Pure Python, no ROS.
"""
from __future__ import annotations

import random
import time
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from agile_cell.domains.bounds.walk_aware import walk_aware_path
from agile_cell.domains.list_schedule import InterferenceScheduler, arm_units, timed_plan
from agile_cell.planning.action_literals import PlanActionError, evaluate_duration
from agile_cell.planning.pddl.model import Domain, FluentRef, Problem
from agile_cell.planning.pddl.state import initial_state
from agile_cell.planning.plan import Plan
from agile_cell.planning.planner.repair import DEFAULT_SEPARATION_S

Token = Tuple[str, Tuple[str, ...]]  # (action name, the arguments that are not derived)
Ground = Tuple[str, Tuple[str, ...]]

#: token kinds and how many leading arguments are derived (arm, station) / trailing (offset)
_ARM_TOKENS = {"ur_pick", "ur_place", "ur_take_out", "ur_clear_slot", "ur_discard"}
_DERIVED = {"ur_move", "qc_check", "ship_box"}
_RELEASE = {"ur_place", "ur_discard"}
_AT_BOX = {"ur_place", "ur_take_out", "ur_clear_slot"}


def _facts(problem: Problem, predicate: str) -> List[Tuple[str, ...]]:
    return sorted(atom.args for atom in problem.init_facts if atom.predicate == predicate)


def is_cell_domain(domain: Domain) -> bool:
    """True for ``pddl/domain.pddl`` (the actions the decoder knows, no others)."""
    names = {a.name for a in domain.actions}
    return {"ur_pick", "ur_place", "ur_move", "shippingbox_move", "ship_box"} <= names and \
        names <= _ARM_TOKENS | _DERIVED | {"shippingbox_move"}


class CellDecoder:
    """Token sequences to ground cell plans and their list-scheduled times (see the module doc)."""

    def __init__(self, domain: Domain, problem: Problem, separation_s: float = DEFAULT_SEPARATION_S):
        self.domain, self.problem, self.separation_s = domain, problem, separation_s
        self.state0 = initial_state(problem, domain)
        fl = problem.init_fluents
        self.value = lambda name, *args: fl.get(FluentRef(name, tuple(args)))
        self.move_s = {ref.args: v for ref, v in fl.items() if ref.name == "move_duration"}
        self.offset_value = {ref.args[0]: v for ref, v in fl.items() if ref.name == "offset_value"}
        self.arm_station = {a: s for a, s in _facts(problem, "arm_at")}
        self.arm = next(iter(self.arm_station), None) or (_facts(problem, "gripper_free") or [("",)])[0][0]
        self.pick_stations: Dict[str, List[str]] = {}
        for s, b in _facts(problem, "can_pick"):
            self.pick_stations.setdefault(b, []).append(s)
        self.box_stations: Dict[Tuple[str, str], List[str]] = {}
        for s, x, o in _facts(problem, "can_place"):
            self.box_stations.setdefault((x, o), []).append(s)
        self.can_check = set(_facts(problem, "can_check"))
        self.can_ship = set(_facts(problem, "can_ship"))
        self.discard_stations = [s for (s,) in _facts(problem, "can_discard")]
        self.belt_moves = set(_facts(problem, "belt_can_move"))
        self.offsets = sorted({o for pair in self.belt_moves for o in pair} | {o for (o,) in _facts(problem, "belt_at")},
                              key=lambda o: self.offset_value.get(o) or 0.0)
        self.goal_boxes = {a.args[0] for a in problem.goal_atoms() if a.predicate == "shipped"}
        self.boxes = sorted({x for x, _ in self.box_stations} | {x for (x,) in _facts(problem, "box_on_belt")})
        self.part_bin = {p: b for p, b in _facts(problem, "in_bin")}
        self.part_type = {p: k for p, k in _facts(problem, "is_type")}
        self.scheduler = InterferenceScheduler(domain, separation_s)
        self._durations: Dict[Ground, float] = {}

    # ---- tokens -------------------------------------------------------------------------------
    def tokens(self, plan: Plan) -> Optional[List[Token]]:
        """The plan's token sequence, or None if it has an action the decoder does not know."""
        result: List[Token] = []
        for action in sorted(plan.actions, key=lambda a: (a.start_s, a.action_id)):
            name, args = action.name, tuple(action.args)
            if name in _DERIVED:
                continue
            if name == "shippingbox_move":
                result.append((name, (args[1],)))
            elif name == "ur_pick":  # ?a ?s ?p ?k ?b
                result.append((name, args[2:]))
            elif name in _AT_BOX:  # ?a ?s ... ?x ?o
                result.append((name, args[2:-1]))
            elif name == "ur_discard":  # ?a ?s ?k
                result.append((name, args[2:]))
            else:
                return None
        return result

    # ---- decoding -----------------------------------------------------------------------------
    def _nearest(self, here: Optional[str], options: Sequence[str]) -> Optional[str]:
        if not options:
            return None
        if here in options:
            return here
        return min(options, key=lambda s: (self.move_s.get((here, s), float("inf")), s))

    def decode(self, tokens: Sequence[Token]) -> Optional[List[Ground]]:
        """The ground actions for ``tokens`` (arm moves, checks, shipments added), or None when the
        sequence cannot be made into a plan reaching the goal."""
        out: List[Ground] = []
        station = self.arm_station.get(self.arm)
        offset = next(iter(_facts(self.problem, "belt_at")), (None,))[0]
        max_offset = self.value("belt_max_offset")
        unfilled = {x: self.value("unfilled", x) or 0.0 for x in self.boxes}
        strays = {x: self.value("strays", x) or 0.0 for x in self.boxes}
        checked = {x for (x,) in _facts(self.problem, "checked")}
        on_belt = {x for (x,) in _facts(self.problem, "box_on_belt")}

        def go(to: Optional[str]) -> bool:
            nonlocal station
            if to is None or station is None:  # no station to go to, or the arm's is unknown
                return False
            if to != station:
                out.append(("ur_move", (self.arm, station, to)))
                station = to
            return True

        def belt(to: str) -> bool:
            nonlocal offset
            if to == offset:
                return True
            value = self.offset_value.get(to)
            if (offset, to) not in self.belt_moves or max_offset is None or value is None or value > max_offset + 1e-9:
                return False
            out.append(("shippingbox_move", (offset, to)))
            offset = to
            return True

        def settle() -> None:
            nonlocal max_offset
            for x in self.boxes:
                if x not in on_belt or unfilled[x] > 0 or strays[x] > 0:
                    continue
                if x not in checked and (x, offset) in self.can_check:
                    out.append(("qc_check", (x, offset)))
                    checked.add(x)
                if x in checked and x in self.goal_boxes and (x, offset) in self.can_ship:
                    out.append(("ship_box", (x, offset)))
                    on_belt.discard(x)
                    max_offset = (max_offset or 0.0) + (self.value("ship_gain", x) or 0.0)

        settle()
        for name, args in tokens:
            if name == "shippingbox_move":
                if not self._belt_with_checks(args[0], offset, belt, settle, unfilled, strays, checked, on_belt):
                    return None
            elif name == "ur_pick":
                part, kind, bin_name = args
                if not go(self._nearest(station, self.pick_stations.get(bin_name, []))):
                    return None
                out.append((name, (self.arm, station, part, kind, bin_name)))
            elif name == "ur_discard":
                if not go(self._nearest(station, self.discard_stations)):
                    return None
                out.append((name, (self.arm, station) + args))
            else:  # at a box
                box = args[-1]
                if not go(self._nearest(station, self.box_stations.get((box, offset), []))):
                    return None
                out.append((name, (self.arm, station) + args + (offset,)))
                if name == "ur_place":
                    unfilled[box] -= 1
                    checked.discard(box)
                else:
                    strays[box] -= 1
            settle()
        for x in sorted(self.goal_boxes, key=lambda b: self._ship_value(b)):
            if x not in on_belt:
                continue
            for target in self.offsets:  # toward the drone, checking where the sensors are
                if x not in on_belt:
                    break
                if (self.offset_value.get(target) or 0.0) <= (self.offset_value.get(offset) or 0.0):
                    continue
                if (x, target) in self.can_check or (x, target) in self.can_ship:
                    if not belt(target):
                        return None
                    settle()
        if on_belt & self.goal_boxes:
            return None
        return out

    def _ship_value(self, box: str) -> float:
        values = [self.offset_value.get(o) or 0.0 for x, o in self.can_ship if x == box]
        return min(values, default=0.0)

    def _belt_with_checks(self, target: str, offset: str, belt, settle, unfilled, strays, checked, on_belt) -> bool:
        """Move the belt to ``target``, stopping first where a complete unchecked box can be checked."""
        start = self.offset_value.get(offset) or 0.0
        end = self.offset_value.get(target)
        if end is None:
            return False
        for stop in self.offsets:
            value = self.offset_value.get(stop) or 0.0
            if not start < value < end:
                continue
            if any(x in on_belt and unfilled[x] <= 0 and strays[x] <= 0 and x not in checked
                   and (x, stop) in self.can_check for x in self.boxes):
                if not belt(stop):
                    return False
                settle()
        return belt(target)

    # ---- scheduling ---------------------------------------------------------------------------
    def schedule(self, grounds: Sequence[Ground]) -> Tuple[List[Tuple[float, float]], float]:
        """(start, duration) per action and the makespan (``list_schedule``; the cell's durations are
        static). Raises PlanActionError if an action does not fit the domain."""
        durations = []
        for ground in grounds:
            duration = self._durations.get(ground)
            if duration is None:
                duration = self._durations[ground] = evaluate_duration(self.scheduler.literals(ground), self.state0, 0.0)
            durations.append(duration)
        return self.scheduler.schedule(grounds, durations)

    @staticmethod
    def units(tokens: Sequence[Token]) -> List[Tuple[Token, ...]]:
        return arm_units(tokens, "shippingbox_move", _RELEASE)

    def neighbour(self, units: List[Tuple[Token, ...]], rng: random.Random) -> List[Tuple[Token, ...]]:
        return _cell_neighbour(units, self, rng)

    def evaluate(self, tokens: Sequence[Token]) -> Optional[Tuple[float, List[Ground], List[Tuple[float, float]]]]:
        grounds = self.decode(tokens)
        if grounds is None:
            return None
        try:
            timing, makespan = self.schedule(grounds)
        except PlanActionError:
            return None
        return makespan, grounds, timing

    to_plan = staticmethod(timed_plan)


def constructive_tokens(decoder: CellDecoder) -> Optional[List[Token]]:
    """Decomposition by order: the boxes in the order they reach the drone, each filled at the first
    belt offset where the arm reaches it, every slot with the unused part nearest that station.
    None if the problem has strays or held parts (this construction does not handle them)."""
    problem = decoder.problem
    if _facts(problem, "stray_in") or _facts(problem, "holding"):
        return None
    slots_of: Dict[str, List[Tuple[str, str]]] = {}
    slot_type = dict(_facts(problem, "slot_type"))
    goal_slots = {a.args[0] for a in problem.goal_atoms() if a.predicate == "filled"}
    empty = {s for (s,) in _facts(problem, "slot_empty")}
    for slot, box in _facts(problem, "slot_of"):
        if slot in goal_slots and slot in empty and slot in slot_type:
            slots_of.setdefault(box, []).append((slot, slot_type[slot]))
    unused = dict(decoder.part_bin)
    tokens: List[Token] = []
    offset = next(iter(_facts(problem, "belt_at")), (None,))[0]
    for box in sorted(slots_of, key=decoder._ship_value):
        here = [o for o in decoder.offsets if (box, o) in decoder.box_stations
                and (decoder.offset_value.get(o) or 0.0) >= (decoder.offset_value.get(offset) or 0.0)]
        if not here:
            return None
        if here[0] != offset:
            offset = here[0]
            tokens.append(("shippingbox_move", (offset,)))
        station = decoder.box_stations[(box, offset)][0]
        for slot, kind in slots_of[box]:
            parts = [p for p in unused if decoder.part_type.get(p) == kind]
            if not parts:
                return None

            def distance(part: str) -> float:
                stations = decoder.pick_stations.get(unused[part], [])
                return min((0.0 if s == station else decoder.move_s.get((station, s), float("inf")) for s in stations),
                           default=float("inf"))
            part = min(parts, key=lambda p: (distance(p), p))
            tokens.append(("ur_pick", (part, kind, unused.pop(part))))
            tokens.append(("ur_place", (kind, slot, box)))
    return tokens


def walk_tokens(decoder: CellDecoder, deadline_s: Optional[float] = None, clock: Callable[[], float] = time.monotonic,
                upper_s: Optional[float] = None, beam: Optional[int] = None) -> Optional[List[Token]]:
    """The places of ``walk_aware``'s best path as tokens (each pick a part of the slot's type from the
    path's bin, each place a goal slot of the box, a belt move before a place at another offset);
    None where the bound is not computed (or ``clock()`` passes ``deadline_s``; ``upper_s``: see
    ``walk_aware_path``)."""
    problem = decoder.problem
    found = walk_aware_path(problem, deadline_s=deadline_s, clock=clock, upper_s=upper_s, beam=beam)
    if found is None:
        return None
    slot_type = dict(_facts(problem, "slot_type"))
    goal_slots = {a.args[0] for a in problem.goal_atoms() if a.predicate == "filled"}
    empty = {s for (s,) in _facts(problem, "slot_empty")}
    open_slots: Dict[Tuple[str, str], List[str]] = {}
    for slot, box in _facts(problem, "slot_of"):
        if slot in goal_slots and slot in empty and slot in slot_type:
            open_slots.setdefault((box, slot_type[slot]), []).append(slot)
    unused = dict(decoder.part_bin)
    tokens: List[Token] = []
    offset = next(iter(_facts(problem, "belt_at")), (None,))[0]
    for step in found[1]:
        parts = [p for p, b in unused.items() if b == step.bin_name and decoder.part_type.get(p) == step.kind]
        slots = open_slots.get((step.box, step.kind), [])
        if not parts or not slots:
            return None
        if step.offset != offset:
            offset = step.offset
            tokens.append(("shippingbox_move", (offset,)))
        part = min(parts)
        del unused[part]
        tokens.append(("ur_pick", (part, step.kind, step.bin_name)))
        tokens.append(("ur_place", (step.kind, slots.pop(0), step.box)))
    return tokens


def _cell_neighbour(units: List[Tuple[Token, ...]], decoder: CellDecoder, rng: random.Random) -> List[Tuple[Token, ...]]:
    new = list(units)
    move = rng.random()
    n = len(new)
    if move < 0.45 and n > 1:  # relocate a unit
        i, j = rng.randrange(n), rng.randrange(n)
        unit = new.pop(i)
        new.insert(j, unit)
    elif move < 0.6 and n > 1:  # swap two units
        i, j = rng.randrange(n), rng.randrange(n)
        new[i], new[j] = new[j], new[i]
    elif move < 0.85:  # another part for a pick: swap with another pick's, or an unused one
        picks = [(u, t) for u, unit in enumerate(new) for t, tok in enumerate(unit) if tok[0] == "ur_pick"]
        if not picks:
            return new
        u, t = rng.choice(picks)
        part, kind, _ = new[u][t][1]
        used = {new[a][b][1][0] for a, b in picks}
        unused = [p for p, k in decoder.part_type.items() if k == kind and p not in used and p in decoder.part_bin]
        same = [(a, b) for a, b in picks if new[a][b][1][1] == kind and (a, b) != (u, t)]
        if unused and (not same or rng.random() < 0.5):
            other = rng.choice(unused)
            new[u] = _replace(new[u], t, ("ur_pick", (other, kind, decoder.part_bin[other])))
        elif same:
            a, b = rng.choice(same)
            mine, theirs = new[u][t], new[a][b]
            new[u] = _replace(new[u], t, theirs)
            new[a] = _replace(new[a], b, mine)
    else:  # belt moves: retarget, drop or add one
        belts = [u for u, unit in enumerate(new) if unit[0][0] == "shippingbox_move"]
        choice = rng.random()
        if belts and choice < 0.5:
            new[rng.choice(belts)] = (("shippingbox_move", (rng.choice(decoder.offsets),)),)
        elif belts and choice < 0.75:
            new.pop(rng.choice(belts))
        else:
            new.insert(rng.randrange(n + 1), (("shippingbox_move", (rng.choice(decoder.offsets),)),))
    return new


def _replace(unit: Tuple[Token, ...], index: int, token: Token) -> Tuple[Token, ...]:
    return unit[:index] + (token,) + unit[index + 1:]
