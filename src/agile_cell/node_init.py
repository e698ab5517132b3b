"""Start a rospy node of this package: :func:`init_rospy` is ``rospy.init_node`` with one fix to rospy.

rospy's TCPROS server (``rospy.impl.tcpros_base.TCPServer.run``) accepts an inbound connection and
reads its handshake header in its single accept thread, blocking, before it accepts the next one. A
peer that connects and then sends nothing, or something that is not a TCPROS header, holds every
other subscriber and service client of the node until it hangs up (ros/ros_comm#1918 shows it with
netcat). It happened here in ``make test``: a process of the concurrently running
``planning_domains`` test (which starts and stops nodes, so its peers hold stale addresses)
connected to the port the knowledge base had just been given and sent 415 bytes that were no
complete header. It held the knowledge base's services for 30 s, until that test's processes
ended: the knowledge population's first update waited all that time, and the trial's start-up took
40 s instead of 9.

:func:`init_rospy` has each accepted connection's handshake read in a thread of its own, so a
stalled peer holds only its own thread. What rospy does with a connection once its header is read
is unchanged: services already answer in a thread per connection, and topic connections are
added under the topic's lock. Only this package's nodes
are affected, and only from :func:`init_rospy` on.

Imports rospy: for nodes, not for the pure cores.
"""
from __future__ import annotations

import functools
import socket
import threading
from typing import Any, Callable, Tuple

import rospy
from rospy.impl import tcpros_base

_MARK = "_agile_cell_threaded"


def _threaded(handle: Callable[[Any, socket.socket, Tuple[str, int]], None]
              ) -> Callable[[Any, socket.socket, Tuple[str, int]], None]:
    """``handle(server, sock, client_addr)`` run in a daemon thread per connection."""

    @functools.wraps(handle)
    def start(server: Any, sock: socket.socket, client_addr: Tuple[str, int]) -> None:
        threading.Thread(target=handle, args=(server, sock, client_addr), daemon=True,
                         name="tcpros-inbound").start()

    setattr(start, _MARK, True)
    return start


def inbound_handshakes_threaded() -> bool:
    """True once rospy reads each inbound connection's handshake in a thread of its own."""
    return bool(getattr(tcpros_base.TCPROSServer._tcp_server_callback, _MARK, False))


def thread_inbound_handshakes() -> None:
    """Make rospy read each inbound connection's handshake in a thread of its own (idempotent).

    Call before the node's TCPROS server starts (its first publisher or service): the server takes
    the handler when it starts."""
    if not inbound_handshakes_threaded():
        tcpros_base.TCPROSServer._tcp_server_callback = _threaded(tcpros_base.TCPROSServer._tcp_server_callback)


def init_rospy(name: str, **kwargs: Any) -> None:
    """``rospy.init_node(name, **kwargs)``, inbound handshakes read in threads (module docstring)."""
    thread_inbound_handshakes()
    rospy.init_node(name, **kwargs)
