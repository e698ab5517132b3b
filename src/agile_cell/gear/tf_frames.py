"""The cell's TF frames (tf2_ros broadcasters), fed by the simulation thread.

Static (``/tf_static``, sent once, all in one message since a latched static message replaces
the previous one): ``world`` -> ``bin1_frame``..``bin5_frame``, ``belt_frame``, every
``<sensor>_frame`` (break beams, logical cameras, a team's ray sensors, QC sensors) and ``linear_arm_actuator`` (the
root link of ``robot_description``: robot_state_publisher adds the arm's links under it).

Dynamic (``/tf``, stamp = sim time): ``world`` -> ``shipping_box_<k>_frame`` (the box frame:
centre of the base's top surface) for each box still in the cell at ``BOX_FRAMES_PERIOD_S``
(50 Hz sim time), and with every camera image (10 Hz) ``<camera>_frame`` ->
``<camera>_<model>_frame`` for what it sees (see :mod:`agile_cell.gear.conversions`).
/tf is published as tf2_ros's TransformBroadcaster does (one TFMessage per call), but without a
queue, like the node's other topics (see :func:`agile_cell.gear.publishers.sync_publisher`).
"""
from __future__ import annotations

from typing import List

import tf2_ros
from geometry_msgs.msg import TransformStamped
from tf2_msgs.msg import TFMessage

from agile_cell.gear.conversions import (WORLD_FRAME, camera_model_transforms, frame_name,
                                         transform_msg)
from agile_cell.gear.publishers import Images, sync_publisher
from agile_cell.cell import ur10_spec
from agile_cell.gear.timing import PeriodicSchedule
from agile_cell.sim.cell import Cell

BOX_FRAMES_PERIOD_S = 0.02


class CellTf:
    """Static frames at construction; :meth:`publish_due` after every physics step."""

    def __init__(self, cell: Cell, box_frames_period_s: float = BOX_FRAMES_PERIOD_S) -> None:
        self.cell = cell
        self.static_broadcaster = tf2_ros.StaticTransformBroadcaster()
        self.tf_publisher = sync_publisher("/tf", TFMessage)
        self._boxes_due = PeriodicSchedule(box_frames_period_s)
        self.static_broadcaster.sendTransform(self.static_transforms(cell.sim_time_s))

    def static_transforms(self, stamp_s: float) -> List[TransformStamped]:
        """Bins, belt, sensors, and the rail (root of the robot's URDF, for robot_state_publisher)."""
        poses = dict(self.cell.bin_poses())
        poses["belt"] = self.cell.belt_pose()
        poses.update(self.cell.sensor_poses())
        transforms = [transform_msg(WORLD_FRAME, frame_name(name), xyz, quat, stamp_s)
                      for name, (xyz, quat) in poses.items()]
        transforms.append(transform_msg(WORLD_FRAME, ur10_spec.RAIL_ROOT_LINK, ur10_spec.RAIL_ORIGIN_XYZ,
                                        (0.0, 0.0, 0.0, 1.0), stamp_s))
        return transforms

    @property
    def has_listeners(self) -> bool:
        """True when someone subscribes to /tf."""
        return self.tf_publisher.get_num_connections() > 0

    def publish_due(self, now_s: float, images: Images) -> None:
        """Box frames when due, and the model frames of the images just taken."""
        transforms: List[TransformStamped] = []
        if self._boxes_due.due(now_s):
            transforms += [transform_msg(WORLD_FRAME, frame_name(name), xyz, quat, now_s)
                           for name, (xyz, quat) in self.cell.box_poses().items()]
        for camera, (image, anonymous) in images.items():
            transforms += camera_model_transforms(camera, image, now_s, anonymous)
        if transforms:
            self.tf_publisher.publish(TFMessage(transforms))
