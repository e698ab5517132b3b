#!/usr/bin/env python3
"""rostest: the GEAR-like interface of /ariac/cell (see cell_interface.test).

The node runs headless as fast as it can (real_time_factor 0) on the default trial. The tests
run in order (numbered): names and types, refusals before the start, the state machine, the
belt (speed from TF, arrivals from the break beams), the arm, the end of the game.
"""
import subprocess
import sys
import unittest
from typing import Dict, List, Tuple

import genpy
import rosgraph.masterapi
import rospy

from rostest_support import wait_for
import rosservice
import rostest
import tf2_ros
from rosgraph_msgs.msg import Clock, Log
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from osrf_gear.msg import ConveyorBeltState, LogicalCameraImage, Order, Proximity, VacuumGripperState
from agile_cell.cell import layout
from osrf_gear.srv import ConveyorBeltControl, DroneControl, VacuumGripperControl
from agile_cell.node_init import init_rospy

PKG = "agile_cell"
TIMEOUT_S = 30.0
BELT_SPEED_MPS = 0.2
BEAMS = [f"break_beam_{position}" for position in layout.BELT_POSITIONS]
CAMERAS = ([f"logical_camera_{name}" for name in layout.BIN_NAMES]
           + [f"logical_camera_belt_{position}" for position in layout.BELT_POSITIONS])

EXPECTED_TOPICS: Dict[str, str] = {
    "/clock": "rosgraph_msgs/Clock",
    "/ariac/cell/clock_coarse": "rosgraph_msgs/Clock",
    "/ariac/competition_state": "std_msgs/String",
    "/ariac/orders": "osrf_gear/Order",
    "/ariac/arm/command": "trajectory_msgs/JointTrajectory",
    "/ariac/joint_states": "sensor_msgs/JointState",
    "/ariac/gripper/state": "osrf_gear/VacuumGripperState",
    "/ariac/cell/gripper_state_changes": "osrf_gear/VacuumGripperState",
    "/ariac/conveyor/state": "osrf_gear/ConveyorBeltState",
    "/ariac/quality_control_sensor_1": "osrf_gear/LogicalCameraImage",
    "/ariac/quality_control_sensor_2": "osrf_gear/LogicalCameraImage",
    "/ariac/drone/state": "std_msgs/String",
    "/ariac/shipping_boxes": "osrf_gear/ShippingBoxContents",
    "/ariac/current_score": "std_msgs/Float32",
    "/tf": "tf2_msgs/TFMessage",
    "/tf_static": "tf2_msgs/TFMessage",
}
EXPECTED_TOPICS.update({f"/ariac/{beam}": "osrf_gear/Proximity" for beam in BEAMS})
EXPECTED_TOPICS.update({f"/ariac/{beam}_change": "osrf_gear/Proximity" for beam in BEAMS})
EXPECTED_TOPICS.update({f"/ariac/{camera}": "osrf_gear/LogicalCameraImage" for camera in CAMERAS})

EXPECTED_SERVICES: Dict[str, str] = {
    "/ariac/start_competition": "std_srvs/Trigger",
    "/ariac/end_competition": "std_srvs/Trigger",
    "/ariac/gripper/control": "osrf_gear/VacuumGripperControl",
    "/ariac/conveyor/control": "osrf_gear/ConveyorBeltControl",
    "/ariac/drone": "osrf_gear/DroneControl",
    "/ariac/submit_shipment": "osrf_gear/SubmitShipment",
    "/ariac/material_locations": "osrf_gear/GetMaterialLocations",
}




class Latest:
    """Keeps the latest message of a topic (and optionally every message)."""

    def __init__(self, topic: str, msg_type, keep_all: bool = False) -> None:
        self.message = None
        self.all: List = []
        self.keep_all = keep_all
        self.subscriber = rospy.Subscriber(topic, msg_type, self._on_message, queue_size=100)

    def _on_message(self, message) -> None:
        self.message = message
        if self.keep_all:
            self.all.append(message)


