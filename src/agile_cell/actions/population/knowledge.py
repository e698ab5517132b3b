"""Knowledge of the cell for ``pddl/domain.pddl``, from its configuration, sensors and orders (pure).

Three kinds of knowledge, each a :class:`KnowledgeSet` of knowledge-base items:

* :func:`static_knowledge`: objects (arm, stations, bins, boxes, belt offsets, part types and
  the ptype ``faulty``) and facts/fluents that never change: ``can_pick``, ``can_place``,
  ``can_ship``, ``can_check`` (a box under a quality-control sensor), ``can_discard``,
  ``belt_can_move`` (every pair of offsets toward the drone; :func:`backward_moves` are added
  only while a repair needs them), the duration fluents, ``offset_value`` and ``ship_gain``.
* :func:`part_knowledge`, :func:`order_knowledge` and :func:`stray_knowledge`: a part, slot or
  stray object with its static facts (``is_type``; ``slot_of``, ``slot_type``; ``stray_kind``,
  ``stray_loose`` or ``stray_blocks``) and the goals (``filled`` per slot, ``shipped`` per box
  with a shipment).
* :func:`sensed_knowledge`: the dynamic facts and fluents as the sensors report them
  (:class:`WorldState`), with the scope they cover, so :func:`fact_updates` can turn them into
  the removals and additions that make the knowledge base say the same, leaving alone what was
  not sensed.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Dict, FrozenSet, Iterable, List, Mapping, Optional, Sequence, Set, Tuple

from agile_cell.cell import naming
from agile_cell.cell.footprints import bridging
from agile_cell.cell.poses import yaw_of_quat
from agile_cell.actions.cell_model import BeltModel, CellLayout, Durations
from agile_cell.actions.box_contents import Stray
from agile_cell.actions.errors import PopulationError
from agile_cell.actions.orders import Slot
from agile_cell.actions.part_registry import PartRecord
from agile_cell.planning.knowledge.items import Fact, FunctionValue, Instance, Update, UpdateType
from agile_cell.planning.pddl.model import Metric, Special

DYNAMIC_PREDICATES: Tuple[str, ...] = (
    "arm_at", "gripper_free", "holding", "in_bin", "belt_at", "belt_idle", "slot_empty", "filled",
    "box_on_belt", "shipped", "drone_ready", "stray_in", "checked", "belt_can_move")
DYNAMIC_FUNCTIONS: Tuple[str, ...] = ("unfilled", "belt_max_offset", "strays")


@dataclass(frozen=True)
class KnowledgeSet:
    """Items to add to the knowledge base (goals are facts to reach)."""

    instances: Tuple[Instance, ...] = ()
    facts: Tuple[Fact, ...] = ()
    functions: Tuple[FunctionValue, ...] = ()
    goals: Tuple[Fact, ...] = ()

    def __add__(self, other: "KnowledgeSet") -> "KnowledgeSet":
        return KnowledgeSet(self.instances + other.instances, self.facts + other.facts,
                            self.functions + other.functions, self.goals + other.goals)


# ---- static ---------------------------------------------------------------------------------

def static_knowledge(layout: CellLayout, belt: BeltModel, durations: Durations,
                     part_types: Iterable[str]) -> KnowledgeSet:
    """Objects, reachability and durations of the cell (see the module docstring).

    Raises:
        PopulationError: a duration the model needs is missing.
    """
    arm = naming.ARM
    stations = list(layout.stations)
    boxes = sorted(belt.box_start_index)
    offsets = {k: naming.offset_name(k) for k in belt.offsets}
    instances = [Instance("arm", arm)]
    instances += [Instance("station", s) for s in stations]
    instances += [Instance("bin", b) for b in layout.bins]
    instances += [Instance("shippingbox", x) for x in boxes]
    instances += [Instance("offset", name) for name in offsets.values()]
    instances += [Instance("ptype", k) for k in sorted(set(part_types) | {naming.FAULTY_KIND})]

    facts: List[Fact] = [Fact("can_pick", (s, b)) for s in stations for b in layout.bins
                         if (s, b) in layout.can_pick]
    functions: List[FunctionValue] = []
    for box in boxes:
        for k, offset in offsets.items():
            position = belt.position_at(box, k)
            if position is None:
                continue
            for station in stations:
                if (station, position) in layout.can_place:
                    facts.append(Fact("can_place", (station, box, offset)))
                    functions.append(FunctionValue(
                        "place_duration", (station, box, offset),
                        _need(durations.place_s, (station, position), "place")))
                    functions.append(FunctionValue(
                        "take_duration", (station, box, offset),
                        _need(durations.take_s, (station, position), "take-out")))
            if position == layout.drone_position:
                facts.append(Fact("can_ship", (box, offset)))
            if position in layout.quality_control_positions:
                facts.append(Fact("can_check", (box, offset)))
        functions.append(FunctionValue("ship_gain", (box,), float(belt.ship_gain(box))))
    for a in stations:
        for b in stations:
            if a != b and (a, b) in durations.move_s:
                functions.append(FunctionValue("move_duration", (a, b), float(durations.move_s[(a, b)])))
    for station in stations:
        for bin_name in layout.bins:
            if (station, bin_name) in layout.can_pick:
                functions.append(FunctionValue("pick_duration", (station, bin_name),
                                               _need(durations.pick_s, (station, bin_name), "pick")))
    for station in stations:
        facts.append(Fact("can_discard", (station,)))
        functions.append(FunctionValue("discard_duration", (station,),
                                       _need(durations.discard_s, station, "discard")))
    for k_from, from_name in offsets.items():
        functions.append(FunctionValue("offset_value", (from_name,), float(k_from)))
        for k_to, to_name in offsets.items():
            if k_to > k_from:
                facts.append(Fact("belt_can_move", (from_name, to_name)))
            if k_to != k_from:
                functions.append(FunctionValue("belt_duration", (from_name, to_name),
                                               _need(durations.belt_s, abs(k_to - k_from), "belt")))
    functions.append(FunctionValue("ship_duration", (), float(durations.ship_s)))
    functions.append(FunctionValue("check_duration", (), float(durations.check_s)))
    return KnowledgeSet(tuple(instances), tuple(facts), tuple(functions))


def backward_moves(belt: BeltModel) -> Tuple[Fact, ...]:
    """``belt_can_move`` toward the belt's start (to < from): added only while a repair needs it."""
    offsets = [naming.offset_name(k) for k in belt.offsets]
    return tuple(Fact("belt_can_move", (offsets[i], offsets[j]))
                 for i in range(len(offsets)) for j in range(i))


