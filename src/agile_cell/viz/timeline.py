"""The plan picture as data (seed paper, figure 5.2): paths, arrows and the parallel-actions count.

``build_timeline(plan, problem=None, places=None)`` turns a Plan into a ``PlanTimeline``; no pixels
(``plan_picture.draw_plan`` draws it). The vertical axis is the belt's logical positions, index 0..6:
left_nomansland, bin1..bin5 (the paper's yellowbox1..5), right_nomansland. Time is the plan's seconds.

* Tracks: ``arm`` tracks (the red line: where each arm is; a ``ur_move`` is a slanted segment over
  its duration) and ``box`` tracks (grey/black: each shipping box's position). Boxes are drawn as
  moving lines over the same positions axis, not as rows of their own, so a place arrow ends where
  the box is at that moment and an arm standing "at" a box (paper model) rides along its line.
* Transfers: one arrow per pick (from the bin at the pick's start to the arm at its end) and per
  place (from the arm at the place's start to the box at its end), labelled with the part.
* Parallel: a step function, how many actions run at each moment (the yellow band).
* Actions: one bar per action on a lane (``arm <name>``, ``belt``, ``drone``, ``other``); actions
  no adapter knows (see ``adapters``) are listed in ``unknown_actions`` and counted in the band.

Where the boxes start (first that applies): ``places[box]``; the problem (``shippingbox_at box yb``
in the paper model; ``can_ship box belt_offset_k`` in the cell model, which holds where the box is
at right_nomansland, so it starts at 6 - k); the plan (a paper ``shippingbox_move``'s from place; a
cell ``ship_box box belt_offset_k``: 6 - k; a cell ``ur_place`` from station_binN at offset k: N - k,
since the box is within reach of the station); else the paper layout (``shippingboxN`` at N). A box
position at belt offset k is its start + k (the cell's belt starts at the problem's ``belt_at``
offset, else the plan's first). Every guess is reported in ``notes``. The arm starts where the
problem's ``ur_at``/``arm_at`` says, else at the first place the plan uses it.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from agile_cell.planning.pddl.model import Domain, Problem
from agile_cell.planning.plan import Plan, PlannedAction
from agile_cell.viz.adapters import (CELL_MODEL, PAPER_MODEL, PAPER_PLACE_NAMES, PLACE_NAMES,
                                     RIGHT_NOMANSLAND_INDEX, ArmMove, ArmPick, ArmPlace, BeltMove, BoxesMove,
                                     BoxShip, Meaning, belt_offset, interpret, kind_of, lane_of, looks_like_box,
                                     place_index)

ARM = "arm"
BOX = "box"
PICK = "pick"
PLACE = "place"
_EPS_S = 1e-9
_PAPER_BOX = re.compile(r"shippingbox(\d+)")


@dataclass(frozen=True)
class Segment:
    """A straight piece of a track: at ``start_place`` at ``start_s``, at ``end_place`` at ``end_s``.

    ``action_id`` is the action that moves it (ur_move, shippingbox_move), None while standing.
    """
    start_s: float
    start_place: float
    end_s: float
    end_place: float
    action_id: Optional[int] = None

    @property
    def moving(self) -> bool:
        return abs(self.end_place - self.start_place) > _EPS_S

    def place_at(self, time_s: float) -> float:
        if self.end_s - self.start_s <= _EPS_S:
            return self.end_place
        fraction = min(1.0, max(0.0, (time_s - self.start_s) / (self.end_s - self.start_s)))
        return self.start_place + fraction * (self.end_place - self.start_place)

    def clipped(self, start_s: float, end_s: float, action_id: Optional[int] = None) -> Optional["Segment"]:
        low, high = max(self.start_s, start_s), min(self.end_s, end_s)
        if high - low <= _EPS_S:
            return None
        return Segment(low, self.place_at(low), high, self.place_at(high), action_id)


@dataclass(frozen=True)
class Track:
    """Where one arm or box is over time (``kind`` is ARM or BOX); segments in time order."""
    name: str
    kind: str
    segments: Tuple[Segment, ...]

    def place_at(self, time_s: float) -> Optional[float]:
        """The position at ``time_s`` (before the first segment: its start; after the last: its end)."""
        if not self.segments:
            return None
        if time_s <= self.segments[0].start_s:
            return self.segments[0].start_place
        for segment in self.segments:
            if segment.start_s - _EPS_S <= time_s <= segment.end_s + _EPS_S:
                return segment.place_at(time_s)
        previous = [s for s in self.segments if s.end_s <= time_s]
        return previous[-1].end_place if previous else self.segments[-1].end_place


@dataclass(frozen=True)
class Transfer:
    """An arrow: a pick (bin -> arm) or a place (arm -> box) from (start_s, from_place) to (end_s, to_place)."""
    kind: str
    action_id: int
    label: str
    start_s: float
    from_place: float
    end_s: float
    to_place: float
    target: str


@dataclass(frozen=True)
class Marker:
    """A point event, e.g. a box shipped by the drone."""
    time_s: float
    place: float
    label: str
    action_id: int


@dataclass(frozen=True)
class ParallelStep:
    """``count`` actions run during [start_s, end_s)."""
    start_s: float
    end_s: float
    count: int


@dataclass(frozen=True)
class ActionBar:
    """One action on the action chart; ``kind`` is move/pick/place/belt/ship/unknown (adapters.kind_of)."""
    action_id: int
    signature: str
    lane: str
    start_s: float
    end_s: float
    kind: str

    @property
    def known(self) -> bool:
        return self.kind != "unknown"


@dataclass(frozen=True)
class PlanTimeline:
    """Everything the plan picture shows (see the module doc)."""
    model: str
    place_labels: Tuple[str, ...]
    tracks: Tuple[Track, ...]
    transfers: Tuple[Transfer, ...]
    markers: Tuple[Marker, ...]
    parallel: Tuple[ParallelStep, ...]
    actions: Tuple[ActionBar, ...]
    unknown_actions: Tuple[str, ...]
    notes: Tuple[str, ...]
    makespan_s: float
    end_s: float  # the paths run until then (>= makespan_s)

    def track(self, name: str) -> Optional[Track]:
        return next((t for t in self.tracks if t.name == name), None)

    @property
    def max_parallel(self) -> int:
        return max((step.count for step in self.parallel), default=0)

    @property
    def lanes(self) -> Tuple[str, ...]:
        """The action chart's lanes: arms first, then belt, drone, other (those used)."""
        used = {bar.lane for bar in self.actions}
        arms = sorted(lane for lane in used if lane.startswith("arm "))
        return tuple(arms + [lane for lane in ("belt", "drone", "other") if lane in used])

    def action(self, action_id: int) -> Optional[ActionBar]:
        return next((a for a in self.actions if a.action_id == action_id), None)


