"""A plain-text progress bar on a stream (stderr by default), redrawn in place with ``\\r``."""
from __future__ import annotations

import sys
import threading
import time
from typing import Callable, Optional, TextIO, Tuple

#: ``() -> (fraction done 0..1, text after the bar)``
ProgressSource = Callable[[], Tuple[float, str]]


def format_bar(label: str, fraction: float, text: str = "", width: int = 30, elapsed_s: Optional[float] = None) -> str:
    """``label |#######-------|  45% text (12 s)`` (no line end)."""
    fraction = min(1.0, max(0.0, fraction))
    filled = int(round(fraction * width))
    clock = f" ({elapsed_s:.0f} s)" if elapsed_s is not None else ""
    return f"{label} |{'#' * filled}{'-' * (width - filled)}| {fraction * 100:3.0f}% {text}{clock}"


class ProgressTicker:
    """Redraws ``format_bar(label, *source())`` every ``period_s`` in a daemon thread until ``close()``.

    Use as a context manager; the final bar is drawn and ended with a newline.
    """

    def __init__(self, label: str, source: ProgressSource, stream: Optional[TextIO] = None, period_s: float = 0.5):
        self.label = label
        self.source = source
        self.stream = stream if stream is not None else sys.stderr
        self.period_s = period_s
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="progress", daemon=True)
        self._started = time.monotonic()
        self._width = 0

    def __enter__(self) -> "ProgressTicker":
        self._thread.start()
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def _draw(self) -> None:
        fraction, text = self.source()
        line = format_bar(self.label, fraction, text, elapsed_s=time.monotonic() - self._started)
        pad = max(0, self._width - len(line))
        self._width = len(line)
        self.stream.write("\r" + line + " " * pad)
        self.stream.flush()

    def _loop(self) -> None:
        while not self._stop.wait(self.period_s):
            self._draw()

    def close(self) -> None:
        if self._stop.is_set():
            return
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()
        self._draw()
        self.stream.write("\n")
        self.stream.flush()