def needs_backward_moves(belt: BeltModel, offset: Optional[int], boxes_on_belt: Iterable[str],
                         strays_by_box: Mapping[str, int], open_by_box: Mapping[str, int],
                         unchecked: Iterable[str] = ()) -> bool:
    """A repair needs the belt to move back: a box on the belt holds a stray, or has open slots but
    no offset from ``offset`` on puts it where a station can place into it, or is not checked but
    no offset from ``offset`` on puts it under a quality-control sensor."""
    placeable = {position for _, position in belt.layout.can_place}
    checkable = set(belt.layout.quality_control_positions)
    unchecked = set(unchecked)

    def ahead(box: str, positions: Set[str]) -> bool:
        return offset is None or any(belt.position_at(box, k) in positions for k in belt.offsets if k >= offset)

    for box in boxes_on_belt:
        if strays_by_box.get(box, 0) > 0:
            return True
        if open_by_box.get(box, 0) > 0 and not ahead(box, placeable):
            return True
        if box in unchecked and not ahead(box, checkable):
            return True
    return False


def _need(table: Mapping, key, what: str) -> float:
    if key not in table:
        raise PopulationError(f"no {what} duration for {key} (the duration model must cover "
                              f"every reachable combination)")
    return float(table[key])


# ---- parts and orders ---------------------------------------------------------------------------

