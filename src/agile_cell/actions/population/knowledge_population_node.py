"""The ``/knowledge_population`` node: fills ``/rosplan_knowledge_base`` from the cell's sensors and orders."""
from __future__ import annotations

import sys
import threading
import time
from typing import Any, Dict, List, Optional, Sequence, Set

import rospy
from std_msgs.msg import String
from std_srvs.srv import Trigger, TriggerResponse

from agile_cell.cell import naming
from agile_cell.actions.box_contents import Stray
from agile_cell.actions.duration_model import load_duration_model
from agile_cell.actions.cell_io import CellIO, now_s
from agile_cell.actions.cell_model import BeltModel, CellLayout, Durations
from agile_cell.actions.errors import ActionsError, PopulationError
from agile_cell.actions.messages import cell_model_msg, order_spec_of
from agile_cell.actions.kinematics_cache import kinematic_facts
from agile_cell.actions.model_source import NOMINAL_PART, build_cell_model, pick_problem
from agile_cell.actions.orders import OrderBook, OrderSpec, Slot, upright_note
from agile_cell.actions.parts import PartRegistry, PartSighting
from agile_cell.actions.population.box_reader import BoxReader
from agile_cell.actions.population.config import KnowledgePopulationConfig
from agile_cell.actions.population.world_watch import BIN_KINDS, WorldWatch
from agile_cell.actions.population.exclusions import (PlaceExclusions, describe_place_exclusion,
                                                      describe_take_out_exclusion, parse_lines)
from agile_cell.actions.population.knowledge import (
    DYNAMIC_PREDICATES, KnowledgeSet, WorldState, add_updates, backward_moves, good_supply, in_bin_changes,
    loosen_strays, needs_backward_moves, order_knowledge, part_knowledge, removal_updates, sensed_knowledge,
    sensed_updates, short_slots, static_knowledge, stray_knowledge, total_time_metric, unsensed_kinds)
from agile_cell.actions.sensing import bin_sightings
from agile_cell.actions.world_model import (CELL_MODEL_TOPIC, EXCLUDED_PARTS_TOPIC, EXCLUDED_PLACES_TOPIC,
                                            EXCLUDED_TAKE_OUTS_TOPIC, HELD_TYPE_TOPIC, BoxInfo, WorldModel)
from agile_cell.msg import CellModel
from osrf_gear.msg import Order
from agile_cell.params import ParamError
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.knowledge.items import Fact, FunctionValue, Instance, Update, UpdateType
from agile_cell.planning.ros.kb_client import KbClient
from agile_cell.node_init import init_rospy

CAMERA_TIMEOUT_S = 1.0
STUCK_AFTER_PLACES = 2        # a held part whose place failed from this many places is discarded instead
BOX_FRAME_MAX_AGE_S = 0.5


