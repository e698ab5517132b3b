#!/usr/bin/env python3
"""rostest: a client written only against the GEAR-like interface fills and ships one order.

Trial ``test/data/gear/one_disk.yaml``: one disk in bin4, shipping_box_0 beside bin4, one order
of one disk at the box centre. The client reads the order (/ariac/orders), finds the disk with
/ariac/logical_camera_bin4 and the box with TF (``shipping_box_0_frame``), picks and places with
/ariac/arm/command + /ariac/gripper/control + /ariac/gripper/state (motions: the pure-math
agile_cell.kinematics.motion planners), runs the belt to right_nomansland (/ariac/conveyor/control, stop on
/ariac/break_beam_right_nomansland_change), ships with /ariac/drone, and checks ARIAC's score
block (~score_log_path) and /ariac/current_score: presence 1, bonus 1, pose 1.
"""
import os
import sys
import unittest
from typing import Dict

import genpy
import numpy as np
import rospy

from rostest_support import wait_for
import rostest
import tf2_ros
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from agile_cell.kinematics import motion, ur10
from agile_cell.kinematics.grasp import as_matrix
from agile_cell.kinematics.trajectory import JointPath
from osrf_gear.msg import LogicalCameraImage, Order, Proximity, VacuumGripperState
from osrf_gear.srv import ConveyorBeltControl, DroneControl, VacuumGripperControl
from agile_cell.node_init import init_rospy

PKG = "agile_cell"
TIMEOUT_S = 60.0
STATION = "bin4"
CAMERA = "/ariac/logical_camera_bin4"
BOX_FRAME = "shipping_box_0_frame"
JOINT_TOLERANCE = 0.003




# ---- the client --------------------------------------------------------------------------------------
class Latest:
    """Keeps the latest message of a topic."""

    def __init__(self, topic: str, msg_type) -> None:
        self.message = None
        self.all = []
        self.subscriber = rospy.Subscriber(topic, msg_type, self._on_message, queue_size=100)

    def _on_message(self, message) -> None:
        self.message = message
        self.all.append(message)


class InterfaceClient:
    """The cell as a team sees it: ARIAC topics, services and TF only."""

    def __init__(self) -> None:
        for name in ("/ariac/start_competition", "/ariac/gripper/control",
                     "/ariac/conveyor/control", "/ariac/drone"):
            rospy.wait_for_service(name, timeout=TIMEOUT_S)
        self.start = rospy.ServiceProxy("/ariac/start_competition", Trigger)
        self.gripper = rospy.ServiceProxy("/ariac/gripper/control", VacuumGripperControl)
        self.conveyor = rospy.ServiceProxy("/ariac/conveyor/control", ConveyorBeltControl)
        self.drone = rospy.ServiceProxy("/ariac/drone", DroneControl)
        self.state = Latest("/ariac/competition_state", String)
        self.orders = Latest("/ariac/orders", Order)
        self.joints = Latest("/ariac/joint_states", JointState)
        self.gripper_state = Latest("/ariac/gripper/state", VacuumGripperState)
        self.camera = Latest(CAMERA, LogicalCameraImage)
        self.drone_beam = Latest("/ariac/break_beam_right_nomansland_change", Proximity)
        self.score = Latest("/ariac/current_score", Float32)
        self.arm = rospy.Publisher("/ariac/arm/command", JointTrajectory, queue_size=10)
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        assert wait_for(lambda: self.joints.message is not None and self.state.message is not None
                        and self.gripper_state.message is not None and self.arm.get_num_connections() > 0, TIMEOUT_S)

    # -- arm --
    def joint_positions(self) -> np.ndarray:
        """Measured joints in ``ur10.JOINT_NAMES`` order (rail first) from /ariac/joint_states."""
        by_name: Dict[str, float] = dict(zip(self.joints.message.name, self.joints.message.position))
        return np.array([by_name[name] for name in ur10.JOINT_NAMES])

    def command(self, path: JointPath) -> None:
        """Publish a planned path as a JointTrajectory (positions, velocities, times)."""
        self.arm.publish(JointTrajectory(joint_names=list(ur10.JOINT_NAMES), points=[
            JointTrajectoryPoint(positions=list(point.positions), velocities=list(point.velocities),
                                 time_from_start=genpy.Duration.from_sec(point.time_from_start_s))
            for point in path.points]))

    def run(self, path: JointPath) -> None:
        """Command ``path`` and wait until the joints reach its last point."""
        self.command(path)
        goal = np.array(path.points[-1].positions)
        assert wait_for(lambda: float(np.max(np.abs(self.joint_positions() - goal))) < JOINT_TOLERANCE, TIMEOUT_S), \
            f"arm did not reach {np.round(goal, 3)}: at {np.round(self.joint_positions(), 3)}"

    # -- world --
    def frame(self, child: str) -> np.ndarray:
        """World pose (4x4) of a TF frame."""
        transform = self.tf_buffer.lookup_transform("world", child, rospy.Time(0), rospy.Duration(10.0))
        translation, rotation = transform.transform.translation, transform.transform.rotation
        return as_matrix(((translation.x, translation.y, translation.z),
                          (rotation.x, rotation.y, rotation.z, rotation.w)))

    def seen_part(self, part_type: str, newer_than: int = 0) -> np.ndarray:
        """World pose of the first ``part_type`` in a camera image (camera pose x model pose);
        ``newer_than``: wait for an image after that many."""
        assert wait_for(lambda: len(self.camera.all) > newer_than
                        and any(m.type == part_type for m in self.camera.all[-1].models), TIMEOUT_S)
        image = self.camera.all[-1]
        model = next(m for m in image.models if m.type == part_type)
        return as_matrix(_pose(image.pose)) @ as_matrix(_pose(model.pose))

    def box_still(self, box_frame: str) -> bool:
        """True once two box frame samples at least 50 ms (sim) apart differ by < 0.5 mm."""
        first = self.tf_buffer.lookup_transform("world", box_frame, rospy.Time(0), rospy.Duration(5.0))
        assert wait_for(lambda: self.tf_buffer.lookup_transform(
            "world", box_frame, rospy.Time(0)).header.stamp.to_sec() >= first.header.stamp.to_sec() + 0.05, TIMEOUT_S)
        second = self.tf_buffer.lookup_transform("world", box_frame, rospy.Time(0))
        return abs(second.transform.translation.y - first.transform.translation.y) < 5e-4


