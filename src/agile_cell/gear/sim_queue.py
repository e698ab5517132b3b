"""Hands work from ROS callback threads to the one thread that owns the simulation (no rospy).

PyBullet and the cell are not thread-safe, so ROS service and subscriber callbacks never touch
them: they queue a job here. The simulation loop runs the queued jobs between two physics
steps (:meth:`SimCommandQueue.run_pending`); :meth:`SimCommandQueue.call` waits for the job's
answer with a timeout, :meth:`SimCommandQueue.post` does not wait. A job whose caller gave up
(timeout) before the loop reached it is dropped, never run late.
"""
from __future__ import annotations

import threading
from collections import deque
from typing import Any, Callable, Deque, Optional, TypeVar

from agile_cell.gear.errors import SimLoopUnavailable

T = TypeVar("T")
ErrorHandler = Callable[[Exception], None]


class _Job:
    """One queued callable and, once run, its result or exception."""

    def __init__(self, function: Callable[[], Any], waited: bool) -> None:
        self.function = function
        self.waited = waited
        self.lock = threading.Lock()
        self.done = threading.Event()
        self.started = False
        self.cancelled = False
        self.result: Any = None
        self.error: Optional[Exception] = None


class SimCommandQueue:
    """Jobs from any thread, run in the simulation thread in arrival order."""

    def __init__(self, on_error: Optional[ErrorHandler] = None) -> None:
        self._jobs: Deque[_Job] = deque()
        self._wakeup = threading.Event()
        self._closed = False
        self._on_error = on_error

    def call(self, function: Callable[[], T], timeout_s: float) -> T:
        """Run ``function`` in the simulation thread and return its result (or raise its error).

        Raises:
            SimLoopUnavailable: the loop did not start the job within ``timeout_s`` wall
                seconds, or the queue is closed.
        """
        job = self._enqueue(function, waited=True)
        if not job.done.wait(timeout_s):
            with job.lock:
                if not job.started:
                    job.cancelled = True
                    raise SimLoopUnavailable(
                        f"the simulation loop did not answer within {timeout_s:g} s")
            job.done.wait()             # already running: it finishes within one job's time
        if job.error is not None:
            raise job.error
        return job.result

    def post(self, function: Callable[[], Any]) -> None:
        """Queue ``function`` without waiting; its exception goes to ``on_error``.

        Raises:
            SimLoopUnavailable: the queue is closed.
        """
        self._enqueue(function, waited=False)

    def run_pending(self) -> int:
        """Run every queued job now, in this (the simulation) thread; returns how many ran."""
        count = 0
        while self._jobs:
            job = self._jobs.popleft()
            with job.lock:
                if job.cancelled:
                    continue
                job.started = True
            try:
                job.result = job.function()
            except Exception as error:  # reported to the caller or the handler, never lost
                job.error = error
                if not job.waited and self._on_error is not None:
                    self._on_error(error)
            job.done.set()
            count += 1
        self._wakeup.clear()
        return count

    def wait_for_work(self, timeout_s: float) -> bool:
        """Sleep up to ``timeout_s`` wall seconds, waking early when a job arrives."""
        if self._jobs:
            return True
        return self._wakeup.wait(timeout_s) if timeout_s > 0.0 else False

    def close(self) -> None:
        """Refuse new jobs and fail the waiting ones (the loop is stopping)."""
        self._closed = True
        while self._jobs:
            job = self._jobs.popleft()
            job.error = SimLoopUnavailable("the simulation loop stopped")
            job.done.set()
        self._wakeup.set()

    def _enqueue(self, function: Callable[[], Any], waited: bool) -> _Job:
        if self._closed:
            raise SimLoopUnavailable("the simulation loop stopped")
        job = _Job(function, waited)
        self._jobs.append(job)
        self._wakeup.set()
        return job
