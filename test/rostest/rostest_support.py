"""Helpers shared by the rostest nodes (imported from the test folder, which is on sys.path)."""
import threading
import time
from typing import Any, Callable, Dict, TypeVar

import rospy

DEFAULT_TIMEOUT_S = 30.0
T = TypeVar("T")


def wait_for(condition: Callable[[], bool], timeout_s: float = DEFAULT_TIMEOUT_S, poll_s: float = 0.01) -> bool:
    """Poll ``condition`` on the wall clock until it holds, ``timeout_s`` passes or rospy shuts down;
    its last value. The one wait of every rostest node.

    Wall clock, not rospy time: the cell's tests run on sim time, which may run faster or stall.
    """
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if condition():
            return True
        time.sleep(poll_s)
    return condition()


def call_within(fn: Callable[[], T], timeout_s: float = DEFAULT_TIMEOUT_S) -> T:
    """``fn()`` run in a daemon thread; AssertionError if it has not returned within ``timeout_s`` (a hang).

    For service calls, which rospy cannot time out; an exception of ``fn`` is raised here.
    """
    outcome: Dict[str, Any] = {}

    def target() -> None:
        try:
            outcome["value"] = fn()
        except Exception as error:  # re-raised in the caller's thread
            outcome["error"] = error
    worker = threading.Thread(target=target, daemon=True)
    worker.start()
    worker.join(timeout_s)
    if worker.is_alive():
        raise AssertionError(f"the call did not return within {timeout_s} s")
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]
