"""A background renderer that always works on the newest request and drops the ones it cannot keep up with."""
from __future__ import annotations

import threading
from typing import Callable, Generic, Optional, TypeVar

Request = TypeVar("Request")


class LatestFrameWorker(Generic[Request]):
    """Runs ``render(request)`` in one daemon thread, off the caller's (ROS callback) thread.

    ``submit`` never blocks: a request submitted while an older one still waits replaces it (the
    older one is counted in ``dropped``); the one being rendered finishes first. ``on_error(error)``
    is called if a render raises (the worker keeps going).
    """

    def __init__(self, render: Callable[[Request], None], on_error: Optional[Callable[[Exception], None]] = None,
                 name: str = "frame_worker"):
        self._render = render
        self._on_error = on_error
        self._condition = threading.Condition()
        self._pending: Optional[Request] = None
        self._has_pending = False
        self._busy = False
        self._stopping = False
        self.rendered = 0
        self.dropped = 0
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)

    def start(self) -> None:
        self._thread.start()

    def submit(self, request: Request) -> None:
        with self._condition:
            if self._has_pending:
                self.dropped += 1
            self._pending, self._has_pending = request, True
            self._condition.notify_all()

    def wait_idle(self, timeout_s: float) -> bool:
        """Wait until nothing is pending or rendering; False on timeout."""
        with self._condition:
            return self._condition.wait_for(lambda: not self._has_pending and not self._busy, timeout_s)

    def stop(self, timeout_s: float = 10.0) -> None:
        """Finish the frame being rendered, drop a pending one, end the thread."""
        with self._condition:
            self._stopping = True
            if self._has_pending:
                self.dropped += 1
            self._pending, self._has_pending = None, False
            self._condition.notify_all()
        if self._thread.is_alive():
            self._thread.join(timeout_s)

    def _loop(self) -> None:
        while True:
            with self._condition:
                self._condition.wait_for(lambda: self._has_pending or self._stopping)
                if self._stopping:
                    return
                request, self._pending, self._has_pending = self._pending, None, False
                self._busy = True
            try:
                self._render(request)  # type: ignore[arg-type]
                self.rendered += 1
            except Exception as error:  # a bad frame must not kill the worker
                if self._on_error is not None:
                    self._on_error(error)
            finally:
                with self._condition:
                    self._busy = False
                    self._condition.notify_all()
