"""``qc_check ?x ?o``: a quality-control sensor reads box ``?x`` at rest under it (belt at ``?o``).

It first waits for any place or take-out still working in the box to end (the plan may let the
check end just after one). The box's current pose comes from TF; it must rest under a sensor (``box_checks.sensor_over``:
a belt position of ``layout.QUALITY_CONTROL_POSITIONS``). An image newer than the action's start
must come within ``IMAGE_TIMEOUT_S``; during a sensor blackout (no sensor has spoken for a while,
``sensor_silence.silent_since_s``) the check waits for the sensors to come back instead, at most
``SharedCell.max_blackout_s`` after they went silent and never past its own deadline (the
dispatcher's timeout for it, less a guard: ``sensor_silence.qc_wait_until_s``). No image by then:
the check fails (a box never ships unchecked). Any model the image reports on the box's base is
a faulty product: the check fails naming the sensor and the products' poses in the box frame (the
population turns them into faulty strays and the loop replans the repair). Otherwise the box is
checked.
"""
from __future__ import annotations

from agile_cell.actions.box_checks import describe_poses, faulty_poses_in_box, sensor_over
from agile_cell.actions.cell_io import now_s
from agile_cell.actions.errors import ActionFailure
from agile_cell.actions.interfaces.action_base import ActionHandler, StopFn
from agile_cell.actions.sensor_silence import qc_wait_until_s
from agile_cell.planning.ros.action_interface import DispatchedAction

BOX_FRAME_MAX_AGE_S = 0.3
#: wall s to wait for a place or take-out into the box to end (the plan may let the check end just
#: after one; the reading must show what that action left)
BOX_BUSY_TIMEOUT_S = 4.0
IMAGE_TIMEOUT_S = 3.0          # sim s to wait for a quality-control image outside a blackout
WAIT_SLICE_S = 0.25            # sim s per wait, between checks of stop requests and the blackout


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
        view = self._wait_for_image(action, sensor, started_s, should_stop)
        faulty = faulty_poses_in_box(view, box_pose)
        if faulty:
            raise ActionFailure(f"{sensor} reports {len(faulty)} faulty product(s) in {box} at "
                                f"{describe_poses(faulty)} (box frame)")
        return f"{box} checked by {sensor}: no faulty product"

    def _wait_for_image(self, action: DispatchedAction, sensor: str, started_s: float, should_stop: StopFn):
        """The sensor's first image after ``started_s``, waiting out a blackout (ActionFailure: none)."""
        announced = False
        while True:
            view = self.cell.io.quality_control_view(sensor, newer_than_s=started_s, timeout_s=WAIT_SLICE_S)
            if view is not None:
                if announced:
                    self.say(action, f"{sensor} is back after {now_s() - started_s:.1f} s")
                return view
            self.check_stop(should_stop, f"waiting for {sensor}")
            silent_since = self.cell.sensors_silent_since()
            until_s = qc_wait_until_s(started_s, action.duration_s, self.cell.timeouts, silent_since,
                                      self.cell.max_blackout_s, IMAGE_TIMEOUT_S)
            now = now_s()
            if silent_since is not None and not announced:
                announced = True
                self.say(action, f"every sensor silent since t = {silent_since:.1f} s (sensor blackout): waiting "
                                 f"for {sensor} until t = {until_s:.1f} s at most")
            if now >= until_s:
                why = (f"sensors silent since t = {silent_since:.1f} s (sensor blackout)" if silent_since is not None
                       else "sensor silent")
                raise ActionFailure(f"no quality-control image from {sensor} for {now - started_s:.1f} s "
                                    f"({why}): the box is not checked")
