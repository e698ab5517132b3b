"""``/cell_actions``: the action interfaces of the cell in one process.

One :class:`~agile_cell.planning.ros.action_interface.ActionInterface` serves ``ur_move``,
``ur_pick``, ``ur_place``, ``shippingbox_move``, ``ship_box`` and the repair operators
``ur_take_out``, ``ur_clear_slot``, ``ur_discard``, ``qc_check`` (the base applies the PDDL
effects to the knowledge base and publishes the feedback); each dispatch runs the handler of its
operator. One process, so that a failure can halt the other running actions at safe points and
have the world re-sensed before anyone reports (see :mod:`agile_cell.actions.interfaces.coordination`).
"""
from __future__ import annotations

import contextlib
import sys
import time
from typing import Dict

import rospy
from std_srvs.srv import Trigger

from agile_cell.actions.interfaces import lookahead
from agile_cell.actions.interfaces.action_base import ActionHandler, SharedCell
from agile_cell.actions.interfaces.cell_actions_config import CellActionsConfig, dispatcher_timeouts
from agile_cell.actions.cell_io import CellIO
from agile_cell.actions.interfaces.coordination import HaltCoordinator
from agile_cell.actions.errors import ActionCancelled, ActionFailure, ActionsError
from agile_cell.actions.model_source import layout_only
from agile_cell.actions.box_checks import quality_control_sensors
from agile_cell.actions.interfaces.qc_check import QcCheck
from agile_cell.actions.interfaces.ship_box import ShipBox
from agile_cell.actions.interfaces.shippingbox_move import ShippingboxMove
from agile_cell.actions.interfaces.ur_discard import UrDiscard
from agile_cell.actions.interfaces.ur_move import UrMove
from agile_cell.actions.interfaces.ur_pick import UrPick
from agile_cell.actions.interfaces.ur_place import UrPlace
from agile_cell.actions.interfaces.ur_take_out import UrTakeOut
from agile_cell.kinematics.grasp import MotionError
from agile_cell.params import ParamError
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.outcomes import ActionStatus
from agile_cell.planning.ros.action_interface import (ActionInterface, ActionInterfaceConfig, ActionOutcome,
                                                      DispatchedAction)
from agile_cell.node_init import init_rospy

HANDLERS = (UrMove, UrPick, UrPlace, ShippingboxMove, ShipBox, UrTakeOut, UrDiscard, QcCheck)
HALTED_REPORT_DELAY_S = 0.3     # wall s a halted action waits so that the failed one reports first
OPERATORS = tuple(operator for h in HANDLERS for operator in h.operators())