def parallel_counts(intervals: Iterable[Tuple[float, float]], end_s: Optional[float] = None) -> Tuple[ParallelStep, ...]:
    """The number of intervals ``[start, end)`` covering each moment, as steps from 0 to the last end.

    Adjacent steps with the same count are merged; zero-length intervals count for nothing.
    """
    changes: Dict[float, int] = {}
    last = 0.0
    for start, end in intervals:
        last = max(last, end)
        if end - start <= _EPS_S:
            continue
        changes[start] = changes.get(start, 0) + 1
        changes[end] = changes.get(end, 0) - 1
    horizon = max(last, end_s or 0.0)
    times = sorted(set(changes) | {0.0, horizon})
    steps: List[ParallelStep] = []
    count = 0
    for index, time_s in enumerate(times[:-1]):
        count += changes.get(time_s, 0)
        following = times[index + 1]
        if following - time_s <= _EPS_S:
            continue
        if steps and steps[-1].count == count:
            steps[-1] = ParallelStep(steps[-1].start_s, following, count)
        else:
            steps.append(ParallelStep(time_s, following, count))
    return tuple(steps)


class _Builder:
    def __init__(self, plan: Plan, domain: Optional[Domain], problem: Optional[Problem],
                 places: Optional[Mapping[str, float]], horizon_s: Optional[float] = None):
        self.actions: List[PlannedAction] = sorted(plan.actions, key=lambda a: (a.start_s, a.action_id))
        self.domain = domain
        self.problem = problem
        self.places = {k.lower(): float(v) for k, v in (places or {}).items()}
        self.notes: List[str] = []
        self.meanings: Dict[int, Optional[Meaning]] = {}
        self.models: set = set()
        for action in self.actions:
            model, meaning = interpret(action)
            self.meanings[action.action_id] = meaning
            if model is not None:
                self.models.add(model)
        self.makespan_s = max([plan.makespan] + [a.end_s for a in self.actions])
        self.end_s = max(self.makespan_s, horizon_s or 0.0)
        self.facts = [(atom.predicate.lower(), tuple(x.lower() for x in atom.args))
                      for atom in (problem.init_facts if problem is not None else [])]
        self.boxes = self._box_names()
        self.box_tracks: Dict[str, Track] = {}

    # ---- what is where ------------------------------------------------------------------
    def _box_names(self) -> List[str]:
        names: List[str] = []

        def add(name: str) -> None:
            if name not in names:
                names.append(name)
        typed = self.domain is not None and "shippingbox" in self.domain.types
        for name, type_name in (self.problem.objects if self.problem is not None else []):
            if (self.domain.is_subtype(type_name, "shippingbox") if typed  # type: ignore[union-attr]
                    else type_name.lower() == "shippingbox"):
                add(name.lower())
        for predicate, args in self.facts:
            if predicate in ("shippingbox_at", "can_ship", "box_on_belt") and args:
                add(args[0])
        for action in self.actions:
            meaning = self.meanings[action.action_id]
            if isinstance(meaning, ArmPlace):
                add(meaning.box)
            elif isinstance(meaning, BoxShip):
                add(meaning.box)
            elif isinstance(meaning, BoxesMove):
                for box, _, _ in meaning.moves:
                    add(box)
            elif isinstance(meaning, ArmMove):
                for loc in (meaning.from_loc, meaning.to_loc):
                    if looks_like_box(loc) and place_index(loc) is None:
                        add(loc)
        return names

    def fixed_place(self, name: str) -> Optional[float]:
        if name in self.places:
            return self.places[name]
        index = place_index(name)
        return float(index) if index is not None else None

    def place(self, name: str, time_s: float) -> Optional[float]:
        """Where location ``name`` is at ``time_s`` (a box: on its track)."""
        if name in self.box_tracks:
            return self.box_tracks[name].place_at(time_s)
        if name in self.boxes and name not in self.places:
            return None
        return self.fixed_place(name)

    def _initial_offset(self) -> int:
        for predicate, args in self.facts:
            if predicate == "belt_at" and args and belt_offset(args[0]) is not None:
                return belt_offset(args[0])  # type: ignore[return-value]
        for action in self.actions:
            meaning = self.meanings[action.action_id]
            if isinstance(meaning, BeltMove):
                return meaning.from_offset
            if isinstance(meaning, (ArmPlace, BoxShip)) and meaning.offset is not None:
                return meaning.offset
        return 0

    def _box_start(self, box: str) -> Optional[float]:
        """The box's position at belt offset 0 (paper model: its position; the belt never moves)."""
        if box in self.places:
            return self.places[box]
        for predicate, args in self.facts:
            if predicate == "shippingbox_at" and len(args) == 2 and args[0] == box:
                place = self.fixed_place(args[1])
                if place is not None:
                    return place
        for predicate, args in self.facts:
            if predicate == "can_ship" and len(args) == 2 and args[0] == box and belt_offset(args[1]) is not None:
                return float(RIGHT_NOMANSLAND_INDEX - belt_offset(args[1]))  # type: ignore[operator]
        for action in self.actions:
            meaning = self.meanings[action.action_id]
            if isinstance(meaning, BoxesMove):
                for moved, from_loc, _ in meaning.moves:
                    if moved == box and self.fixed_place(from_loc) is not None:
                        return self.fixed_place(from_loc)
            if isinstance(meaning, BoxShip) and meaning.box == box and meaning.offset is not None:
                self.notes.append(f"{box}: start position taken from {action.signature()}")
                return float(RIGHT_NOMANSLAND_INDEX - meaning.offset)
        for action in self.actions:
            meaning = self.meanings[action.action_id]
            if isinstance(meaning, ArmPlace) and meaning.box == box and meaning.offset is not None:
                station = self.fixed_place(meaning.at_loc)
                if station is not None:
                    self.notes.append(f"{box}: start position guessed from {action.signature()} "
                                      "(box beside the arm's station)")
                    return station - meaning.offset
        paper_box = _PAPER_BOX.fullmatch(box)
        if paper_box and place_index(f"bin{paper_box.group(1)}") is not None:
            index = int(paper_box.group(1))
            self.notes.append(f"{box}: start position guessed as position {index} (the paper's layout)")
            return float(index)
        self.notes.append(f"{box}: start position unknown, not drawn")
        return None

    # ---- boxes ----------------------------------------------------------------------------
    def build_box_tracks(self) -> Tuple[List[Track], List[Marker]]:
        offset0 = self._initial_offset()
        tracks: List[Track] = []
        markers: List[Marker] = []
        for box in self.boxes:
            start = self._box_start(box)
            if start is None:
                continue
            position = start + offset0
            segments: List[Segment] = []
            now = 0.0
            shipped = False
            for action in self.actions:
                meaning = self.meanings[action.action_id]
                move: Optional[Tuple[float, float]] = None
                if isinstance(meaning, BeltMove):
                    move = (start + meaning.from_offset, start + meaning.to_offset)
                elif isinstance(meaning, BoxesMove):
                    for moved, from_loc, to_loc in meaning.moves:
                        if moved != box:
                            continue
                        begin, finish = self.fixed_place(from_loc), self.fixed_place(to_loc)
                        if begin is None or finish is None:
                            self.notes.append(f"{action.signature()}: unknown place for {box}")
                        else:
                            move = (begin, finish)
                elif isinstance(meaning, BoxShip) and meaning.box == box:
                    if action.start_s - now > _EPS_S:
                        segments.append(Segment(now, position, action.start_s, position))
                    segments.append(Segment(action.start_s, position, action.end_s, position, action.action_id))
                    markers.append(Marker(action.end_s, position, f"{box} shipped", action.action_id))
                    shipped = True
                    break
                if move is None:
                    continue
                if abs(move[0] - position) > _EPS_S:
                    self.notes.append(f"{action.signature()}: {box} is at {position:g}, the action moves it "
                                      f"from {move[0]:g}")
                if action.start_s - now > _EPS_S:
                    segments.append(Segment(now, position, action.start_s, position))
                segments.append(Segment(action.start_s, move[0], action.end_s, move[1], action.action_id))
                now, position = action.end_s, move[1]
            if not shipped and self.end_s - now > _EPS_S:
                segments.append(Segment(now, position, self.end_s, position))
            if not segments:
                segments.append(Segment(0.0, position, 0.0, position))
            track = Track(box, BOX, tuple(segments))
            tracks.append(track)
            self.box_tracks[box] = track
        return tracks, markers

    # ---- arms -----------------------------------------------------------------------------
    def _arm_start(self, arm: str, first: Meaning) -> str:
        for predicate, args in self.facts:
            if predicate in ("ur_at", "arm_at") and len(args) == 2 and args[0] == arm:
                return args[1]
        if isinstance(first, ArmMove):
            return first.from_loc
        return first.at_loc  # type: ignore[union-attr]

    def _stay(self, arm: str, loc: str, start_s: float, end_s: float) -> List[Segment]:
        if end_s - start_s <= _EPS_S:
            return []
        if loc in self.box_tracks:
            pieces = [s.clipped(start_s, end_s) for s in self.box_tracks[loc].segments]
            return [p for p in pieces if p is not None]
        place = self.place(loc, start_s)
        if place is None:
            self.notes.append(f"{arm}: unknown place {loc}")
            return []
        return [Segment(start_s, place, end_s, place)]

    def build_arm_tracks(self) -> List[Track]:
        arms: Dict[str, List[Tuple[PlannedAction, Meaning]]] = {}
        for action in self.actions:
            meaning = self.meanings[action.action_id]
            if isinstance(meaning, (ArmMove, ArmPick, ArmPlace)):
                arms.setdefault(meaning.arm, []).append((action, meaning))
        tracks = []
        for arm, steps in arms.items():
            loc = self._arm_start(arm, steps[0][1])
            now = 0.0
            segments: List[Segment] = []
            for action, meaning in steps:
                if isinstance(meaning, ArmMove):
                    if meaning.from_loc != loc:
                        self.notes.append(f"{action.signature()}: {arm} is at {loc}, not {meaning.from_loc}")
                    segments += self._stay(arm, loc, now, action.start_s)
                    begin = self.place(meaning.from_loc, action.start_s)
                    finish = self.place(meaning.to_loc, action.end_s)
                    if begin is None or finish is None:
                        self.notes.append(f"{action.signature()}: unknown place, move not drawn")
                    else:
                        segments.append(Segment(action.start_s, begin, action.end_s, finish, action.action_id))
                    loc, now = meaning.to_loc, action.end_s
                elif meaning.at_loc != loc:  # type: ignore[union-attr]
                    self.notes.append(f"{action.signature()}: {arm} is at {loc}, not {meaning.at_loc}")
                    segments += self._stay(arm, loc, now, action.start_s)
                    loc, now = meaning.at_loc, action.start_s  # type: ignore[union-attr]
            segments += self._stay(arm, loc, now, self.end_s)
            tracks.append(Track(arm, ARM, tuple(segments)))
        return tracks

    # ---- arrows, bars ---------------------------------------------------------------------
    def build_transfers(self) -> List[Transfer]:
        transfers = []
        for action in self.actions:
            meaning = self.meanings[action.action_id]
            if isinstance(meaning, ArmPick):
                begin = self.place(meaning.source_loc, action.start_s)
                finish = self.place(meaning.at_loc, action.end_s)
                kind, target = PICK, meaning.source_loc
            elif isinstance(meaning, ArmPlace):
                begin = self.place(meaning.at_loc, action.start_s)
                finish = self.place(meaning.box, action.end_s)
                kind, target = PLACE, meaning.box
            else:
                continue
            if begin is None or finish is None:
                self.notes.append(f"{action.signature()}: unknown place, arrow not drawn")
                continue
            transfers.append(Transfer(kind, action.action_id, meaning.label, action.start_s, begin,
                                      action.end_s, finish, target))
        return transfers

    def build(self) -> PlanTimeline:
        box_tracks, markers = self.build_box_tracks()
        arm_tracks = self.build_arm_tracks()
        transfers = self.build_transfers()
        bars = tuple(ActionBar(a.action_id, a.signature(), lane_of(self.meanings[a.action_id]), a.start_s, a.end_s,
                               kind_of(self.meanings[a.action_id])) for a in self.actions)
        unknown = tuple(a.signature() for a in self.actions if self.meanings[a.action_id] is None)
        specific = self.models - {"both"}
        if specific == {PAPER_MODEL} or (not specific and self.models and self._paper_names()):
            model, labels = PAPER_MODEL, PAPER_PLACE_NAMES
        elif specific == {CELL_MODEL} or (not specific and self.models):
            model, labels = CELL_MODEL, PLACE_NAMES
        elif specific:
            model, labels = "mixed", PLACE_NAMES
        else:
            model, labels = "unknown", PLACE_NAMES
        notes = tuple(dict.fromkeys(self.notes))  # unique, in order
        return PlanTimeline(model=model, place_labels=labels, tracks=tuple(arm_tracks + box_tracks),
                            transfers=tuple(transfers), markers=tuple(markers),
                            parallel=parallel_counts(((a.start_s, a.end_s) for a in self.actions), self.end_s),
                            actions=bars, unknown_actions=unknown, notes=notes, makespan_s=self.makespan_s,
                            end_s=self.end_s)

    def _paper_names(self) -> bool:
        return any("yellowbox" in arg for a in self.actions for arg in a.args)


