#!/usr/bin/env python3
"""rostest: what RViz shows of the cell: markers for bins, belt, boxes and parts that follow the
simulation, and a TF tree in which every marker frame and every robot link resolves to world."""
import sys
import unittest
import xml.etree.ElementTree as ElementTree

import rospy
import rostest
import tf2_ros
from visualization_msgs.msg import Marker, MarkerArray

import rostest_support
from agile_cell.node_init import init_rospy

TIMEOUT_S = 30.0


class TestCellRviz(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_cell_rviz")
        cls.arrays = []
        cls.sub = rospy.Subscriber("/ariac/cell/markers", MarkerArray, cls.arrays.append, queue_size=10)
        cls.tf_buffer = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)

    def test_markers_show_bins_belt_boxes_and_parts(self):
        self.assertTrue(rostest_support.wait_for(lambda: len(self.arrays) >= 2, TIMEOUT_S), "no markers")
        markers = [m for m in self.arrays[-1].markers if m.action == Marker.ADD]
        by_ns = {}
        for marker in markers:
            by_ns.setdefault(marker.ns, []).append(marker)
        self.assertEqual(len(by_ns.get("bins", [])), 5)
        self.assertEqual(len(by_ns.get("belt", [])), 1)
        self.assertGreaterEqual(len(by_ns.get("shipping_boxes", [])), 1)
        self.assertEqual(len(by_ns.get("parts", [])), 15)        # the default trial's disks
        self.assertEqual(self.arrays[-1].markers[0].action, Marker.DELETEALL)   # stale ones go

    def test_every_marker_frame_and_robot_link_resolves_to_world(self):
        self.assertTrue(rostest_support.wait_for(lambda: bool(self.arrays), TIMEOUT_S), "no markers")
        frames = {m.header.frame_id for m in self.arrays[-1].markers if m.action == Marker.ADD}
        urdf = ElementTree.fromstring(rospy.get_param("/robot_description"))
        links = {link.get("name") for link in urdf.iter("link")}
        self.assertIn("vacuum_gripper_link", links)
        for frame in sorted(frames | links):
            self.assertTrue(rostest_support.wait_for(
                lambda: self.tf_buffer.can_transform("world", frame, rospy.Time(0)), TIMEOUT_S),
                f"{frame} does not resolve to world")


if __name__ == "__main__":
    rostest.rosrun("agile_cell", "test_cell_rviz", TestCellRviz, sys.argv)
