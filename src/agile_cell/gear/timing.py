"""Sim-time schedules for the publishers and wall-clock pacing of the simulation loop (no rospy)."""
from __future__ import annotations

import math
import time
from typing import Callable, Optional

_EPS_S = 1e-9


class PeriodicSchedule:
    """Says when a periodic job is due in sim time: at ``first_s``, ``first_s + period_s``, ...

    A late check fires once and skips the missed slots (no bursts), keeping the phase.
    """

    def __init__(self, period_s: float, first_s: float = 0.0) -> None:
        if period_s <= 0.0:
            raise ValueError(f"period_s must be > 0, got {period_s}")
        self.period_s = float(period_s)
        self.next_s = float(first_s)

    def due(self, now_s: float) -> bool:
        """True (and advance) when a slot has come since the last due one."""
        if now_s + _EPS_S < self.next_s:
            return False
        missed = math.floor((now_s + _EPS_S - self.next_s) / self.period_s)
        self.next_s += (missed + 1) * self.period_s
        return True


class RealTimePacer:
    """Keeps sim time at ``real_time_factor`` x wall time; 0 means never wait.

    :meth:`delay_s` says how long to wait now. If the simulation falls behind by more than
    ``max_lag_s`` of wall time (it cannot keep up, or it was paused), the reference is moved
    up so the loop does not run fast afterwards to catch up: the factor is a ceiling.
    """

    def __init__(self, real_time_factor: float, wall_clock: Callable[[], float] = time.monotonic,
                 max_lag_s: float = 0.1) -> None:
        if real_time_factor < 0.0:
            raise ValueError(f"real_time_factor must be >= 0, got {real_time_factor}")
        self.real_time_factor = float(real_time_factor)
        self.wall_clock = wall_clock
        self.max_lag_s = float(max_lag_s)
        self._ref_wall_s: Optional[float] = None
        self._ref_sim_s = 0.0
        self._start_wall_s: Optional[float] = None
        self._start_sim_s = 0.0

    def start(self, sim_s: float) -> None:
        """Take the reference: ``sim_s`` corresponds to the wall time now."""
        now = self.wall_clock()
        self._ref_wall_s, self._ref_sim_s = now, float(sim_s)
        self._start_wall_s, self._start_sim_s = now, float(sim_s)

    def set_factor(self, real_time_factor: float, sim_s: float) -> None:
        """Hold ``real_time_factor`` from now on (``sim_s`` is the sim time now); 0 = unpaced.
        :meth:`achieved_factor` still counts from :meth:`start`."""
        if real_time_factor < 0.0:
            raise ValueError(f"real_time_factor must be >= 0, got {real_time_factor}")
        self.real_time_factor = float(real_time_factor)
        self._ref_wall_s, self._ref_sim_s = self.wall_clock(), float(sim_s)

    def delay_s(self, sim_s: float) -> float:
        """Wall seconds to wait before simulating past ``sim_s`` (0 when behind or unpaced)."""
        if self._ref_wall_s is None:
            self.start(sim_s)
        if self.real_time_factor == 0.0:
            return 0.0
        now = self.wall_clock()
        target_wall_s = self._ref_wall_s + (sim_s - self._ref_sim_s) / self.real_time_factor
        ahead_s = target_wall_s - now
        if ahead_s < -self.max_lag_s:
            self._ref_wall_s, self._ref_sim_s = now, float(sim_s)
            return 0.0
        return max(ahead_s, 0.0)

    def achieved_factor(self, sim_s: float) -> float:
        """Sim seconds per wall second since :meth:`start` (0 before any wall time passed)."""
        if self._start_wall_s is None:
            return 0.0
        wall_s = self.wall_clock() - self._start_wall_s
        return (sim_s - self._start_sim_s) / wall_s if wall_s > 0.0 else 0.0



#: PlanningCycle phases (agile_cell/PlanningCycle) in which the planning system works in wall time
PLANNER_BUSY_PHASES = ("planning",)                       # the planner interface's status
LOOP_RUNNING_PHASES = ("dispatching", "done")             # the loop's cycle: a plan runs, or none is due


def planner_busy(phase: str) -> bool:
    """The planner interface's status ``phase``: it plans (until its next status)."""
    return phase in PLANNER_BUSY_PHASES


def loop_thinking(phase: str, replanning: bool) -> bool:
    """The planning loop's cycle ``phase``: no plan runs and one is on its way (generating the
    problem, planning, parsing, or a failed cycle that replans: stopping, re-sensing)."""
    if phase == "failed":
        return replanning
    return bool(phase) and phase not in LOOP_RUNNING_PHASES


def factor_while_planning(real_time_factor: float, cap: float) -> float:
    """``real_time_factor`` (0: unpaced) no faster than ``cap`` (0: no cap). While the planner
    runs, so planning costs at least as much sim time as at the cap."""
    if cap <= 0.0:
        return real_time_factor
    if real_time_factor == 0.0:
        return cap
    return min(real_time_factor, cap)


class LoopPacing:
    """Which factor the loop holds: ``real_time_factor``, capped while the planner runs
    (``planning_real_time_factor``) and before the competition starts (``init_real_time_factor``;
    nothing a trial scores happens then); a cap of 0 is no cap."""

    def __init__(self, real_time_factor: float, planning_real_time_factor: float = 0.0,
                 init_real_time_factor: float = 0.0) -> None:
        self.normal = float(real_time_factor)
        self.planning_cap = float(planning_real_time_factor)
        self.init_cap = float(init_real_time_factor)
        self.current = self.factor(planning=False, waiting=True)     # the cell starts in init

    def factor(self, planning: bool, waiting: bool) -> float:
        """The factor for the planner running or not, the competition not started or started."""
        factor = self.normal
        if planning:
            factor = factor_while_planning(factor, self.planning_cap)
        if waiting:
            factor = factor_while_planning(factor, self.init_cap)
        return factor

    def update(self, planning: bool, waiting: bool) -> Optional[float]:
        """The factor to hold from now on when it changes, else None."""
        factor = self.factor(planning, waiting)
        if factor == self.current:
            return None
        self.current = factor
        return factor
