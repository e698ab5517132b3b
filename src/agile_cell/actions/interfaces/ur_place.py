"""``ur_place ?a ?s ?k ?l ?x ?o``: put the held part (type ``?k``) at slot ``?l`` of box ``?x``.

The target is the slot's pose in the box frame (the population's CellModel) composed with
the box frame as TF reports it now (``world -> shipping_box_<n>_frame``). Steps: approach above
it (``attached`` watched: a drop in transit fails), descend to the release height, suction
off, confirm ``attached`` false, retreat; then a belt camera must see a part of type ``?k``
within ARIAC's 3 cm of the slot pose, and, when the box rests under a quality-control sensor,
the sensor must not report a faulty product there (else the action fails "faulty", so the
repair starts at once). When no motion places this part from here (geometric), the place is
excluded for the part held now (``SharedCell.exclude_place``) so it is not planned again.
"""
from __future__ import annotations

import math
from typing import List, Tuple

import rospy

from agile_cell.actions.box_checks import describe_poses, faulty_near, faulty_poses_in_box, sensor_over
from agile_cell.actions.interfaces.action_base import ActionHandler, SharedCell, StopFn
from agile_cell.actions.cell_io import now_s, wait_until
from agile_cell.actions.errors import ActionFailure
from agile_cell.cell.pose_rules import orientation_ok
from agile_cell.cell.poses import Pose, compose, planar_distance, relative, yaw_difference
from agile_cell.actions.sensing import SLOT_POSITION_TOLERANCE_M, world_products
from agile_cell.kinematics.grasp import MotionError
from agile_cell.kinematics.motion import PICK_RAIL_SHIFTS_M, RELEASE_DWELL_S, plan_place
from agile_cell.planning.ros.action_interface import DispatchedAction
from agile_cell.cell.poses import rpy_to_quat

RELEASE_TIMEOUT_S = 0.5
BOX_FRAME_MAX_AGE_S = 0.3
CHECK_TIMEOUT_S = 1.0
#: CPU s the place's motion search may take before it counts as impossible from here (the usual
#: place takes a fraction of a second; the dispatcher's deadline is about 3.6 x the planned time)
PLACE_PLANNING_BUDGET_S = 4.0
SETTLE_S = 0.2                     # the released part has settled in the box after this


def slot_pose(cell: SharedCell, slot: str, box: str, part_type: str) -> Pose:
    """The slot's pose in the box frame (the population's CellModel), on the box floor."""
    found = cell.world.find(lambda model: model.slot(slot))
    if found is None:
        raise ActionFailure(f"slot {slot} is not in the knowledge population's cell model")
    if found.box != box or found.type != part_type:
        raise ActionFailure(f"slot {slot} is a {found.type} in {found.box}, not a {part_type} in {box}")
    return (found.xyz[0], found.xyz[1], 0.0), rpy_to_quat(*found.rpy)


def place_target(cell: SharedCell, slot: str, box: str, part_type: str) -> Tuple[Pose, List[Pose]]:
    """(world pose of the slot now, every box's pose with ``box`` first), from TF."""
    box_pose = cell.io.frame_pose(f"{box}_frame", BOX_FRAME_MAX_AGE_S)
    if box_pose is None:
        raise ActionFailure(f"TF has no recent {box}_frame (shipped?)")
    target = compose(box_pose, slot_pose(cell, slot, box, part_type))
    return target, [box_pose] + list(cell.box_poses(exclude=box).values())


