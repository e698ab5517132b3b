"""agile_cell.node_init: a peer that connects and sends no TCPROS header does not hold a node's other
inbound connections (rospy's TCPROS server alone, on a free port: no ROS master needed)."""
from __future__ import annotations

import os
import socket
import threading
from typing import Dict, Iterator, List

import pytest
from rosgraph.network import write_ros_handshake_header
from rospy.impl import tcpros_base

from agile_cell import node_init

WAIT_S = 5.0


@pytest.fixture
def server() -> Iterator[tcpros_base.TCPROSServer]:
    node_init.thread_inbound_handshakes()
    tcpros = tcpros_base.TCPROSServer()
    tcpros.start_server()
    yield tcpros
    tcpros.shutdown()


def _connect(tcpros: tcpros_base.TCPROSServer) -> socket.socket:
    _host, port = tcpros.get_address()
    return socket.create_connection(("127.0.0.1", port), timeout=WAIT_S)


def test_a_subscriber_connects_while_another_peer_sends_half_a_header(server):
    headers: List[Dict[str, str]] = []
    arrived = threading.Event()

    def on_topic(sock, _address, header):
        headers.append(header)
        arrived.set()
        sock.close()
        return None

    server.topic_connection_handler = on_topic
    stalled = _connect(server)
    stalled.sendall(b"POST /RPC2 HTTP/1.1\r\n")      # read as a 1.4 GB length prefix: never complete
    subscriber = _connect(server)
    try:
        write_ros_handshake_header(subscriber, {"topic": "/ariac/orders", "callerid": "/test",
                                                "md5sum": "*", "type": "*"})
        assert arrived.wait(WAIT_S), "the subscriber's header was not read while another peer stalled"
        assert headers[0]["topic"] == "/ariac/orders"
    finally:
        subscriber.close()
        stalled.close()


def test_threading_the_handshakes_is_idempotent():
    node_init.thread_inbound_handshakes()
    handler = tcpros_base.TCPROSServer._tcp_server_callback
    node_init.thread_inbound_handshakes()
    assert tcpros_base.TCPROSServer._tcp_server_callback is handler
    assert node_init.inbound_handshakes_threaded()


def test_every_node_of_the_package_and_of_its_rostests_starts_through_init_rospy():
    root = os.path.join(os.path.dirname(__file__), "..", "..")
    direct = []
    for top in (os.path.join(root, "src", "agile_cell"), os.path.join(root, "test", "rostest")):
        for folder, _dirs, files in os.walk(top):
            for name in files:
                path = os.path.join(folder, name)
                if name.endswith(".py") and name != "node_init.py":
                    with open(path, encoding="utf-8") as handle:
                        if "rospy.init_node(" in handle.read():
                            direct.append(os.path.relpath(path, root))
    assert direct == [], "call agile_cell.node_init.init_rospy instead of rospy.init_node"