def part_knowledge(records: Iterable[PartRecord]) -> KnowledgeSet:
    """Part objects, their types (as ptype objects too) and ``is_type`` facts."""
    records = list(records)
    types = sorted({r.type for r in records})
    return KnowledgeSet(
        tuple(Instance("ptype", k) for k in types) + tuple(Instance("part", r.name) for r in records),
        tuple(Fact("is_type", (r.name, r.type)) for r in records))


def order_knowledge(slots: Sequence[Slot]) -> KnowledgeSet:
    """Slot objects, ``slot_of``/``slot_type``, and goals: every slot filled, every box shipped."""
    types = sorted({slot.type for slot in slots})
    boxes = []
    for slot in slots:
        if slot.box not in boxes:
            boxes.append(slot.box)
    instances = tuple(Instance("ptype", k) for k in types) + tuple(Instance("slot", s.name) for s in slots)
    facts = tuple(f for s in slots for f in (Fact("slot_of", (s.name, s.box)),
                                             Fact("slot_type", (s.name, s.type))))
    goals = tuple(Fact("filled", (s.name,)) for s in slots) + tuple(Fact("shipped", (b,)) for b in boxes)
    return KnowledgeSet(instances, facts, (), goals)


def stray_knowledge(strays: Iterable[Stray]) -> KnowledgeSet:
    """Stray objects, their kinds (as ptype objects too) and ``stray_kind`` with ``stray_blocks``
    (the slot whose place it occupies) or ``stray_loose``."""
    strays = list(strays)
    kinds = sorted({s.kind for s in strays} | {s.type for s in strays})
    facts: List[Fact] = []
    for stray in strays:
        facts.append(Fact("stray_kind", (stray.name, stray.kind)))
        facts.append(Fact("stray_blocks", (stray.name, stray.blocks)) if stray.blocks
                     else Fact("stray_loose", (stray.name,)))
    return KnowledgeSet(tuple(Instance("ptype", k) for k in kinds)
                        + tuple(Instance("stray", s.name) for s in strays), tuple(facts))


# ---- sensed state ------------------------------------------------------------------------------

@dataclass(frozen=True)
class WorldState:
    """The dynamic state as sensed; None (or a missing key) means "not sensed, keep".

    Attributes:
        station: the station the arm stands at.
        gripper_attached: the gripper holds something.
        held_type: the type of what it holds (the last confirmed pick).
        parts_in_bin: part -> bin for every sensed part lying in a bin (for ``sensed_bins``).
        sensed_bins: bins whose camera reported; parts registered in them and not in
            ``parts_in_bin`` are not in any bin.
        registered_parts: part -> the bin it was registered in (every known part).
        offset: the belt offset.
        belt_moving: the belt is running (then no ``belt_at`` and no ``belt_idle``).
        boxes_on_belt: boxes still in the cell (None: not sensed).
        filled_slots: slot -> filled, for the slots of boxes a camera saw.
        blocked_slots: slots a stray occupies (neither filled nor free; also in filled_slots
            as False).
        box_strays: box -> the strays lying in it, for the boxes a camera saw.
        drone_ready: the drone can take a box.
    """

    station: Optional[str] = None
    gripper_attached: Optional[bool] = None
    held_type: Optional[str] = None
    parts_in_bin: Mapping[str, str] = field(default_factory=dict)
    sensed_bins: FrozenSet[str] = frozenset()
    registered_parts: Mapping[str, str] = field(default_factory=dict)   # part -> registered bin
    offset: Optional[int] = None
    belt_moving: Optional[bool] = None
    boxes_on_belt: Optional[FrozenSet[str]] = None
    filled_slots: Mapping[str, bool] = field(default_factory=dict)
    blocked_slots: FrozenSet[str] = frozenset()
    box_strays: Mapping[str, Tuple[str, ...]] = field(default_factory=dict)
    drone_ready: Optional[bool] = None


@dataclass(frozen=True)
class Sensed:
    """Sensed facts and fluents plus the scope they cover (facts outside it are left alone)."""

    facts: FrozenSet[Fact]
    functions: Tuple[FunctionValue, ...]
    covers: Callable[[Fact], bool]


