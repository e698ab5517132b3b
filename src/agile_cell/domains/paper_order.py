"""Order search for the seed paper's model (``pddl/paper/domain.pddl``): its decoder and moves.

A plan is abstracted to *tokens* in start order: ``ur_pick`` (piece, and the station it was picked
from), ``ur_place`` (piece, box, station) and ``shippingbox_move`` (where the first box goes); the
arm's moves are left out. :class:`PaperDecoder` plays a token sequence forward in the PDDL state
(every action's conditions checked, every duration evaluated in the state it starts in): before an
arm token the arm walks the cheapest path of ``ur_move``s (durations grow with the squared
distance, so a walk of short moves beats one long move) to the token's station, or to the station
with the cheapest walk plus action when the token names none or one that cannot do it; before a
belt move the arm steps off a shipping box. The actions are then list-scheduled
(``list_schedule``): a pick from a yellow box overlaps a belt move, a place into a moving box does not.

:meth:`PaperDecoder.neighbour` gives the search's moves (relocate or swap a pick-place unit or a
belt move, retarget, drop or add a belt move, change or clear a token's station);
:func:`constructive_tokens` is the decomposition by order: each (source, box) group of the goal in
turn, the box moved under its source first, the group orders tried exhaustively up to
``MAX_GROUP_ORDERS``. ``order_search.improve_order`` runs the search. Pure Python, no ROS.
"""
from __future__ import annotations

import heapq
import itertools
import math
import random
from typing import Dict, List, Optional, Sequence, Tuple

from agile_cell.domains.list_schedule import Ground, InterferenceScheduler, arm_units, timed_plan
from agile_cell.planning.action_literals import ActionLiterals, PlanActionError, apply_effects, evaluate_duration
from agile_cell.planning.errors import ValidationError
from agile_cell.planning.pddl.model import Atom, Domain, Problem
from agile_cell.planning.pddl.state import State, holds, initial_state, objects_by_type
from agile_cell.planning.plan import Plan

Token = Tuple[str, Tuple[str, ...], Optional[str]]  # (action, its non-derived arguments, station or None)
Unit = Tuple[Token, ...]

_ARM = {"ur_pick", "ur_place"}
_BELT = "shippingbox_move"
_ARITY = {"ur_move": 3, "ur_pick": 4, "ur_place": 4, _BELT: 6}
#: the decomposition by order tries every order of the goal's (source, box) groups up to this many orders
MAX_GROUP_ORDERS = 720


def is_paper_domain(domain: Domain) -> bool:
    """True for the seed paper's domain (exactly its four actions with their arities)."""
    return {a.name: len(a.params) for a in domain.actions} == _ARITY


