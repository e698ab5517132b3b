"""The cell's sensors as the knowledge population reads them: ROS glue over CellIO, no policy."""
from __future__ import annotations

import time
from typing import Callable, Dict, List, Optional, Sequence, TypeVar

import rospy

from agile_cell.actions.cell_io import CellIO
from agile_cell.actions.cell_model import CellLayout
from agile_cell.actions.errors import PopulationError
from agile_cell.actions.part_registry import PartSighting
from agile_cell.actions.population.box_reader import BoxReader
from agile_cell.actions.sensing import bin_sightings

CAMERA_TIMEOUT_S = 1.0
BOX_FRAME_MAX_AGE_S = 0.5
POLL_S = 0.1
T = TypeVar("T")


def wait_for(read: Callable[[], Optional[T]], timeout_s: float, why_not: Callable[[], str]) -> T:
    """``read()`` once it is not None, polled for ``timeout_s`` wall s (PopulationError(why_not()) after)."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = read()
        if value is not None:
            return value
        if time.monotonic() > deadline or rospy.is_shutdown():
            raise PopulationError(why_not())
        time.sleep(POLL_S)


class PopulationSensors:
    """The bin cameras, the belt cameras and quality-control sensors (``boxes``), TF and the cell's states."""

    def __init__(self, layout: CellLayout) -> None:
        self.layout = layout
        self.bin_cameras = {b: f"logical_camera_{b}" for b in layout.bins}
        belt_cameras, qc_sensors = BoxReader.cameras(layout.belt_positions)
        self.io = CellIO(cameras=list(self.bin_cameras.values()) + list(belt_cameras) + list(qc_sensors))
        self.boxes = BoxReader(self.io, belt_cameras)

    def bin_sightings(self, since_s: float, timeout_s: float = CAMERA_TIMEOUT_S) -> Optional[List[PartSighting]]:
        """The parts every bin camera sees in an image taken after ``since_s`` (None: one is silent)."""
        sightings: List[PartSighting] = []
        for bin_name, camera in self.bin_cameras.items():
            view = self.io.camera_view(camera, newer_than_s=since_s, timeout_s=timeout_s)
            frame = self.io.frame_pose(f"{bin_name}_frame")
            if view is None or frame is None:
                return None
            sightings += bin_sightings(bin_name, view, frame)
        return sightings

    def box_frames(self, boxes: Sequence[str]) -> Dict[str, tuple]:
        """The poses of the ``boxes`` TF shows now (a shipped box has none)."""
        return self.io.box_frames(boxes, BOX_FRAME_MAX_AGE_S)

    def belt_still(self) -> bool:
        return self.io.conveyor_power() == 0.0

    def wait_for_boxes(self, timeout_s: float) -> Dict[str, tuple]:
        """The poses of the boxes on the belt, once TF shows one (wall s)."""
        return wait_for(lambda: self.box_frames(self.io.known_box_names()) or None, timeout_s,
                        lambda: "no shipping_box_<n>_frame in TF: no box on the belt?")

    def _silent_bins(self) -> List[str]:
        return [camera for bin_name, camera in self.bin_cameras.items()
                if self.io.camera_view(camera, timeout_s=0.0) is None
                or self.io.frame_pose(f"{bin_name}_frame") is None]

    def wait_for_bin_sensors(self, timeout_s: float) -> None:
        """Wait (wall s) until every bin camera has sent an image and every bin frame is in TF.

        At start-up, under load, the first images and the static TF can take longer than the
        1 s a later sensing round allows; the first fill must not fail on that.
        """
        wait_for(lambda: True if not self._silent_bins() else None, timeout_s,
                 lambda: f"no image or TF frame from {', '.join(self._silent_bins())} after {timeout_s:.0f} s")
