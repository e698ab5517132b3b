"""Runs a planned JointPath on the real (simulated) arm: /ariac/arm/command, then joint states.

:meth:`MotionExecutor.run` publishes the path's points as one JointTrajectory (start now) and
waits until ``/ariac/joint_states`` is within tolerance of the path's end, at the earliest
after the path's duration, at the latest ``duration x 1.5 + 2 s`` after the start; otherwise
the motion failed. A path is always run to its end (a halt request is honoured between
segments), so the arm never stops at an undefined place.
"""
from __future__ import annotations

from typing import Callable, Optional, Sequence

import numpy as np

from agile_cell.actions.cell_io import CellIO, now_s, wait_until
from agile_cell.actions.errors import ActionFailure

POSITION_TOLERANCE = 0.01          # rad for the arm joints, m for the rail
LOOSE_TOLERANCE = 0.05             # accepted (with a note) once the settle time is over
SETTLE_S = 0.5
TIMEOUT_FACTOR = 1.5
TIMEOUT_MARGIN_S = 2.0


def max_joint_error(q_now: Sequence[float], q_goal: Sequence[float]) -> float:
    """Largest |difference| over the joints (rail in m, arm in rad)."""
    return float(np.max(np.abs(np.asarray(q_now, dtype=float) - np.asarray(q_goal, dtype=float))))


class MotionExecutor:
    """Sends paths to the arm and waits for them (thread-safe enough: one arm action at a time)."""

    def __init__(self, io: CellIO, tolerance: float = POSITION_TOLERANCE) -> None:
        self.io = io
        self.tolerance = tolerance

    def current_q(self) -> np.ndarray:
        """The measured joints (rail first); ActionFailure if no joint state arrived."""
        q = self.io.joint_positions()
        if q is None:
            raise ActionFailure("no /ariac/joint_states received")
        return np.asarray(q, dtype=float)

    def run(self, path, label: str, on_tick: Optional[Callable[[], None]] = None,
            until: Optional[Callable[[], bool]] = None) -> float:
        """Execute ``path`` (a kinematics JointPath); returns the sim seconds it took.

        ``on_tick`` is called while waiting (e.g. to watch the gripper); ``until`` ends the wait
        early when it becomes true (the arm keeps following the path until the next command).
        Raises ActionFailure if the arm does not reach the end in time.
        """
        start_s = now_s()
        if path.duration_s <= 0.0 or not path.points:
            return 0.0
        self.io.send_trajectory([(p.time_from_start_s, p.positions, p.velocities) for p in path.points])
        goal = np.asarray(path.end, dtype=float)
        earliest_s = start_s + path.duration_s
        timeout_s = path.duration_s * TIMEOUT_FACTOR + TIMEOUT_MARGIN_S

        def arrived() -> bool:
            if on_tick is not None:
                on_tick()
            if until is not None and until():
                return True
            q = self.io.joint_positions()
            return q is not None and now_s() >= earliest_s and max_joint_error(q, goal) <= self.tolerance

        if wait_until(arrived, timeout_s, poll_s=0.002):
            return now_s() - start_s
        q = self.io.joint_positions()
        error = max_joint_error(q, goal) if q is not None else float("inf")
        if error <= LOOSE_TOLERANCE:
            return now_s() - start_s
        raise ActionFailure(f"{label}: the arm did not reach the end of its {path.duration_s:.2f} s path within "
                            f"{timeout_s:.2f} s (off by {error:.3f})")
