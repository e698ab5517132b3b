#!/usr/bin/env python3
"""rostest: /plan_viz redraws after each dispatch and writes plan.png when the plan completes (see plan_viz.test)."""
import os
import threading
import unittest
from typing import List

import rospy

from rostest_support import wait_for
import rostest
from diagnostic_msgs.msg import KeyValue
from sensor_msgs.msg import Image
from std_msgs.msg import String

from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback, EsterelPlan, EsterelPlanNode
from agile_cell.node_init import init_rospy

PKG = "agile_cell"
TIMEOUT_S = 20.0
SUCCEEDED = 2
PLAN_GRAPH = ('digraph plan {\n0[ label="plan_start",style=filled,fillcolor=black,fontcolor=white];\n'
              '1[ label="ur_pick_start\\n(ur,yellowbox3,yellowbox3,disk7)",style=filled,fillcolor=darkgreen];\n'
              '"0" -> "1" [ label="[0, inf]" , penwidth=2, color="black"]\n}\n')
PLAN = [  # (name, args, dispatch_time, duration): the paper model
    ("ur_pick", ["ur", "yellowbox3", "yellowbox3", "disk7"], 0.0, 1.5),
    ("ur_move", ["ur", "yellowbox3", "shippingbox1"], 1.5, 3.0),
    ("ur_place", ["ur", "shippingbox1", "shippingbox1", "disk7"], 4.5, 1.5),
]




def dispatch_msg(action_id: int) -> ActionDispatch:
    name, args, start, duration = PLAN[action_id]
    return ActionDispatch(action_id=action_id, plan_id=0, name=name, duration=duration, dispatch_time=start,
                          parameters=[KeyValue(f"p{i}", value) for i, value in enumerate(args)])


def esterel_plan() -> EsterelPlan:
    nodes = [EsterelPlanNode(node_type=EsterelPlanNode.PLAN_START, node_id=0, name="plan_start")]
    for action_id in range(len(PLAN)):
        for node_type, suffix in ((EsterelPlanNode.ACTION_START, "start"), (EsterelPlanNode.ACTION_END, "end")):
            nodes.append(EsterelPlanNode(node_type=node_type, node_id=len(nodes), name=f"{PLAN[action_id][0]}_{suffix}",
                                         action=dispatch_msg(action_id)))
    return EsterelPlan(nodes=nodes, edges=[])


class TestPlanViz(unittest.TestCase):

    @classmethod
    def setUpClass(cls) -> None:
        init_rospy("test_plan_viz")
        cls.output_dir = rospy.get_param("~output_dir")
        cls.plan_png = os.path.join(cls.output_dir, "plan.png")
        if os.path.exists(cls.plan_png):
            os.remove(cls.plan_png)
        cls.lock = threading.Lock()
        cls.images: List[Image] = []
        cls.image_sub = rospy.Subscriber("/plan_viz/plan_image", Image, cls.on_image, queue_size=20)
        cls.graph_images: List[Image] = []
        cls.graph_sub = rospy.Subscriber("/plan_viz/plan_graph_image", Image, cls.on_graph_image, queue_size=5)
        cls.graph_pub = rospy.Publisher("/rosplan_plan_dispatcher/plan_graph", String, queue_size=1, latch=True)
        cls.plan_pub = rospy.Publisher("/rosplan_parsing_interface/complete_plan", EsterelPlan, queue_size=1,
                                       latch=True)
        cls.dispatch_pub = rospy.Publisher("/rosplan_plan_dispatcher/action_dispatch", ActionDispatch, queue_size=10)
        cls.feedback_pub = rospy.Publisher("/rosplan_plan_dispatcher/action_feedback", ActionFeedback, queue_size=10)

    @classmethod
    def on_image(cls, msg: Image) -> None:
        with cls.lock:
            cls.images.append(msg)

    @classmethod
    def on_graph_image(cls, msg: Image) -> None:
        with cls.lock:
            cls.graph_images.append(msg)

    def image_count(self) -> int:
        with self.lock:
            return len(self.images)

    def assert_rgb_image(self, image: Image) -> None:
        self.assertEqual(image.encoding, "rgb8")
        self.assertGreater(image.width, 100)
        self.assertEqual(image.step, image.width * 3)
        self.assertEqual(len(image.data), image.height * image.step)

    def test_an_image_follows_every_dispatch_and_plan_png_is_written(self) -> None:
        self.assertTrue(wait_for(lambda: self.dispatch_pub.get_num_connections() > 0
                                 and self.feedback_pub.get_num_connections() > 0
                                 and self.image_sub.get_num_connections() > 0, TIMEOUT_S),
                        "plan_viz did not connect to the dispatcher topics")
        self.plan_pub.publish(esterel_plan())
        self.assertTrue(wait_for(lambda: self.image_count() >= 1, TIMEOUT_S), "no image after the plan arrived")
        for action_id in range(len(PLAN)):
            before = self.image_count()
            self.dispatch_pub.publish(dispatch_msg(action_id))
            self.assertTrue(wait_for(lambda: self.image_count() > before, TIMEOUT_S),
                            f"no image after dispatch {action_id}")
            with self.lock:
                self.assert_rgb_image(self.images[-1])
            self.assertFalse(os.path.exists(self.plan_png), "plan.png written before the plan completed")
            self.feedback_pub.publish(ActionFeedback(action_id=action_id, plan_id=0, status=SUCCEEDED))
        self.assertTrue(wait_for(lambda: os.path.isfile(self.plan_png), TIMEOUT_S),
                        "plan.png not written at completion")
        with open(self.plan_png, "rb") as handle:
            self.assertEqual(handle.read(8), b"\x89PNG\r\n\x1a\n")

    def test_the_plan_graph_is_rendered_and_published(self) -> None:
        graph_png = os.path.join(self.output_dir, "plan_graph.png")
        self.assertTrue(wait_for(lambda: self.graph_pub.get_num_connections() > 0
                                 and self.graph_sub.get_num_connections() > 0, TIMEOUT_S),
                        "plan_viz did not subscribe to the plan graph")
        self.graph_pub.publish(String(data=PLAN_GRAPH))
        self.assertTrue(wait_for(lambda: bool(self.graph_images), TIMEOUT_S), "no plan graph image")
        with self.lock:
            self.assert_rgb_image(self.graph_images[-1])
        self.assertTrue(wait_for(lambda: os.path.isfile(graph_png), TIMEOUT_S), "plan_graph.png not written")


if __name__ == "__main__":
    rostest.rosrun(PKG, "test_plan_viz", TestPlanViz)