class PaperDecoder:
    """Token sequences of the paper model to ground plans and their list-scheduled times."""

    def __init__(self, domain: Domain, problem: Problem, separation_s: float):
        self.domain, self.problem = domain, problem
        self.state0 = initial_state(problem, domain)
        self.types = objects_by_type(domain, problem.objects)
        self.scheduler = InterferenceScheduler(domain, separation_s)
        self.locations = sorted(self.types.get("location", []))
        self.belt_targets = sorted(self.types.get("yellowbox", []))
        at = sorted(a.args for a in problem.init_facts if a.predicate == "ur_at")
        self.arm, self.arm_start = at[0] if at else ("", "")
        self._reads: Dict[int, Tuple] = {}
        self._durations: Dict[Tuple, float] = {}

    # ---- tokens -------------------------------------------------------------------------------
    def tokens(self, plan: Plan) -> Optional[List[Token]]:
        """The plan's token sequence, or None if an action does not fit the paper domain."""
        result: List[Token] = []
        for action in sorted(plan.actions, key=lambda a: (a.start_s, a.action_id)):
            name, args = action.name, tuple(action.args)
            if _ARITY.get(name) != len(args):
                return None
            if name == "ur_pick":  # ?ur ?at ?from ?piece
                result.append((name, (args[3],), args[1]))
            elif name == "ur_place":  # ?ur ?at ?box ?piece
                result.append((name, (args[3], args[2]), args[1]))
            elif name == _BELT:  # ?box1 ?box2 ?from ?to ?from2 ?to2
                result.append((name, (args[3],), None))
        return result

    @staticmethod
    def units(tokens: Sequence[Token]) -> List[Unit]:
        """Pick-place units (a pick up to its place) and single belt moves."""
        return arm_units(tokens, _BELT, ("ur_place",))

    # ---- playing a sequence forward -------------------------------------------------------------
    def _holds(self, lits: ActionLiterals, when: str, state: State) -> bool:
        facts = state.facts
        if not lits.pos[when] <= facts or lits.neg[when] & facts:
            return False
        try:
            return all(holds(f, {}, state, self.types) for f in lits.other_conditions[when])
        except ValidationError:
            return False

    def _duration(self, ground: Ground, state: State) -> float:
        gid = self.scheduler.id(ground)
        reads = self._reads.get(gid)
        if reads is None:
            reads = self._reads[gid] = tuple(sorted(self.scheduler.literals(ground).fluents_read("start"),
                                                    key=lambda f: (f.name, f.args)))
        key = (gid,) + tuple(state.fluents.get(f) for f in reads)
        value = self._durations.get(key)
        if value is None:
            value = self._durations[key] = evaluate_duration(self.scheduler.literals(ground), state, 0.0)
        return value

    def _run(self, ground: Ground, state: State, out: List[Ground], durations: List[float]) -> bool:
        """Apply ``ground`` (start, then end) if its conditions hold; False otherwise."""
        lits = self.scheduler.literals(ground)
        if not self._holds(lits, "start", state):
            return False
        duration = self._duration(ground, state)
        apply_effects(state, lits, "start", duration)
        if not self._holds(lits, "all", state) or not self._holds(lits, "end", state):
            return False
        apply_effects(state, lits, "end", duration)
        out.append(ground)
        durations.append(duration)
        return True

    def _walks(self, here: str, state: State) -> Dict[str, Tuple[float, List[str]]]:
        """Cheapest walk (cost, stations after ``here``) to every location (Dijkstra over ur_move)."""
        best: Dict[str, Tuple[float, List[str]]] = {here: (0.0, [])}
        queue = [(0.0, here)]
        done = set()
        while queue:
            cost, node = heapq.heappop(queue)
            if node in done:
                continue
            done.add(node)
            for other in self.locations:
                if other in done:
                    continue
                step = cost + self._duration(("ur_move", (self.arm, node, other)), state)
                if other not in best or step < best[other][0] - 1e-12:
                    best[other] = (step, best[node][1] + [other])
                    heapq.heappush(queue, (step, other))
        return best

    def _after_move_ok(self, lits: ActionLiterals, here: str, to: str, state: State) -> bool:
        """Whether ``lits``' start and over-all conditions hold once the arm has walked from ``here``
        to ``to`` (the walk's net effect is that of the single move)."""
        if here == to:
            return self._holds(lits, "start", state) and self._holds(lits, "all", state)
        move = self.scheduler.literals(("ur_move", (self.arm, here, to)))
        adds = move.adds["start"] | move.adds["end"]
        dels = (move.dels["start"] | move.dels["end"]) - adds
        facts = (state.facts - dels) | adds
        return all(lits.pos[w] <= facts and not lits.neg[w] & facts and not lits.other_conditions[w]
                   for w in ("start", "all"))

    def _arm_ground(self, token: Token, at: str, state: State) -> Optional[Ground]:
        name, args, _ = token
        if name == "ur_pick":
            piece = args[0]
            source = next((x for x in self.locations if Atom("is_in", (piece, x)) in state.facts), None)
            return None if source is None else (name, (self.arm, at, source, piece))
        return (name, (self.arm, at, args[1], args[0]))

    def _walk(self, path: Sequence[str], here: str, state: State, out: List[Ground], durations: List[float]) -> bool:
        for station in path:
            if not self._run(("ur_move", (self.arm, here, station)), state, out, durations):
                return False
            here = station
        return True

    def decode(self, tokens: Sequence[Token]) -> Optional[Tuple[List[Ground], List[float]]]:
        """The ground actions (moves added) and their durations, or None when the sequence cannot be
        played or does not reach the goal."""
        state = self.state0.copy()
        out: List[Ground] = []
        durations: List[float] = []
        here = self.arm_start
        try:
            for token in tokens:
                if token[0] == _BELT:
                    moved = self._belt(token[1][0], here, state, out, durations)
                    if moved is None:
                        return None
                    here = moved
                    continue
                walks = self._walks(here, state)
                choice = None
                for station in ([token[2]] if token[2] in walks else []) + self.locations:
                    ground = self._arm_ground(token, station, state)
                    if ground is None or not self._after_move_ok(self.scheduler.literals(ground), here, station, state):
                        continue
                    cost = walks[station][0] + self._duration(ground, state)
                    if station == token[2]:
                        choice = (cost, station, ground)
                        break
                    if choice is None or cost < choice[0] - 1e-12:
                        choice = (cost, station, ground)
                if choice is None or not self._walk(walks[choice[1]][1], here, state, out, durations):
                    return None
                here = choice[1]
                if not self._run(choice[2], state, out, durations):
                    return None
            goal_reached = self.problem.goal is None or holds(self.problem.goal, {}, state, self.types)
        except (PlanActionError, ValidationError):
            return None
        return (out, durations) if goal_reached else None

    def _belt(self, target: str, here: str, state: State, out: List[Ground], durations: List[float]) -> Optional[str]:
        """Move the boxes so that the first stands at ``target``; the arm's station after, or None."""
        pairs = sorted(a.args for a in state.facts if a.predicate == "is_different")
        at = {a.args[0]: a.args[1] for a in state.facts if a.predicate == "shippingbox_at"}
        if not pairs or any(x not in at for x in pairs[0]):
            return None
        first, second = pairs[0]
        if at[first] == target:
            return here
        if here in (first, second):  # step off the boxes onto the cheapest other station
            walks = self._walks(here, state)
            off = min((s for s in walks if s not in (first, second)), key=lambda s: (walks[s][0], s), default=None)
            if off is None or not self._walk(walks[off][1], here, state, out, durations):
                return None
            here = off
        for to2 in self.belt_targets:
            ground = (_BELT, (first, second, at[first], target, at[second], to2))
            if self._holds(self.scheduler.literals(ground), "start", state):
                return here if self._run(ground, state, out, durations) else None
        return None

    def evaluate(self, tokens: Sequence[Token]) -> Optional[Tuple[float, List[Ground], List[Tuple[float, float]]]]:
        decoded = self.decode(tokens)
        if decoded is None:
            return None
        try:
            timing, makespan = self.scheduler.schedule(*decoded)
        except PlanActionError:
            return None
        return makespan, decoded[0], timing

    to_plan = staticmethod(timed_plan)

    # ---- the search's moves ---------------------------------------------------------------------
    def neighbour(self, units: List[Unit], rng: random.Random) -> List[Unit]:
        new = list(units)
        n = len(new)
        move = rng.random()
        if move < 0.4 and n > 1:  # relocate a unit
            unit = new.pop(rng.randrange(n))
            new.insert(rng.randrange(n), unit)
        elif move < 0.55 and n > 1:  # swap two units
            i, j = rng.randrange(n), rng.randrange(n)
            new[i], new[j] = new[j], new[i]
        elif move < 0.75:  # another station for an arm token (or the cheapest)
            arm = [(u, t) for u, unit in enumerate(new) for t, token in enumerate(unit) if token[0] in _ARM]
            if arm:
                u, t = rng.choice(arm)
                name, args, _ = new[u][t]
                station = rng.choice([None] + self.locations)
                new[u] = new[u][:t] + ((name, args, station),) + new[u][t + 1:]
        else:  # belt moves: retarget, drop or add one
            belts = [u for u, unit in enumerate(new) if unit[0][0] == _BELT]
            choice = rng.random()
            if belts and choice < 0.5:
                new[rng.choice(belts)] = ((_BELT, (rng.choice(self.belt_targets),), None),)
            elif belts and choice < 0.75:
                new.pop(rng.choice(belts))
            else:
                new.insert(rng.randrange(n + 1), ((_BELT, (rng.choice(self.belt_targets),), None),))
        return new


