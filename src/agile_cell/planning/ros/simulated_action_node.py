"""Simulated action interfaces (ROSPlan's simulatedAction): wait the action's duration, succeed or fail."""
from __future__ import annotations

import random
import sys
import threading
from typing import Optional, Set, Tuple

import rospy

from agile_cell.params import ParamError
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.outcomes import ActionStatus
from agile_cell.planning.ros.action_interface import ActionInterface, ActionOutcome, DispatchedAction
from agile_cell.planning.ros.action_interface_config import ActionInterfaceConfig
from agile_cell.planning.ros.simulated_action_config import SimulatedActionConfig
from agile_cell.node_init import init_rospy

SETUP_TIMEOUT_S = 30.0


class FailurePlan:
    """Which dispatches fail on purpose: listed action ids and signature prefixes, each only once."""

    def __init__(self, action_ids: Tuple[int, ...] = (), signature_prefixes: Tuple[Tuple[str, ...], ...] = ()):
        self._ids: Set[int] = set(action_ids)
        self._prefixes = list(signature_prefixes)
        self._lock = threading.Lock()

    def should_fail(self, action_id: int, name: str, args: Tuple[str, ...]) -> Optional[str]:
        """The reason if this dispatch must fail (and forget the rule that matched), else None."""
        with self._lock:
            if action_id in self._ids:
                self._ids.discard(action_id)
                return f"simulated failure of action id {action_id} (~fail_action_ids)"
            words = (name.lower(),) + tuple(a.lower() for a in args)
            for prefix in self._prefixes:
                if words[:len(prefix)] == prefix:
                    self._prefixes.remove(prefix)
                    return f"simulated failure of ({' '.join(prefix)} ...) (~fail_once_on_args)"
            return None


class SimulatedActionNode(ActionInterface):
    """Simulated action interface for one or several operators (``rosplan_interface_<action>``).

    Waits the action's duration divided by ``~time_scale`` (ROS time), then succeeds with
    probability ``~action_probability`` (exactly: 1 always, 0 never); the base class applies the
    PDDL effects. A failed or cancelled simulated action undoes its at-start effects
    (``~restore_on_failure``), so the KB shows the world as it is and a replan can continue from it.

    ROS Parameters (besides ActionInterface's; with neither ~pddl_action_name nor ~pddl_action_names,
    every operator of the domain is simulated):
        * **~action_duration** (float, -1): seconds; -1 uses the dispatched (planned) duration
          (ROSPlan's launch default 0.0 ignored it: ROSPlan#298).
        * **~action_duration_stddev** (float, 0): Gaussian noise on the duration (s, clipped at 0).
        * **~action_probability** (float, 1): success probability.
        * **~time_scale** (float, 1): simulated seconds per wall second (20: a 60 s plan in 3 s).
        * **~fail_action_ids** (list of int, []): these action ids fail the first time they are dispatched.
        * **~fail_once_on_args** (list of str, []): e.g. ``"goto_waypoint"`` or ``"goto_waypoint kenny wp1"``:
          the first dispatch whose ``name args...`` starts with these words fails (each entry once).
        * **~restore_on_failure** (bool, true): undo the at-start effects of failed/cancelled actions.
        * **~random_seed** (int, none): seed of the duration noise and of the success draws.
    """

    RECORD_START_STATE = True

    def __init__(self, config: Optional[ActionInterfaceConfig] = None,
                 simulation: Optional[SimulatedActionConfig] = None) -> None:
        super().__init__(config or ActionInterfaceConfig.from_params(rospy.get_param, all_operators_by_default=True))
        self.simulation = simulation or SimulatedActionConfig.from_params(rospy.get_param)
        self._random = random.Random(self.simulation.random_seed)
        self._failures = FailurePlan(self.simulation.fail_action_ids, self.simulation.fail_once_on_args)

    def simulated_duration_s(self, action: DispatchedAction) -> float:
        """Seconds of ROS time this action takes (before time scaling)."""
        duration = action.duration_s if self.simulation.action_duration_s < 0 else self.simulation.action_duration_s
        if self.simulation.action_duration_stddev_s > 0:
            duration += self._random.gauss(0.0, self.simulation.action_duration_stddev_s)
        return max(0.0, duration)

    def execute(self, action: DispatchedAction) -> ActionOutcome:
        duration = self.simulated_duration_s(action)
        completed = self.wait_for(action, duration / self.simulation.time_scale)
        if not completed:
            self._restore(action)
            return ActionOutcome(ActionStatus.HALTED, "cancelled")
        reason = self._failures.should_fail(action.action_id, action.name, action.args)
        if reason is None and self._random.random() >= self.simulation.action_probability:
            reason = f"simulated failure (~action_probability {self.simulation.action_probability:g})"
        if reason is not None:
            self._restore(action)
            return ActionOutcome.failed(reason)
        return ActionOutcome.succeeded()

    def _restore(self, action: DispatchedAction) -> None:
        if self.simulation.restore_on_failure:
            self.restore_start_state(action)


def default_node_name(argv) -> str:
    """``rosplan_interface_<action>`` for ``_pddl_action_name:=<action>`` (ROSPlan's name), else a generic one."""
    for arg in argv[1:]:
        if arg.startswith("_pddl_action_name:=") and arg.split(":=", 1)[1].strip():
            return "rosplan_interface_" + arg.split(":=", 1)[1].strip().lower()
    return "rosplan_interface_simulated_actions"


def main() -> None:
    """Entry point (scripts/simulated_action)."""
    init_rospy(default_node_name(sys.argv))
    try:
        interface = SimulatedActionNode()
    except (ParamError, PlanningError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not interface.setup(SETUP_TIMEOUT_S):
        rospy.logfatal("%s: setup failed", rospy.get_name())
        sys.exit(1)
    interface.spin()