def unsensed_kinds(state: WorldState, bins: Iterable[str]) -> List[str]:
    """The kinds of dynamic facts the population owns that ``state`` does not say, each naming its
    source (empty: complete). The first fill waits until this is empty, so the first problem never
    lacks a belt offset, the belt's motion, the arm's station, the gripper or a bin's parts."""
    missing: List[str] = []
    if state.station is None:
        missing.append("arm station (/ariac/joint_states)")
    if state.gripper_attached is None:
        missing.append("gripper (/ariac/gripper/state)")
    unseen = sorted(set(bins) - set(state.sensed_bins))
    if unseen:
        missing.append("bin parts (logical cameras over " + ", ".join(unseen) + ")")
    if state.offset is None:
        missing.append("belt offset (shipping box frames in TF)")
    if state.belt_moving is None:
        missing.append("belt motion (/ariac/conveyor/state)")
    if not state.boxes_on_belt:
        missing.append("boxes (shipping_box_<n>_frame in TF)")
    return missing


def sensed_knowledge(state: WorldState, belt: BeltModel, slots: Sequence[Slot],
                     all_boxes: Sequence[str], shipped_before: Iterable[str] = ()) -> Sensed:
    """The dynamic facts/fluents ``state`` determines, and which facts it covers."""
    arm = naming.ARM
    facts: Set[Fact] = set()
    covered_predicates: Set[str] = set()
    covered_args: Dict[str, Set[Tuple[str, ...]]] = {}
    functions: List[FunctionValue] = []

    if state.station is not None:
        facts.add(Fact("arm_at", (arm, state.station)))
        covered_predicates.add("arm_at")
    if state.gripper_attached is not None:
        covered_predicates.update(("gripper_free", "holding"))
        if not state.gripper_attached:
            facts.add(Fact("gripper_free", (arm,)))
        elif state.held_type:
            facts.add(Fact("holding", (arm, state.held_type)))
        else:
            raise PopulationError("the gripper holds a part of unknown type (no confirmed pick)")
    if state.sensed_bins:
        in_bin_scope = covered_args.setdefault("in_bin", set())
        for part, registered_bin in state.registered_parts.items():
            if registered_bin in state.sensed_bins or part in state.parts_in_bin:
                for bin_name in belt.layout.bins:
                    in_bin_scope.add((part, bin_name))
        for part, bin_name in state.parts_in_bin.items():
            facts.add(Fact("in_bin", (part, bin_name)))
    if state.belt_moving is not None:
        covered_predicates.update(("belt_at", "belt_idle"))
        if not state.belt_moving:
            facts.add(Fact("belt_idle"))
            if state.offset is not None:
                facts.add(Fact("belt_at", (naming.offset_name(state.offset),)))
    shipped = set(shipped_before)
    if state.boxes_on_belt is not None:
        covered_predicates.update(("box_on_belt", "shipped"))
        for box in all_boxes:
            if box in state.boxes_on_belt:
                facts.add(Fact("box_on_belt", (box,)))
            else:
                facts.add(Fact("shipped", (box,)))
                shipped.add(box)
        functions.append(FunctionValue("belt_max_offset", (), float(belt.max_offset(
            [b for b in all_boxes if b in state.boxes_on_belt]))))
    slot_scope = covered_args.setdefault("slot_empty", set())
    filled_scope = covered_args.setdefault("filled", set())
    unfilled: Dict[str, int] = {}
    slot_known: Dict[str, bool] = {}
    for slot in slots:
        filled = state.filled_slots.get(slot.name)
        if filled is None and slot.box in shipped:
            filled = True           # shipped boxes keep whatever they had; nothing to do there
        if filled is None:
            continue
        slot_known[slot.name] = filled
        slot_scope.add((slot.name,))
        filled_scope.add((slot.name,))
        if filled:
            facts.add(Fact("filled", (slot.name,)))
        elif slot.name not in state.blocked_slots:
            facts.add(Fact("slot_empty", (slot.name,)))
    for box in all_boxes:
        box_slots = [s for s in slots if s.box == box]
        if all(s.name in slot_known for s in box_slots):
            unfilled[box] = sum(1 for s in box_slots if not slot_known[s.name])
    functions += [FunctionValue("unfilled", (box,), float(n)) for box, n in sorted(unfilled.items())]
    stray_boxes = {box: names for box, names in state.box_strays.items() if box not in shipped}
    for box, names in sorted(stray_boxes.items()):
        facts.update(Fact("stray_in", (name, box)) for name in names)
        functions.append(FunctionValue("strays", (box,), float(len(names))))
    stray_boxes_seen = set(stray_boxes)
    if state.drone_ready is not None:
        covered_predicates.add("drone_ready")
        if state.drone_ready:
            facts.add(Fact("drone_ready"))

    def covers(fact: Fact) -> bool:
        if fact.predicate in covered_predicates:
            return True
        if fact.predicate == "stray_in":
            return len(fact.args) == 2 and fact.args[1] in stray_boxes_seen
        return tuple(fact.args) in covered_args.get(fact.predicate, ())

    return Sensed(frozenset(facts), tuple(functions), covers)