def constructive_tokens(decoder: PaperDecoder) -> Optional[List[Token]]:
    """Decomposition by order: the goal's pieces grouped by (where they are, their box); each group
    is one box moved under the group's source (if the belt can), then its picks and places at the
    cheapest stations. The best of the group orders tried (all up to MAX_GROUP_ORDERS, else the
    problem's order); None if the goal names no placement or no order can be played."""
    state = decoder.state0
    source_of = {a.args[0]: a.args[1] for a in state.facts if a.predicate == "is_in"}
    groups: Dict[Tuple[str, str], List[str]] = {}
    placements = [a.args for a in decoder.problem.goal_atoms() if a.predicate == "is_in" and len(a.args) == 2]
    for piece, box in placements:
        if source_of.get(piece) != box:
            groups.setdefault((source_of.get(piece, ""), box), []).append(piece)
    if not groups:
        return None
    pairs = sorted(a.args for a in state.facts if a.predicate == "is_different")
    position = {r.args[0]: v for r, v in state.fluents.items() if r.name == "yellowbox-position"}
    by_position = {v: name for name, v in position.items()}

    def group_tokens(key: Tuple[str, str], pieces: List[str]) -> List[Token]:
        source, box = key
        tokens: List[Token] = []
        if pairs and box in pairs[0] and source in position:
            target = by_position.get(position[source] - pairs[0].index(box))
            if target is not None:
                tokens.append((_BELT, (target,), None))
        for piece in sorted(pieces):
            tokens += [("ur_pick", (piece,), None), ("ur_place", (piece, box), None)]
        return tokens

    keys = sorted(groups)
    orders = itertools.permutations(keys) if math.factorial(len(keys)) <= MAX_GROUP_ORDERS else [keys]
    best: Optional[Tuple[float, List[Token]]] = None
    for order in orders:
        tokens = [t for key in order for t in group_tokens(key, groups[key])]
        result = decoder.evaluate(tokens)
        if result is not None and (best is None or result[0] < best[0] - 1e-9):
            best = (result[0], tokens)
    return best[1] if best is not None else None

