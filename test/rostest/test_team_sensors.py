#!/usr/bin/env python3
"""rostest: a team sensor layout (trial test/data/gear/team_sensors.yaml).

Each of its sensors publishes on ``/ariac/<name>`` with GEAR's message type (break beams also
``<name>_change``), ARIAC's quality-control sensors are still there, the default layout's are
not, and TF has ``<name>_frame`` for each and ``logical_camera_1_<model>_frame`` for the disk the
camera sees.
"""
import sys
import unittest
from typing import Dict, Set

import rospy
import rostest
import tf2_ros
from osrf_gear.msg import LogicalCameraImage, Proximity
from sensor_msgs.msg import LaserScan, PointCloud, Range
from tf2_msgs.msg import TFMessage

from agile_cell.node_init import init_rospy
from rostest_support import wait_for

TIMEOUT_S = 60.0
SENSORS = {
    "logical_camera_1": LogicalCameraImage,
    "break_beam_1": Proximity,
    "break_beam_1_change": Proximity,
    "proximity_sensor_1": Range,
    "laser_profiler_1": LaserScan,
    "depth_camera_1": PointCloud,
    "quality_control_sensor_1": LogicalCameraImage,
}


class TestTeamSensors(unittest.TestCase):
    def setUp(self) -> None:
        init_rospy("test_team_sensors")
        self.messages: Dict[str, object] = {}
        self.dynamic_frames: Set[str] = set()
        for name, message_type in SENSORS.items():
            rospy.Subscriber("/ariac/" + name, message_type, self._keeper(name), queue_size=1)
        rospy.Subscriber("/tf", TFMessage, self._on_tf, queue_size=50)
        self.buffer = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.buffer)

    def _keeper(self, name: str):
        def keep(message: object) -> None:
            self.messages[name] = message
        return keep

    def _on_tf(self, message: TFMessage) -> None:
        self.dynamic_frames.update(transform.child_frame_id for transform in message.transforms)

    def test_each_sensor_publishes_its_type_with_its_frame(self) -> None:
        self.assertTrue(wait_for(lambda: set(self.messages) == set(SENSORS), TIMEOUT_S),
                        f"no message from {sorted(set(SENSORS) - set(self.messages))}")
        self.assertTrue(self.messages["break_beam_1"].object_detected)    # across shipping_box_0
        self.assertAlmostEqual(self.messages["proximity_sensor_1"].range, 0.10, delta=0.01)
        self.assertEqual(len(self.messages["laser_profiler_1"].ranges), 400)
        self.assertGreater(len(self.messages["depth_camera_1"].points), 0)
        seen = [model.type for model in self.messages["logical_camera_1"].models]
        self.assertEqual(seen, ["disk_part"])
        for name in ("logical_camera_1", "break_beam_1", "proximity_sensor_1", "laser_profiler_1",
                     "depth_camera_1", "quality_control_sensor_1"):
            frame = name + "_frame"
            self.assertTrue(wait_for(lambda: self.buffer.can_transform("world", frame, rospy.Time(0)),
                                     TIMEOUT_S), f"no TF frame {frame}")
        self.assertTrue(wait_for(lambda: any(frame.startswith("logical_camera_1_disk_part_")
                                             for frame in self.dynamic_frames), TIMEOUT_S),
                        f"no logical_camera_1_<model>_frame in {sorted(self.dynamic_frames)}")
        self.assertFalse(self.buffer.can_transform("world", "logical_camera_bin1_frame", rospy.Time(0)))


if __name__ == "__main__":
    rostest.rosrun("agile_cell", "test_team_sensors", TestTeamSensors, sys.argv)
