"""The population's reading of the boxes: belt cameras for what lies in them, quality control for
what is faulty (ROS glue over :mod:`agile_cell.actions.box_contents`).

Quality control is read only while the belt is still and for a box resting under a sensor
(:func:`agile_cell.actions.box_checks.sensor_over`); what it reports is remembered by the
:class:`~agile_cell.actions.box_contents.BoxWatch` until the product leaves the box: a reading
without it, or a take-out of it that succeeded (:class:`.running_actions.RunningActions`; then a
good product placed where it lay is read as good, even before any reading without it). A silent
sensor (blackout) changes nothing.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Callable, Dict, FrozenSet, Mapping, Optional, Sequence, Tuple

import rospy

from agile_cell.actions.box_checks import faulty_poses_in_box, quality_control_sensors, sensor_over
from agile_cell.actions.box_contents import BoxWatch, Product
from agile_cell.actions.cell_io import CellIO
from agile_cell.actions.orders import Slot
from agile_cell.actions.population.running_actions import RunningActions
from agile_cell.actions.sensing import box_products, world_products

CAMERA_TIMEOUT_S = 1.0
QC_TIMEOUT_S = 0.5


@dataclass(frozen=True)
class BoxesRead:
    """slot -> filled, the blocked slots, box -> its strays' names and the lost slots (a product no
    pick can lift lies on them: ``BoxReading.lost``), for the boxes read."""

    filled: Mapping[str, bool] = field(default_factory=dict)
    blocked: FrozenSet[str] = frozenset()
    strays: Mapping[str, Tuple[str, ...]] = field(default_factory=dict)
    lost: FrozenSet[str] = frozenset()


class BoxReader:
    """Reads the boxes' contents through ``io`` (its cameras must include the belt and QC ones);
    ``running``: the dispatched actions (a new follower of the dispatcher if not given)."""

    def __init__(self, io: CellIO, belt_cameras: Sequence[str], running: Optional[RunningActions] = None) -> None:
        self.io = io
        self.belt_cameras = list(belt_cameras)
        self.watch = BoxWatch()
        self.product_counts: Dict[str, int] = {}
        self.running = running if running is not None else RunningActions()

    def _forget_taken_out(self) -> None:
        for name in self.running.pop_taken_out():
            self.watch.taken_out(name)

    @staticmethod
    def cameras(belt_positions: Sequence[str]) -> Tuple[Tuple[str, ...], Tuple[str, ...]]:
        """(belt camera names, quality-control sensor names) to give CellIO."""
        return tuple(f"logical_camera_belt_{p}" for p in belt_positions), quality_control_sensors()

    def read(self, since_s: float, box_poses: Mapping[str, tuple], belt_still: Optional[bool],
             slots_of_box: Callable[[str], Sequence[Slot]]) -> BoxesRead:
        """Read every box in ``box_poses`` (images taken after ``since_s``); nothing when a belt
        camera is silent."""
        self._forget_taken_out()
        views = [self.io.camera_view(c, newer_than_s=since_s, timeout_s=CAMERA_TIMEOUT_S) for c in self.belt_cameras]
        if not all(view is not None for view in views):
            return BoxesRead()
        if belt_still:
            self._read_quality_control(since_s, box_poses)
        return self._read_boxes(self.watch, world_products(views), box_poses, slots_of_box, self.product_counts)

    def peek(self, since_s: float, box_poses: Mapping[str, tuple], slots_of_box: Callable[[str], Sequence[Slot]],
             timeout_s: float = 0.0) -> Optional[BoxesRead]:
        """What ``read`` would say now, changing nothing (no quality-control reading, the watch's
        memory untouched but for the strays taken out: continuous sensing compares before anything
        is committed); None when a belt camera has no image newer than ``since_s`` within ``timeout_s``."""
        self._forget_taken_out()
        views = [self.io.camera_view(c, newer_than_s=since_s, timeout_s=timeout_s) for c in self.belt_cameras]
        if not all(view is not None for view in views):
            return None
        return self._read_boxes(copy.deepcopy(self.watch), world_products(views), box_poses, slots_of_box, {})

    @staticmethod
    def _read_boxes(watch: BoxWatch, products: Sequence, box_poses: Mapping[str, tuple],
                    slots_of_box: Callable[[str], Sequence[Slot]], counts: Dict[str, int]) -> BoxesRead:
        filled: Dict[str, bool] = {}
        blocked = set()
        lost = set()
        strays: Dict[str, Tuple[str, ...]] = {}
        for box, pose in box_poses.items():
            inside = [Product(p.type, p.pose[0], p.pose[1]) for p in box_products(products, pose)]
            counts[box] = len(inside)
            slots = slots_of_box(box)
            reading = watch.read(box, slots, inside)
            filled.update({s.name: s.name in reading.filled for s in slots})
            blocked |= reading.blocked
            lost |= reading.lost
            strays[box] = tuple(sorted(s.name for s in reading.strays))
        return BoxesRead(filled, frozenset(blocked), strays, frozenset(lost))

    def _read_quality_control(self, since_s: float, box_poses: Mapping[str, tuple]) -> None:
        for box, pose in box_poses.items():
            sensor = sensor_over(pose[0][1])
            if sensor is None or sensor not in self.io.cameras:
                continue
            view = self.io.camera_view(sensor, newer_than_s=since_s, timeout_s=QC_TIMEOUT_S)
            if view is None:
                continue                      # silent (blackout): keep what is known
            faulty = [p[0] for p in faulty_poses_in_box(view, pose)]
            for xyz in self.watch.quality_control(box, faulty):
                rospy.logwarn("%s: %s reports a faulty product in %s at [%.3f, %.3f] (box frame): it is taken out "
                              "and replaced before the box ships", rospy.get_name(), sensor, box, xyz[0], xyz[1])
