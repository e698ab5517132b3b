"""Local search over the order of a plan's arm work and belt moves: the cell model
(``pddl/domain.pddl``, this module's decoder) and the seed paper's (``pddl/paper``, the decoder of
``paper_order``); other domains are left alone.

A valid plan is abstracted to a sequence of *tokens*: its picks, places, take-outs, clears,
discards and belt moves in start order (moves of the arm, quality checks and shipments are left
out). :class:`CellDecoder` turns a token sequence back into a plan: the arm moves to the nearest
station that can do the next token (the place's station is the one that reaches its box at the
belt's offset then), a box is checked as soon as it is complete and resting under a
quality-control sensor and shipped as soon as it is checked at the drone, and the boxes still to
ship are moved there at the end. Each ground action then starts as early as the earlier actions it
interferes with allow (list scheduling, ``repair`` "interference" semantics) with the model's
durations (static in the cell domain; ``list_schedule``).

:func:`improve_order` does first-improvement hill climbing with plateau moves on the token
sequence: relocate or swap an arm unit (a pick with its place, a take-out with its discard...) or a
belt move, swap the parts of two picks or pick an unused part instead, retarget, drop or add a belt
move. Every new best is checked with the project's validator; the search keeps the best valid
plan. A plan with an action the decoder does not know is returned as it is.
"""
from __future__ import annotations

import random
import time
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from agile_cell.domains.bounds.walk_aware import walk_aware_path
from agile_cell.domains.list_schedule import InterferenceScheduler, arm_units, timed_plan
from agile_cell.domains.paper_order import PaperDecoder, is_paper_domain
from agile_cell.domains.paper_order import constructive_tokens as paper_constructive_tokens
from agile_cell.planning.action_literals import PlanActionError, evaluate_duration
from agile_cell.planning.pddl.model import Domain, FluentRef, Problem
from agile_cell.planning.pddl.state import initial_state
from agile_cell.planning.plan import Plan
from agile_cell.planning.planner.repair import DEFAULT_SEPARATION_S

Token = Tuple[str, Tuple[str, ...]]  # (action name, the arguments that are not derived)
Ground = Tuple[str, Tuple[str, ...]]
Validator = Callable[[Plan], object]

#: token kinds and how many leading arguments are derived (arm, station) / trailing (offset)
_ARM_TOKENS = {"ur_pick", "ur_place", "ur_take_out", "ur_clear_slot", "ur_discard"}
_DERIVED = {"ur_move", "qc_check", "ship_box"}
_ACQUIRE = {"ur_pick", "ur_take_out", "ur_clear_slot"}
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


def walk_plan(domain: Domain, problem: Problem, deadline_s: Optional[float] = None,
              clock: Callable[[], float] = time.monotonic, upper_s: Optional[float] = None,
              beam: Optional[int] = None) -> Optional[Plan]:
    """:func:`walk_tokens` decoded and list-scheduled (the cell model); None where they do not apply.
    Where the path is exact, the plan is the walk-aware bound plus the dispatcher's separations."""
    decoder = make_decoder(domain, problem)
    if not isinstance(decoder, CellDecoder):
        return None
    tokens = walk_tokens(decoder, deadline_s, clock, upper_s, beam)
    result = decoder.evaluate(tokens) if tokens is not None else None
    return decoder.to_plan(result[1], result[2], "walk-aware path") if result is not None else None


def make_decoder(domain: Domain, problem: Problem, separation_s: float = DEFAULT_SEPARATION_S):
    """The decoder for ``domain`` (``CellDecoder`` or ``paper_order.PaperDecoder``), None for others."""
    if is_cell_domain(domain):
        return CellDecoder(domain, problem, separation_s)
    if is_paper_domain(domain):
        return PaperDecoder(domain, problem, separation_s)
    return None


def constructive_plan(domain: Domain, problem: Problem) -> Optional[Plan]:
    """The plan of the decomposition by order (:func:`constructive_tokens` for the cell,
    ``paper_order.constructive_tokens`` for the paper model), list-scheduled; None for other
    domains or when the construction does not apply."""
    decoder = make_decoder(domain, problem)
    if decoder is None:
        return None
    tokens = constructive_tokens(decoder) if isinstance(decoder, CellDecoder) else paper_constructive_tokens(decoder)
    result = decoder.evaluate(tokens) if tokens is not None else None
    return decoder.to_plan(result[1], result[2], "constructive (by order)") if result is not None else None


@dataclass(frozen=True)
class SearchResult:
    """The best valid plan found (``plan`` is the input when nothing better was found)."""
    plan: Plan
    start_makespan: float
    decoded_makespan: Optional[float]
    evaluations: int
    improvements: int
    elapsed_s: float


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