def build_timeline(plan: Plan, domain: Optional[Domain] = None, problem: Optional[Problem] = None,
                   places: Optional[Mapping[str, float]] = None, horizon_s: Optional[float] = None) -> PlanTimeline:
    """The picture data of ``plan`` (see the module doc).

    Args:
        plan: any Plan (action ids are kept; actions need not be in time order).
        domain: optional, to recognise shipping-box objects of subtypes in ``problem``.
        problem: optional, for the initial arm and box positions and the belt offset.
        places: optional position index per object name: a box's start position (at belt offset 0),
            or the position of a place the naming rules do not know.
        horizon_s: draw the paths at least until then (e.g. "now" in the live picture); default:
            the makespan.
    """
    return _Builder(plan, domain, problem, places, horizon_s).build()


def plan_from_steps(steps: Sequence[Tuple[int, str, Sequence[str], float, float]], **info) -> Plan:
    """A Plan keeping the given action ids: ``(action_id, name, args, start_s, duration_s)`` each.

    (``make_plan`` renumbers chronologically; the live node needs the dispatcher's ids.)
    """
    actions = tuple(sorted((PlannedAction(int(i), name.lower(), tuple(a.lower() for a in args), float(s), float(d))
                            for i, name, args, s, d in steps), key=lambda a: (a.start_s, a.action_id)))
    return Plan(actions=actions, makespan=max((a.end_s for a in actions), default=0.0), **info)