def fact_updates(current: Iterable[Fact], sensed: Sensed) -> Tuple[List[Fact], List[Fact]]:
    """(facts to remove, facts to add) so that the covered part of ``current`` equals ``sensed``."""
    current_set = {Fact(f.predicate, tuple(f.args)) for f in current if not f.is_negative}
    remove = sorted((f for f in current_set if sensed.covers(f) and f not in sensed.facts), key=str)
    add = sorted((f for f in sensed.facts if f not in current_set), key=str)
    return remove, add


def initial_dynamic_defaults() -> Tuple[Fact, ...]:
    """Facts true at the start before anything is sensed: the belt is idle, the drone ready."""
    return (Fact("belt_idle"), Fact("drone_ready"))


# ---- knowledge-base updates ----------------------------------------------------------------------

def total_time_metric() -> Metric:
    """``(:metric minimize (total-time))``: the plan's makespan."""
    return Metric("minimize", Special("total-time"))


def add_updates(knowledge: KnowledgeSet) -> List[Update]:
    """ADD_KNOWLEDGE for instances, facts and fluents (in that order), then ADD_GOAL."""
    updates = [Update(UpdateType.ADD_KNOWLEDGE, item)
               for item in knowledge.instances + knowledge.facts + knowledge.functions]
    return updates + [Update(UpdateType.ADD_GOAL, goal) for goal in knowledge.goals]


def sensed_updates(current_facts: Iterable[Fact], sensed: Sensed) -> List[Update]:
    """Removals, then additions, then fluent assignments that make the KB say what was sensed."""
    remove, add = fact_updates(current_facts, sensed)
    return ([Update(UpdateType.REMOVE_KNOWLEDGE, fact) for fact in remove]
            + [Update(UpdateType.ADD_KNOWLEDGE, fact) for fact in add]
            + [Update(UpdateType.ADD_KNOWLEDGE, value) for value in sensed.functions])


def removal_updates(instances: Iterable[Instance]) -> List[Update]:
    """REMOVE_KNOWLEDGE of objects (the store also drops their facts, fluents and goals)."""
    return [Update(UpdateType.REMOVE_KNOWLEDGE, instance) for instance in instances]


# ---- insufficient products ------------------------------------------------------------------------

def bridging_slots(slots: Sequence[Slot]) -> Set[str]:
    """Names of the slots whose product would lie on the products of two or more other slots of
    its box, touching no floor (``agile_cell.cell.footprints.bridging``): it would not count."""
    names: Set[str] = set()
    for box in sorted({slot.box for slot in slots}):
        in_box = [slot for slot in slots if slot.box == box]
        placements = [(slot.type, slot.xyz[0], slot.xyz[1], yaw_of_quat(slot.quat)) for slot in in_box]
        names.update(in_box[index].name for index in bridging(placements))
    return names


