#!/usr/bin/env python3
"""rostest: ``<node pkg="osrf_gear" type="gear.py" args="-f A B --development-mode --no-gui">``
runs the cell (see gear_cli.test): /ariac/competition_state comes up, the competition starts, the
order announced on /ariac/orders is the later file's, and the development-mode services are there."""
import sys
import unittest

import rosgraph
import rospy
import rostest
from osrf_gear.msg import Order
from std_msgs.msg import String
from std_srvs.srv import Trigger

from agile_cell.node_init import init_rospy
from rostest_support import call_within, wait_for

TIMEOUT_S = 60.0


class Latest:
    """The messages of one topic, in order."""

    def __init__(self, topic: str, msg_type) -> None:
        self.messages = []
        rospy.Subscriber(topic, msg_type, self.messages.append, queue_size=100)


class TestGearCli(unittest.TestCase):

    def test_the_cell_runs_the_joined_configuration(self) -> None:
        state = Latest("/ariac/competition_state", String)
        orders = Latest("/ariac/orders", Order)
        self.assertTrue(wait_for(lambda: bool(state.messages), TIMEOUT_S), "no /ariac/competition_state")
        publishers = dict(rosgraph.Master(rospy.get_name()).getSystemState()[0])
        self.assertIn("/ariac_sim", publishers["/ariac/competition_state"], "the launch file names the node")
        rospy.wait_for_service("/ariac/start_competition", TIMEOUT_S)
        start = rospy.ServiceProxy("/ariac/start_competition", Trigger)
        self.assertTrue(call_within(start).success)
        self.assertTrue(wait_for(lambda: state.messages[-1].data == "go", TIMEOUT_S))
        self.assertTrue(wait_for(lambda: bool(orders.messages), TIMEOUT_S), "no /ariac/orders")
        self.assertEqual([order.order_id for order in orders.messages], ["order_0"])
        self.assertEqual(len(orders.messages[0].shipments[0].products), 2)
        # a development-mode service: --development-mode reached the node
        rospy.wait_for_service("/ariac/material_locations", TIMEOUT_S)


if __name__ == "__main__":
    init_rospy("test_gear_cli")
    rostest.rosrun("agile_cell", "test_gear_cli", TestGearCli, sys.argv)