def _pose(pose) -> tuple:
    """(xyz, quat_xyzw) of a geometry_msgs/Pose."""
    return ((pose.position.x, pose.position.y, pose.position.z),
            (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w))


class TestCellPickPlace(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_cell_pick_place")
        cls.score_log_path = rospy.get_param("~score_log_path")
        if os.path.exists(cls.score_log_path):
            os.remove(cls.score_log_path)
        cls.client = InterfaceClient()

    def read_score_log(self) -> str:
        """The node's score block so far ('' before it is written)."""
        if not os.path.exists(self.score_log_path):
            return ""
        with open(self.score_log_path, encoding="utf-8") as stream:
            return stream.read()

    def test_pick_place_ship_and_score_one_disk(self) -> None:
        client = self.client
        self.assertTrue(client.start().success)
        self.assertTrue(wait_for(lambda: client.state.message.data == "go", TIMEOUT_S))
        self.assertTrue(wait_for(lambda: client.orders.message is not None, TIMEOUT_S))
        shipment = client.orders.message.shipments[0]
        product = shipment.products[0]
        self.assertEqual((shipment.shipment_type, product.type), ("order_0_shipment_0", "disk_part"))

        # To the bin4 station, then pick: approach, suction on, descend until attached, lift.
        box_pose = client.frame(BOX_FRAME)
        client.run(motion.plan_move_rail(client.joint_positions(), motion.station_rail_position(STATION),
                                         facing=motion.FACING_BINS, box_poses_world=[box_pose]))
        pick = motion.plan_pick(client.joint_positions(), client.seen_part(product.type), product.type,
                                box_poses_world=[box_pose])
        client.run(pick.approach)
        self.assertTrue(client.gripper(enable=True).success)
        client.command(pick.descend)
        self.assertTrue(wait_for(lambda: client.gripper_state.message.attached, TIMEOUT_S), "no attach")
        images = len(client.camera.all)
        grasp = motion.grasp_from_poses(ur10.suction_face_pose_world(client.joint_positions()),
                                        client.seen_part(product.type, newer_than=images), product.type)
        client.run(pick.lift)
        self.assertTrue(client.gripper_state.message.attached, "dropped the disk")

        # Place at the order's pose (box frame) in the box (TF), release, retreat.
        target = client.frame(BOX_FRAME) @ as_matrix(_pose(product.pose))
        place = motion.plan_place(client.joint_positions(), target, grasp, box_poses_world=[box_pose])
        client.run(place.approach)
        client.run(place.descend)
        self.assertTrue(client.gripper(enable=False).success)
        self.assertTrue(wait_for(lambda: not client.gripper_state.message.attached, TIMEOUT_S))
        client.run(place.retreat)

        # Belt to the drone: run toward +y, stop on the right_nomansland beam's rising edge.
        self.assertTrue(client.conveyor(power=-100.0).success)
        self.assertTrue(wait_for(lambda: client.drone_beam.message is not None
                                 and client.drone_beam.message.object_detected, TIMEOUT_S))
        self.assertTrue(client.conveyor(power=0.0).success)
        self.assertTrue(wait_for(lambda: client.box_still(BOX_FRAME), TIMEOUT_S))
        answer = client.drone(shipment_type=shipment.shipment_type)
        self.assertTrue(answer.success)

        # Every order shipped: end_game then done; ARIAC's score block counts the disk.
        self.assertTrue(wait_for(lambda: client.state.message.data == "done", TIMEOUT_S))
        self.assertTrue(wait_for(lambda: client.score.message is not None
                                 and client.score.message.data == 3.0, TIMEOUT_S))
        self.assertTrue(wait_for(lambda: "</game_score>" in self.read_score_log(), TIMEOUT_S))
        report = self.read_score_log()
        block = report[report.index("<shipment_score order_0_shipment_0>"):]
        self.assertIn("Submitted: [true]", block)
        self.assertIn("Product presence score: [1]", block)
        self.assertIn("All products bonus: [1]", block)
        self.assertIn("Product pose score: [1]", block)
        self.assertIn("Total game score: [3]", report)


if __name__ == "__main__":
    rostest.rosrun(PKG, "test_cell_pick_place", TestCellPickPlace, sys.argv)
