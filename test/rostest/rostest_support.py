"""Helpers shared by the rostest nodes (imported from the test folder, which is on sys.path)."""
import time
from typing import Callable

DEFAULT_TIMEOUT_S = 30.0


def wait_for(condition: Callable[[], bool], timeout_s: float = DEFAULT_TIMEOUT_S, poll_s: float = 0.005) -> bool:
    """Poll ``condition`` on the wall clock until it holds or ``timeout_s`` passes; its last value.

    Wall clock, not rospy time: the cell's tests run on sim time, which may run faster or stall.
    """
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(poll_s)
    return condition()