class KnowledgePopulationNode:
    """Fills the knowledge base: no hand-written problem, everything from the cell's interface.

    At setup (after the cell, the KB and the sensors are up): the objects, static facts and
    durations of ``pddl/domain.pddl`` (see :mod:`agile_cell.actions.population`), the parts the
    bin cameras see (named ``<type>_<bin>_<i>``), the dynamic facts as sensed, and the metric
    ``minimize total-time``. Then every order on ``/ariac/orders`` (collected for
    ``~order_batch_s`` so simultaneous orders make one goal change) adds its slots and goals.
    ``~resense`` re-senses the dynamic facts and replaces what the KB says about them (the
    action interfaces call it once the cell is still after a failure or cancel; the planning
    loop's next problem then describes the sensed world).

    ROS Parameters:
        * **~knowledge_base** (str, "rosplan_knowledge_base")
        * **~duration_model_path** (str, ""): calibrated factors (config/duration_model.yaml).
        * **~order_batch_s** (float, 0.5): sim s to collect orders announced together.
        * **~setup_timeout_s** (float, 120): wall s to wait for the KB and the cell's sensors.
        * **~watch_period_s** (float, 1; 0 = off), **~watch_confirm_s** (float, 2), **~plan_topic**
          (str, "/rosplan_planner_interface/planner_output"): continuous sensing (sim s), see below.
        * **~kinematics_cache** (bool, true), **~kinematics_cache_dir** (str, "" = ``$ROS_HOME/agile_cell``):
          keep the kinematics' reachability and duration estimates (some 7 s of motion planning) in a
          file named by a hash of the kinematics' and the cell description's source
          (:mod:`~agile_cell.actions.kinematics_cache`); false computes them at every start.

    ROS Publishers: **~world_changed** (agile_cell/WorldChange): each confirmed difference of sensors and
    KB (``replan``: the plan on ``~plan_topic`` relies on it). **~cell_model** (agile_cell/CellModel,
    latched, whole on every change): the registered parts' sensed world poses, the slots' poses in their
    boxes, the boxes' shipments and start positions, the belt offsets (:mod:`~agile_cell.actions.world_model`).

    ROS Subscribers: **/ariac/orders** (osrf_gear/Order), **/cell_actions/held_type**
    (std_msgs/String, latched: the type the gripper holds, '' for none),
    **/cell_actions/excluded_parts** (std_msgs/String, latched: parts unreachable by any means,
    space separated; they never get ``in_bin`` again, each is reported once), and the sensors of
    :class:`~agile_cell.actions.cell_io.CellIO` (bin and belt logical cameras, joint and gripper
    states, conveyor and drone states, TF); for continuous sensing ``~plan_topic`` and the dispatcher's
    **action_dispatch** / **action_feedback** (a box a running action works on is not compared).

    ROS Services:
        * **~resense** (std_srvs/Trigger): advertised once the KB is filled and /ariac/orders is
          connected (so a start after it misses no order); re-senses the dynamic
          facts (arm_at, gripper_free/holding, in_bin, belt_at, belt_idle, slot_empty/filled,
          box_on_belt/shipped, drone_ready, unfilled, belt_max_offset).

    Services used: /rosplan_knowledge_base/update_array, state/propositions.

    No predicate is marked sensed (``update_sensed_predicates``): the action interfaces' effects keep the KB in step
    while a plan runs, and the world is re-sensed whenever it may differ (at the start, and after a failure or
    cancel, once every action has stopped), so sensing never fights the effects of a running action. In between, the
    sensors are watched (continuous sensing, :mod:`~agile_cell.actions.population.divergence`; bin parts' ``in_bin``
    follow at once). ``drone_ready`` is always sensed true: a ``ship_box`` waits for the drone itself, and false
    would make every shipping goal unreachable. The arm is at the station nearest its rail position.

    Box contents (strays, quality control, moves of the belt back), places found impossible, insufficient
    products: see :mod:`agile_cell.actions.population`; products wanted upside down: :mod:`~agile_cell.actions.orders`;
    a product in a box no pick can lift (it ships, its slot is given up): :mod:`~agile_cell.actions.box_contents`.
    """

    def __init__(self, config: KnowledgePopulationConfig, layout: CellLayout, durations: Durations) -> None:
        self.config = config
        self.layout = layout
        self.durations = durations
        self.bin_cameras = {b: f"logical_camera_{b}" for b in layout.bins}
        belt_cameras, qc_sensors = BoxReader.cameras(layout.belt_positions)
        self.io = CellIO(cameras=list(self.bin_cameras.values()) + list(belt_cameras) + list(qc_sensors))
        self.boxes_reader = BoxReader(self.io, belt_cameras)
        self._strays_in_kb: Dict[str, Stray] = {}
        self._backward_allowed = False
        self._exclusions = PlaceExclusions()
        self.kb = KbClient(config.knowledge_base)
        self.registry = PartRegistry()
        self.belt: Optional[BeltModel] = None
        self.book: Optional[OrderBook] = None
        self.boxes: List[str] = []
        self._lock = threading.RLock()
        self._pending: List[OrderSpec] = []
        self._batch_timer: Optional[threading.Timer] = None
        self._orders_sub: Optional[rospy.Subscriber] = None
        self._resense_srv: Optional[rospy.Service] = None
        self.orders_seen: List[OrderSpec] = []
        self._model_pub = rospy.Publisher(CELL_MODEL_TOPIC, CellModel, queue_size=1, latch=True)
        self._held_type = ""
        self._held_stuck = False      # the held part has no place left: the KB calls it faulty (discard it)
        self._held_sub = rospy.Subscriber(HELD_TYPE_TOPIC, String, self._on_held_type, queue_size=1)
        self._excluded: Set[str] = set()
        self._given_up: Dict[str, Slot] = {}
        self._excluded_sub = rospy.Subscriber(EXCLUDED_PARTS_TOPIC, String, self._on_excluded, queue_size=10)
        self._excluded_places_sub = rospy.Subscriber(EXCLUDED_PLACES_TOPIC, String, self._on_excluded_places,
                                                     queue_size=10)
        self._excluded_take_outs_sub = rospy.Subscriber(EXCLUDED_TAKE_OUTS_TOPIC, String,
                                                        self._on_excluded_take_outs, queue_size=10)
        self.watch = (WorldWatch(config.watch_confirm_s, config.plan_topic, running=self.boxes_reader.running)
                      if config.watch_period_s > 0 else None)
        self._watch_timer: Optional[rospy.Timer] = None

    # ---- lifecycle -----------------------------------------------------------------------

    def setup(self, timeout_s: float) -> bool:
        """Wait for the KB and the sensors, fill the KB, then take orders and offer ~resense."""
        ok, missing = self.kb.wait(timeout_s, ["update_array", "state/goals", "state/propositions"])
        if ok:
            ok, missing = self.io.wait_for_cell(timeout_s)
        if not ok:
            rospy.logerr("%s: %s not available after %.0f s", rospy.get_name(), missing, timeout_s)
            return False
        try:
            boxes = self._wait_for_boxes(timeout_s)
            self._wait_for_bin_sensors(timeout_s)
            with self._lock:
                self._initial_fill(boxes, timeout_s)
        except (ActionsError, PlanningError, rospy.ROSException) as error:
            rospy.logerr("%s: cannot fill the knowledge base: %s", rospy.get_name(), error)
            return False
        self._orders_sub = rospy.Subscriber("/ariac/orders", Order, self._on_order, queue_size=100)
        deadline = time.monotonic() + timeout_s        # connected before ~resense: the start waits for it
        while self._orders_sub.get_num_connections() == 0 and time.monotonic() < deadline and not rospy.is_shutdown():
            time.sleep(0.05)
        self._resense_srv = rospy.Service("~resense", Trigger, self._on_resense)
        if self.watch is not None:
            self._watch_timer = rospy.Timer(rospy.Duration(self.config.watch_period_s), self._on_watch)
        return True

    def _on_watch(self, _event: Any) -> None:
        """Continuous sensing, one look (skipped while the KB is being changed)."""
        if self.book is None or not self.watch.due(time.monotonic()) or not self._lock.acquire(blocking=False):
            return
        try:
            self._watch_once(now_s(), now_s() - self.config.watch_period_s)
        except (ActionsError, PlanningError) as error:
            rospy.logwarn_throttle(10.0, "%s: continuous sensing failed: %s", rospy.get_name(), error)
        finally:
            self._lock.release()

    def _watch_once(self, now: float, since: float) -> None:
        sightings = self._bin_sightings(since, timeout_s=0.0)
        box_poses = self.io.box_frames(self.boxes, BOX_FRAME_MAX_AGE_S)
        facts = self.kb.facts("in_bin") + self.kb.facts("filled")
        still = self.io.conveyor_power() == 0.0
        boxes = self.boxes_reader.peek(since, box_poses, self._active_slots_of) if still else None
        confirmed = self.watch.look(now, sightings, self.registry, self.layout.bins, facts, self._excluded,
                                    [(s.box, s.blocks or "") for s in self._strays_in_kb.values()], boxes,
                                    {box: [slot.name for slot in self._active_slots_of(box)] for box in box_poses})
        if any(d.kind in BIN_KINDS for d in confirmed) and sightings is not None:
            added = self.registry.update(sightings, bins_seen=self.layout.bins)
            self._check_pickable(added)
            in_bin = {part: b for part, b in self.registry.in_bin().items() if part not in self._excluded}
            self.kb.update(add_updates(part_knowledge(self.registry.get(n) for n in added))
                           + in_bin_changes(facts, in_bin))
            self._publish_model()
        self.watch.report(confirmed, set(box_poses))

    def _wait_for_boxes(self, timeout_s: float) -> Dict[str, tuple]:
        deadline = time.monotonic() + timeout_s
        while not rospy.is_shutdown():
            names = self.io.known_box_names()
            poses = self.io.box_frames(names, BOX_FRAME_MAX_AGE_S)
            if poses:
                return poses
            if time.monotonic() > deadline:
                break
            time.sleep(0.1)
        raise PopulationError("no shipping_box_<n>_frame in TF: no box on the belt?")

    def _wait_for_bin_sensors(self, timeout_s: float) -> None:
        """Wait (wall s) until every bin camera has sent an image and every bin frame is in TF.

        At start-up, under load, the first images and the static TF can take longer than the
        1 s a later sensing round allows; the first fill must not fail on that.
        """
        deadline = time.monotonic() + timeout_s
        while not rospy.is_shutdown():
            missing = [camera for bin_name, camera in self.bin_cameras.items()
                       if self.io.camera_view(camera, timeout_s=0.0) is None
                       or self.io.frame_pose(f"{bin_name}_frame") is None]
            if not missing:
                return
            if time.monotonic() > deadline:
                raise PopulationError(f"no image or TF frame from {', '.join(missing)} after {timeout_s:.0f} s")
            time.sleep(0.1)

    def _complete_world_state(self, timeout_s: float) -> WorldState:
        """The sensed state once every kind of fact is sensed (wall s; PopulationError naming the
        kinds still missing after ``timeout_s``)."""
        deadline = time.monotonic() + timeout_s
        while True:
            state = self._world_state(now_s())
            missing = unsensed_kinds(state, self.layout.bins)
            if not missing:
                return state
            if time.monotonic() > deadline or rospy.is_shutdown():
                raise PopulationError(f"not sensed after {timeout_s:.0f} s: {', '.join(missing)}")
            time.sleep(0.1)

    def _initial_fill(self, box_poses: Dict[str, tuple], timeout_s: float) -> None:
        self.boxes = sorted(box_poses)
        self.belt = BeltModel.from_box_positions(self.layout, {b: p[0][1] for b, p in box_poses.items()})
        self.book = OrderBook(self.belt.boxes_right_to_left())
        sightings = self._bin_sightings(now_s())
        if sightings is None:
            raise PopulationError("the bin cameras report nothing")
        self.registry.update(sightings, bins_seen=self.layout.bins)
        self._check_pickable(self.registry.records)
        self._publish_model()
        knowledge = (static_knowledge(self.layout, self.belt, self.durations, self.registry.types())
                     + part_knowledge(self.registry.records.values()))
        updates = add_updates(knowledge)
        updates.append(Update(UpdateType.ADD_METRIC, total_time_metric()))
        if not self.kb.update(updates):
            raise PopulationError("the knowledge base rejected the cell's objects and static facts (see its log)")
        if not self._sync([], self._complete_world_state(timeout_s)):
            raise PopulationError("the knowledge base rejected the sensed state (see its log)")
        empty = [box for box in self.boxes if self.boxes_reader.product_counts.get(box) == 0]
        if not self.kb.update([Update(UpdateType.ADD_KNOWLEDGE, Fact("checked", (box,))) for box in empty]):
            raise PopulationError("the knowledge base rejected the boxes' checked facts (see its log)")
        rospy.loginfo("%s: ready, every kind of fact sensed; knowledge base filled: %d stations, %d bins, "
                      "%d boxes (%s), %d belt offsets, %d parts (%s)", rospy.get_name(), len(self.layout.stations),
                      len(self.layout.bins), len(self.boxes),
                      ", ".join(f"{b} at {self.layout.belt_positions[i]}" for b, i in
                                sorted(self.belt.box_start_index.items())),
                      len(self.belt.offsets), len(self.registry.records), ", ".join(
                          f"{sum(1 for r in self.registry.records.values() if r.type == t)} {t}"
                          for t in self.registry.types()))

    # ---- sensing ---------------------------------------------------------------------------

    def _bin_sightings(self, since_s: float, timeout_s: float = CAMERA_TIMEOUT_S) -> Optional[List[PartSighting]]:
        sightings: List[PartSighting] = []
        for bin_name, camera in self.bin_cameras.items():
            view = self.io.camera_view(camera, newer_than_s=since_s, timeout_s=timeout_s)
            frame = self.io.frame_pose(f"{bin_name}_frame")
            if view is None or frame is None:
                return None
            sightings += bin_sightings(bin_name, view, frame)
        return sightings

    def _world_state(self, since_s: float) -> WorldState:
        """Everything the sensors say now (images taken after ``since_s``)."""
        q = self.io.joint_positions()
        station = self.layout.nearest_station(q[0]) if q is not None else None
        gripper = self.io.gripper_state()
        attached = gripper[1] if gripper is not None else None
        held_type = (naming.FAULTY_KIND if self._held_stuck and self._held_type else self._held_type) or None
        if attached and not held_type:
            rospy.logwarn("%s: the gripper holds something of unknown type; holding left as it is",
                          rospy.get_name())
            attached = None
        sightings = self._bin_sightings(since_s)
        sensed_bins = frozenset()
        if sightings is not None:
            new = self.registry.update(sightings, bins_seen=self.layout.bins)
            sensed_bins = frozenset(self.layout.bins)
            if new:
                rospy.loginfo("%s: new parts sensed: %s", rospy.get_name(), ", ".join(new))
                self._check_pickable(new)
                self.kb.update(add_updates(part_knowledge(self.registry.get(n) for n in new)))
            self._publish_model()
        box_poses = self.io.box_frames(self.boxes, BOX_FRAME_MAX_AGE_S)
        power = self.io.conveyor_power()
        offset = self.belt.sensed_offset({b: p[0][1] for b, p in box_poses.items()})
        read = self.boxes_reader.read(since_s, box_poses, power == 0.0, self._active_slots_of)
        return WorldState(
            station=station, gripper_attached=attached, held_type=held_type,
            parts_in_bin={part: bin_name for part, bin_name in self.registry.in_bin().items()
                          if part not in self._excluded}, sensed_bins=sensed_bins,
            registered_parts={n: r.bin for n, r in self.registry.records.items()},
            offset=offset, belt_moving=None if power is None else power != 0.0,
            boxes_on_belt=frozenset(box_poses), filled_slots=read.filled, blocked_slots=read.blocked,
            box_strays=read.strays, drone_ready=True)

    def _current_facts(self) -> List[Fact]:
        return [fact for fact in self.kb.facts("") if fact.predicate in DYNAMIC_PREDICATES]

    def _sync(self, shipped_before: Sequence[str], state: Optional[WorldState] = None) -> bool:
        """Make the KB's dynamic facts say what the sensors say (lock held)."""
        state = state if state is not None else self._world_state(now_s())
        if not self._sync_strays():
            return False
        sensed = sensed_knowledge(state, self.belt, self._active_slots(), self.boxes, shipped_before)
        facts = self._current_facts()
        updates = sensed_updates(facts, sensed)
        updates += self._backward_move_updates(state, {f.args[0] for f in facts if f.predicate == "checked"})
        removed = [str(u.item) for u in updates if u.update_type == UpdateType.REMOVE_KNOWLEDGE]
        added = [str(u.item) for u in updates if u.update_type == UpdateType.ADD_KNOWLEDGE
                 and isinstance(u.item, Fact)]
        ok = self.kb.update(updates)
        if removed or added:
            rospy.loginfo("%s: sensed: %s%s", rospy.get_name(),
                          "removed " + " ".join(removed) + "; " if removed else "",
                          "added " + " ".join(added) if added else "")
        return self._give_up_short_slots() and ok

    def _sync_strays(self) -> bool:
        """Add the stray objects first seen, remove those gone (or changed: kind, slot blocked)."""
        def key(stray: Stray) -> tuple:
            return stray.box, stray.kind, stray.blocks

        now = dict(self.boxes_reader.watch.strays)
        gone = [name for name, old in self._strays_in_kb.items() if name not in now or key(now[name]) != key(old)]
        new = [stray for name, stray in sorted(now.items())
               if name not in self._strays_in_kb or name in gone]
        if not gone and not new:
            return True
        for stray in new:
            if stray.name not in self._strays_in_kb:
                what = "faulty " + stray.type if stray.faulty else stray.type
                where = f"where {stray.blocks} goes" if stray.blocks else "on no slot"
                rospy.logwarn("%s: %s in %s is a stray (%s at [%.3f, %.3f], %s): it is taken out before the box "
                              "ships", rospy.get_name(), what, stray.box, stray.name, stray.xyz[0], stray.xyz[1], where)
        updates = removal_updates(Instance("stray", name) for name in gone)
        updates += add_updates(stray_knowledge(new))
        ok = self.kb.update(updates)
        for name in gone:
            del self._strays_in_kb[name]
        self._strays_in_kb.update({stray.name: stray for stray in new})
        self._publish_model()
        self._refresh_can_place()
        return ok

    def _backward_move_updates(self, state: WorldState, checked: Set[str]) -> List[Update]:
        """Allow or forbid moves of the belt back (see the class docstring)."""
        if state.boxes_on_belt is None or not state.box_strays:
            return []
        open_by_box: Dict[str, int] = {}
        for slot in self._active_slots():
            if state.filled_slots.get(slot.name) is False:
                open_by_box[slot.box] = open_by_box.get(slot.box, 0) + 1
        strays_by_box = {box: len(names) for box, names in state.box_strays.items()}
        needed = needs_backward_moves(self.belt, state.offset, state.boxes_on_belt, strays_by_box, open_by_box,
                                      [box for box in state.boxes_on_belt if box not in checked])
        if needed == self._backward_allowed:
            return []
        self._backward_allowed = needed
        rospy.loginfo("%s: the belt may %s move back", rospy.get_name(), "now" if needed else "no longer")
        kind = UpdateType.ADD_KNOWLEDGE if needed else UpdateType.REMOVE_KNOWLEDGE
        return [Update(kind, fact) for fact in backward_moves(self.belt)]

    def _resense_boxes(self, boxes: Sequence[str]) -> bool:
        """Read what lies in ``boxes`` against their slots now (an order update: the products put in
        before it fill the new slots they fit and are strays otherwise; lock held)."""
        # the update re-made the boxes' slots, and the KB dropped the facts naming them (stray_blocks)
        self.kb.update(add_updates(stray_knowledge(s for s in self._strays_in_kb.values() if s.box in boxes)))
        box_poses = self.io.box_frames(boxes, BOX_FRAME_MAX_AGE_S)
        read = self.boxes_reader.read(now_s(), box_poses, self.io.conveyor_power() == 0.0, self._active_slots_of)
        if not read.strays:
            return True                         # sensors silent: the next re-sense reads them
        if not self._sync_strays():
            return False
        state = WorldState(filled_slots=read.filled, blocked_slots=read.blocked, box_strays=read.strays)
        sensed = sensed_knowledge(state, self.belt, self._active_slots(), self.boxes)
        return self.kb.update(sensed_updates(self._current_facts(), sensed))

    def _active_slots_of(self, box: str) -> List[Slot]:
        """The slots of ``box`` that are not given up (lock held)."""
        return [slot for slot in self.book.slots_of_box(box) if slot.name not in self._given_up]

    def _active_slots(self) -> List[Slot]:
        """The orders' slots that are not given up (lock held)."""
        return [slot for slot in self.book.slots() if slot.name not in self._given_up]

    def _give_up_short_slots(self) -> bool:
        """Give up the slots no good part is left for and those a stuck product occupies (see the
        class docstring and ``box_contents``); a stray on one lies on no slot from then on (lock held)."""
        facts = self._current_facts()
        supply = good_supply(self.registry.records.items(), self._excluded, facts, self._strays_in_kb.values())
        empty = {fact.args[0] for fact in facts if fact.predicate == "slot_empty"}
        empty |= {stray.blocks for stray in self._strays_in_kb.values() if stray.blocks}
        filled = {slot.name for slot in self._active_slots() if slot.name not in empty}
        shipped = {fact.args[0] for fact in facts if fact.predicate == "shipped"}
        lost_names = self.boxes_reader.watch.lost_slots()
        lost = [slot for slot in self._active_slots() if slot.name in lost_names and slot.box not in shipped]
        self._given_up.update((slot.name, slot) for slot in lost)
        short = short_slots(self._active_slots(), filled, supply, self.belt.boxes_right_to_left(), shipped)
        if not short and not lost:
            return True
        self._given_up.update((slot.name, slot) for slot in short)
        for slot in lost:
            rospy.logwarn("%s: a product no pick can lift (lying over) is where %s goes (%s, %s): the slot is given "
                          "up, the box ships with it", rospy.get_name(), slot.name, slot.shipment_type, slot.box)
        for slot in short:
            rospy.logwarn("%s: insufficient products: no good %s left for %s (%s, %s): given up, the box "
                          "ships without it", rospy.get_name(), slot.type, slot.name, slot.shipment_type, slot.box)
        names = [slot.name for slot in short + lost]
        loose, loose_facts = loosen_strays(self._strays_in_kb, names)
        self._strays_in_kb.update(loose)        # and in the watch, should a sync come before the next reading
        self.boxes_reader.watch.strays.update(loosen_strays(self.boxes_reader.watch.strays, names)[0])
        updates = removal_updates(Instance("slot", name) for name in names) + loose_facts
        for box in sorted({slot.box for slot in short + lost}):
            still_open = sum(1 for s in self._active_slots() if s.box == box and s.name not in filled)
            updates.append(Update(UpdateType.ADD_KNOWLEDGE, FunctionValue("unfilled", (box,), float(still_open))))
        return self.kb.update(updates)

    def _check_pickable(self, names: Sequence[str]) -> None:
        """Exclude the parts no grasp or rail shift of their bin's station reaches (reported once)."""
        for name in names:
            record = self.registry.get(name)
            if record is None or name in self._excluded:
                continue
            problem = pick_problem(record.bin, (record.xyz, record.quat), record.type)
            if problem is not None:
                self._excluded.add(name)
                rospy.logwarn("%s: %s cannot be picked by any grasp or rail position (%s): left out of every "
                              "problem, another part of its type is used", rospy.get_name(), name, problem)

    def _on_excluded(self, msg: String) -> None:
        names = set(msg.data.split())
        with self._lock:
            new, self._excluded = sorted(names - self._excluded), self._excluded | names
        for name in new:
            rospy.logwarn("%s: %s cannot be picked by any grasp or rail position: left out of every next "
                          "problem (another part of its type is used)", rospy.get_name(), name)

    def _on_excluded_places(self, msg: String) -> None:
        with self._lock:
            added = self._exclusions.set_places(parse_lines(msg.data, 3), [w[0] for w in parse_lines(msg.data, 1)])
            self._refresh_can_place()
        for words in added:
            rospy.logwarn("%s: %s", rospy.get_name(), describe_place_exclusion(words))

    def _on_excluded_take_outs(self, msg: String) -> None:
        with self._lock:
            added = self._exclusions.add_take_outs(parse_lines(msg.data, 4))
            self._refresh_can_place()
        for words in added:
            rospy.logwarn("%s: %s", rospy.get_name(), describe_take_out_exclusion(words))

    def _refresh_can_place(self) -> None:
        """Withdraw the ``can_place`` facts of the exclusions now, give back the others (lock held)."""
        if self.belt is None:
            return
        removed, restored = self._exclusions.changes(self._strays_in_kb)
        updates = [Update(UpdateType.REMOVE_KNOWLEDGE, fact) for fact in removed]
        updates += [Update(UpdateType.ADD_KNOWLEDGE, fact) for fact in restored]
        if updates and not self.kb.update(updates):
            rospy.logerr("%s: the knowledge base rejected the place exclusions", rospy.get_name())

    def _on_resense(self, _request: Any) -> TriggerResponse:
        try:
            with self._lock:
                if self._held_type and len(self._exclusions.places) >= STUCK_AFTER_PLACES and not self._held_stuck:
                    self._held_stuck = True
                    rospy.logwarn("%s: the held %s could not be placed from %d places: the knowledge base calls it "
                                  "faulty, so the plan discards it", rospy.get_name(), self._held_type,
                                  len(self._exclusions.places))
                ok = self._sync([])
                if self.watch is not None:
                    self.watch.confirmer.forget()      # the KB says what the sensors say now
        except (ActionsError, PlanningError) as error:
            rospy.logerr("%s: re-sensing failed: %s", rospy.get_name(), error)
            return TriggerResponse(success=False, message=str(error))
        return TriggerResponse(success=ok, message="knowledge base re-sensed" if ok else
                               "the knowledge base rejected the sensed facts (see its log)")

    def _on_held_type(self, msg: String) -> None:
        self._held_stuck, self._held_type = self._held_stuck and msg.data.strip() == self._held_type, msg.data.strip()

    def _publish_model(self) -> None:
        """Publish the parts, slots and boxes as they are now (lock held)."""
        shipments = {box: shipment for shipment, box in self.book.box_of_shipment.items()} if self.book else {}
        boxes = {box: BoxInfo(box, shipments.get(box, ""), self.layout.belt_positions[index])
                 for box, index in self.belt.box_start_index.items()} if self.belt else {}
        model = WorldModel(parts=self.registry.records, slots={s.name: s for s in self.book.slots()} if self.book
                           else {}, boxes=boxes,
                           belt_offsets=tuple(naming.offset_name(k) for k in self.belt.offsets) if self.belt else (),
                           strays=dict(self._strays_in_kb))
        self._model_pub.publish(cell_model_msg(model))

    # ---- orders ------------------------------------------------------------------------------

    def _on_order(self, msg: Order) -> None:
        spec = order_spec_of(msg)
        with self._lock:
            if any(seen.order_id == spec.order_id for seen in self.orders_seen):
                return          # sent again to a connection made as it was announced (ids are unique)
            rospy.loginfo("%s: order %s: %s", rospy.get_name(), spec.order_id, "; ".join(
                f"{s.shipment_type}: {len(s.products)} products" for s in spec.shipments))
            self._pending.append(spec)
            self.orders_seen.append(spec)
            if self._batch_timer is None:
                self._batch_timer = threading.Timer(0.0, self._take_orders_after_batch)
                self._batch_timer.daemon = True
                self._batch_timer.start()

    def _take_orders_after_batch(self) -> None:
        start = now_s()
        while not rospy.is_shutdown() and now_s() - start < self.config.order_batch_s:
            time.sleep(0.01)
        with self._lock:
            orders, self._pending = self._pending, []
            self._batch_timer = None
            try:
                self._take_orders(orders)
            except (ActionsError, PlanningError) as error:
                rospy.logerr("%s: orders %s not taken: %s", rospy.get_name(),
                             ", ".join(o.order_id for o in orders), error)

    def _take_orders(self, orders: Sequence[OrderSpec]) -> None:
        shipped = [b for b in self.boxes if b not in self.io.box_frames(self.boxes, BOX_FRAME_MAX_AGE_S)]
        added: List[Slot] = []
        removed: List[Slot] = []
        for order in orders:
            new, old = self.book.add_order(order, shipped)
            added = [s for s in added if s.name not in {o.name for o in old}] + new
            removed += old
        if self.book.unassigned:
            rospy.logwarn("%s: no free box for %s", rospy.get_name(), ", ".join(self.book.unassigned))
        for slot in (s for s in self.book.turned_upright if s in added):
            rospy.logwarn("%s: %s", rospy.get_name(), upright_note(slot))
        self._publish_model()
        knowledge = order_knowledge(added)
        updates = removal_updates(Instance("slot", s.name) for s in removed)
        updates += add_updates(KnowledgeSet(knowledge.instances, knowledge.facts))
        if not self.kb.update(updates):
            raise PopulationError("the knowledge base rejected the slots (see its log)")
        state = WorldState(filled_slots={s.name: False for s in added})
        sensed = sensed_knowledge(state, self.belt, self._active_slots(), self.boxes)
        boxes = {s.box for s in added} | {s.box for s in removed}
        updates = [u for u in sensed_updates(self._current_facts(), sensed)
                   if not isinstance(u.item, FunctionValue) or (u.item.args and u.item.args[0] in boxes)]
        updates += [Update(UpdateType.ADD_GOAL, goal) for goal in knowledge.goals]
        if not self.kb.update(updates):
            raise PopulationError("the knowledge base rejected the orders' goals (see its log)")
        if not self._give_up_short_slots():
            raise PopulationError("the knowledge base rejected giving up slots (see its log)")
        holding_products = sorted({s.box for s in added if self.boxes_reader.product_counts.get(s.box, 0) > 0})
        if holding_products and not self._resense_boxes(holding_products):
            raise PopulationError("the knowledge base rejected the boxes' contents (see its log)")
        rospy.loginfo("%s: %d slot(s) and %d goal(s) added for %s (boxes: %s)", rospy.get_name(), len(added),
                      len(knowledge.goals), ", ".join(o.order_id for o in orders),
                      ", ".join(f"{b} <- {s}" for s, b in self.book.box_of_shipment.items()))


def main() -> None:
    """Entry point (scripts/knowledge_population): exit 1 on a bad configuration or setup."""
    init_rospy("knowledge_population")
    try:
        config = KnowledgePopulationConfig.from_params(rospy.get_param)
        started = time.monotonic()
        facts, cached = kinematic_facts(NOMINAL_PART, config.cache_dir())
        layout, durations = build_cell_model(load_duration_model(config.duration_model_path), facts)
        rospy.loginfo("%s: cell model from the kinematics in %.1f s (%s)", rospy.get_name(),
                      time.monotonic() - started, f"read from {cached.path}" if cached.hit
                      else f"computed, kept in {cached.path}" if cached.path and not cached.write_error
                      else "computed")
        if cached.write_error:
            rospy.logwarn("%s: cannot keep the kinematics' facts: %s", rospy.get_name(), cached.write_error)
        node = KnowledgePopulationNode(config, layout, durations)
    except (ParamError, ActionsError, PlanningError, OSError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not node.setup(config.setup_timeout_s):
        rospy.logfatal("%s: setup failed", rospy.get_name())
        sys.exit(1)
    rospy.spin()
