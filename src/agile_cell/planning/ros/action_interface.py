"""Base class of PDDL action interfaces (ROSPlan's RPActionInterface, in Python): subclass, implement execute."""
from __future__ import annotations

import sys
import threading
import traceback
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Set, Tuple, Type, Union

import rospy
from diagnostic_msgs.msg import KeyValue

from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from rosplan_knowledge_msgs.msg import DomainOperator
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.knowledge import Fact, Update
from agile_cell.planning.outcomes import ActionStatus
from agile_cell.planning.pddl.model import Atom, FluentRef, Not
from agile_cell.planning.ros.action_interface_config import ActionInterfaceConfig
from agile_cell.planning.ros.kb_client import KbClient, KnowledgeBaseCallError
from agile_cell.planning.ros.operator_grounding import (
    GroundingError, GroundOperator, bind_arguments, effect_updates, ground_operator, operator_labels,
    restore_updates, touched_facts, touched_fluents)
from agile_cell.planning.ros.plan_msgs import CANCEL_ACTION
from agile_cell.node_init import init_rospy

#: How long a worker waits for the feedback topic to have a subscriber before publishing anyway.
FEEDBACK_CONNECTION_WAIT_S = 2.0


@dataclass(frozen=True)
class DispatchedAction:
    """One dispatched action as ``execute`` sees it.

    Attributes:
        action_id: the plan's action id (ActionDispatch.action_id).
        plan_id: the plan's id (set by the parsing interface; 0 from ROSPlan's parsers).
        name: the operator name, lowercase.
        parameters: operator parameter label (no ``?``) -> object, e.g. ``{"v": "kenny", "to": "wp1"}``.
        args: the objects in the operator's parameter order.
        duration_s: the planned duration.
        dispatch_time_s: the planned start, seconds from the plan start.
    """
    action_id: int
    plan_id: int
    name: str
    parameters: Dict[str, str]
    args: Tuple[str, ...]
    duration_s: float
    dispatch_time_s: float

    def signature(self) -> str:
        return "(" + " ".join((self.name,) + self.args) + ")"


@dataclass(frozen=True)
class ActionOutcome:
    """The result of ``execute``: a status and a message for people (sent in the FAILED feedback)."""
    status: ActionStatus
    message: str = ""

    @property
    def success(self) -> bool:
        return self.status is ActionStatus.SUCCEEDED

    @classmethod
    def of(cls, success: bool, message: str = "") -> "ActionOutcome":
        """SUCCEEDED or FAILED."""
        return cls(ActionStatus.SUCCEEDED if success else ActionStatus.FAILED, message)

    @classmethod
    def succeeded(cls, message: str = "") -> "ActionOutcome":
        return cls(ActionStatus.SUCCEEDED, message)

    @classmethod
    def failed(cls, message: str) -> "ActionOutcome":
        return cls(ActionStatus.FAILED, message)


@dataclass
class _StartRecord:
    applied: List[Update]
    facts_before: Dict[Fact, bool]
    fluents_before: Dict[FluentRef, Optional[float]]


