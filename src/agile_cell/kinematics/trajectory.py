"""Timed joint paths for the UR10 on its rail, in plain numpy: :class:`JointPath`.

A path is a chain of *pieces*. A piece is a polyline in joint space (two knots for a joint-space
straight line, many IK knots for a Cartesian straight line) run with a trapezoidal speed
profile along its own parameter ``s`` (the fraction 0..1 of a joint-space line, or metres
along a Cartesian line), synchronised so every joint stays within
``speed_fraction x`` its velocity limit and within its acceleration limit. Consecutive pieces
may *blend*: the next piece starts while the previous one decelerates, by at most the shorter
of the two ramps, so the path cuts the corner at the junction but no joint ever moves faster
than the faster of the two pieces asks (the two speed ramps cross-fade). A blend of 0 stops
at the junction.

The trajectory is the sum of the pieces' displacements, so it is quadratic in time between
the *breakpoints* (ramp ends, knots, piece starts and ends). :attr:`JointPath.points` holds a
point (time, positions, velocities) at every breakpoint, at most ``MAX_POINT_GAP_S`` apart, so
the cell's cubic-Hermite trajectory follower reproduces joint-space lines exactly; along a
Cartesian line the polyline's slope changes slightly at each knot (one velocity per point),
which the follower smooths by well under a millimetre.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from agile_cell.kinematics import ur10
from agile_cell.kinematics.grasp import MotionError

JOINT_COUNT = len(ur10.JOINT_NAMES)
DEFAULT_SPEED_FRACTION = 0.9
# Acceleration limits (rail m/s^2, arm rad/s^2), rail first: brisk, well within what the cell's
# motors track (the executed motions keep to the planned timing); a held 0.5 kg part
# then feels at most ~12 m/s^2 extra, far below what the suction holds.
DEFAULT_ACCELERATION_LIMITS: Tuple[float, ...] = (3.0, 10.0, 10.0, 10.0, 15.0, 15.0, 15.0)
MAX_POINT_GAP_S = 0.1
_TIME_EPS_S = 1e-6


@dataclass(frozen=True)
class MotionLimits:
    """Speed and acceleration limits a path is timed with (rail first, ``ur10.JOINT_NAMES`` order)."""

    speed_fraction: float = DEFAULT_SPEED_FRACTION
    acceleration_limits: Tuple[float, ...] = DEFAULT_ACCELERATION_LIMITS

    def __post_init__(self) -> None:
        if not 0.0 < self.speed_fraction <= 1.0:
            raise MotionError(f"speed_fraction must be in (0, 1], got {self.speed_fraction}")
        if len(self.acceleration_limits) != JOINT_COUNT or min(self.acceleration_limits) <= 0.0:
            raise MotionError(f"need {JOINT_COUNT} positive acceleration limits, got {self.acceleration_limits}")

    @property
    def velocity_limits(self) -> np.ndarray:
        """Joint speed limits used for planning: ``speed_fraction`` x the URDF limits."""
        return ur10.VELOCITY_LIMITS * self.speed_fraction


@dataclass(frozen=True)
class PathPoint:
    """One trajectory point, shaped like ``agile_cell.sim.arm.TrajectoryPoint`` (JOINT_NAMES order)."""

    time_from_start_s: float
    positions: Tuple[float, ...]
    velocities: Tuple[float, ...]


class Profile:
    """Trapezoidal (or triangular) rest-to-rest profile over a length ``length``."""

    def __init__(self, length: float, max_speed: float, max_acceleration: float) -> None:
        self.length = float(length)
        if self.length <= 0.0:
            self.ramp_s, self.duration_s, self.peak_speed, self.acceleration = 0.0, 0.0, 0.0, 0.0
            return
        if self.length <= max_speed * max_speed / max_acceleration:
            self.ramp_s = math.sqrt(self.length / max_acceleration)
            self.duration_s = 2.0 * self.ramp_s
        else:
            self.ramp_s = max_speed / max_acceleration
            self.duration_s = self.length / max_speed + self.ramp_s
        self.peak_speed = self.length / (self.duration_s - self.ramp_s)
        self.acceleration = self.peak_speed / self.ramp_s

    def at(self, time_s: float) -> Tuple[float, float]:
        """(position, speed) along the profile at ``time_s`` after its start (clamped)."""
        if self.duration_s <= 0.0:
            return (self.length if time_s > 0.0 else 0.0), 0.0
        t = min(max(time_s, 0.0), self.duration_s)
        if t < self.ramp_s:
            return 0.5 * self.acceleration * t * t, self.acceleration * t
        if t <= self.duration_s - self.ramp_s:
            return 0.5 * self.acceleration * self.ramp_s ** 2 + self.peak_speed * (t - self.ramp_s), self.peak_speed
        remaining = self.duration_s - t
        return self.length - 0.5 * self.acceleration * remaining * remaining, self.acceleration * remaining

    def at_many(self, times_s: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """:meth:`at` for an array of times."""
        t = np.clip(np.asarray(times_s, dtype=float), 0.0, self.duration_s)
        if self.duration_s <= 0.0:
            return np.where(np.asarray(times_s) > 0.0, self.length, 0.0), np.zeros_like(t)
        a, ramp, peak, total = self.acceleration, self.ramp_s, self.peak_speed, self.duration_s
        remaining = total - t
        position = np.where(t < ramp, 0.5 * a * t * t,
                            np.where(t <= total - ramp, 0.5 * a * ramp ** 2 + peak * (t - ramp),
                                     self.length - 0.5 * a * remaining * remaining))
        speed = np.where(t < ramp, a * t, np.where(t <= total - ramp, peak, a * remaining))
        return position, speed

    def time_at(self, position: float) -> float:
        """Inverse of :meth:`at`: the time the profile reaches ``position``."""
        if self.duration_s <= 0.0:
            return 0.0
        position = min(max(position, 0.0), self.length)
        ramp_length = 0.5 * self.acceleration * self.ramp_s ** 2
        if position <= ramp_length:
            return math.sqrt(2.0 * position / self.acceleration)
        if position <= self.length - ramp_length:
            return self.ramp_s + (position - ramp_length) / self.peak_speed
        return self.duration_s - math.sqrt(max(2.0 * (self.length - position) / self.acceleration, 0.0))


@dataclass
class Piece:
    """A joint-space polyline (``knots``, K x 7) parameterised by ``stations`` (K, increasing).

    ``max_speed`` / ``max_acceleration`` cap the parameter's own rate (e.g. a Cartesian speed
    for a Cartesian line, in m/s and m/s^2); the joint limits always apply on top.
    ``check_part``: whether a held part's clearance is checked along it (off for the first lift
    off a bin floor, where the part starts in contact).
    """

    knots: np.ndarray
    stations: np.ndarray
    max_speed: float = math.inf
    max_acceleration: float = math.inf
    check_part: bool = True
    label: str = ""
    profile: Optional[Profile] = field(default=None, repr=False)

    @classmethod
    def line(cls, q_from: Sequence[float], q_to: Sequence[float], label: str = "",
             check_part: bool = True) -> "Piece":
        """A joint-space straight line."""
        knots = np.array([np.asarray(q_from, dtype=float), np.asarray(q_to, dtype=float)])
        return cls(knots, np.array([0.0, 1.0]), label=label, check_part=check_part)

    @property
    def start(self) -> np.ndarray:
        return self.knots[0]

    @property
    def end(self) -> np.ndarray:
        return self.knots[-1]

    def timed(self, limits: MotionLimits) -> "Piece":
        """This piece with its profile computed for ``limits``."""
        steps = np.diff(self.knots, axis=0)
        spans = np.diff(self.stations)
        speed, acceleration = self.max_speed, self.max_acceleration
        velocity_limits = limits.velocity_limits
        acceleration_limits = np.asarray(limits.acceleration_limits, dtype=float)
        for step, span in zip(steps, spans):
            if span <= 0.0:
                continue
            slope = np.abs(step) / span
            moving = slope > 1e-12
            if np.any(moving):
                speed = min(speed, float(np.min(velocity_limits[moving] / slope[moving])))
                acceleration = min(acceleration, float(np.min(acceleration_limits[moving] / slope[moving])))
        length = float(self.stations[-1] - self.stations[0])
        if not np.any(np.abs(steps) > 1e-12) or not math.isfinite(speed) or not math.isfinite(acceleration):
            length, speed, acceleration = 0.0, 1.0, 1.0
        return Piece(self.knots, self.stations, self.max_speed, self.max_acceleration, self.check_part,
                     self.label, Profile(length, speed, acceleration))

    def displacement(self, time_s: float) -> Tuple[np.ndarray, np.ndarray]:
        """(q - start, dq/dt) at ``time_s`` after the piece's start (clamped to the piece)."""
        assert self.profile is not None
        position, speed = self.profile.at(time_s)
        s = self.stations[0] + position
        index = int(np.clip(np.searchsorted(self.stations, s, side="right") - 1, 0, len(self.stations) - 2))
        span = self.stations[index + 1] - self.stations[index]
        slope = (self.knots[index + 1] - self.knots[index]) / span if span > 0.0 else np.zeros(JOINT_COUNT)
        q = self.knots[index] + slope * (s - self.stations[index])
        return q - self.knots[0], slope * speed

    def displacements(self, times_s: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """:meth:`displacement` for an array of times (T x 7 each)."""
        assert self.profile is not None
        position, speed = self.profile.at_many(times_s)
        s = self.stations[0] + position
        index = np.clip(np.searchsorted(self.stations, s, side="right") - 1, 0, len(self.stations) - 2)
        spans = np.diff(self.stations)
        slopes = np.diff(self.knots, axis=0) / np.where(spans > 0.0, spans, 1.0)[:, None]
        slopes[spans <= 0.0] = 0.0
        q = self.knots[index] + slopes[index] * (s - self.stations[index])[:, None]
        return q - self.knots[0], slopes[index] * speed[:, None]

    def breakpoints_s(self) -> List[float]:
        """Times (after the piece's start) where the motion changes its polynomial."""
        assert self.profile is not None
        profile = self.profile
        times = [0.0, profile.ramp_s, profile.duration_s - profile.ramp_s, profile.duration_s]
        times += [profile.time_at(s - self.stations[0]) for s in self.stations[1:-1]]
        return times


class JointPath:
    """A timed path from ``start`` (7 joints, rail first): pieces, each starting at a time.

    ``points`` (read-only) are trajectory points after the start, ready for a
    JointTrajectory / ``Cell.command_arm(ur10.JOINT_NAMES, path.points)``; ``duration_s`` is the
    time of the last one; :meth:`sample` evaluates the path exactly at any time.
    """

    def __init__(self, start: Sequence[float], pieces: Sequence[Piece], start_times_s: Sequence[float],
                 source_indices: Optional[Sequence[int]] = None) -> None:
        self.start = np.asarray(start, dtype=float)
        self.pieces = list(pieces)
        self.start_times_s = [float(t) for t in start_times_s]
        # index of each piece in the list given to build_path (pieces that do not move are dropped)
        self.source_indices = list(source_indices) if source_indices is not None else list(range(len(self.pieces)))
        ends = [t + piece.profile.duration_s for t, piece in zip(self.start_times_s, self.pieces)]
        self.duration_s = max(ends, default=0.0)
        self._points: Optional[Tuple[PathPoint, ...]] = None

    @property
    def end(self) -> np.ndarray:
        """Joint positions at the end of the path."""
        return self.sample(self.duration_s)[0]

    def sample(self, time_s: float) -> Tuple[np.ndarray, np.ndarray]:
        """(positions, velocities) at ``time_s`` from the start (clamped)."""
        q = self.start.copy()
        v = np.zeros(JOINT_COUNT)
        for start_s, piece in zip(self.start_times_s, self.pieces):
            if time_s <= start_s:
                continue
            dq, dv = piece.displacement(time_s - start_s)
            q += dq
            if time_s < start_s + piece.profile.duration_s:
                v += dv
        return q, v

    def sample_many(self, times_s: Sequence[float]) -> Tuple[np.ndarray, np.ndarray]:
        """(positions, velocities), T x 7 each, at an array of times (as :meth:`sample`)."""
        times = np.asarray(times_s, dtype=float)
        q = np.tile(self.start, (len(times), 1))
        v = np.zeros((len(times), JOINT_COUNT))
        for start_s, piece in zip(self.start_times_s, self.pieces):
            local = times - start_s
            started = local > 0.0
            if not np.any(started):
                continue
            dq, dv = piece.displacements(np.maximum(local, 0.0))
            q[started] += dq[started]
            moving = started & (local < piece.profile.duration_s)
            v[moving] += dv[moving]
        return q, v

    def breakpoints_s(self) -> List[float]:
        """Every time where the motion changes its polynomial, sorted, from 0 to the end."""
        times = {0.0, self.duration_s}
        for start_s, piece in zip(self.start_times_s, self.pieces):
            times.update(start_s + t for t in piece.breakpoints_s())
        ordered = sorted(t for t in times if 0.0 <= t <= self.duration_s + _TIME_EPS_S)
        merged: List[float] = []
        for t in ordered:
            if not merged or t - merged[-1] > _TIME_EPS_S * 10:
                merged.append(t)
        return merged

    def sample_times_s(self, max_gap_s: float) -> List[float]:
        """Breakpoints with extra times so no gap exceeds ``max_gap_s``."""
        times: List[float] = []
        breakpoints = self.breakpoints_s()
        for a, b in zip(breakpoints[:-1], breakpoints[1:]):
            count = max(int(math.ceil((b - a) / max_gap_s)), 1)
            times += [a + (b - a) * k / count for k in range(count)]
        times.append(breakpoints[-1])
        return times

    @property
    def points(self) -> Tuple[PathPoint, ...]:
        """Trajectory points after the start (the last one at ``duration_s``, at rest)."""
        if self._points is None:
            times = self.sample_times_s(MAX_POINT_GAP_S)[1:]
            qs, vs = self.sample_many(times)
            points = []
            for t, q, v in zip(times, qs, vs):
                if t >= self.duration_s - _TIME_EPS_S:
                    v = np.zeros(JOINT_COUNT)
                points.append(PathPoint(float(t), tuple(float(x) for x in q), tuple(float(x) for x in v)))
            self._points = tuple(points)
        return self._points

    def active_pieces(self, time_s: float) -> List[int]:
        """Indices (into ``pieces``) of the pieces moving at ``time_s``."""
        return [index for index, (start_s, piece) in enumerate(zip(self.start_times_s, self.pieces))
                if start_s - 1e-9 <= time_s <= start_s + piece.profile.duration_s + 1e-9]

    def blended_junctions_at(self, time_s: float, slack_s: float = 0.0) -> List[int]:
        """Junctions (index i: between input pieces i and i+1) whose blend is under way at ``time_s``."""
        junctions = []
        for k in range(len(self.pieces) - 1):
            overlap_start = self.start_times_s[k + 1]
            overlap_end = self.start_times_s[k] + self.pieces[k].profile.duration_s
            if (overlap_end > overlap_start + 1e-9 and overlap_start - slack_s <= time_s <= overlap_end + slack_s
                    and self.source_indices[k + 1] == self.source_indices[k] + 1):
                junctions.append(self.source_indices[k])
        return junctions

    def __repr__(self) -> str:
        return f"JointPath({len(self.pieces)} pieces, {self.duration_s:.3f} s)"


def build_path(start: Sequence[float], pieces: Sequence[Piece], blends: Sequence[float],
               limits: MotionLimits) -> JointPath:
    """Time ``pieces`` back to back from ``start``; ``blends[i]`` (0..1) blends piece i into i+1.

    Each piece's first knot must equal the previous piece's last knot (the path is continuous).
    Pieces that do not move are dropped (and the junctions around them do not blend).
    """
    if len(blends) != max(len(pieces) - 1, 0):
        raise MotionError(f"need {max(len(pieces) - 1, 0)} blends for {len(pieces)} pieces, got {len(blends)}")
    kept: List[Piece] = []
    sources: List[int] = []
    kept_blends: List[float] = []
    pending_blend: Optional[float] = None
    for index, piece in enumerate(pieces):
        timed = piece.timed(limits)
        if timed.profile.duration_s <= 0.0:
            pending_blend = 0.0 if kept else None
            continue
        if kept:
            blend = blends[index - 1] if pending_blend is None else 0.0
            kept_blends.append(min(max(float(blend), 0.0), 1.0))
        kept.append(timed)
        sources.append(index)
        pending_blend = None
    if not kept:
        kept = [pieces[0].timed(limits)] if pieces else [Piece.line(start, start).timed(limits)]
        sources = [0]
    start_times: List[float] = [0.0]
    for index in range(1, len(kept)):
        previous, piece = kept[index - 1], kept[index]
        overlap = kept_blends[index - 1] * min(previous.profile.ramp_s, piece.profile.ramp_s)
        start_times.append(start_times[-1] + previous.profile.duration_s - overlap)
    return JointPath(start, kept, start_times, sources)


