"""``/ariac/orders``: every announced order, also to a subscriber that connects late.

GEAR latches the topic, and a latch (rospy's and roscpp's alike) keeps only the last message:
a client whose connection is made after two orders were announced at once (the default trial
announces both at the start) receives the second alone and never learns of the first. Here a
new subscriber is sent every order and update announced so far, in announcement order, and then
the new ones as they come: what a latch does for a topic with one message, for all of them.

A subscriber that connects in the very instant an order is announced can receive that order
twice (rospy adds the connection before it calls the listener; its own latch has the same
window). Order ids are unique (an update has an id of its own, ``order_0_update_0``), so a
client takes each id once, as the project's knowledge population and demo supervisor do.

Thread use: :meth:`OrderTopic.publish` runs in the simulation thread, the replay in rospy's
connection thread; one lock orders them, so a message is never written twice at once.
"""
from __future__ import annotations

import threading
from typing import Callable, List

import rospy

from osrf_gear.msg import Order


class OrderTopic(rospy.SubscribeListener):
    """The orders publisher: publish each order once; new subscribers get all of them."""

    def __init__(self, advertise: Callable[[rospy.SubscribeListener], rospy.Publisher]) -> None:
        """``advertise(listener)`` makes the Order publisher, not latched, with ``listener`` as
        its subscriber listener (a rospy latch would re-send the last order, and keep the last
        order replayed to a newcomer as its latch)."""
        super().__init__()
        self._lock = threading.Lock()
        self._announced: List[Order] = []
        self.publisher = advertise(self)

    def publish(self, message: Order) -> None:
        """Announce ``message`` to every subscriber, and to every later one on connection."""
        with self._lock:
            self._announced.append(message)
            self.publisher.publish(message)

    def peer_subscribe(self, topic_name: str, topic_publish: Callable[[Order], None],
                       peer_publish: Callable[[Order], None]) -> None:
        """rospy: a subscriber connected; send it what was announced before."""
        with self._lock:
            for message in self._announced:
                peer_publish(message)

