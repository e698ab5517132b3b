"""The cell node is the source of /clock: it sets its own rospy time instead of listening to itself.

With ``/use_sim_time`` rospy subscribes every node to /clock, the cell node too. For the node
that *publishes* /clock at 500 Hz this self-subscription is pure cost: every message is
serialized, sent over loopback TCP, read by a receive thread and deserialized, and the
thread switches fight the simulation loop for the GIL at every message.
:class:`OwnSimClock` drops that subscription and sets rospy's time directly from the loop.
It uses rospy internals (``rospy.impl.simtime._clock_sub``, ``rospy.rostime._set_rostime``);
if they are missing it changes nothing and the node keeps rospy's own subscription.
"""
from __future__ import annotations

import rospy
import rospy.impl.simtime
import rospy.rostime


class OwnSimClock:
    """Call :meth:`set` with every /clock value the node publishes."""

    def __init__(self) -> None:
        subscriber = getattr(rospy.impl.simtime, "_clock_sub", None)
        setter = getattr(rospy.rostime, "_set_rostime", None)
        self.active = (subscriber is not None and setter is not None
                       and not rospy.rostime.is_wallclock())
        self._setter = setter
        if self.active:
            subscriber.unregister()

    def set(self, seconds: float) -> None:
        """This node's rospy time becomes ``seconds`` (sim time)."""
        if self.active:
            self._setter(rospy.Time.from_sec(max(seconds, 0.0)))