class ActionInterface:
    """Executes dispatched PDDL actions and keeps the knowledge base in step, like ROSPlan's RPActionInterface.

    Subclass it and implement ``execute(action) -> ActionOutcome`` (or bool). For each dispatch of an
    operator it serves (name compared case-insensitively, parameters bound by key to the operator's
    labels from ``domain/operator_details``) the base, in a worker thread of its own (concurrent
    dispatches of one operator are allowed):

    1. publishes ACTION_ENABLED (1);
    2. applies the at-start effects with one ``update_array``: deletes, then adds, then numeric effects
       (assign/increase/decrease/scale-up/scale-down, right-hand sides evaluated on the KB's current
       fluent values, ``?duration`` = the dispatched duration); effects on sensed predicates
       (``update_sensed_predicates``) are skipped;
    3. calls ``execute(action)``; it blocks as long as the action runs and should return early (any
       outcome) once ``cancelled(action.action_id)`` is True;
    4. on success applies the at-end effects the same way and publishes ACTION_SUCCEEDED_TO_GOAL_STATE
       (2); on failure publishes ACTION_FAILED (10) with the message in ``information`` (key
       ``message``) and applies nothing more (at-start effects stay: whoever owns the sensors re-senses
       the world; a simulation may call ``restore_start_state``); when cancelled it applies nothing
       and publishes ACTION_FAILED with message ``cancelled`` (ROSPlan sends nothing: the dispatcher
       uses it to know the action stopped). An ``execute`` whose action completed although it is
       reported failed (a cancel that came too late to stop it) calls :meth:`apply_end_effects`.

    A dispatch whose parameters do not bind, or whose effects the KB rejects, gets ACTION_FAILED with
    the reason. ``execute`` raising an exception counts as a failure (logged with its traceback).

    Minimal subclass::

        class GotoWaypointInterface(ActionInterface):
            PDDL_ACTION_NAMES = ("goto_waypoint",)

            def execute(self, action):
                ok = self.robot.go_to(action.parameters["to"])
                return ActionOutcome.of(ok, "" if ok else "move_base aborted the goal")

        if __name__ == "__main__":
            run_action_interface(GotoWaypointInterface, "rosplan_interface_goto_waypoint")

    ROS Parameters:
        * **~pddl_action_name** (str): the operator served; **~pddl_action_names** (list of str) for
          several; default: the class attribute PDDL_ACTION_NAMES.
        * **~knowledge_base** (str, "rosplan_knowledge_base"): name of the KB node.
        * **~action_dispatch_topic** (str, "/rosplan_plan_dispatcher/action_dispatch")
        * **~action_feedback_topic** (str, "/rosplan_plan_dispatcher/action_feedback")

    ROS Subscribers:
        * **<action_dispatch_topic>** (rosplan_dispatch_msgs/ActionDispatch): dispatches and ``cancel_action``.

    ROS Publishers:
        * **<action_feedback_topic>** (rosplan_dispatch_msgs/ActionFeedback): ENABLED, SUCCEEDED, FAILED.

    Services used: ``/<kb>/domain/operator_details``, ``domain/predicate_details``, ``state/functions``,
    ``query_state``, ``update_array`` (and ``domain/operators`` when serving every operator).
    """

    #: Operators served when the ~pddl_action_name(s) parameters are not set.
    PDDL_ACTION_NAMES: Tuple[str, ...] = ()
    #: Remember the KB values the at-start effects change, so ``restore_start_state`` can undo them.
    RECORD_START_STATE: bool = False

    def __init__(self, config: Optional[ActionInterfaceConfig] = None) -> None:
        """Create the feedback publisher and dispatch subscriber (dispatches wait for ``setup``).

        Raises:
            ParamError: ``config`` not given and a parameter is invalid.
        """
        self.config = config or ActionInterfaceConfig.from_params(rospy.get_param,
                                                                  default_names=self.PDDL_ACTION_NAMES)
        self.kb = KbClient(self.config.knowledge_base)
        self._operators: Dict[str, DomainOperator] = {}
        self._lock = threading.Lock()
        self._running: Dict[Tuple[int, int], DispatchedAction] = {}
        self._cancelled: Set[Tuple[int, int]] = set()
        self._start_records: Dict[Tuple[int, int], _StartRecord] = {}
        self._ready = threading.Event()
        self._setup_timeout_s = 30.0
        self._feedback_pub = rospy.Publisher(self.config.action_feedback_topic, ActionFeedback, queue_size=100)
        self._dispatch_sub = rospy.Subscriber(self.config.action_dispatch_topic, ActionDispatch,
                                              self._on_dispatch, queue_size=100)

    # ---- to implement --------------------------------------------------------------------

    def execute(self, action: DispatchedAction) -> Union[ActionOutcome, bool]:
        """Carry out ``action``; return its outcome (a bool is accepted). Runs in a worker thread."""
        raise NotImplementedError("subclasses of ActionInterface implement execute(action)")

    # ---- for subclasses ------------------------------------------------------------------

    @property
    def operator_names(self) -> Tuple[str, ...]:
        """The operators served (known after ``setup``)."""
        return tuple(self._operators)

    def operator(self, name: str) -> Optional[DomainOperator]:
        """The DomainOperator of a served operator (after ``setup``)."""
        return self._operators.get(name.lower())

    def cancelled(self, action_id: int, plan_id: Optional[int] = None) -> bool:
        """True once a ``cancel_action`` for this running action arrived (any plan if ``plan_id`` is None)."""
        with self._lock:
            if plan_id is not None:
                return (plan_id, action_id) in self._cancelled
            return any(key[1] == action_id for key in self._cancelled)

    def wait_for(self, action: DispatchedAction, duration_s: float, poll_s: float = 0.02) -> bool:
        """Sleep ``duration_s`` (ROS time) unless the action is cancelled; True if the time elapsed."""
        deadline = rospy.get_rostime().to_sec() + max(0.0, duration_s)
        while not rospy.is_shutdown():
            if self.cancelled(action.action_id, action.plan_id):
                return False
            remaining = deadline - rospy.get_rostime().to_sec()
            if remaining <= 0:
                return True
            try:
                rospy.sleep(min(poll_s, remaining))
            except rospy.ROSInterruptException:
                return False
        return False

    def restore_start_state(self, action: DispatchedAction) -> bool:
        """Undo the at-start effects of ``action`` in the KB (needs RECORD_START_STATE); True if done.

        For simulations, where a failed or cancelled action leaves the world as it was; a real
        robot re-senses the world instead.
        """
        with self._lock:
            record = self._start_records.get((action.plan_id, action.action_id))
        if record is None:
            return False
        updates = restore_updates(record.applied, record.facts_before, record.fluents_before)
        try:
            ok = self.kb.update(updates)
        except KnowledgeBaseCallError as error:
            rospy.logerr("%s: cannot restore the state before %s: %s", rospy.get_name(), action.signature(), error)
            return False
        if not ok:
            rospy.logerr("%s: the KB rejected restoring the state before %s", rospy.get_name(), action.signature())
        return ok

    # ---- lifecycle -----------------------------------------------------------------------

    def setup(self, timeout_s: float) -> bool:
        """Wait for the KB and fetch the served operators; False (logged) if impossible."""
        self._setup_timeout_s = timeout_s
        ok, missing = self.kb.wait(timeout_s)
        if not ok:
            rospy.logerr("%s: knowledge-base service %s not available after %.0f s", rospy.get_name(), missing,
                         timeout_s)
            return False
        try:
            names = self.config.pddl_action_names or tuple(self.kb.operator_names())
            for name in names:
                op = self.kb.operator(name)
                if op is None:
                    rospy.logerr("%s: the domain has no operator '%s' (operators: %s)", rospy.get_name(), name,
                                 ", ".join(self.kb.operator_names()))
                    return False
                self._operators[op.formula.name.lower()] = op
        except KnowledgeBaseCallError as error:
            rospy.logerr("%s: %s", rospy.get_name(), error)
            return False
        self._ready.set()
        rospy.loginfo("%s: ready for %s", rospy.get_name(), ", ".join(self._operators) or "no operator")
        return True

    def spin(self) -> None:
        rospy.spin()

    # ---- dispatch handling ---------------------------------------------------------------

    def _on_dispatch(self, msg: ActionDispatch) -> None:
        name = msg.name.strip().lower()
        if name == CANCEL_ACTION:
            key = (msg.plan_id, msg.action_id)
            with self._lock:
                if key in self._running:
                    self._cancelled.add(key)
                    rospy.loginfo("%s: cancel of action %d %s", rospy.get_name(), msg.action_id,
                                  self._running[key].signature())
            return
        if not self._ready.is_set() and not self._ready.wait(self._setup_timeout_s):
            return
        op = self._operators.get(name)
        if op is None:
            return
        try:
            args = bind_arguments(op, msg.parameters)
        except GroundingError as error:
            rospy.logerr("%s: %s", rospy.get_name(), error)
            self._publish(msg.action_id, msg.plan_id, ActionFeedback.ACTION_FAILED, str(error))
            return
        labels = operator_labels(op)
        action = DispatchedAction(action_id=msg.action_id, plan_id=msg.plan_id, name=name,
                                  parameters=dict(zip(labels, args)), args=args, duration_s=float(msg.duration),
                                  dispatch_time_s=float(msg.dispatch_time))
        key = (action.plan_id, action.action_id)
        with self._lock:
            if key in self._running:
                rospy.logwarn("%s: action %d of plan %d is already running; dispatch ignored", rospy.get_name(),
                              action.action_id, action.plan_id)
                return
            self._running[key] = action
            self._cancelled.discard(key)
        threading.Thread(target=self._run, args=(action, op), name=f"action-{action.action_id}",
                         daemon=True).start()

    def _run(self, action: DispatchedAction, op: DomainOperator) -> None:
        key = (action.plan_id, action.action_id)
        try:
            self._wait_for_feedback_subscriber()
            rospy.loginfo("%s: action %d %s [%.3f] enabled", rospy.get_name(), action.action_id,
                          action.signature(), action.duration_s)
            self._publish(action.action_id, action.plan_id, ActionFeedback.ACTION_ENABLED)
            try:
                grounded = ground_operator(op, action.args)
                sensed = self._sensed_predicates(grounded)
                self._apply_effects(action, grounded, "start", sensed, record=self.RECORD_START_STATE)
            except (GroundingError, KnowledgeBaseCallError) as error:
                self._fail(action, f"at-start effects not applied: {error}")
                return
            outcome = self._execute(action)
            if self.cancelled(action.action_id, action.plan_id):
                rospy.loginfo("%s: action %d %s cancelled", rospy.get_name(), action.action_id, action.signature())
                self._publish(action.action_id, action.plan_id, ActionFeedback.ACTION_FAILED, "cancelled")
                return
            if not outcome.success:
                self._fail(action, outcome.message or "failed")
                return
            try:
                self._apply_effects(action, grounded, "end", sensed)
            except (GroundingError, KnowledgeBaseCallError) as error:
                self._fail(action, f"executed, but the at-end effects were not applied: {error}")
                return
            rospy.loginfo("%s: action %d %s succeeded", rospy.get_name(), action.action_id, action.signature())
            self._publish(action.action_id, action.plan_id, ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE,
                          outcome.message)
        finally:
            with self._lock:
                self._running.pop(key, None)
                self._cancelled.discard(key)
                self._start_records.pop(key, None)

    def _execute(self, action: DispatchedAction) -> ActionOutcome:
        try:
            result = self.execute(action)
        except Exception as error:  # a subclass bug must not kill the interface: report the failure
            rospy.logerr("%s: execute(%s) raised %s\n%s", rospy.get_name(), action.signature(),
                         type(error).__name__, traceback.format_exc())
            return ActionOutcome.failed(f"{type(error).__name__}: {error}")
        if isinstance(result, ActionOutcome):
            return result
        if isinstance(result, bool):
            return ActionOutcome.of(result, "" if result else "execute returned False")
        rospy.logerr("%s: execute(%s) returned %r, not an ActionOutcome or bool", rospy.get_name(),
                     action.signature(), result)
        return ActionOutcome.failed(f"execute returned {type(result).__name__}")

    def apply_end_effects(self, action: DispatchedAction) -> bool:
        """Apply ``action``'s at-end effects now, for an action that did what it was dispatched to do
        but is reported failed (cancelled, or halted, after it completed): the KB then holds what the
        world does even where no sensor can tell (a blackout). Call it from ``execute`` before the
        world is re-sensed (re-sensing sets absolute values, such as counters, after it). True if
        applied (failures are logged)."""
        op = self._operators.get(action.name)
        if op is None:
            return False
        try:
            grounded = ground_operator(op, action.args)
            self._apply_effects(action, grounded, "end", self._sensed_predicates(grounded))
        except (GroundingError, KnowledgeBaseCallError) as error:
            rospy.logwarn("%s: action %d %s completed, but its at-end effects were not applied: %s",
                          rospy.get_name(), action.action_id, action.signature(), error)
            return False
        return True

    def _sensed_predicates(self, grounded: GroundOperator) -> Set[str]:
        predicates = set()
        for time in ("start", "end"):
            for effect in grounded.effects_at(time):
                if isinstance(effect, Atom):
                    predicates.add(effect.predicate)
                elif isinstance(effect, Not) and isinstance(effect.operand, Atom):
                    predicates.add(effect.operand.predicate)
        return {p for p in predicates if self.kb.is_sensed(p)}

    def _apply_effects(self, action: DispatchedAction, grounded: GroundOperator, time: str, sensed: Set[str],
                       record: bool = False) -> None:
        """Raises GroundingError / KnowledgeBaseCallError (also when the KB rejects the update)."""
        effects = grounded.effects_at(time)
        if not effects:
            return
        numeric = any(not isinstance(e, (Atom, Not)) for e in effects)
        values = self.kb.function_values() if numeric or record else {}
        updates = effect_updates(grounded, time, values, action.duration_s, sensed)
        if not updates:
            return
        if record:
            facts = touched_facts(updates)
            _, held = self.kb.query_items(facts)
            fluents = touched_fluents(updates)
            with self._lock:
                self._start_records[(action.plan_id, action.action_id)] = _StartRecord(
                    updates, dict(zip(facts, held)), {f: values.get(f) for f in fluents})
        if not self.kb.update(updates):
            raise KnowledgeBaseCallError(f"the knowledge base rejected the {time} effects of {action.signature()} "
                                         f"(see its log)")

    def _fail(self, action: DispatchedAction, message: str) -> None:
        rospy.logwarn("%s: action %d %s failed: %s", rospy.get_name(), action.action_id, action.signature(),
                      message)
        self._publish(action.action_id, action.plan_id, ActionFeedback.ACTION_FAILED, message)

    def _wait_for_feedback_subscriber(self) -> None:
        deadline = rospy.get_rostime().to_sec() + FEEDBACK_CONNECTION_WAIT_S
        while self._feedback_pub.get_num_connections() == 0 and not rospy.is_shutdown():
            if rospy.get_rostime().to_sec() >= deadline:
                return
            rospy.sleep(0.01)

    def _publish(self, action_id: int, plan_id: int, status: int, message: str = "") -> None:
        information = [KeyValue(key="message", value=message)] if message else []
        self._feedback_pub.publish(ActionFeedback(action_id=action_id, plan_id=plan_id, status=status,
                                                  information=information))


def run_action_interface(interface_class: Type[ActionInterface], node_name: str, setup_timeout_s: float = 30.0,
                         **kwargs: Any) -> None:
    """``main()`` of an action-interface script: init the node, construct, ``setup``, spin (exit 1 on errors)."""
    init_rospy(node_name)
    try:
        interface = interface_class(**kwargs)
    except PlanningError as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not interface.setup(setup_timeout_s):
        rospy.logfatal("%s: setup failed", rospy.get_name())
        sys.exit(1)
    interface.spin()