class UrPlace(ActionHandler):
    """Place at the slot pose in the box's sensed frame, release, confirm, check the result."""

    OPERATOR = "ur_place"
    WORKS_IN_BOX = True

    def run(self, action: DispatchedAction, should_stop: StopFn) -> str:
        _, station, part_type, slot, box, offset = action.args
        io = self.cell.io
        self.check_stop(should_stop, "before placing")
        held = self.held_part(part_type)
        target, boxes = place_target(self.cell, slot, box, part_type)
        q_now = self.cell.arm.current_q()
        with self.cell.motion_search.searching():   # wall time: paced as real time (search_signal)
            ready = self.cell.prefetcher.take(action.action_id)
            if ready is not None and ready.extra and ready.extra[0] is held.grasp and ready.usable(q_now, target):
                motion, how = ready.motion, "prefetched"
            else:
                try:
                    motion = plan_place(q_now, target, held.grasp, box_poses_world=boxes,
                                        rail_shifts_m=PICK_RAIL_SHIFTS_M, budget_s=PLACE_PLANNING_BUDGET_S)
                except MotionError as error:
                    # geometric: this part, held as it is, goes into this box from nowhere near here
                    self.cell.exclude_place(station, box, offset)
                    raise ActionFailure(f"no place into {slot} of {box}: {error}; placing the held {held.type} into "
                                        f"{box} from {station} at {offset} is excluded while it is held") from None
                how = "planned"
        # the search can outlast the action's time on a loaded machine: a place cancelled meanwhile
        # must not go on (its product would lie in a slot the knowledge base calls empty)
        self.check_stop(should_stop, "before moving to the box, the part still held")
        self.say(action, f"{held.name} -> {slot} in {box} at {[round(v, 3) for v in target[0]]}, "
                         f"{motion.duration_s:.2f} s {how}")
        self.cell.prefetch_next(action, motion.retreat.end)
        lost = []

        def watch() -> None:
            if not lost and not io.attached():
                lost.append(now_s())

        self.cell.arm.run(motion.approach, "place approach", on_tick=watch)
        self.cell.arm.run(motion.descend, "place descend", on_tick=watch)
        if lost:
            io.set_suction(False)
            self.cell.set_held(None)
            self.cell.arm.run(motion.retreat, "retreat after a drop")
            raise ActionFailure(f"{held.name} was dropped on the way to {box} (attached went false)")
        if not io.set_suction(False):
            raise ActionFailure("/ariac/gripper/control refused to disable suction")
        released = wait_until(lambda: not io.attached(), RELEASE_TIMEOUT_S)
        rospy.sleep(RELEASE_DWELL_S)
        released_s = now_s()
        self.cell.set_held(None)
        self.cell.arm.run(motion.retreat, "place retreat")
        if not released:
            raise ActionFailure(f"{held.name} still attached {RELEASE_TIMEOUT_S:.1f} s after the suction was off")
        self._check(box, slot, part_type, target, released_s + SETTLE_S)
        self._quality_check(box, slot, target, released_s + SETTLE_S)
        return f"{held.name} in {slot}"

    def _quality_check(self, box: str, slot: str, target: Pose, image_after_s: float) -> None:
        """Under a quality-control sensor, an image taken after ``image_after_s`` must report no
        faulty product at the slot (sensors silent: nothing to check; qc_check reads it later)."""
        io = self.cell.io
        box_pose = io.frame_pose(f"{box}_frame", BOX_FRAME_MAX_AGE_S)
        sensor = None if box_pose is None else sensor_over(box_pose[0][1])
        if sensor is None or sensor not in io.quality_control:
            return
        view = io.quality_control_view(sensor, newer_than_s=image_after_s, timeout_s=CHECK_TIMEOUT_S)
        if view is None:
            return
        faulty = faulty_near(faulty_poses_in_box(view, box_pose), relative(box_pose, target)[0],
                             SLOT_POSITION_TOLERANCE_M)
        if faulty is not None:
            raise ActionFailure(f"faulty: {sensor} reports the product just placed in {slot} of {box} faulty "
                                f"(at {describe_poses([faulty])}, box frame)")

    def _check(self, box: str, slot: str, part_type: str, target: Pose, image_after_s: float) -> None:
        """A belt camera image taken after ``image_after_s`` must show a ``part_type`` at the slot's
        pose by ARIAC's checks (3 cm, not flipped, yaw within 0.1 rad; compared in the box frame the
        place aimed at). Otherwise the place failed: the re-sense reads the product as a stray."""
        io = self.cell.io
        box_pose = io.frame_pose(f"{box}_frame", BOX_FRAME_MAX_AGE_S)
        if box_pose is None:
            return
        position = self.cell.layout.belt_positions[self.cell.layout.nearest_position_index(box_pose[0][1])]
        camera = f"logical_camera_belt_{position}"
        if camera not in io.cameras:
            return
        view = io.camera_view(camera, newer_than_s=image_after_s, timeout_s=CHECK_TIMEOUT_S)
        if view is None:
            return                       # sensors silent (blackout): nothing to check against
        slot_local = relative(box_pose, target)
        best, best_quat = math.inf, None
        for model_type, world in world_products([view]):
            if model_type != part_type:
                continue
            local = relative(box_pose, world)
            gap = planar_distance(local[0], slot_local[0])
            if gap < best:
                best, best_quat = gap, local[1]
        if best > SLOT_POSITION_TOLERANCE_M:
            raise ActionFailure(f"{camera} sees no {part_type} within {SLOT_POSITION_TOLERANCE_M * 100:.0f} cm of "
                                f"{slot} (nearest {best * 100:.1f} cm)")
        if not orientation_ok(best_quat, slot_local[1]):
            off = yaw_difference(best_quat, slot_local[1])
            raise ActionFailure(f"{camera} sees the {part_type} at {slot} turned or flipped (yaw off by {off:.2f} rad)")
