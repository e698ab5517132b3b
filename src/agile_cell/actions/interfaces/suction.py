"""The suction grasp that ``ur_pick`` and the take-outs share: approach, suction on, descend until
``attached``, lift while watching it.

:func:`grasp_and_lift` runs a :class:`~agile_cell.kinematics.motion.PickMotion`'s pieces and returns
how the part sits on the cup; it raises ActionFailure when the part is not attached after the
descent (suction off, back out first) or is lost during the lift (suction off, nothing held).
"""
from __future__ import annotations

from typing import Callable, List, Optional

from agile_cell.actions.cell_io import now_s, wait_until
from agile_cell.actions.errors import ActionFailure
from agile_cell.actions.interfaces.action_base import ActionHandler, SharedCell, StopFn
from agile_cell.cell.poses import Pose
from agile_cell.kinematics import ur10
from agile_cell.kinematics.grasp import GraspOffset, grasp_from_poses

ATTACH_GRACE_S = 0.1                 # after the descent, attached may still come this late


def grasp_and_lift(cell: SharedCell, motion, target: Pose, part_type: str, name: str, what: str, above: str,
                   should_stop: StopFn, on_attached: Optional[Callable[[GraspOffset], None]] = None) -> GraspOffset:
    """Grasp ``name`` (a ``part_type`` at world ``target``) along ``motion`` and lift it; ``what``
    names the action in the arm's log ("pick", "take-out"), ``above`` the safe point where a stop
    request is honoured ("above the part"); ``on_attached(grasp)`` runs before the lift (e.g. to
    plan the next action meanwhile)."""
    io = cell.io
    cell.arm.run(motion.approach, f"{what} approach")
    ActionHandler.check_stop(should_stop, above)
    if not io.set_suction(True):
        raise ActionFailure("/ariac/gripper/control refused to enable suction")
    cell.arm.run(motion.descend, f"{what} descend", until=io.attached)
    if not wait_until(io.attached, ATTACH_GRACE_S):
        io.set_suction(False)
        cell.arm.run(motion.lift, "back out after a missed grasp")
        raise ActionFailure(f"{name} not attached after the descent (gripper attached=false)")
    grasp = grasp_from_poses(ur10.suction_face_pose_world(cell.arm.current_q()), target, part_type)
    if on_attached is not None:
        on_attached(grasp)
    lost: List[float] = []

    def watch() -> None:
        if not lost and not io.attached():
            lost.append(now_s())

    cell.arm.run(motion.lift, f"{what} lift", on_tick=watch)
    watch()
    if lost:
        io.set_suction(False)
        cell.set_held(None)
        raise ActionFailure(f"{name} was lost during the lift (attached went false at t={lost[0]:.2f} s)")
    return grasp
