"""``ur_discard ?a ?s ?k``: drop the held part (kind ``?k``) at station ``?s``'s discard point.

The discard point is ``agile_cell.cell.layout.discard_point`` (on the floor between the rail and the bins,
outside every bin and every camera's view); the motion is ``kinematics.discard.plan_discard``:
carry the part over it, suction off, confirm ``attached`` false, fold back facing the bins.
"""
from __future__ import annotations

import rospy

from agile_cell.actions.cell_io import now_s, wait_until
from agile_cell.actions.errors import ActionFailure
from agile_cell.actions.interfaces.action_base import ActionHandler, StopFn
from agile_cell.cell import naming
from agile_cell.kinematics.grasp import MotionError
from agile_cell.kinematics.discard import plan_discard
from agile_cell.kinematics.motion import RELEASE_DWELL_S
from agile_cell.planning.ros.action_interface import DispatchedAction

RELEASE_TIMEOUT_S = 0.5


class UrDiscard(ActionHandler):
    """Carry the held part to the station's discard point and let go there."""

    OPERATOR = "ur_discard"

    def run(self, action: DispatchedAction, should_stop: StopFn) -> str:
        _, station, kind = action.args
        io = self.cell.io
        # `faulty` is the kind no slot takes: a faulty product taken out of a box, or a held part the
        # population found no place for (it calls that part faulty so the plan discards it)
        self.check_stop(should_stop, "before discarding")
        held = self.held_part(kind, any_type=kind == naming.FAULTY_KIND)
        with self.cell.motion_search.searching():   # wall time: paced as real time (search_signal)
            try:
                motion = plan_discard(self.cell.arm.current_q(), held.grasp, naming.station_bin(station),
                                      box_poses_world=list(self.cell.box_poses().values()))
            except (MotionError, ValueError) as error:
                self.cell.exclude_discard(station)
                raise ActionFailure(f"no discard of {held.name} at {station}: {error}; that discard is excluded "
                                    f"while the gripper holds it") from None
        self.check_stop(should_stop, "before moving to the discard point, the part still held")
        self.say(action, f"{held.name} ({held.type}) -> discard point of {station}, {motion.duration_s:.2f} s")
        lost = []

        def watch() -> None:
            if not lost and not io.attached():
                lost.append(now_s())

        self.cell.arm.run(motion.approach, "discard approach", on_tick=watch)
        if not io.set_suction(False):
            raise ActionFailure("/ariac/gripper/control refused to disable suction")
        released = wait_until(lambda: not io.attached(), RELEASE_TIMEOUT_S)
        rospy.sleep(RELEASE_DWELL_S)
        self.cell.set_held(None)
        self.cell.arm.run(motion.retreat, "discard retreat")
        if lost:
            raise ActionFailure(f"{held.name} was dropped on the way to the discard point (attached went false "
                                f"at t={lost[0]:.2f} s)")
        if not released:
            raise ActionFailure(f"{held.name} still attached {RELEASE_TIMEOUT_S:.1f} s after the suction was off")
        return f"{held.name} discarded at {station}"
