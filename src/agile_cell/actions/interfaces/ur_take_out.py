"""``ur_take_out ?a ?s ?r ?k ?x ?o`` and ``ur_clear_slot ?a ?s ?r ?k ?l ?x ?o``: take stray ``?r``
(kind ``?k``) out of box ``?x``, standing at ``?s`` (the belt at offset ``?o``).

The stray is the population's (CellModel ``strays``: type and pose in the box frame); it is
located now with the belt camera over the box's current position: the detection of its type
nearest its recorded pose in the box frame composed with the box's TF frame; when the camera
reports nothing (ARIAC's sensor blackout: box frames go on, cameras do not) the stray is taken
at that recorded pose (it moves only with its box; see ``actions.sensor_silence``), and the log
says so. The pick is
``kinematics.motion.plan_pick`` with the box's walls as obstacles (off-centre and tilted grasps,
rail shifts). When no motion exists (geometric) the take-out is excluded
(``SharedCell.exclude_take_out``) and fails, so it is not planned again the same way.
Steps as a pick: approach, suction on, descend until ``attached``, lift watching it; then the
gripper holds the stray's kind (``faulty`` for a faulty one: only a discard takes it).
"""
from __future__ import annotations

import numpy as np

from agile_cell.actions.box_checks import nearest_product, stray_world_pose
from agile_cell.actions.box_contents import Stray
from agile_cell.actions.cell_io import now_s
from agile_cell.actions.errors import ActionCancelled, ActionFailure
from agile_cell.actions.interfaces.suction import grasp_and_lift
from agile_cell.actions.interfaces.action_base import ActionHandler, HeldPart, StopFn
from agile_cell.actions.sensing import world_products
from agile_cell.actions.sensor_silence import Located, PoseSource, locate
from agile_cell.cell.poses import Pose
from agile_cell.kinematics.grasp import MotionError
from agile_cell.kinematics.motion import PICK_RAIL_SHIFTS_M, plan_pick
from agile_cell.planning.ros.action_interface import DispatchedAction

MAX_SIGHTING_DISTANCE_M = 0.10      # the stray must be within this of its recorded pose
CAMERA_TIMEOUT_S = 1.0
IMAGE_MAX_AGE_S = 0.25
BOX_FRAME_MAX_AGE_S = 0.3


class UrTakeOut(ActionHandler):
    """Sensed-pose take-out of a stray from a box, with attach confirmation and loss detection."""

    OPERATOR = "ur_take_out"
    OPERATORS = ("ur_take_out", "ur_clear_slot")
    WORKS_IN_BOX = True

    def run(self, action: DispatchedAction, should_stop: StopFn) -> str:
        station, stray_name, kind, box, offset = (action.args[1], action.args[2], action.args[3],
                                                  action.args[-2], action.args[-1])
        io = self.cell.io
        self.check_stop(should_stop, "before taking out")
        if io.attached():
            raise ActionFailure("the gripper already holds something")
        stray = self._stray(stray_name, kind, box)
        box_pose = io.frame_pose(f"{box}_frame", BOX_FRAME_MAX_AGE_S)
        if box_pose is None:
            raise ActionFailure(f"TF has no recent {box}_frame (shipped?)")
        located = self._sense(stray, box_pose)
        target = located.pose
        boxes = [box_pose] + list(self.cell.box_poses(exclude=box).values())
        with self.cell.motion_search.searching():   # wall time: paced as real time (search_signal)
            try:
                motion = plan_pick(self.cell.arm.current_q(), target, stray.type, box_poses_world=boxes,
                                   rail_shifts_m=PICK_RAIL_SHIFTS_M)
            except MotionError as error:
                # geometric: no grasp, tilt or rail shift reaches it from here; the same take-out would fail again
                self.cell.exclude_take_out(stray.name, station, box, offset)
                raise ActionFailure(f"no take-out of {stray.name} ({stray.type}) from {box} at {station}, {offset}: "
                                    f"{error}; this take-out is excluded from the next problems") from None
        seen = ("seen" if located.source is PoseSource.SENSED
                else "not seen (belt camera silent: sensor blackout?), taken at its recorded pose")
        self.say(action, f"{stray.name} ({stray.kind}) {seen} at {np.round(target[0], 3).tolist()}; "
                         f"take-out {motion.duration_s:.2f} s")
        grasp = grasp_and_lift(self.cell, motion, target, stray.type, stray.name, "take-out", "above the stray",
                               should_stop)
        self.cell.set_held(HeldPart(stray.name, stray.kind, grasp))
        if should_stop():
            raise ActionCancelled(f"stopped holding {stray.name}")
        return f"holding {stray.name} ({stray.kind}) out of {box}"

    def _stray(self, name: str, kind: str, box: str) -> Stray:
        """The population's stray; ActionFailure if it is unknown or does not fit the action."""
        stray = self.cell.world.find(lambda model: model.stray(name))
        if stray is None:
            raise ActionFailure(f"stray {name} is not in the knowledge population's cell model")
        if stray.box != box or stray.kind != kind:
            raise ActionFailure(f"{name} is a {stray.kind} in {stray.box}, not a {kind} in {box}")
        return stray

    def _sense(self, stray: Stray, box_pose: Pose) -> Located:
        """World pose of the belt camera's detection of the stray's type nearest its recorded pose
        (the recorded pose on the box's current frame when the camera is silent)."""
        io = self.cell.io
        position = self.cell.layout.belt_positions[self.cell.layout.nearest_position_index(box_pose[0][1])]
        camera = f"logical_camera_belt_{position}"
        if camera not in io.cameras:
            raise ActionFailure(f"no logical camera over belt position {position}")
        expected = stray_world_pose(box_pose, (stray.xyz, stray.quat))
        view = None
        if self.cell.sensors_silent_since() is None:
            view = io.camera_view(camera, newer_than_s=now_s() - IMAGE_MAX_AGE_S, timeout_s=CAMERA_TIMEOUT_S)
        found = None if view is None else nearest_product(world_products([view]), stray.type, expected,
                                                          MAX_SIGHTING_DISTANCE_M)
        located = locate(view is not None, found, expected)
        if located is None:
            raise ActionFailure(f"{camera} sees no {stray.type} within {MAX_SIGHTING_DISTANCE_M * 100:.0f} cm of "
                                f"where {stray.name} was recorded in {stray.box}")
        return located
