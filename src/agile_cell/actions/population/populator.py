"""The knowledge base kept in step with the sensors and orders: the population's sequence of reads and
updates, over injected ports (no rospy; the node passes its sensors, KB client and publisher).

:class:`Populator` holds the population's state (parts registered, order book, belt, the policy's
state) and does one thing per call: the first fill, a re-sense, booking orders, a look of continuous
sensing, an exclusion. It reports what happened as typed events (``report``); the node logs them.
Not thread-safe: the node calls it with its lock held.
"""
from __future__ import annotations

from typing import Callable, Dict, Iterable, List, Mapping, Optional, Protocol, Sequence

from agile_cell.actions.cell_model import BeltModel, CellLayout, Durations
from agile_cell.actions.errors import PopulationError
from agile_cell.actions.orders import OrderBook, OrderSpec, Slot
from agile_cell.actions.part_registry import PartRecord, PartRegistry
from agile_cell.actions.population import orders_intake, reports
from agile_cell.actions.population.knowledge import (
    DYNAMIC_PREDICATES, WorldState, add_updates, in_bin_changes, part_knowledge, sensed_knowledge, sensed_updates,
    static_knowledge, stray_knowledge, total_time_metric)
from agile_cell.actions.population.divergence import BIN_KINDS
from agile_cell.actions.population.policy import Event, Level, Note, PopulationPolicy, Step
from agile_cell.actions.world_model import WorldModel
from agile_cell.planning.knowledge.items import Fact, Update, UpdateType


class KnowledgeBase(Protocol):
    """The knowledge-base calls the population makes (``KbClient``)."""

    def update(self, updates: List[Update]) -> bool: ...

    def facts(self, predicate: str) -> List[Fact]: ...


