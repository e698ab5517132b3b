#!/usr/bin/env python3
"""rostest: GEAR's development-mode scoring path (trial test/data/gear/devmode_box.yaml).

As GEAR's own scoring tests do, it starts the competition, submits shipping_box_0 (its products
spawned at the start, one gear 5 cm off its place) as ``order_0_shipment_0`` through
/ariac/submit_shipment, and reads /ariac/current_score: 14. A submission as a shipment type no
order has is looked at (success) and scores nothing; an unknown box is refused.
"""
import sys
import unittest
from typing import Optional

import rospy
import rostest
from osrf_gear.srv import SubmitShipment
from std_msgs.msg import Float32, String
from std_srvs.srv import Trigger

from agile_cell.node_init import init_rospy
from rostest_support import call_within, wait_for

TIMEOUT_S = 60.0
EXPECTED_SCORE = 14.0


class TestGearDevelopmentMode(unittest.TestCase):
    def setUp(self) -> None:
        init_rospy("test_gear_devmode")
        self.state: Optional[str] = None
        self.score: Optional[float] = None
        rospy.Subscriber("/ariac/competition_state", String, self._on_state, queue_size=10)
        rospy.Subscriber("/ariac/current_score", Float32, self._on_score, queue_size=10)

    def _on_state(self, message: String) -> None:
        self.state = message.data

    def _on_score(self, message: Float32) -> None:
        self.score = float(message.data)

    def test_submit_shipment_scores_the_spawned_box_and_current_score_shows_it(self) -> None:
        for name in ("/ariac/start_competition", "/ariac/submit_shipment"):
            rospy.wait_for_service(name, timeout=TIMEOUT_S)
        self.assertTrue(wait_for(lambda: self.score == 0.0, TIMEOUT_S), "no /ariac/current_score 0 before the start")
        submit = rospy.ServiceProxy("/ariac/submit_shipment", SubmitShipment)
        self.assertTrue(call_within(lambda: rospy.ServiceProxy("/ariac/start_competition", Trigger)()).success)
        self.assertTrue(wait_for(lambda: self.state == "go", TIMEOUT_S), f"state {self.state}, not go")

        answer = call_within(lambda: submit(shipping_box_id="shipping_box_0::box_base",
                                            shipment_type="order_0_shipment_0"))
        self.assertTrue(answer.success)
        self.assertEqual(answer.inspection_result, EXPECTED_SCORE)
        self.assertTrue(wait_for(lambda: self.score == EXPECTED_SCORE, TIMEOUT_S), f"current score {self.score}")

        unknown_type = call_within(lambda: submit(shipping_box_id="shipping_box_1::box_base",
                                                  shipment_type="order_1_shipment_0"))
        self.assertTrue(unknown_type.success)
        self.assertEqual(unknown_type.inspection_result, 0.0)
        unknown_box = call_within(lambda: submit(shipping_box_id="shipping_box_7::box_base",
                                                 shipment_type="order_0_shipment_1"))
        self.assertFalse(unknown_box.success)
        self.assertEqual(self.state, "go")            # order_0's second shipment is still due
        self.assertEqual(self.score, EXPECTED_SCORE)


if __name__ == "__main__":
    rostest.rosrun("agile_cell", "test_gear_devmode", TestGearDevelopmentMode, sys.argv)
