"""bench_sim's client process: subscribes to the topics given on the command line (not
deserialized) until it is terminated; imports rospy only, so many can run at once. ROS remaps
(``/clock:=...``, as demo.launch gives the nodes on the cell's coarse clock) apply to its own
sim-time subscription."""
from __future__ import annotations

import sys
from typing import Sequence

import rospy
from agile_cell.node_init import init_rospy

LISTENER_NAME = "bench_sim_listener"


def listen(topics: Sequence[str]) -> None:
    """Subscribe to ``topics`` (any type) and spin."""
    init_rospy(LISTENER_NAME, anonymous=True)
    subscribers = [rospy.Subscriber(topic, rospy.AnyMsg, lambda _msg: None, queue_size=10)
                   for topic in topics]
    rospy.spin()
    del subscribers


if __name__ == "__main__":
    listen(rospy.myargv(sys.argv)[1:])