def improve_order(plan: Plan, domain: Domain, problem: Problem, validate: Validator, time_budget_s: float,
                  seed: int = 0, clock: Callable[[], float] = time.monotonic,
                  max_evaluations: Optional[int] = None, patience: int = 300, kick_moves: int = 3) -> SearchResult:
    """Hill climbing on ``plan``'s token sequence for ``time_budget_s`` (or ``max_evaluations``),
    restarting from ``kick_moves`` random moves of the best sequence after ``patience`` evaluations
    without a new best; returns the best plan the validator accepts (``plan`` itself if none is
    better)."""
    started = clock()
    decoder = make_decoder(domain, problem)
    tokens = decoder.tokens(plan) if decoder is not None else None
    if tokens is None:
        return SearchResult(plan, plan.makespan, None, 0, 0, clock() - started)
    rng = random.Random(seed)
    units = decoder.units(tokens)
    best_plan, best_makespan = plan, plan.makespan
    first = decoder.evaluate(tokens)
    current_cost = first[0] if first is not None else float("inf")
    evaluations, improvements = 1, 0
    if first is not None and first[0] < best_makespan - 1e-6:
        candidate = decoder.to_plan(first[1], first[2], f"{plan.source} order search".strip())
        if getattr(validate(candidate), "valid", False):
            best_plan, best_makespan, improvements = candidate, first[0], 1
    best_units, stale = units, 0
    while clock() - started < time_budget_s and (max_evaluations is None or evaluations < max_evaluations):
        if stale >= patience:  # iterated local search: restart from a random kick of the best sequence
            units, stale = best_units, 0
            for _ in range(kick_moves):
                units = decoder.neighbour(units, rng)
            kicked = decoder.evaluate([t for unit in units for t in unit])
            evaluations += 1
            current_cost = kicked[0] if kicked is not None else float("inf")
            continue
        candidate_units = decoder.neighbour(units, rng)
        result = decoder.evaluate([t for unit in candidate_units for t in unit])
        evaluations += 1
        stale += 1
        if result is None or result[0] > current_cost + 1e-9:
            continue
        units, current_cost = candidate_units, result[0]
        if result[0] < best_makespan - 1e-6:
            candidate = decoder.to_plan(result[1], result[2], f"{plan.source} order search".strip())
            if getattr(validate(candidate), "valid", False):
                best_plan, best_makespan, best_units, stale = candidate, result[0], candidate_units, 0
                improvements += 1
    return SearchResult(best_plan, plan.makespan, first[0] if first is not None else None, evaluations,
                        improvements, clock() - started)


#: Share of :func:`improve_from_both`'s budget spent on the search from the constructive plan.
CONSTRUCTIVE_SHARE = 0.6
#: states kept per layer of ``walk_aware``'s path when it is only a start: wide enough to keep the
#: exact path on the default trial's problem, in a fraction of the exact search's time (a narrower
#: beam gave a longer plan there)
WALK_BEAM = 500


def improve_from_both(plan: Plan, domain: Domain, problem: Problem, validate: Validator, time_budget_s: float,
                      seed: int = 0, clock: Callable[[], float] = time.monotonic, walk_share: float = 0.0) -> Plan:
    """The order search from two starts: ``CONSTRUCTIVE_SHARE`` of the budget from
    :func:`constructive_plan` (a different basin from a planner's plan, from which the search reaches
    shorter plans in the same time), the rest from the shorter of that result and ``plan``. Returns
    the shortest valid plan (``plan`` if nothing is shorter).

    ``walk_share`` > 0 (the cell model): the first start is the shorter of that and :func:`walk_plan`
    (``walk_aware``'s path, the best ``WALK_BEAM`` states a layer) if the path is found within that
    share of the budget: a plan at about the walk-aware bound. Off by default: that plan fills the
    first order's box first, so when that order is replaced soon after (the ``order_update`` trial)
    the cell takes those parts out again and the trial ends later than without it."""
    started = clock()
    share_end = started + CONSTRUCTIVE_SHARE * time_budget_s
    walk = walk_plan(domain, problem, deadline_s=started + walk_share * time_budget_s, clock=clock,
                     upper_s=plan.makespan, beam=WALK_BEAM) if walk_share > 0 else None
    starts = [constructive_plan(domain, problem), walk]
    valid = [s for s in starts if s is not None and getattr(validate(s), "valid", False)]
    best = plan
    if valid:
        start = min(valid, key=lambda s: s.makespan)
        if start.makespan < best.makespan - 1e-6:
            best = start
        if share_end > clock():
            searched = improve_order(start, domain, problem, validate, share_end - clock(), seed=seed, clock=clock).plan
            if searched.makespan < best.makespan - 1e-6:
                best = searched
    rest_s = time_budget_s - (clock() - started)
    if rest_s > 0:
        best = improve_order(best, domain, problem, validate, rest_s, seed=seed + 1, clock=clock).plan
    return best


@dataclass(frozen=True)
class OrderSearch:
    """:func:`improve_from_both` as a ``PlanImprover`` for the domains ``accepts`` recognises."""
    name: str
    accepts: Callable[[Domain], bool]

    def recognises(self, domain: Domain) -> bool:
        return self.accepts(domain)

    def improve(self, plan: Plan, domain: Domain, problem: Problem, validate: Validator, budget_s: float) -> Plan:
        return improve_from_both(plan, domain, problem, validate, budget_s)


CELL_ORDER_SEARCH = OrderSearch("cell order search", is_cell_domain)
PAPER_ORDER_SEARCH = OrderSearch("paper order search", is_paper_domain)
#: the improvers of this module, in the order the planner interface tries them
ORDER_SEARCHES = (CELL_ORDER_SEARCH, PAPER_ORDER_SEARCH)
#: the specs of ORDER_SEARCHES for the planner interface's ``~plan_improvers`` (the launch files' default)
IMPROVER_SPECS = tuple(f"{__name__}:{name}" for name in ("CELL_ORDER_SEARCH", "PAPER_ORDER_SEARCH"))
