"""An action that completed although a cancel arrived (too late to stop it) is reported failed,
but its at-end effects reach the KB before the world is re-sensed: in a sensor blackout the
re-sense cannot see the box it filled, and the slot would be neither empty nor filled."""
from __future__ import annotations

import contextlib
import threading
from typing import List

from agile_cell.actions.interfaces.cell_actions_node import CellActionsNode
from agile_cell.actions.interfaces.coordination import HaltCoordinator
from agile_cell.planning.outcomes import ActionStatus
from agile_cell.planning.ros.action_interface import DispatchedAction

PLACE = DispatchedAction(8, 1, "ur_place", {}, ("ur10", "station_bin4", "gear_part", "order_0_shipment_0_p2",
                                                  "shipping_box_1", "belt_offset_2"), 3.06, 17.48)


class _Handler:
    WORKS_IN_BOX = False

    def __init__(self, node: "CellActionsNode", cancel: bool) -> None:
        self.node, self.cancel = node, cancel

    def run(self, action, should_stop) -> str:
        if self.cancel:         # the dispatcher's cancel arrives once the place can no longer stop
            self.node._cancelled.add((action.plan_id, action.action_id))
        return "gear_part_1 in order_0_shipment_0_p2"


def _node(events: List[str], cancel: bool) -> CellActionsNode:
    node = CellActionsNode.__new__(CellActionsNode)      # no ROS: only what execute uses
    node._lock = threading.Lock()
    node._cancelled = set()
    node.cell = type("Cell", (), {"box_work": lambda self, box: contextlib.nullcontext()})()
    node.handlers = {"ur_place": _Handler(node, cancel)}
    node.coordinator = HaltCoordinator(lambda: events.append("re-sensed") or True)
    node.apply_end_effects = lambda action: events.append("end effects") or True
    return node


def test_a_place_cancelled_after_it_completed_applies_its_effects_before_the_re_sense():
    events: List[str] = []
    outcome = _node(events, cancel=True).execute(PLACE)
    assert outcome.status is ActionStatus.FAILED
    assert events == ["end effects", "re-sensed"]


def test_a_place_that_succeeds_leaves_its_effects_to_the_base():
    events: List[str] = []
    outcome = _node(events, cancel=False).execute(PLACE)
    assert outcome.status is ActionStatus.SUCCEEDED
    assert events == []