class CellActionsNode(ActionInterface):
    """Executes the cell's operators through the GEAR-like interface only (topics, services, TF).

    Each handler detects its own failure and the dispatcher gets ACTION_FAILED with the reason:
    ``ur_move`` (no path, rail not at the station), ``ur_pick`` (part not seen near its
    registered pose, not attached after the descent, lost during the lift), ``ur_place`` (no
    part held, dropped in transit, not released, not within 3 cm of the slot), ``shippingbox_move``
    (target break beam silent for planned x 1.5 + 3 s, overshoot), ``ship_box`` (drone not
    ready, refused, box still there), ``ur_take_out`` / ``ur_clear_slot`` (stray not seen, no motion:
    excluded, not attached, lost), ``ur_discard`` (nothing held, not released), ``qc_check`` (no
    sensor over the box, no image even after waiting out a blackout, faulty products). A silent
    camera (sensor blackout) fails no pick or take-out: the registered pose is used. Then every
    running action halts at a safe point, the last one calls ``~resense_service`` and only then do they report.

    ROS Parameters (besides the base's ~knowledge_base and feedback/dispatch topics):
        * **~resense_service** (str, "/knowledge_population/resense"): std_srvs/Trigger.
        * **~resense_timeout_s** (float, 10): wall s to wait for it.
        * **~setup_timeout_s** (float, 120): wall s to wait for the KB, the cell and that service.
        * **~plan_dispatcher** (str, "/rosplan_plan_dispatcher"): whose per-action timeout parameters
          bound an action's own waits (a qc_check waiting out a sensor blackout).
        * **~max_blackout_s** (float, 90; GEAR's samples black out for 50 s, its qual2b for 70 s): the
          longest sensor blackout a qc_check waits out (see ``actions.sensor_silence``).

    Topics and services of the cell: see :class:`~agile_cell.actions.cell_io.CellIO`.
    ROS Subscribers: /knowledge_population/cell_model (agile_cell/CellModel, latched): the
    registered parts, the slots' poses in their boxes, the boxes' shipments.

    ROS Publishers: **/cell_actions/held_type** (std_msgs/String, latched): the type the gripper
    holds after a confirmed pick, '' for none (the population reads it when it re-senses);
    **/cell_actions/excluded_parts** (std_msgs/String, latched): the names (space separated) of
    every part a ur_pick found unreachable by any grasp or rail position (the population leaves
    them out of ``in_bin``, so a pick that failed for a geometric reason is never planned again);
    **/cell_actions/excluded_places** (std_msgs/String, latched): ``station box offset`` per line, the
    places found impossible for the part held now ('' once another part or none is held);
    **/cell_actions/excluded_take_outs** (std_msgs/String, latched): ``stray station box offset`` per
    line, every take-out found impossible so far; **/cell_actions/motion_search** (std_msgs/Bool,
    latched): true while an arm action waits for its motion (a search, or a prefetch still
    running): the cell paces that wall time as the planner's (``search_signal``).
    """

    PDDL_ACTION_NAMES = OPERATORS

    def __init__(self, config: CellActionsConfig) -> None:
        base = ActionInterfaceConfig.from_params(rospy.get_param, default_names=OPERATORS)
        super().__init__(base)
        self.cell_config = config
        layout = layout_only()
        self.io = CellIO(cameras=[f"logical_camera_{b}" for b in layout.bins]
                         + [f"logical_camera_belt_{p}" for p in layout.belt_positions],
                         beam_positions=layout.belt_positions, quality_control=quality_control_sensors())
        self.cell = SharedCell(self.io, layout, timeouts=dispatcher_timeouts(config.plan_dispatcher, rospy.get_param),
                               max_blackout_s=config.max_blackout_s)
        self.cell.set_lookahead(lookahead.next_arm_action_planner(self.cell))
        self.handlers: Dict[str, ActionHandler] = {}
        for handler_class in HANDLERS:
            handler = handler_class(self.cell)
            self.handlers.update({operator: handler for operator in handler_class.operators()})
        self._resense_proxy = rospy.ServiceProxy(config.resense_service, Trigger)
        self.coordinator = HaltCoordinator(self._resense, log=lambda text: rospy.loginfo(
            "%s: %s", rospy.get_name(), text))
        self.cell.set_held(None)

    def setup(self, timeout_s: float) -> bool:
        """The base's setup, then the cell's interface and the re-sense service."""
        if not super().setup(timeout_s):
            return False
        ok, missing = self.io.wait_for_cell(timeout_s)
        if not ok:
            rospy.logerr("%s: %s not available after %.0f s", rospy.get_name(), missing, timeout_s)
            return False
        try:
            self._resense_proxy.wait_for_service(timeout_s)
        except rospy.ROSException:
            rospy.logerr("%s: %s not available after %.0f s", rospy.get_name(),
                         self.cell_config.resense_service, timeout_s)
            return False
        return True

    def _resense(self) -> bool:
        try:
            self._resense_proxy.wait_for_service(self.cell_config.resense_timeout_s)
            response = self._resense_proxy()
        except (rospy.ServiceException, rospy.ROSException) as error:
            rospy.logerr("%s: %s failed: %s", rospy.get_name(), self.cell_config.resense_service, error)
            return False
        if not response.success:
            rospy.logerr("%s: re-sensing refused: %s", rospy.get_name(), response.message)
        return bool(response.success)

    def execute(self, action: DispatchedAction) -> ActionOutcome:
        key = (action.plan_id, action.action_id)
        handler = self.handlers[action.name]
        self.coordinator.begin(key, action.signature())
        started = time.monotonic()
        rospy.loginfo("%s: [%d] %s planned %.2f s", rospy.get_name(), action.action_id, action.signature(),
                      action.duration_s)

        def should_stop() -> bool:
            return self.cancelled(action.action_id, action.plan_id) or self.coordinator.halted()

        status, message = ActionStatus.FAILED, ""
        try:
            with self.cell.box_work(action.args[-2]) if handler.WORKS_IN_BOX else contextlib.nullcontext():
                message = handler.run(action, should_stop)
            status = ActionStatus.SUCCEEDED
        except ActionCancelled as stop:
            status = ActionStatus.HALTED
            message = f"halted ({self.coordinator.reason or 'cancelled'}): {stop}"
        except (ActionFailure, MotionError) as error:
            message = str(error)
            rospy.logwarn("%s: [%d] %s FAILED: %s", rospy.get_name(), action.action_id, action.signature(),
                          message)
            self.coordinator.request_halt(f"{action.signature()} failed: {message}")
        except (ActionsError, rospy.ROSException) as error:
            message = f"{type(error).__name__}: {error}"
            self.coordinator.request_halt(f"{action.signature()} failed: {message}")
        completed = status is ActionStatus.SUCCEEDED        # the handler did what it was dispatched to do
        if completed and self.cancelled(action.action_id, action.plan_id):
            status = ActionStatus.FAILED
            message = "cancelled after it completed"
        succeeded = status is ActionStatus.SUCCEEDED
        if completed and (not succeeded or self.coordinator.halted()):
            # reported failed, but done: the KB says so before the world is re-sensed (in a sensor
            # blackout the re-sense cannot see the box it filled, and would leave the slot unknown)
            self.apply_end_effects(action)
        allowed = self.coordinator.end(key, succeeded)
        if status in (ActionStatus.SUCCEEDED, ActionStatus.HALTED) and not allowed:
            # let the action whose failure caused the halt report first: the dispatcher and the
            # planning loop then name the real reason
            time.sleep(HALTED_REPORT_DELAY_S)
        if succeeded and not allowed:
            return ActionOutcome.failed(f"completed, but reported as halted: {message}")
        if succeeded:
            rospy.loginfo("%s: [%d] %s done: %s (%.2f wall s)", rospy.get_name(), action.action_id,
                          action.name, message, time.monotonic() - started)
        return ActionOutcome(status, message)


def main() -> None:
    """Entry point (scripts/cell_actions)."""
    init_rospy("cell_actions")
    try:
        config = CellActionsConfig.from_params(rospy.get_param)
        node = CellActionsNode(config)
    except (ParamError, ActionsError, PlanningError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not node.setup(config.setup_timeout_s):
        rospy.logfatal("%s: setup failed", rospy.get_name())
        sys.exit(1)
    node.spin()
