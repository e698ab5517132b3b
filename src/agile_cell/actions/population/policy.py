"""The population's policy over what it sensed, and the state it keeps: pure (no rospy, no KB calls).

The node (:mod:`~agile_cell.actions.population.knowledge_population_node`) reads the sensors and the
knowledge base, hands what they say to :class:`PopulationPolicy`, sends the updates it answers and
logs the typed events it answers. What the policy decides (see :mod:`agile_cell.actions.population`):

* the strays in the KB follow the boxes' readings (a stray whose kind or blocked slot changed is
  removed and added again under its name);
* the belt may move back while a repair needs it;
* slots no good part is left for, and slots a product no pick can lift lies in, are given up;
* a held part that could not be placed from :data:`STUCK_AFTER_PLACES` places is called faulty;
* parts no grasp or rail position reaches are left out of ``in_bin``.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Set, Tuple

from agile_cell.actions.box_contents import Stray
from agile_cell.actions.cell_model import BeltModel
from agile_cell.actions.orders import Slot
from agile_cell.actions.part_registry import PartRecord
from agile_cell.actions.population.exclusions import PlaceExclusions
from agile_cell.actions.population.knowledge import (WorldState, add_updates, backward_moves, good_supply,
                                                     loosen_strays, needs_backward_moves, removal_updates,
                                                     short_slots, stray_knowledge)
from agile_cell.cell import naming
from agile_cell.planning.knowledge.items import Fact, FunctionValue, Instance, Update, UpdateType

#: A held part whose place failed from this many places (no motion: a bad grasp) is called faulty, the
#: kind no slot takes: the plan discards it instead of finding no plan once every place is withdrawn.
STUCK_AFTER_PLACES = 2


class Level(enum.Enum):
    """How loudly the node logs an event."""
    INFO = "info"
    WARNING = "warning"
    ERROR = "error"


class GiveUpReason(enum.Enum):
    """Why a slot is given up."""
    LOST = "lost"                   # a product no pick can lift lies where the slot's product goes
    SHORT = "short"                 # no good part of its type is left for it (insufficient products)


@dataclass(frozen=True)
class Event:
    """Something the population decided or found that the node reports (logs at ``level``)."""

    @property
    def level(self) -> Level:
        return Level.WARNING

    def message(self) -> str:
        raise NotImplementedError


@dataclass(frozen=True)
class Note(Event):
    """A line on the population's progress (``level`` INFO unless given)."""
    text: str
    note_level: Level = Level.INFO

    @property
    def level(self) -> Level:
        return self.note_level

    def message(self) -> str:
        return self.text


@dataclass(frozen=True)
class StraySeen(Event):
    """A product in a box fills no slot: it is taken out before the box ships."""
    stray: Stray

    def message(self) -> str:
        stray = self.stray
        what = "faulty " + stray.type if stray.faulty else stray.type
        where = f"where {stray.blocks} goes" if stray.blocks else "on no slot"
        return (f"{what} in {stray.box} is a stray ({stray.name} at [{stray.xyz[0]:.3f}, {stray.xyz[1]:.3f}], "
                f"{where}): it is taken out before the box ships")


@dataclass(frozen=True)
class BeltBackward(Event):
    """Moves of the belt back are now allowed (or no longer)."""
    allowed: bool

    @property
    def level(self) -> Level:
        return Level.INFO

    def message(self) -> str:
        return f"the belt may {'now' if self.allowed else 'no longer'} move back"


@dataclass(frozen=True)
class SlotGivenUp(Event):
    """A slot is given up: its box ships without (``SHORT``) or with the product lying there (``LOST``)."""
    slot: Slot
    reason: GiveUpReason

    def message(self) -> str:
        slot = self.slot
        if self.reason is GiveUpReason.LOST:
            return (f"a product no pick can lift (lying over) is where {slot.name} goes ({slot.shipment_type}, "
                    f"{slot.box}): the slot is given up, the box ships with it")
        return (f"insufficient products: no good {slot.type} left for {slot.name} ({slot.shipment_type}, "
                f"{slot.box}): given up, the box ships without it")


@dataclass(frozen=True)
class HeldPartStuck(Event):
    """The held part could not be placed from ``places`` places: the KB calls it faulty."""
    part_type: str
    places: int

    def message(self) -> str:
        return (f"the held {self.part_type} could not be placed from {self.places} places: the knowledge base "
                f"calls it faulty, so the plan discards it")


