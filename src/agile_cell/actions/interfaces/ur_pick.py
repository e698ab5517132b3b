"""``ur_pick ?a ?s ?p ?k ?b``: pick part ``?p`` (type ``?k``) from bin ``?b``, standing at ``?s``.

The part is where the bin's logical camera sees it now (the detection of type ``?k`` nearest
the registered pose of ``?p``: the plan follows the sensed world, not the nominal layout). When
the camera reports nothing (ARIAC's sensor blackout) the part is where the population last
sensed it (its registered pose: parts in a bin do not move on their own; see
``actions.sensor_silence``), and the log says so; a camera that reports and shows no such part
near there fails the pick.
The motion tries the centred grasp, then off-centre and slightly tilted grasps and rail shifts
(``kinematics.motion.plan_pick``); when none is clear the part is unreachable by any means: it is
excluded (``SharedCell.exclude_part``, the population then drops its ``in_bin``), so the next
problem uses another part instead of dispatching the same pick again.
Steps: approach above it, enable suction, descend; ``attached`` must come by the end of the
descent (else: suction off, back out, fail); lift, watching ``attached`` (it going false means
the part was lost: fail); then the arm holds it in the transport pose facing the bins.
"""
from __future__ import annotations

import numpy as np

from agile_cell.actions.interfaces.suction import grasp_and_lift
from agile_cell.actions.interfaces.action_base import ActionHandler, HeldPart, SharedCell, StopFn
from agile_cell.actions.cell_io import now_s
from agile_cell.actions.errors import ActionCancelled, ActionFailure
from agile_cell.actions.part_registry import PartRecord, nearest_sighting
from agile_cell.actions.sensing import bin_sightings
from agile_cell.actions.sensor_silence import Located, PoseSource, locate
from agile_cell.kinematics.grasp import MotionError
from agile_cell.kinematics.motion import PICK_RAIL_SHIFTS_M, plan_pick
from agile_cell.planning.ros.action_interface import DispatchedAction

MAX_SIGHTING_DISTANCE_M = 0.15       # the part must be within this of its registered pose
CAMERA_TIMEOUT_S = 1.0
IMAGE_MAX_AGE_S = 0.25               # parts lie still: a recent image is as good as a new one


def part_record(cell: SharedCell, part: str, part_type: str, bin_name: str) -> PartRecord:
    """The registered part (the population's CellModel); ActionFailure if it does not fit."""
    record = cell.world.find(lambda model: model.part(part))
    if record is None:
        raise ActionFailure(f"part {part} is not in the knowledge population's cell model")
    if record.type != part_type:
        raise ActionFailure(f"{part} is registered as {record.type}, not {part_type}")
    if record.bin != bin_name:
        raise ActionFailure(f"{part} is registered in {record.bin}, not {bin_name}")
    return record


def sense_part(cell: SharedCell, record: PartRecord, bin_name: str, wait: bool = True) -> Located:
    """World pose of the bin camera's detection of ``record``'s type nearest its registered pose,
    or the registered pose itself when the camera is silent (a blackout).

    ``wait``: wait for an image at most IMAGE_MAX_AGE_S old; else take the latest one. During a
    known blackout (no sensor spoke for ``sensor_silence.SILENT_AFTER_S``) no image is waited for.
    """
    io = cell.io
    camera = f"logical_camera_{bin_name}"
    if camera not in io.cameras:
        raise ActionFailure(f"no logical camera over {bin_name}")
    silent_since = cell.sensors_silent_since()
    view = None
    if silent_since is None:
        newer_than = now_s() - IMAGE_MAX_AGE_S if wait else None
        view = io.camera_view(camera, newer_than_s=newer_than, timeout_s=CAMERA_TIMEOUT_S)
    sighting = None
    if view is not None:
        bin_frame = io.frame_pose(f"{bin_name}_frame")
        if bin_frame is None:
            raise ActionFailure(f"TF has no {bin_name}_frame")
        found = nearest_sighting(record, bin_sightings(bin_name, view, bin_frame), MAX_SIGHTING_DISTANCE_M)
        sighting = None if found is None else (found.xyz, found.quat)
    located = locate(view is not None, sighting, (record.xyz, record.quat))
    if located is None:
        raise ActionFailure(f"{camera} sees no {record.type} within {MAX_SIGHTING_DISTANCE_M * 100:.0f} cm of "
                            f"where {record.name} was registered")
    return located


def describe_source(located: Located, camera: str) -> str:
    """How the log names where a target pose came from."""
    if located.source is PoseSource.SENSED:
        return "seen"
    return f"not seen ({camera} silent: sensor blackout?), taken at its last sensed pose"


class UrPick(ActionHandler):
    """Sensed-pose pick with attach confirmation and loss detection."""

    OPERATOR = "ur_pick"

    def run(self, action: DispatchedAction, should_stop: StopFn) -> str:
        _, station, part, part_type, bin_name = action.args
        io = self.cell.io
        self.check_stop(should_stop, "before picking")
        if io.attached():
            raise ActionFailure("the gripper already holds something")
        record = part_record(self.cell, part, part_type, bin_name)
        located = sense_part(self.cell, record, bin_name)
        target = located.pose
        q_now = self.cell.arm.current_q()
        with self.cell.motion_search.searching():   # wall time: paced as real time (search_signal)
            ready = self.cell.prefetcher.take(action.action_id)
            if ready is not None and ready.usable(q_now, target):
                motion, how = ready.motion, "prefetched"
            else:
                try:
                    motion = plan_pick(q_now, target, part_type, box_poses_world=list(self.cell.box_poses().values()),
                                       rail_shifts_m=PICK_RAIL_SHIFTS_M)
                except MotionError as error:
                    # geometric: no grasp, tilt or rail shift reaches it; the same pick would fail again
                    self.cell.exclude_part(part)
                    raise ActionFailure(f"no pick of {part} in {bin_name}: {error}; {part} is excluded from "
                                        f"the next problems (unreachable by any grasp or rail position)") from None
                how = "planned"
        offset_mm = 1000.0 * float(np.linalg.norm(np.subtract(target[0], record.xyz)))
        self.say(action, f"{part} {describe_source(located, f'logical_camera_{bin_name}')} at "
                         f"{np.round(target[0], 3).tolist()} ({offset_mm:.0f} mm from its registered pose); "
                         f"pick {motion.duration_s:.2f} s {how}")
        grasp = grasp_and_lift(self.cell, motion, target, part_type, part, "pick", "above the part", should_stop,
                               on_attached=lambda grasp: self.cell.prefetch_next(action, motion.lift.end, grasp))
        self.cell.set_held(HeldPart(part, part_type, grasp))
        if should_stop():
            raise ActionCancelled(f"stopped holding {part}")
        return f"holding {part}"
