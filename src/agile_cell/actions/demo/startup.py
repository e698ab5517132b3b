"""When the demo was launched: the start of the roslaunch (or rostest) process that runs this node,
from Linux's /proc (pure: no rospy). The supervisor measures its start-up KPIs from it."""
from __future__ import annotations

import enum
import os
import signal
import time
from typing import Optional, Tuple

LAUNCHERS = ("roslaunch", "rostest")


def process_age_s(pid: int, proc: str = "/proc") -> Optional[float]:
    """Wall seconds since process ``pid`` started (10 ms resolution), None if unknown."""
    try:
        with open(os.path.join(proc, str(pid), "stat"), encoding="utf-8") as stream:
            fields = stream.read().rsplit(")", 1)[1].split()
        start_ticks = int(fields[19])          # field 22 of proc(5), counted after "(comm)"
    except (OSError, IndexError, ValueError):
        return None
    age_s = time.clock_gettime(time.CLOCK_BOOTTIME) - start_ticks / os.sysconf("SC_CLK_TCK")
    return max(age_s, 0.0)


def command_line(pid: int, proc: str = "/proc") -> str:
    """The command line of ``pid`` with spaces between its words ("" if unknown)."""
    try:
        with open(os.path.join(proc, str(pid), "cmdline"), "rb") as stream:
            return stream.read().replace(b"\0", b" ").decode("utf-8", "replace").strip()
    except OSError:
        return ""


def launch_age_s(pid: Optional[int] = None, parent: Optional[int] = None,
                 proc: str = "/proc") -> Tuple[float, str]:
    """(seconds since the launch, what was launched): the parent's age when the parent is a
    roslaunch or rostest, else this process's own (0 if even that is unknown)."""
    pid = os.getpid() if pid is None else pid
    parent = os.getppid() if parent is None else parent
    words = command_line(parent, proc).split()
    if any(os.path.basename(word) in LAUNCHERS for word in words[:2]):
        age_s = process_age_s(parent, proc)
        if age_s is not None:
            return age_s, os.path.basename(next(w for w in words[:2] if os.path.basename(w) in LAUNCHERS))
    own_s = process_age_s(pid, proc)
    return (own_s if own_s is not None else 0.0), "this node"


class LaunchEnd(enum.Enum):
    """What :func:`end_parent_launch` did."""
    ENDED = "ended"                     # SIGINT sent to the parent roslaunch
    NOT_ROSLAUNCH = "not_roslaunch"     # the parent is another program: left alone
    UNKNOWN = "unknown"                 # the parent's command line cannot be read


def end_parent_launch(parent: Optional[int] = None, proc: str = "/proc") -> LaunchEnd:
    """SIGINT to the roslaunch process that started this node, as Ctrl-C would: roslaunch then stops
    every node without its "REQUIRED process has died" banner, which stays for real crashes."""
    parent = os.getppid() if parent is None else parent
    try:
        with open(os.path.join(proc, str(parent), "cmdline"), "rb") as stream:
            command = stream.read().split(b"\0")
    except OSError:
        return LaunchEnd.UNKNOWN
    if not any(os.path.basename(part) == b"roslaunch" for part in command[:2]):
        return LaunchEnd.NOT_ROSLAUNCH
    os.kill(parent, signal.SIGINT)
    return LaunchEnd.ENDED