@dataclass(frozen=True)
class HeldUnknown(Event):
    """The gripper holds something no confirmed pick named."""

    def message(self) -> str:
        return "the gripper holds something of unknown type; holding left as it is"


@dataclass(frozen=True)
class PartUnpickable(Event):
    """A part no grasp or rail position reaches; ``problem`` says why ('' when an action interface found it)."""
    name: str
    problem: str = ""

    def message(self) -> str:
        if self.problem:
            return (f"{self.name} cannot be picked by any grasp or rail position ({self.problem}): left out of "
                    f"every problem, another part of its type is used")
        return (f"{self.name} cannot be picked by any grasp or rail position: left out of every next problem "
                f"(another part of its type is used)")


@dataclass(frozen=True)
class Step:
    """One decision: the KB updates to send and the events to report."""
    updates: Tuple[Update, ...] = ()
    events: Tuple[Event, ...] = ()


@dataclass(frozen=True)
class GiveUp(Step):
    """Slots given up; ``watch_strays``: the box watch's strays on them, loosened (they lie on no slot)."""
    watch_strays: Mapping[str, Stray] = field(default_factory=dict)


def _stray_key(stray: Stray) -> tuple:
    return stray.box, stray.kind, stray.blocks


class PopulationPolicy:
    """What the population tells the KB beyond the sensed facts, and the state behind it.

    Attributes:
        strays: the strays the KB knows, by name.
        given_up: the slots given up, by name.
        excluded: the parts left out of ``in_bin`` (no pick reaches them).
        places: the places and take-outs the action interfaces found impossible.
    """

    def __init__(self) -> None:
        self.strays: Dict[str, Stray] = {}
        self.given_up: Dict[str, Slot] = {}
        self.excluded: Set[str] = set()
        self.places = PlaceExclusions()
        self.backward_allowed = False
        self.held_type = ""
        self.held_stuck = False

    # ---- slots ---------------------------------------------------------------------------

    def active(self, slots: Iterable[Slot]) -> List[Slot]:
        """The ``slots`` not given up."""
        return [slot for slot in slots if slot.name not in self.given_up]

    def give_up(self, slots: Sequence[Slot], facts: Sequence[Fact], records: Mapping[str, PartRecord],
                lost_names: Iterable[str], ship_order: Sequence[str],
                watch_strays: Mapping[str, Stray]) -> Optional[GiveUp]:
        """Give up the ``slots`` (the orders') no good part is left for and those a product no pick can
        lift lies in (``lost_names``); the strays on them lie on no slot from then on. None: none to give up.

        ``facts``: the KB's dynamic facts; ``ship_order``: the boxes, first shipped first.
        """
        supply = good_supply(records.items(), self.excluded, facts, self.strays.values())
        empty = {fact.args[0] for fact in facts if fact.predicate == "slot_empty"}
        empty |= {stray.blocks for stray in self.strays.values() if stray.blocks}
        filled = {slot.name for slot in self.active(slots) if slot.name not in empty}
        shipped = {fact.args[0] for fact in facts if fact.predicate == "shipped"}
        lost_set = set(lost_names)
        lost = [slot for slot in self.active(slots) if slot.name in lost_set and slot.box not in shipped]
        self.given_up.update((slot.name, slot) for slot in lost)
        short = short_slots(self.active(slots), filled, supply, ship_order, shipped)
        if not short and not lost:
            return None
        self.given_up.update((slot.name, slot) for slot in short)
        events = [SlotGivenUp(slot, GiveUpReason.LOST) for slot in lost]
        events += [SlotGivenUp(slot, GiveUpReason.SHORT) for slot in short]
        names = [slot.name for slot in short + lost]
        loose, loose_facts = loosen_strays(self.strays, names)
        self.strays.update(loose)
        updates = removal_updates(Instance("slot", name) for name in names) + loose_facts
        for box in sorted({slot.box for slot in short + lost}):
            still_open = sum(1 for s in self.active(slots) if s.box == box and s.name not in filled)
            updates.append(Update(UpdateType.ADD_KNOWLEDGE, FunctionValue("unfilled", (box,), float(still_open))))
        return GiveUp(tuple(updates), tuple(events), loosen_strays(watch_strays, names)[0])

    # ---- strays and the belt ---------------------------------------------------------------

    def sync_strays(self, now: Mapping[str, Stray]) -> Optional[Step]:
        """Make the KB's strays the boxes' strays ``now``: add those first seen, remove those gone or
        changed (kind, slot blocked). None: the KB has them already."""
        gone = [name for name, old in self.strays.items()
                if name not in now or _stray_key(now[name]) != _stray_key(old)]
        new = [stray for name, stray in sorted(now.items()) if name not in self.strays or name in gone]
        if not gone and not new:
            return None
        events = tuple(StraySeen(stray) for stray in new if stray.name not in self.strays)
        updates = removal_updates(Instance("stray", name) for name in gone) + add_updates(stray_knowledge(new))
        for name in gone:
            del self.strays[name]
        self.strays.update({stray.name: stray for stray in new})
        return Step(tuple(updates), events)

    def backward_moves(self, state: WorldState, belt: BeltModel, slots: Sequence[Slot],
                       checked: Iterable[str]) -> Step:
        """Allow moves of the belt back while a repair needs them (a stray in a box on the belt, open
        slots or no quality check left past every reachable position), forbid them otherwise."""
        if state.boxes_on_belt is None or not state.box_strays:
            return Step()
        open_by_box: Dict[str, int] = {}
        for slot in self.active(slots):
            if state.filled_slots.get(slot.name) is False:
                open_by_box[slot.box] = open_by_box.get(slot.box, 0) + 1
        strays_by_box = {box: len(names) for box, names in state.box_strays.items()}
        checked_boxes = set(checked)
        needed = needs_backward_moves(belt, state.offset, state.boxes_on_belt, strays_by_box, open_by_box,
                                      [box for box in state.boxes_on_belt if box not in checked_boxes])
        if needed == self.backward_allowed:
            return Step()
        self.backward_allowed = needed
        kind = UpdateType.ADD_KNOWLEDGE if needed else UpdateType.REMOVE_KNOWLEDGE
        return Step(tuple(Update(kind, fact) for fact in backward_moves(belt)), (BeltBackward(needed),))

    def can_place_updates(self) -> List[Update]:
        """Withdraw the ``can_place`` facts of the place exclusions now, give back the others."""
        removed, restored = self.places.changes(self.strays)
        return ([Update(UpdateType.REMOVE_KNOWLEDGE, fact) for fact in removed]
                + [Update(UpdateType.ADD_KNOWLEDGE, fact) for fact in restored])

    # ---- the held part ---------------------------------------------------------------------

    def on_held_type(self, text: str) -> None:
        """The type the gripper holds after a confirmed pick ('' for none): a new part is not stuck."""
        held = text.strip()
        self.held_stuck, self.held_type = self.held_stuck and held == self.held_type, held

    def check_held(self) -> Optional[HeldPartStuck]:
        """Before a re-sense: call the held part faulty once it could not be placed from enough places."""
        if self.held_type and len(self.places.places) >= STUCK_AFTER_PLACES and not self.held_stuck:
            self.held_stuck = True
            return HeldPartStuck(self.held_type, len(self.places.places))
        return None

    def sensed_holding(self, attached: Optional[bool]) -> Tuple[Optional[bool], Optional[str], Tuple[Event, ...]]:
        """(attached, held type or None, events) to sense: a stuck part is held as faulty; something
        held of no known type is left as the KB has it (attached None)."""
        held_type = (naming.FAULTY_KIND if self.held_stuck and self.held_type else self.held_type) or None
        if attached and not held_type:
            return None, None, (HeldUnknown(),)
        return attached, held_type, ()

    # ---- parts ---------------------------------------------------------------------------

    def check_pickable(self, records: Iterable[Optional[PartRecord]],
                       problem_of: Callable[[PartRecord], Optional[str]]) -> List[PartUnpickable]:
        """Exclude the parts ``problem_of`` finds no grasp or rail position for (reported once)."""
        events = []
        for record in records:
            if record is None or record.name in self.excluded:
                continue
            problem = problem_of(record)
            if problem is not None:
                self.excluded.add(record.name)
                events.append(PartUnpickable(record.name, problem))
        return events

    def exclude(self, names: Iterable[str]) -> List[PartUnpickable]:
        """Exclude the parts an action interface found unreachable (each reported once)."""
        names = set(names)
        new, self.excluded = sorted(names - self.excluded), self.excluded | names
        return [PartUnpickable(name) for name in new]

    def in_bin(self, in_bin: Mapping[str, str]) -> Dict[str, str]:
        """Part -> bin of the parts ``in_bin`` that are not excluded."""
        return {part: bin_name for part, bin_name in in_bin.items() if part not in self.excluded}
