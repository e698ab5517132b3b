"""``qc_check ?x ?o``: a quality-control sensor reads box ``?x`` at rest under it (belt at ``?o``).

It first waits for any place or take-out still working in the box to end (the plan may let the
check end just after one). The box's current pose comes from TF; it must rest under a sensor (``box_checks.sensor_over``:
a belt position of ``layout.QUALITY_CONTROL_POSITIONS``). An image newer than the action's start
must come within ``IMAGE_TIMEOUT_S`` (sensors silent, e.g. a blackout: the check fails, a box
never ships unchecked); any model it reports on the box's base is a faulty product: the check
fails naming the sensor and the products' poses in the box frame (the population turns them into
faulty strays and the loop replans the repair). Otherwise the box is checked.
"""
from __future__ import annotations

from agile_cell.actions.box_checks import describe_poses, faulty_poses_in_box, sensor_over
from agile_cell.actions.cell_io import now_s
from agile_cell.actions.errors import ActionFailure
from agile_cell.actions.interfaces.action_base import ActionHandler, StopFn
from agile_cell.planning.ros.action_interface import DispatchedAction

BOX_FRAME_MAX_AGE_S = 0.3
#: wall s to wait for a place or take-out into the box to end (the plan may let the check end just
#: after one; the reading must show what that action left)
BOX_BUSY_TIMEOUT_S = 4.0
IMAGE_TIMEOUT_S = 3.0          # sim s to wait for a quality-control image before giving up


class QcCheck(ActionHandler):
    """Read the quality-control sensor over the box; fail on any faulty product in it."""

    OPERATOR = "qc_check"

    def run(self, action: DispatchedAction, should_stop: StopFn) -> str:
        box, _offset = action.args
        io = self.cell.io
        if not self.cell.wait_box_idle(box, BOX_BUSY_TIMEOUT_S):
            raise ActionFailure(f"the arm still works in {box} after {BOX_BUSY_TIMEOUT_S:.0f} s: not checked")
        started_s = now_s()
        box_pose = io.frame_pose(f"{box}_frame", BOX_FRAME_MAX_AGE_S)
        if box_pose is None:
            raise ActionFailure(f"TF has no recent {box}_frame (shipped?)")
        sensor = sensor_over(box_pose[0][1])
        if sensor is None or sensor not in io.quality_control:
            raise ActionFailure(f"{box} (y = {box_pose[0][1]:.3f} m) rests under no quality-control sensor")
        self.check_stop(should_stop, "before the quality-control reading")
        view = io.quality_control_view(sensor, newer_than_s=started_s, timeout_s=IMAGE_TIMEOUT_S)
        if view is None:
            raise ActionFailure(f"no quality-control image from {sensor} for {IMAGE_TIMEOUT_S:.1f} s "
                                f"(sensors silent): {box} not checked")
        faulty = faulty_poses_in_box(view, box_pose)
        if faulty:
            raise ActionFailure(f"{sensor} reports {len(faulty)} faulty product(s) in {box} at "
                                f"{describe_poses(faulty)} (box frame)")
        return f"{box} checked by {sensor}: no faulty product"
