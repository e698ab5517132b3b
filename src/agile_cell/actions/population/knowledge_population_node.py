"""The ``/knowledge_population`` node: fills ``/rosplan_knowledge_base`` from the cell's sensors and orders."""
from __future__ import annotations

import sys
import threading
import time
from typing import Any, List, Optional

import rospy
from std_msgs.msg import String
from std_srvs.srv import Trigger, TriggerResponse

from agile_cell.actions.cell_io import now_s
from agile_cell.actions.cell_model import CellLayout, Durations
from agile_cell.actions.errors import ActionsError
from agile_cell.actions.messages import cell_model_msg, order_spec_of
from agile_cell.actions.model_source import pick_problem
from agile_cell.actions.population import orders_intake, reports
from agile_cell.actions.population.config import KnowledgePopulationConfig
from agile_cell.actions.population.exclusions import describe_place_exclusion, describe_take_out_exclusion, parse_lines
from agile_cell.actions.population.knowledge import WorldState, unsensed_kinds
from agile_cell.actions.population.policy import Event, Level
from agile_cell.actions.population.populator import Populator
from agile_cell.actions.population.sensors import PopulationSensors, wait_for
from agile_cell.actions.population.world_watch import WorldWatch
from agile_cell.actions.world_model import (CELL_MODEL_TOPIC, EXCLUDED_PARTS_TOPIC, EXCLUDED_PLACES_TOPIC,
                                            EXCLUDED_TAKE_OUTS_TOPIC, HELD_TYPE_TOPIC)
from agile_cell.msg import CellModel
from osrf_gear.msg import Order
from agile_cell.params import ParamError
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.ros.kb_client import KbClient
from agile_cell.node_init import init_rospy