class TestCellInterface(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_cell_interface")
        for name in EXPECTED_SERVICES:
            rospy.wait_for_service(name, timeout=TIMEOUT_S)
        cls.start = rospy.ServiceProxy("/ariac/start_competition", Trigger)
        cls.end = rospy.ServiceProxy("/ariac/end_competition", Trigger)
        cls.gripper = rospy.ServiceProxy("/ariac/gripper/control", VacuumGripperControl)
        cls.conveyor = rospy.ServiceProxy("/ariac/conveyor/control", ConveyorBeltControl)
        cls.drone = rospy.ServiceProxy("/ariac/drone", DroneControl)
        cls.state = Latest("/ariac/competition_state", String, keep_all=True)
        cls.orders = Latest("/ariac/orders", Order, keep_all=True)
        cls.gripper_state = Latest("/ariac/gripper/state", VacuumGripperState)
        cls.gripper_changes = Latest("/ariac/cell/gripper_state_changes", VacuumGripperState, keep_all=True)
        cls.conveyor_state = Latest("/ariac/conveyor/state", ConveyorBeltState)
        cls.joints = Latest("/ariac/joint_states", JointState)
        cls.camera = Latest("/ariac/logical_camera_bin1", LogicalCameraImage)
        cls.rosout = Latest("/rosout", Log, keep_all=True)
        cls.coarse_clock = Latest("/ariac/cell/clock_coarse", Clock, keep_all=True)
        cls.beam_changes = {beam: Latest(f"/ariac/{beam}_change", Proximity, keep_all=True)
                            for beam in BEAMS}
        cls.beam = Latest("/ariac/break_beam_bin1", Proximity)
        cls.tf_buffer = tf2_ros.Buffer(cache_time=rospy.Duration(60.0))
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        # every state topic has spoken once: later checks read .message without a None guard
        assert wait_for(lambda: all(latest.message is not None for latest in
                                    (cls.state, cls.joints, cls.gripper_state, cls.conveyor_state)), TIMEOUT_S)

    def box_y(self, box: str) -> Tuple[float, float, float]:
        """(x, y, stamp_s) of the latest box frame in world."""
        transform = self.tf_buffer.lookup_transform("world", f"{box}_frame", rospy.Time(0),
                                                    rospy.Duration(5.0))
        return (transform.transform.translation.x, transform.transform.translation.y,
                transform.header.stamp.to_sec())

    # ---- 1: names and types ---------------------------------------------------------------------
    def test_1_every_topic_and_service_exists_with_its_type(self) -> None:
        master = rosgraph.masterapi.Master("/test_cell_interface")
        wait_for(lambda: set(EXPECTED_TOPICS) <= {n for n, _ in master.getTopicTypes()}, TIMEOUT_S)
        types = dict(master.getTopicTypes())
        for topic, msg_type in EXPECTED_TOPICS.items():
            self.assertEqual(types.get(topic), msg_type, topic)
        publishers = {topic: nodes for topic, nodes in master.getSystemState()[0]}
        subscribers = {topic: nodes for topic, nodes in master.getSystemState()[1]}
        for topic in EXPECTED_TOPICS:
            if topic == "/ariac/arm/command":
                self.assertIn("/ariac/cell", subscribers.get(topic, []), topic)
            else:
                self.assertIn("/ariac/cell", publishers.get(topic, []), topic)
        for service, srv_type in EXPECTED_SERVICES.items():
            self.assertEqual(rosservice.get_service_type(service), srv_type, service)

    def test_1_sensor_messages_carry_frames_sim_stamps_and_the_gripper_joint(self) -> None:
        self.assertTrue(wait_for(lambda: self.beam.message is not None
                                 and self.camera.message is not None, TIMEOUT_S))
        self.assertEqual(self.beam.message.header.frame_id, "break_beam_bin1_frame")
        self.assertLess(abs(self.beam.message.header.stamp.to_sec() - rospy.get_time()), 1.0)
        self.assertIn("vacuum_gripper_joint", self.joints.message.name)
        self.assertEqual(len(self.joints.message.name), 8)
        self.assertEqual({m.type for m in self.camera.message.models}, {"disk_part"})
        self.assertEqual(len(self.camera.message.models), 3)
        for frame in ["bin1_frame", "belt_frame", "break_beam_bin3_frame",
                      "logical_camera_bin2_frame", "quality_control_sensor_1_frame"]:
            self.assertTrue(self.tf_buffer.can_transform("world", frame, rospy.Time(0),
                                                         rospy.Duration(5.0)), frame)
        # bin1 holds the default trial's disk_part_7..9 (GEAR names bin5's disks first)
        camera_part = self.tf_buffer.lookup_transform("world", "logical_camera_bin1_disk_part_7_frame",
                                                      rospy.Time(0), rospy.Duration(5.0))
        self.assertLess(abs(camera_part.transform.translation.x - layout.BIN_X_M), 0.3)

    def test_1_the_coarse_clock_is_the_sim_time_every_10_ms(self) -> None:
        self.assertTrue(wait_for(lambda: len(self.coarse_clock.all) >= 20, TIMEOUT_S))
        times_s = [m.clock.to_sec() for m in list(self.coarse_clock.all)]
        for earlier, later in zip(times_s, times_s[1:]):
            steps = (later - earlier) / 0.01
            self.assertGreaterEqual(steps, 0.999, (earlier, later))           # never back, never faster
            self.assertAlmostEqual(steps, round(steps), delta=1e-3)          # on the 10 ms grid
        self.assertLessEqual(times_s[-1], rospy.get_time() + 0.01)           # the same time as /clock

    # ---- 2: before the start --------------------------------------------------------------------
    def test_2_before_the_start_belt_and_drone_refuse_and_the_gripper_answers(self) -> None:
        self.assertEqual(self.state.message.data, "init")
        self.assertFalse(self.conveyor(power=-100.0).success)
        self.assertFalse(self.drone(shipment_type="order_0_shipment_0").success)
        self.assertTrue(self.gripper(enable=True).success)
        self.assertTrue(wait_for(lambda: self.gripper_state.message.enabled, TIMEOUT_S))
        self.assertFalse(self.gripper_state.message.attached)
        self.assertTrue(self.gripper(enable=False).success)
        self.assertTrue(wait_for(lambda: not self.gripper_state.message.enabled, TIMEOUT_S))
        # the on-change copy: each state once, the last one the current state
        self.assertTrue(wait_for(lambda: len(self.gripper_changes.all) >= 3, TIMEOUT_S))
        states = [(m.enabled, m.attached) for m in self.gripper_changes.all]
        self.assertEqual(states[-3:], [(False, False), (True, False), (False, False)], states)

    # ---- 3: start ------------------------------------------------------------------------------------
    def test_3_start_goes_to_go_once_and_announces_the_orders(self) -> None:
        answer = self.start()
        self.assertTrue(answer.success, answer.message)
        self.assertTrue(wait_for(lambda: self.state.message.data == "go", TIMEOUT_S), self.state.message.data)
        again = self.start()
        self.assertFalse(again.success)
        self.assertEqual(again.message, "cannot start if not in 'init' state")
        self.assertTrue(wait_for(lambda: len(self.orders.all) >= 2, TIMEOUT_S), [o.order_id for o in self.orders.all])
        # (a reconnection is sent the orders again: compare distinct ids)
        order_ids = [o.order_id for o in self.orders.all]
        self.assertEqual(sorted(set(order_ids), key=order_ids.index), ["order_0", "order_1"])
        shipment = self.orders.all[0].shipments[0]
        self.assertEqual(shipment.shipment_type, "order_0_shipment_0")
        self.assertEqual(len(shipment.products), 6)
        # a client that subscribes after both announcements gets both, in order (a latch keeps the last only)
        late = subprocess.run(["rostopic", "echo", "-n", "2", "/ariac/orders/order_id"], stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, universal_newlines=True, timeout=TIMEOUT_S)
        self.assertEqual(late.returncode, 0, late.stdout)
        self.assertLess(late.stdout.find("order_0"), late.stdout.find("order_1"), late.stdout)
        self.assertGreaterEqual(late.stdout.find("order_0"), 0, late.stdout)
        self.assertTrue(wait_for(lambda: self.conveyor_state.message.enabled, TIMEOUT_S), self.conveyor_state.message)

    # ---- 4: belt, beams, drone ------------------------------------------------------------------------
    def test_4_belt_power_rules_speed_and_break_beam_arrivals(self) -> None:
        self.assertFalse(self.conveyor(power=30.0).success)
        self.assertFalse(self.drone(shipment_type="order_0_shipment_0").success)
        for beam in ("break_beam_bin1", "break_beam_bin2"):
            self.assertTrue(wait_for(lambda b=beam: self.beam_changes[b].all
                                     and self.beam_changes[b].all[-1].object_detected, TIMEOUT_S), beam)
        at_rest = self.box_y("shipping_box_0")[1]
        self.assertTrue(self.conveyor(power=-100.0).success)
        self.assertTrue(wait_for(lambda: self.conveyor_state.message.power == -100.0, TIMEOUT_S))
        # past the belt's 0.1 s ramp (0.01 m) before measuring
        self.assertTrue(wait_for(lambda: self.box_y("shipping_box_0")[1] > at_rest + 0.05, TIMEOUT_S))
        first = {box: self.box_y(box) for box in ("shipping_box_0", "shipping_box_1")}
        self.assertTrue(wait_for(lambda: self.box_y("shipping_box_0")[2] >= first["shipping_box_0"][2] + 2.0,
                                 TIMEOUT_S))
        for box, (x0, y0, t0) in first.items():
            x1, y1, t1 = self.box_y(box)
            speed = (y1 - y0) / (t1 - t0)
            self.assertAlmostEqual(speed, BELT_SPEED_MPS, delta=0.05 * BELT_SPEED_MPS, msg=box)
            self.assertLess(abs(x1 - x0), 0.01, box)
        # Box 0 (bin1) reaches bin2 and box 1 (bin2) reaches bin3: each arrival is a change to True.
        self.assertTrue(wait_for(lambda: self.beam_changes["break_beam_bin3"].all[-1].object_detected, TIMEOUT_S))
        self.assertTrue(wait_for(lambda: self.beam_changes["break_beam_bin2"].all[-1].object_detected
                                 and len(self.beam_changes["break_beam_bin2"].all) >= 3, TIMEOUT_S))
        self.assertTrue(self.conveyor(power=0.0).success)
        bin2 = [m.object_detected for m in self.beam_changes["break_beam_bin2"].all]
        self.assertEqual(bin2[:3], [True, False, True])       # box 1 leaves, box 0 arrives
        stamps = [m.header.stamp.to_sec() for m in self.beam_changes["break_beam_bin2"].all]
        self.assertEqual(stamps, sorted(stamps))
        self.assertTrue(wait_for(lambda: self.conveyor_state.message.power == 0.0, TIMEOUT_S))

    # ---- 5: arm ------------------------------------------------------------------------------------
    def test_5_arm_follows_a_command_in_any_joint_order_and_logs_a_refusal(self) -> None:
        rail = JointTrajectory(joint_names=["linear_arm_actuator_joint"], points=[
            JointTrajectoryPoint(positions=[0.3], time_from_start=genpy.Duration(1.0))])
        arm_publisher = rospy.Publisher("/ariac/arm/command", JointTrajectory, queue_size=10)
        self.assertTrue(wait_for(lambda: arm_publisher.get_num_connections() > 0, TIMEOUT_S))
        arm_publisher.publish(rail)

        def rail_position() -> float:
            message = self.joints.message
            return message.position[message.name.index("linear_arm_actuator_joint")]

        self.assertTrue(wait_for(lambda: abs(rail_position() - 0.3) < 0.005, TIMEOUT_S))
        arm_publisher.publish(JointTrajectory(joint_names=["no_such_joint"], points=[
            JointTrajectoryPoint(positions=[0.0], time_from_start=genpy.Duration(1.0))]))
        self.assertTrue(wait_for(lambda: any(
            m.level == Log.WARN and m.name == "/ariac/cell" and "/ariac/arm/command refused" in m.msg and "no_such_joint" in m.msg
            for m in self.rosout.all), TIMEOUT_S))

    # ---- 6: end ------------------------------------------------------------------------------------
    def test_6_end_competition_goes_to_end_game_then_done(self) -> None:
        answer = self.end()
        self.assertTrue(answer.success, answer.message)
        self.assertTrue(wait_for(lambda: self.state.message.data == "done", TIMEOUT_S))
        seen = [m.data for m in self.state.all]
        self.assertIn("end_game", seen)
        self.assertLess(seen.index("go"), seen.index("end_game"))
        self.assertTrue(wait_for(lambda: not self.conveyor_state.message.enabled, TIMEOUT_S))

    # ---- 7: a malformed trial ------------------------------------------------------------------------
    def test_7_a_malformed_trial_is_one_fatal_line_naming_file_and_key_and_exit_code_1(self) -> None:
        bad_trial = rospy.get_param("~bad_trial")
        result = subprocess.run(
            ["rosrun", PKG, "cell", "__name:=bad_cell", f"_trial:={bad_trial}"],
            capture_output=True, text=True, timeout=60, check=False)
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 1, output)
        self.assertNotIn("Traceback", output)
        fatal = [line for line in output.splitlines() if "[FATAL]" in line]
        self.assertEqual(len(fatal), 1, output)
        self.assertIn(bad_trial, fatal[0])
        self.assertIn("orders.order_0.products.p1.type", fatal[0])


if __name__ == "__main__":
    rostest.rosrun(PKG, "test_cell_interface", TestCellInterface, sys.argv)
