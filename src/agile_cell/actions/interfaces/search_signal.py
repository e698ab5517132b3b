"""Whether an arm action is waiting for its motion: a search, or a prefetched one still running.

That wait is wall time, like the planner's: at ``real_time_factor`` 1 the arm stands still for it,
and an unpaced cell (the rostests) would turn it into several times as much sim time. The cell
holds ``~planning_real_time_factor`` while the signal is on (``~motion_search_topic``), so a
rostest's process time is what ``make demo`` gives. Pure: the node passes the publishing.
"""
from __future__ import annotations

import contextlib
import threading
from typing import Callable, Iterator


class MotionSearchSignal:
    """On while any ``with signal.searching():`` block runs (they may nest or overlap); calls
    ``publish(True)`` when the first begins and ``publish(False)`` when the last ends."""

    def __init__(self, publish: Callable[[bool], None]) -> None:
        self._publish = publish
        self._lock = threading.Lock()
        self._count = 0

    @property
    def on(self) -> bool:
        with self._lock:
            return self._count > 0

    @contextlib.contextmanager
    def searching(self) -> Iterator[None]:
        with self._lock:
            self._count += 1
            if self._count == 1:
                self._publish(True)
        try:
            yield
        finally:
            with self._lock:
                self._count -= 1
                if self._count == 0:
                    self._publish(False)
