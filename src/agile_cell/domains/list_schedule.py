"""What the order searches' decoders share: list scheduling of a sequence of ground actions under
``repair``'s "interference" semantics, the plan of a schedule, and the split of a token sequence
into units.

Each action starts as early as the earlier actions it interferes with allow (after their end plus
``separation_s``): one writes an atom the other touches (a condition or an effect), or a fluent the
other reads (conditions, effect values, the duration) or writes. The durations are the caller's
(static in the cell domain, evaluated in the sequential state in the paper domain: interfering
actions keep the sequence's order, so a duration is read in the same state in the schedule).
The decoders of ``cell_order`` and ``paper_order`` schedule through this; pure Python, no ROS.
"""
from __future__ import annotations

from typing import Collection, Dict, List, Sequence, Tuple

from agile_cell.planning.action_literals import ActionLiterals, action_literals
from agile_cell.planning.pddl.model import Domain
from agile_cell.planning.plan import Plan, make_plan

Ground = Tuple[str, Tuple[str, ...]]  # (action name, its arguments)


class InterferenceScheduler:
    """Interns what each ground action writes and touches once; :meth:`schedule` is then linear."""

    def __init__(self, domain: Domain, separation_s: float):
        self.domain, self.separation_s = domain, separation_s
        self._ids: Dict[Ground, int] = {}
        self._keys: List[Tuple[Tuple[int, ...], Tuple[int, ...]]] = []  # per action: keys written, touched
        self._literals: List[ActionLiterals] = []
        self._key_ids: Dict[object, int] = {}

    def literals(self, ground: Ground) -> ActionLiterals:
        """The ground action's literals (cached). Raises PlanActionError if it does not fit the domain."""
        return self._literals[self.id(ground)]

    def id(self, ground: Ground) -> int:
        gid = self._ids.get(ground)
        if gid is None:
            lits = action_literals(self.domain, ground[0], ground[1])
            effects = frozenset().union(*lits.adds.values(), *lits.dels.values())
            fluent_writes = lits.fluents_written()
            written = self._intern(list(effects) + [("f", f) for f in fluent_writes])
            touched = self._intern(list(lits.atoms_touched()) + [("f", f) for f in lits.fluents_read() | fluent_writes])
            gid = self._ids[ground] = len(self._keys)
            self._keys.append((written, touched))
            self._literals.append(lits)
        return gid

    def _intern(self, keys) -> Tuple[int, ...]:
        return tuple(self._key_ids.setdefault(key, len(self._key_ids)) for key in keys)

    def schedule(self, grounds: Sequence[Ground], durations: Sequence[float]) -> Tuple[List[Tuple[float, float]], float]:
        """(start, duration) per action and the makespan. Raises PlanActionError if an action does
        not fit the domain."""
        ids = [self.id(g) for g in grounds]
        never = -1.0 - self.separation_s
        written = [never] * len(self._key_ids)  # latest end of an earlier action writing the key
        touched = [never] * len(self._key_ids)  # latest end of an earlier action touching the key
        timing: List[Tuple[float, float]] = []
        makespan, separation = 0.0, self.separation_s
        for gid, duration in zip(ids, durations):
            writes, touches = self._keys[gid]
            latest = never
            for key in touches:
                if written[key] > latest:
                    latest = written[key]
            for key in writes:
                if touched[key] > latest:
                    latest = touched[key]
            start = max(0.0, latest + separation)
            end = start + duration
            for key in writes:
                if written[key] < end:
                    written[key] = end
            for key in touches:
                if touched[key] < end:
                    touched[key] = end
            timing.append((start, duration))
            makespan = max(makespan, end)
        return timing, makespan


def timed_plan(grounds: Sequence[Ground], timing: Sequence[Tuple[float, float]], source: str) -> Plan:
    """The plan of ``grounds`` at ``timing`` ((start, duration) each, as :meth:`schedule` gives)."""
    return make_plan([(n, a, s, d) for (n, a), (s, d) in zip(grounds, timing)], source=source)


def arm_units(tokens: Sequence[tuple], belt_action: str, releases: Collection[str]) -> List[tuple]:
    """The tokens (``token[0]`` is the action) as units the search moves whole: the arm's work from
    an acquire up to its release (an action in ``releases``), and each belt move on its own (one
    inside an arm unit too); a trailing incomplete unit as it is."""
    units: List[tuple] = []
    current: List[tuple] = []
    for token in tokens:
        if token[0] == belt_action:
            units.append((token,))
            continue
        current.append(token)
        if token[0] in releases:
            units.append(tuple(current))
            current = []
    if current:
        units.append(tuple(current))
    return units