class Populator:
    """The population's state and its steps (see the module docstring).

    ``sensors``: a :class:`~agile_cell.actions.population.sensors.PopulationSensors`; ``clock``: now (sim s);
    ``pick_problem(record)``: why no grasp or rail position reaches a part (None: one does).
    """

    def __init__(self, layout: CellLayout, durations: Durations, sensors, kb: KnowledgeBase,
                 publish: Callable[[WorldModel], None], report: Callable[[Event], None], clock: Callable[[], float],
                 pick_problem: Callable[[PartRecord], Optional[str]]) -> None:
        self.layout, self.durations = layout, durations
        self.sensors, self.io, self.boxes_reader = sensors, sensors.io, sensors.boxes
        self.kb, self._publish, self._report, self._clock = kb, publish, report, clock
        self._pick_problem = pick_problem
        self.policy = PopulationPolicy()
        self.registry = PartRegistry()
        self.belt: Optional[BeltModel] = None
        self.book: Optional[OrderBook] = None
        self.boxes: List[str] = []

    def _log(self, events: Iterable[Event]) -> None:
        for event in events:
            self._report(event)

    def _apply(self, step: Optional[Step]) -> bool:
        """Report a policy step's events and send its updates (True: the KB took them, or there were none)."""
        if step is None:
            return True
        self._log(step.events)
        return not step.updates or self.kb.update(list(step.updates))

    def _need(self, ok: bool, what: str) -> None:
        if not ok:
            raise PopulationError(f"the knowledge base rejected {what} (see its log)")

    # ---- the first fill ------------------------------------------------------------------

    def fill_static(self, box_poses: Mapping[str, tuple]) -> None:
        """The cell's objects, static facts, durations, the parts the bin cameras see and the metric."""
        self.boxes = sorted(box_poses)
        self.belt = BeltModel.from_box_positions(self.layout, {b: p[0][1] for b, p in box_poses.items()})
        self.book = OrderBook(self.belt.boxes_right_to_left())
        sightings = self.sensors.bin_sightings(self._clock())
        if sightings is None:
            raise PopulationError("the bin cameras report nothing")
        self.registry.update(sightings, bins_seen=self.layout.bins)
        self._check_pickable(self.registry.records)
        self.publish_model()
        knowledge = (static_knowledge(self.layout, self.belt, self.durations, self.registry.types())
                     + part_knowledge(self.registry.records.values()))
        updates = add_updates(knowledge) + [Update(UpdateType.ADD_METRIC, total_time_metric())]
        self._need(self.kb.update(updates), "the cell's objects and static facts")

    def fill_sensed(self, state: WorldState) -> None:
        """The dynamic facts of the first complete ``state``, and the boxes found empty are ``checked``."""
        self._need(self.sync([], state), "the sensed state")
        empty = [box for box in self.boxes if self.boxes_reader.product_counts.get(box) == 0]
        self._need(self.kb.update([Update(UpdateType.ADD_KNOWLEDGE, Fact("checked", (box,))) for box in empty]),
                   "the boxes' checked facts")
        self._report(Note(reports.fill_line(self.layout, self.belt, self.boxes, self.registry)))

    # ---- sensing ---------------------------------------------------------------------------

    def world_state(self, since_s: float) -> WorldState:
        """Everything the sensors say now (images taken after ``since_s``); new parts are registered."""
        q = self.io.joint_positions()
        station = self.layout.nearest_station(q[0]) if q is not None else None
        gripper = self.io.gripper_state()
        attached, held_type, events = self.policy.sensed_holding(gripper[1] if gripper is not None else None)
        self._log(events)
        sightings = self.sensors.bin_sightings(since_s)
        sensed_bins = frozenset()
        if sightings is not None:
            new = self.registry.update(sightings, bins_seen=self.layout.bins)
            sensed_bins = frozenset(self.layout.bins)
            if new:
                self._report(Note("new parts sensed: " + ", ".join(new)))
                self._check_pickable(new)
                self.kb.update(add_updates(part_knowledge(self.registry.get(n) for n in new)))
            self.publish_model()
        box_poses = self.sensors.box_frames(self.boxes)
        power = self.io.conveyor_power()
        offset = self.belt.sensed_offset({b: p[0][1] for b, p in box_poses.items()})
        read = self.boxes_reader.read(since_s, box_poses, power == 0.0, self.active_slots_of)
        return WorldState(
            station=station, gripper_attached=attached, held_type=held_type,
            parts_in_bin=self.policy.in_bin(self.registry.in_bin()), sensed_bins=sensed_bins,
            registered_parts={n: r.bin for n, r in self.registry.records.items()},
            offset=offset, belt_moving=None if power is None else power != 0.0,
            boxes_on_belt=frozenset(box_poses), filled_slots=read.filled, blocked_slots=read.blocked,
            box_strays=read.strays, drone_ready=True)

    def _current_facts(self) -> List[Fact]:
        return [fact for fact in self.kb.facts("") if fact.predicate in DYNAMIC_PREDICATES]

    def resense(self) -> bool:
        """Make the KB's dynamic facts say what the sensors say now (a held part no place takes is faulty)."""
        stuck = self.policy.check_held()
        self._log([stuck] if stuck is not None else [])
        return self.sync([])

    def sync(self, shipped_before: Sequence[str], state: Optional[WorldState] = None) -> bool:
        """Make the KB's dynamic facts say what ``state`` (default: the sensors now) says."""
        state = state if state is not None else self.world_state(self._clock())
        if not self._sync_strays():
            return False
        sensed = sensed_knowledge(state, self.belt, self.active_slots(), self.boxes, shipped_before)
        facts = self._current_facts()
        step = self.policy.backward_moves(state, self.belt, self.book.slots(),
                                          {f.args[0] for f in facts if f.predicate == "checked"})
        self._log(step.events)
        updates = sensed_updates(facts, sensed) + list(step.updates)
        ok = self.kb.update(updates)
        line = reports.sensed_line(updates)
        if line:
            self._report(Note(line))
        return self._give_up_short_slots() and ok

    def _sync_strays(self) -> bool:
        """Add the stray objects first seen, remove those gone or changed."""
        step = self.policy.sync_strays(dict(self.boxes_reader.watch.strays))
        if step is None:
            return True
        ok = self._apply(step)
        self.publish_model()
        self.refresh_can_place()
        return ok

    def _resense_boxes(self, boxes: Sequence[str]) -> bool:
        """Read what lies in ``boxes`` against their slots now (an order update: the products put in
        before it fill the new slots they fit and are strays otherwise)."""
        # the update re-made the boxes' slots, and the KB dropped the facts naming them (stray_blocks)
        self.kb.update(add_updates(stray_knowledge(s for s in self.policy.strays.values() if s.box in boxes)))
        box_poses = self.sensors.box_frames(boxes)
        read = self.boxes_reader.read(self._clock(), box_poses, self.sensors.belt_still(), self.active_slots_of)
        if not read.strays:
            return True                         # sensors silent: the next re-sense reads them
        if not self._sync_strays():
            return False
        state = WorldState(filled_slots=read.filled, blocked_slots=read.blocked, box_strays=read.strays)
        sensed = sensed_knowledge(state, self.belt, self.active_slots(), self.boxes)
        return self.kb.update(sensed_updates(self._current_facts(), sensed))

    def watch_once(self, watch, now_s: float, since_s: float) -> None:
        """One look of continuous sensing (``watch``: a WorldWatch): a bin part gone or moved, or a new
        one, changes ``in_bin`` at once; the watch reports what the plan relies on."""
        sightings = self.sensors.bin_sightings(since_s, timeout_s=0.0)
        box_poses = self.sensors.box_frames(self.boxes)
        facts = self.kb.facts("in_bin") + self.kb.facts("filled")
        boxes = self.boxes_reader.peek(since_s, box_poses, self.active_slots_of) if self.sensors.belt_still() else None
        confirmed = watch.look(now_s, sightings, self.registry, self.layout.bins, self.policy.excluded,
                               [(s.box, s.blocks or "") for s in self.policy.strays.values()], boxes,
                               {box: [slot.name for slot in self.active_slots_of(box)] for box in box_poses})
        if any(d.kind in BIN_KINDS for d in confirmed) and sightings is not None:
            added = self.registry.update(sightings, bins_seen=self.layout.bins)
            self._check_pickable(added)
            self.kb.update(add_updates(part_knowledge(self.registry.get(n) for n in added))
                           + in_bin_changes(facts, self.policy.in_bin(self.registry.in_bin())))
            self.publish_model()
        watch.report(confirmed, set(box_poses))

    # ---- slots, parts, places ---------------------------------------------------------------

    def active_slots_of(self, box: str) -> List[Slot]:
        """The slots of ``box`` that are not given up."""
        return self.policy.active(self.book.slots_of_box(box))

    def active_slots(self) -> List[Slot]:
        """The orders' slots that are not given up."""
        return self.policy.active(self.book.slots())

    def _give_up_short_slots(self) -> bool:
        watch = self.boxes_reader.watch
        step = self.policy.give_up(self.book.slots(), self._current_facts(), self.registry.records,
                                   watch.lost_slots(), self.belt.boxes_right_to_left(), watch.strays)
        if step is not None:
            watch.strays.update(step.watch_strays)     # should a sync come before the next reading
        return self._apply(step)

    def _check_pickable(self, names: Iterable[str]) -> None:
        """Exclude the parts no grasp or rail shift of their bin's station reaches (reported once)."""
        self._log(self.policy.check_pickable((self.registry.get(name) for name in names), self._pick_problem))

    def exclude(self, names: Iterable[str]) -> None:
        """Parts an action interface found unreachable: out of every next problem."""
        self._log(self.policy.exclude(names))

    def refresh_can_place(self) -> None:
        """Withdraw the ``can_place`` facts of the place exclusions now, give back the others."""
        if self.belt is None:
            return
        updates = self.policy.can_place_updates()
        if updates and not self.kb.update(updates):
            self._report(Note("the knowledge base rejected the place exclusions", Level.ERROR))

    def publish_model(self) -> None:
        """Publish the parts, slots and boxes as they are now."""
        self._publish(reports.world_model(self.registry, self.layout, self.book, self.belt, self.policy.strays))

    # ---- orders ------------------------------------------------------------------------------

    def take_orders(self, orders: Sequence[OrderSpec]) -> None:
        """Book ``orders`` and add their slots and goals (PopulationError: the KB rejected them)."""
        shipped = [b for b in self.boxes if b not in self.sensors.box_frames(self.boxes)]
        taken = orders_intake.take_orders(self.book, orders, shipped)
        self._log(taken.events)
        self.publish_model()
        self._need(self.kb.update(orders_intake.slot_updates(taken)), "the slots")
        state = WorldState(filled_slots={s.name: False for s in taken.added})
        sensed = sensed_knowledge(state, self.belt, self.active_slots(), self.boxes)
        self._need(self.kb.update(orders_intake.goal_updates(taken, sensed_updates(self._current_facts(), sensed))),
                   "the orders' goals")
        self._need(self._give_up_short_slots(), "giving up slots")
        holding: Dict[str, int] = self.boxes_reader.product_counts
        boxes = sorted({s.box for s in taken.added if holding.get(s.box, 0) > 0})
        self._need(not boxes or self._resense_boxes(boxes), "the boxes' contents")
        self._report(Note(orders_intake.taken_line(taken, orders, self.book)))
