"""``ship_box ?x ?o``: the drone collects box ``?x`` waiting at its position as the box's shipment.

The shipment type is the box's assignment (the population's CellModel; an unassigned box is
sent as ``<box>_unassigned``, which ARIAC removes unscored). Waits for the drone to be ready,
calls ``/ariac/drone``, confirms the box left (its TF frame is no longer published) and waits
for the drone to come back (``ready_to_collect``), which is the action's planned duration.
"""
from __future__ import annotations

from agile_cell.actions.interfaces.action_base import ActionHandler, SharedCell, StopFn
from agile_cell.actions.cell_io import wait_until
from agile_cell.actions.errors import ActionCancelled, ActionFailure
from agile_cell.planning.ros.action_interface import DispatchedAction

READY = "ready_to_collect"
READY_TIMEOUT_S = 15.0
GONE_TIMEOUT_S = 1.0
RETURN_TIMEOUT_S = 20.0
TRIAL_OVER = ("end_game", "done")   # the last shipment ends the trial: no need to wait for the drone


def shipment_type_of(cell: SharedCell, box: str) -> str:
    """The shipment assigned to ``box`` in the population's CellModel (or ``<box>_unassigned``)."""
    return cell.world.model.shipment_of(box) or f"{box}_unassigned"


class ShipBox(ActionHandler):
    """Drone call and wait for its cycle."""

    OPERATOR = "ship_box"

    def run(self, action: DispatchedAction, should_stop: StopFn) -> str:
        box = action.args[0]
        io = self.cell.io
        shipment = shipment_type_of(self.cell, box)
        self.check_stop(should_stop, "before calling the drone")
        if not wait_until(lambda: io.drone_state() == READY, READY_TIMEOUT_S, should_stop):
            self.check_stop(should_stop, "waiting for the drone")
            raise ActionFailure(f"the drone is not ready ({io.drone_state() or 'no state'}) after "
                                f"{READY_TIMEOUT_S:.0f} s")
        self.say(action, f"drone collects {box} as {shipment}")
        if not io.call_drone(shipment):
            raise ActionFailure(f"/ariac/drone refused to collect {box} as {shipment} (not at the drone, or "
                                f"the belt is moving)")
        frame = f"{box}_frame"
        def gone() -> bool:
            # the shipment that ends the trial stops the cell: its box frame may stay in TF
            return io.frame_pose(frame, max_age_s=0.2) is None or io.competition_state() in TRIAL_OVER

        if not wait_until(gone, GONE_TIMEOUT_S):
            raise ActionFailure(f"{box} is still on the belt after the drone call")
        wait_until(lambda: io.drone_state() != READY, GONE_TIMEOUT_S)   # the state message may lag

        def back() -> bool:
            return io.drone_state() == READY or io.competition_state() in TRIAL_OVER

        if not wait_until(back, RETURN_TIMEOUT_S, should_stop):
            if should_stop():
                raise ActionCancelled(f"{box} shipped; stopped waiting for the drone")
            raise ActionFailure(f"{box} shipped, but the drone did not come back in {RETURN_TIMEOUT_S:.0f} s")
        return f"{box} shipped as {shipment}"
