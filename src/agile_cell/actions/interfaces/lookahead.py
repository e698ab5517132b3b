"""Background planning of the next arm action (see :mod:`agile_cell.actions.interfaces.prefetch`)."""
from __future__ import annotations

from typing import Optional

import numpy as np
import rospy

from agile_cell.actions.errors import ActionFailure
from agile_cell.actions.interfaces import ur_pick, ur_place
from agile_cell.actions.interfaces.action_base import Lookahead, SharedCell
from agile_cell.actions.interfaces.prefetch import Prefetched
from agile_cell.actions.sensor_silence import PoseSource
from agile_cell.kinematics.motion import PICK_RAIL_SHIFTS_M, plan_pick, plan_place
from agile_cell.planning.ros.action_interface import DispatchedAction

IDLE_POWER = 0.0
PREFETCH_PLACE_BUDGET_S = 8.0     # CPU s; beyond it the place handler plans (and gives up) itself


def next_arm_action_planner(cell: SharedCell) -> Lookahead:
    """What ``cell.prefetch_next`` calls: plan the next pick or place after the current arm action."""

    def prefetch_next(action: DispatchedAction, q_end, grasp: Optional[object] = None) -> None:
        if cell.plan is None:
            return
        step = cell.plan.next_arm_step(action.action_id)
        if step is None:
            return
        q_start = np.asarray(q_end, dtype=float).copy()
        if step.name == "ur_pick":
            _, _, part, part_type, bin_name = step.args

            def pick_job() -> Optional[Prefetched]:
                record = ur_pick.part_record(cell, part, part_type, bin_name)
                located = ur_pick.sense_part(cell, record, bin_name, wait=False)
                if located.source is PoseSource.REGISTERED:
                    rospy.loginfo("%s: prefetch of [%d] ur_pick: logical_camera_%s silent (sensor blackout?): "
                                  "%s taken at its last sensed pose", rospy.get_name(), step.action_id, bin_name, part)
                target = located.pose
                motion = plan_pick(q_start, target, part_type, box_poses_world=list(cell.box_poses().values()),
                                   rail_shifts_m=PICK_RAIL_SHIFTS_M)
                return Prefetched(q_start, target, motion)

            cell.prefetcher.submit(step.action_id, pick_job)
        elif step.name == "ur_place" and grasp is not None:
            _, _, part_type, slot, box, _ = step.args

            def place_job() -> Optional[Prefetched]:
                if cell.io.conveyor_power() != IDLE_POWER:
                    return None            # the box will be elsewhere: plan it when it is there
                try:
                    target, boxes = ur_place.place_target(cell, slot, box, part_type)
                except ActionFailure:
                    return None
                motion = plan_place(q_start, target, grasp, box_poses_world=boxes, rail_shifts_m=PICK_RAIL_SHIFTS_M,
                                    budget_s=PREFETCH_PLACE_BUDGET_S)
                return Prefetched(q_start, target, motion, (grasp,))

            cell.prefetcher.submit(step.action_id, place_job)

    return prefetch_next
