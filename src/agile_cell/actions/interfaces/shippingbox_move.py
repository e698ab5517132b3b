"""``shippingbox_move ?from ?to``: run the belt until every box moved ``to - from`` positions.

The leading box (the one nearest the end the boxes move toward) goes from the logical
position it is at (TF) to that plus ``to - from``; the belt runs at full power in that direction
(negative power: toward +y) and stops on the rising edge of the target position's break beam.
It fails when the beam has not fired after ``planned x 1.5 + 3 s``, or when the beam does not
report the box afterwards. During a sensor blackout (the beams silent too) it stops when the boxes'
TF frames show the leading box at the target instead. Asked to stop, it stops at the next logical position instead.
"""
from __future__ import annotations

import threading
from typing import List, Optional

import rospy

from agile_cell.cell import naming
from agile_cell.actions.interfaces.action_base import ActionHandler, StopFn
from agile_cell.actions.cell_io import now_s, wait_until
from agile_cell.actions.errors import ActionCancelled, ActionFailure
from agile_cell.actions.sensor_silence import positions_reached
from agile_cell.planning.ros.action_interface import DispatchedAction

FULL_POWER = 100.0
TIMEOUT_FACTOR = 1.5
TIMEOUT_MARGIN_S = 3.0
SETTLE_TIMEOUT_S = 0.5
HALT_TIMEOUT_S = 10.0
TF_POLL_S = 0.02                 # sim s between TF reads of the box poses during a blackout


class ShippingboxMove(ActionHandler):
    """Belt moves by break beam."""

    OPERATOR = "shippingbox_move"

    def run(self, action: DispatchedAction, should_stop: StopFn) -> str:
        k_from, k_to = (naming.offset_value(name) for name in action.args)
        steps = k_to - k_from
        if steps == 0:
            return "no move"
        self.check_stop(should_stop, "before moving the belt")
        layout = self.cell.layout
        boxes = self.cell.box_poses()
        if not boxes:
            raise ActionFailure("no shipping box on the belt (TF has no recent box frame)")
        ys = [pose[0][1] for pose in boxes.values()]
        lead_y = max(ys) if steps > 0 else min(ys)
        lead_index = layout.nearest_position_index(lead_y)
        target_index = lead_index + steps
        if not 0 <= target_index <= layout.last_index:
            raise ActionFailure(f"the leading box at {layout.belt_positions[lead_index]} cannot move {steps:+d} "
                                f"positions")
        direction = 1 if steps > 0 else -1
        ahead = [layout.belt_positions[i] for i in range(lead_index + direction, target_index + direction, direction)]
        target = ahead[-1]
        fired: List[str] = []
        event = threading.Event()

        def on_beam(position: str, detected: bool) -> None:
            if detected and position in ahead:
                fired.append(position)
                event.set()

        io = self.cell.io
        io.add_beam_listener(on_beam)
        try:
            power = -FULL_POWER * direction          # negative power moves the boxes toward +y
            timeout_s = action.duration_s * TIMEOUT_FACTOR + TIMEOUT_MARGIN_S
            self.say(action, f"belt {power:+.0f} % : leading box {layout.belt_positions[lead_index]} -> {target} "
                             f"(timeout {timeout_s:.1f} s)")
            if not io.set_belt_power(power):
                raise ActionFailure(f"/ariac/conveyor/control refused power {power:+.0f}")
            stop_at: Optional[str] = None
            halted_after: Optional[int] = None       # how many beams had fired when asked to stop
            deadline = now_s() + timeout_s
            next_tf_s = 0.0
            while True:
                silent = self.cell.sensors_silent_since() is not None
                if silent and now_s() >= next_tf_s:        # blackout: the beams say nothing, TF does
                    next_tf_s = now_s() + TF_POLL_S
                    fired += [p for p in self._reached_by_tf(direction, ahead) if p not in fired]
                if halted_after is None and should_stop():
                    halted_after = len(fired)
                    deadline = min(deadline, now_s() + HALT_TIMEOUT_S)
                if target in fired:
                    stop_at = target
                elif halted_after is not None and len(fired) > halted_after:
                    stop_at = fired[-1]
                if stop_at is not None:
                    break
                if now_s() > deadline:
                    io.set_belt_power(0.0)
                    raise ActionFailure(f"break_beam_{target} did not fire within {timeout_s:.1f} s")
                event.wait(0.002)
                event.clear()
            io.set_belt_power(0.0)
        finally:
            io.remove_beam_listener(on_beam)
        if not wait_until(lambda: io.conveyor_power() == 0.0, SETTLE_TIMEOUT_S):
            io.set_belt_power(0.0)
        rospy.sleep(0.15)                        # the belt's 0.1 s stop ramp, then one beam sample
        if stop_at != target:
            raise ActionCancelled(f"belt stopped early at {stop_at}")
        if self.cell.sensors_silent_since() is None and io.beam_detected(target) is False:
            raise ActionFailure(f"the leading box overshot {target} (its break beam is clear after the stop)")
        return f"leading box at {target}"

    def _reached_by_tf(self, direction: int, ahead: List[str]) -> List[str]:
        """The positions in ``ahead`` the leading box has reached, from the boxes' TF frames."""
        ys = [pose[0][1] for pose in self.cell.box_poses().values()]
        if not ys:
            return []
        lead_y = max(ys) if direction > 0 else min(ys)
        return positions_reached(lead_y, direction, ahead, self.cell.layout.belt_position_y_m)