_LOG = {Level.INFO: rospy.loginfo, Level.WARNING: rospy.logwarn, Level.ERROR: rospy.logerr}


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

    The reads and updates are :class:`~agile_cell.actions.population.populator.Populator`'s; strays, moves of the
    belt back, slots given up, a held part no place takes and parts no pick reaches are decided by
    :mod:`~agile_cell.actions.population.policy`. This node wires them to ROS and logs what they report.
    """
    def __init__(self, config: KnowledgePopulationConfig, layout: CellLayout, durations: Durations) -> None:
        self.config = config
        self.layout = layout
        self.sensors = PopulationSensors(layout)
        self.io = self.sensors.io
        self.kb = KbClient(config.knowledge_base)
        self._model_pub = rospy.Publisher(CELL_MODEL_TOPIC, CellModel, queue_size=1, latch=True)
        self.populator = Populator(
            layout, durations, self.sensors, self.kb, publish=lambda model: self._model_pub.publish(
                cell_model_msg(model)), report=self._log, clock=now_s,
            pick_problem=lambda record: pick_problem(record.bin, (record.xyz, record.quat), record.type))
        self.policy = self.populator.policy
        self._lock = threading.RLock()
        self._orders = orders_intake.OrderBatch()
        self._batch_timer: Optional[threading.Timer] = None
        self._orders_sub: Optional[rospy.Subscriber] = None
        self._resense_srv: Optional[rospy.Service] = None
        self._subs = [rospy.Subscriber(HELD_TYPE_TOPIC, String, lambda m: self.policy.on_held_type(m.data),
                                       queue_size=1),
                      rospy.Subscriber(EXCLUDED_PARTS_TOPIC, String, self._on_excluded, queue_size=10),
                      rospy.Subscriber(EXCLUDED_PLACES_TOPIC, String, self._on_excluded_places, queue_size=10),
                      rospy.Subscriber(EXCLUDED_TAKE_OUTS_TOPIC, String, self._on_excluded_take_outs, queue_size=10)]
        self.watch = (WorldWatch(config.watch_confirm_s, config.plan_topic, running=self.sensors.boxes.running)
                      if config.watch_period_s > 0 else None)
        self._watch_timer: Optional[rospy.Timer] = None

    @staticmethod
    def _log(event: Event) -> None:
        _LOG[event.level]("%s: %s", rospy.get_name(), event.message())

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
            boxes = self.sensors.wait_for_boxes(timeout_s)
            self.sensors.wait_for_bin_sensors(timeout_s)
            with self._lock:
                self.populator.fill_static(boxes)
                self.populator.fill_sensed(self._complete_world_state(timeout_s))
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

    def _complete_world_state(self, timeout_s: float) -> WorldState:
        """The sensed state once every kind of fact is sensed (wall s; PopulationError naming the
        kinds still missing after ``timeout_s``)."""
        last: List[WorldState] = []

        def complete() -> Optional[WorldState]:
            last[:] = [self.populator.world_state(now_s())]
            return None if unsensed_kinds(last[0], self.layout.bins) else last[0]
        return wait_for(complete, timeout_s, lambda: f"not sensed after {timeout_s:.0f} s: "
                        f"{', '.join(unsensed_kinds(last[0], self.layout.bins))}")

    # ---- callbacks -----------------------------------------------------------------------

    def _on_watch(self, _event: Any) -> None:
        """Continuous sensing, one look (skipped while the KB is being changed)."""
        if self.populator.book is None or not self.watch.due(time.monotonic()) \
                or not self._lock.acquire(blocking=False):
            return
        try:
            self.populator.watch_once(self.watch, now_s(), now_s() - self.config.watch_period_s)
        except (ActionsError, PlanningError) as error:
            rospy.logwarn_throttle(10.0, "%s: continuous sensing failed: %s", rospy.get_name(), error)
        finally:
            self._lock.release()

    def _on_excluded(self, msg: String) -> None:
        with self._lock:
            self.populator.exclude(msg.data.split())

    def _on_excluded_places(self, msg: String) -> None:
        with self._lock:
            added = self.policy.places.set_places(parse_lines(msg.data, 3), [w[0] for w in parse_lines(msg.data, 1)])
            self.populator.refresh_can_place()
        for words in added:
            rospy.logwarn("%s: %s", rospy.get_name(), describe_place_exclusion(words))

    def _on_excluded_take_outs(self, msg: String) -> None:
        with self._lock:
            added = self.policy.places.add_take_outs(parse_lines(msg.data, 4))
            self.populator.refresh_can_place()
        for words in added:
            rospy.logwarn("%s: %s", rospy.get_name(), describe_take_out_exclusion(words))

    def _on_resense(self, _request: Any) -> TriggerResponse:
        try:
            with self._lock:
                ok = self.populator.resense()
                if self.watch is not None:
                    self.watch.confirmer.forget()      # the KB says what the sensors say now
        except (ActionsError, PlanningError) as error:
            rospy.logerr("%s: re-sensing failed: %s", rospy.get_name(), error)
            return TriggerResponse(success=False, message=str(error))
        return TriggerResponse(success=ok, message="knowledge base re-sensed" if ok else
                               "the knowledge base rejected the sensed facts (see its log)")

    def _on_order(self, msg: Order) -> None:
        spec = order_spec_of(msg)
        with self._lock:
            if not self._orders.add(spec):
                return
            rospy.loginfo("%s: %s", rospy.get_name(), orders_intake.order_line(spec))
            if self._batch_timer is None:
                self._batch_timer = threading.Timer(0.0, self._take_orders_after_batch)
                self._batch_timer.daemon = True
                self._batch_timer.start()

    def _take_orders_after_batch(self) -> None:
        start = now_s()
        while not rospy.is_shutdown() and now_s() - start < self.config.order_batch_s:
            time.sleep(0.01)
        with self._lock:
            orders = self._orders.take()
            self._batch_timer = None
            try:
                self.populator.take_orders(orders)
            except (ActionsError, PlanningError) as error:
                rospy.logerr("%s: orders %s not taken: %s", rospy.get_name(),
                             ", ".join(o.order_id for o in orders), error)


def main() -> None:
    """Entry point (scripts/knowledge_population): exit 1 on a bad configuration or setup."""
    init_rospy("knowledge_population")
    try:
        config = KnowledgePopulationConfig.from_params(rospy.get_param)
        model = reports.load_cell_model(config)
        rospy.loginfo("%s: %s", rospy.get_name(), model.line())
        if model.cached.write_error:
            rospy.logwarn("%s: cannot keep the kinematics' facts: %s", rospy.get_name(), model.cached.write_error)
        node = KnowledgePopulationNode(config, model.layout, model.durations)
    except (ParamError, ActionsError, PlanningError, OSError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not node.setup(config.setup_timeout_s):
        rospy.logfatal("%s: setup failed", rospy.get_name())
        sys.exit(1)
    rospy.spin()