def good_supply(records: Iterable[Tuple[str, PartRecord]], excluded: Iterable[str], facts: Iterable[Fact],
                strays: Iterable[Stray]) -> Dict[str, int]:
    """Good parts of each type still available for a slot: the registered parts in a bin and not
    ``excluded``, the one held (``holding``) and the strays that are not faulty (they can be re-placed).

    Errs toward keeping slots: a part picked since its bin was last sensed still counts (shortly
    after a re-sense it is exact)."""
    gone = set(excluded)
    supply: Dict[str, int] = {}
    for name, record in records:
        if record.in_bin and name not in gone:
            supply[record.type] = supply.get(record.type, 0) + 1
    for fact in facts:
        if fact.predicate == "holding":
            supply[fact.args[1]] = supply.get(fact.args[1], 0) + 1
    for stray in strays:
        if not stray.faulty:
            supply[stray.type] = supply.get(stray.type, 0) + 1
    return supply


def short_slots(slots: Sequence[Slot], filled: Iterable[str], supply_by_type: Mapping[str, int],
                ship_order: Sequence[str], shipped: Iterable[str] = ()) -> List[Slot]:
    """Slots no good part is left for (ARIAC's insufficient-products case), to give up so that the
    boxes ship as complete as possible instead of the planner finding no plan.

    ``supply_by_type``: good parts of each type still available (in bins and not excluded, plus
    the one held). For every type whose open slots (not ``filled``, box not ``shipped``) outnumber
    its supply, the surplus is given up: first the open slots whose product would bridge others
    (:func:`bridging_slots`: it would not count, and its part scores in another box), then from
    the box the drone takes last (``ship_order``: first shipped first), last slot first, so the
    earlier shipments stay complete.
    """
    done = set(filled)
    gone = set(shipped)
    rank = {box: index for index, box in enumerate(ship_order)}
    bridging = bridging_slots(slots)
    open_by_type: Dict[str, List[Slot]] = {}
    for slot in slots:
        if slot.name not in done and slot.box not in gone:
            open_by_type.setdefault(slot.type, []).append(slot)
    short: List[Slot] = []
    for part_type, open_slots in sorted(open_by_type.items()):
        surplus = len(open_slots) - max(int(supply_by_type.get(part_type, 0)), 0)
        if surplus <= 0:
            continue
        ordered = sorted(enumerate(open_slots), key=lambda item: (item[1].name in bridging,
                                                                  rank.get(item[1].box, len(rank)), item[0]))
        short += [slot for _, slot in ordered[-surplus:]]
    return short


def loosen_strays(strays: Mapping[str, Stray], given_up: Iterable[str]) -> Tuple[Dict[str, Stray], List[Update]]:
    """The strays that block a slot being given up lie on no slot from now on: their records with
    ``blocks`` cleared and ``stray_loose`` for each. Removing the slot drops its ``stray_blocks``
    fact; without ``stray_loose`` no action could take the stray out, its box could never ship, and
    LPG-td 1.4 crashed (SIGSEGV) on every such problem (GEAR's sample_not_enough_products, qual1a)."""
    gone = set(given_up)
    loose = {name: replace(stray, blocks="") for name, stray in strays.items() if stray.blocks in gone}
    return loose, [Update(UpdateType.ADD_KNOWLEDGE, Fact("stray_loose", (name,))) for name in sorted(loose)]


def in_bin_changes(facts: Iterable[Fact], in_bin: Mapping[str, str]) -> List[Update]:
    """Updates that make the KB's ``in_bin`` facts among ``facts`` say ``part -> bin`` of ``in_bin`` for
    the parts the KB has in a bin (continuous sensing: a part gone or moved; new parts are added apart)."""
    updates: List[Update] = []
    for fact in facts:
        if fact.predicate != "in_bin" or in_bin.get(fact.args[0]) == fact.args[1]:
            continue
        updates.append(Update(UpdateType.REMOVE_KNOWLEDGE, fact))
        if fact.args[0] in in_bin:
            updates.append(Update(UpdateType.ADD_KNOWLEDGE, Fact("in_bin", (fact.args[0], in_bin[fact.args[0]]))))
    return updates

