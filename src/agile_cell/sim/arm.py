"""The cell's UR10 on its linear rail in PyBullet, driven like a ROS JointTrajectory controller.

A command (:meth:`Ur10OnRail.command_trajectory`) becomes a plan of segments from the
current reference state: linear between points that carry positions only (as ROS does),
cubic Hermite when every point carries velocities too. A segment that would need more
than a joint's velocity limit is slowed down uniformly (same path, arrives late) and the
later points shift with it. :meth:`Ur10OnRail.update` samples the plan before every
physics step and sets stiff POSITION_CONTROL targets with the velocity limit as
``maxVelocity``, so the joints never move faster than their limits. A new command starts
from the reference (not the measured) state, so it joins the old motion smoothly.

The suction cup link gets a soft contact (rubber), so pressing it a few mm into a part
pushes lightly instead of with the motors' full force. Not thread-safe: call
``command_trajectory`` and ``update`` from the same (simulation) thread.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import pybullet as p

from agile_cell.cell import ur10_spec
from agile_cell.sim.errors import CommandError, SimError
from agile_cell.sim.robot_urdf import EFFORT_LIMITS, SUCTION_LINK, TOOL0_LINK, URDF_PATH

JOINT_NAMES: Tuple[str, ...] = ur10_spec.JOINT_NAMES
# Rail centred, arm folded over the rail facing the bins, suction cup pointing down.
HOME_POSITIONS: Tuple[float, ...] = (0.0, 0.0, -2.2, 2.3, -math.pi / 2 - 0.1, -math.pi / 2, 0.0)

POSITION_GAIN = 0.3            # PyBullet positionGain: fraction of the position error closed per step
VELOCITY_GAIN = 1.0            # PyBullet velocityGain on the reference velocity
MOVING_SPEED_THRESHOLD = 1e-3  # rad/s or m/s: below this a joint counts as still
# Headroom below the velocity limits: references are planned at REFERENCE_SPEED_FRACTION of a
# limit and the motors are clamped at MOTOR_SPEED_FRACTION, so the solver's tiny overshoot of
# its clamp still stays under the limit.
REFERENCE_SPEED_FRACTION = 0.998
MOTOR_SPEED_FRACTION = 0.999
# The suction cup is soft rubber: pressing it d metres into a part pushes with about
# SUCTION_CUP_STIFFNESS_N_PER_M * d, instead of the motors' full force on a rigid contact.
SUCTION_CUP_STIFFNESS_N_PER_M = 5000.0
SUCTION_CUP_DAMPING_N_S_PER_M = 80.0
SUCTION_CUP_FRICTION = 1.0
_LIMIT_TOLERANCE = 1e-9
_MIN_SEGMENT_S = 1e-3

Vector = np.ndarray


@dataclass(frozen=True)
class TrajectoryPoint:
    """One JointTrajectory point: positions (and optionally velocities) in the command's joint order."""

    time_from_start_s: float
    positions: Tuple[float, ...]
    velocities: Tuple[float, ...] = ()


@dataclass(frozen=True)
class _Segment:
    """Reference motion from ``q_a`` to ``q_b`` over ``duration_s``; linear when ``v_a`` is None."""

    start_s: float
    duration_s: float
    q_a: Vector
    q_b: Vector
    v_a: Optional[Vector] = None
    v_b: Optional[Vector] = None

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    def __post_init__(self) -> None:
        # Per joint, as plain floats: (q_a, q_b - q_a) for a linear segment, the Hermite knots
        # (q_a, span v_a, q_b, span v_b) for a cubic one. A sample runs before every physics
        # step, on seven values: plain float arithmetic costs a fraction of numpy's per call.
        q_a, q_b = self.q_a.tolist(), self.q_b.tolist()
        if self.v_a is not None and self.v_b is not None:
            span = self.duration_s
            knots = list(zip(q_a, (span * self.v_a).tolist(), q_b, (span * self.v_b).tolist()))
        else:
            knots = [(a, b - a) for a, b in zip(q_a, q_b)]
        object.__setattr__(self, "_knots", knots)

    def sample(self, time_s: float) -> Tuple[Vector, Vector]:
        position, velocity = self.sample_values(time_s)
        return np.array(position), np.array(velocity)

    def sample_values(self, time_s: float) -> Tuple[List[float], List[float]]:
        """(positions, velocities) at ``time_s`` as lists (clamped to the segment)."""
        duration_s = self.duration_s
        u = min(max((time_s - self.start_s) / duration_s, 0.0), 1.0)
        if self.v_a is None or self.v_b is None:
            return [a + u * d for a, d in self._knots], [d / duration_s for _, d in self._knots]
        u2, u3 = u * u, u * u * u
        h0, h1, h2, h3 = 2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2
        d0, d1, d2, d3 = 6 * u2 - 6 * u, 3 * u2 - 4 * u + 1, -6 * u2 + 6 * u, 3 * u2 - 2 * u
        position = [h0 * a + h1 * b + h2 * c + h3 * d for a, b, c, d in self._knots]
        velocity = [(d0 * a + d1 * b + d2 * c + d3 * d) / duration_s for a, b, c, d in self._knots]
        return position, velocity

    def peak_speeds(self) -> Vector:
        """Per-joint maximum |velocity| over the segment."""
        if self.v_a is None or self.v_b is None:
            return np.abs(self.q_b - self.q_a) / self.duration_s
        span = self.duration_s
        # d q / d u = A u^2 + B u + C
        a = 6 * self.q_a + 3 * span * self.v_a - 6 * self.q_b + 3 * span * self.v_b
        b = -6 * self.q_a - 4 * span * self.v_a + 6 * self.q_b - 2 * span * self.v_b
        c = span * self.v_a
        peak = np.maximum(np.abs(c), np.abs(a + b + c))
        with np.errstate(divide="ignore", invalid="ignore"):
            vertex = np.where(np.abs(a) > 1e-12, -b / (2 * a), -1.0)
        inside = (vertex > 0.0) & (vertex < 1.0)
        at_vertex = np.abs(a * vertex * vertex + b * vertex + c)
        peak = np.where(inside, np.maximum(peak, at_vertex), peak)
        return peak / span

    def stretched(self, factor: float, start_s: float) -> "_Segment":
        """The same path ``factor`` times slower, starting at ``start_s``."""
        v_a = None if self.v_a is None else self.v_a / factor
        v_b = None if self.v_b is None else self.v_b / factor
        return _Segment(start_s, self.duration_s * factor, self.q_a, self.q_b, v_a, v_b)


@dataclass
class _Plan:
    """The reference from ``activation_s`` on: segments back to back, then hold ``final_q``."""

    activation_s: float
    start_q: Vector
    segments: List[_Segment] = field(default_factory=list)
    _starts_s: List[float] = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        self._starts_s = [segment.start_s for segment in self.segments]

    @property
    def end_s(self) -> float:
        return self.segments[-1].end_s if self.segments else self.activation_s

    @property
    def final_q(self) -> Vector:
        return self.segments[-1].q_b if self.segments else self.start_q

    def sample(self, time_s: float) -> Tuple[Vector, Vector]:
        position, velocity = self.sample_values(time_s)
        return np.array(position), np.array(velocity)

    def sample_values(self, time_s: float) -> Tuple[List[float], List[float]]:
        """(positions, velocities) of the reference at ``time_s`` as lists."""
        if not self.segments or time_s >= self.end_s:
            final = self.final_q.tolist()
            return final, [0.0] * len(final)
        index = max(bisect.bisect_right(self._starts_s, time_s) - 1, 0)
        return self.segments[index].sample_values(time_s)


def smooth_move_points(start: Sequence[float], goal: Sequence[float],
                       speed_fraction: float = 1.0) -> List[TrajectoryPoint]:
    """One cubic point from ``start`` to ``goal`` (7 values each, rest to rest) at about
    ``speed_fraction`` of the slowest joint's limit; command it with JOINT_NAMES."""
    if not 0.0 < speed_fraction <= 1.0:
        raise CommandError(f"speed_fraction must be in (0, 1], got {speed_fraction}")
    delta = np.abs(np.asarray(goal, dtype=float) - np.asarray(start, dtype=float))
    # A rest-to-rest cubic peaks at 1.5 times its mean speed.
    duration_s = max(1.5 * float(np.max(delta / (np.asarray(ur10_spec.VELOCITY_LIMITS) * REFERENCE_SPEED_FRACTION)))
                     / speed_fraction, _MIN_SEGMENT_S)
    return [TrajectoryPoint(duration_s, tuple(float(v) for v in goal), (0.0,) * len(JOINT_NAMES))]


class Ur10OnRail:
    """The UR10 + rail + suction cup body in one PyBullet client, with a trajectory follower.

    Attributes: ``body_id``, ``joint_indices`` (PyBullet joint index per JOINT_NAMES entry),
    ``suction_link_index`` (the cup; its link frame is the cup face, +z the suction axis),
    ``tool0_link_index``. Call :meth:`update` with the sim time before every ``stepSimulation``.
    """

    JOINT_NAMES: Tuple[str, ...] = JOINT_NAMES

    def __init__(self, client: int, base_xyz: Sequence[float] = ur10_spec.RAIL_ORIGIN_XYZ, urdf_path: str = URDF_PATH, home_positions: Sequence[float] = HOME_POSITIONS) -> None:
        self.client = client
        self.base_xyz = tuple(float(v) for v in base_xyz)
        self.body_id = p.loadURDF(urdf_path, self.base_xyz, (0.0, 0.0, 0.0, 1.0), useFixedBase=True,
                                  flags=p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER,
                                  physicsClientId=client)
        names: Dict[str, int] = {}
        for index in range(p.getNumJoints(self.body_id, physicsClientId=client)):
            info = p.getJointInfo(self.body_id, index, physicsClientId=client)
            names[info[1].decode()] = index
            names["link:" + info[12].decode()] = index
        missing = [name for name in JOINT_NAMES if name not in names]
        if missing:
            raise SimError(f"{urdf_path} lacks joints {missing}")
        self.joint_indices: Tuple[int, ...] = tuple(names[name] for name in JOINT_NAMES)
        self.suction_link_index: int = names["link:" + SUCTION_LINK]
        self.tool0_link_index: int = names["link:" + TOOL0_LINK]
        p.changeDynamics(self.body_id, self.suction_link_index,
                         contactStiffness=SUCTION_CUP_STIFFNESS_N_PER_M, contactDamping=SUCTION_CUP_DAMPING_N_S_PER_M,
                         lateralFriction=SUCTION_CUP_FRICTION, physicsClientId=client)
        self._name_to_slot = {name: slot for slot, name in enumerate(JOINT_NAMES)}
        self._lower, self._upper = np.array(ur10_spec.LOWER_LIMITS), np.array(ur10_spec.UPPER_LIMITS)
        self._speed_limits = np.asarray(ur10_spec.VELOCITY_LIMITS) * REFERENCE_SPEED_FRACTION
        self._motor_speed_limits = np.asarray(ur10_spec.VELOCITY_LIMITS) * MOTOR_SPEED_FRACTION
        self._lower_values, self._upper_values = self._lower.tolist(), self._upper.tolist()
        self._motor_speed_values: List[float] = self._motor_speed_limits.tolist()
        self._plans: List[_Plan] = []
        self._hold_q = np.zeros(len(JOINT_NAMES))
        self._last_update_s: Optional[float] = None
        self._finished_time_s: Optional[float] = None
        self._motor_targets: Optional[Tuple[List[float], List[float]]] = None
        self.reset_joints(home_positions)

    # --- state ----------------------------------------------------------------------------

    def reset_joints(self, positions: Sequence[float]) -> None:
        """Teleport the joints to ``positions`` (7 values, rail first), at rest, and hold there.

        For the initial pose only: it drops any trajectory.
        """
        q = self._checked_vector(positions, "reset positions")
        self._check_limits(q, "reset positions")
        for slot, index in enumerate(self.joint_indices):
            p.resetJointState(self.body_id, index, float(q[slot]), 0.0, physicsClientId=self.client)
        self._plans = []
        self._hold_q = q.copy()
        self._motor_targets = None
        self._apply_motors(q.tolist(), [0.0] * len(q))

    def joint_state(self) -> Tuple[List[str], List[float], List[float], List[float]]:
        """(names, positions, velocities, efforts) of the 7 joints, rail first."""
        states = p.getJointStates(self.body_id, self.joint_indices, physicsClientId=self.client)
        return (list(JOINT_NAMES), [s[0] for s in states], [s[1] for s in states], [s[3] for s in states])

    def joint_positions(self) -> np.ndarray:
        """Measured positions of the 7 joints, rail first."""
        return np.array(self.joint_state()[1])

    def desired_state(self, time_s: float) -> Tuple[np.ndarray, np.ndarray]:
        """Reference (positions, velocities) of the current command at sim time ``time_s``."""
        position, velocity = self._reference(time_s)
        return np.array(position), np.array(velocity)

    def _reference(self, time_s: float) -> Tuple[List[float], List[float]]:
        """:meth:`desired_state` as lists (positions inside the joint limits)."""
        plan = None
        for candidate in self._plans:
            if candidate.activation_s <= time_s:
                plan = candidate
            else:
                break
        if plan is None:
            hold = self._hold_q.tolist()
            return hold, [0.0] * len(hold)
        position, velocity = plan.sample_values(time_s)
        return [min(max(value, low), high) for value, low, high in zip(position, self._lower_values,
                                                                         self._upper_values)], velocity

    @property
    def trajectory_finished_time_s(self) -> Optional[float]:
        """Sim time at which the latest command's reference reaches its last point (None before any)."""
        return self._finished_time_s

    def is_moving(self) -> bool:
        """True while a trajectory is being followed or any joint still moves."""
        if self._plans and (self._last_update_s is None or self._last_update_s < self._plans[-1].end_s):
            return True
        return bool(np.any(np.abs(self.joint_state()[2]) > MOVING_SPEED_THRESHOLD))

    def suction_pose_world(self) -> Tuple[Tuple[float, float, float], Tuple[float, float, float, float]]:
        """World pose of the suction cup face (xyz, quaternion xyzw); its +z is the suction axis."""
        state = p.getLinkState(self.body_id, self.suction_link_index, computeForwardKinematics=True,
                               physicsClientId=self.client)
        return tuple(state[4]), tuple(state[5])  # type: ignore[return-value]

    # --- commands ---------------------------------------------------------------------------

    def command_trajectory(self, joint_names: Sequence[str], points: Sequence[TrajectoryPoint],
                           start_time_s: float) -> None:
        """Follow ``points`` (times relative to ``start_time_s``), replacing the current command from then on.

        Joints not named hold their reference. Points already in the past are skipped (all
        but the last if every point is past); a point that comes too early for the velocity
        limits is reached late, on the same path. Raises CommandError on a bad command.
        """
        slots = self._checked_names(joint_names)
        with_velocities = self._checked_points(joint_names, points)
        now_s = self._last_update_s if self._last_update_s is not None else start_time_s
        activation_s = max(float(start_time_s), now_s)
        q0, v0 = self.desired_state(activation_s)
        knots: List[Tuple[float, Vector, Vector]] = []
        for point in points:
            q = q0.copy()
            q[slots] = point.positions
            v = np.zeros_like(q)
            if with_velocities:
                v[slots] = point.velocities
            knots.append((start_time_s + point.time_from_start_s, q, v))
        future = [knot for knot in knots if knot[0] >= activation_s]
        plan = _Plan(activation_s, q0, self._segments(activation_s, q0, v0, future or knots[-1:],
                                                      with_velocities))
        self._plans = [kept for kept in self._plans if kept.activation_s < activation_s] + [plan]
        self._finished_time_s = plan.end_s

    def _segments(self, activation_s: float, q0: Vector, v0: Vector,
                  knots: Sequence[Tuple[float, Vector, Vector]], cubic: bool) -> List[_Segment]:
        segments: List[_Segment] = []
        previous_nominal_s, previous_q, previous_v = activation_s, q0, v0
        cursor_s = activation_s
        for nominal_s, q, v in knots:
            nominal_duration_s = nominal_s - previous_nominal_s
            previous_nominal_s = nominal_s
            if nominal_duration_s <= _MIN_SEGMENT_S / 10:
                if np.max(np.abs(q - previous_q)) < 1e-9:
                    continue  # a point at "now" on the current position: nothing to move
                # No time given to get there: start from the quickest straight-line time.
                nominal_duration_s = max(float(np.max(np.abs(q - previous_q) / self._speed_limits)),
                                         _MIN_SEGMENT_S)
            segment = _Segment(cursor_s, nominal_duration_s, previous_q, q,
                               previous_v if cubic else None, v if cubic else None)
            factor = max(1.0, float(np.max(segment.peak_speeds() / self._speed_limits)))
            if factor > 1.0:
                segment = segment.stretched(factor, cursor_s)
            segments.append(segment)
            cursor_s = segment.end_s
            previous_q = q
            previous_v = segment.v_b if cubic and segment.v_b is not None else v
        return segments

    def update(self, now_s: float) -> None:
        """Set the motor targets for the physics step that starts at sim time ``now_s``."""
        self._last_update_s = float(now_s)
        while len(self._plans) > 1 and self._plans[1].activation_s <= now_s:
            self._plans.pop(0)
        self._apply_motors(*self._reference(now_s))

    def _apply_motors(self, position: Sequence[float], velocity: Sequence[float]) -> None:
        targets = (list(position), list(velocity))
        if targets == self._motor_targets:
            return                  # holding still: the motors keep the targets they have
        self._motor_targets = targets
        body, client, control = self.body_id, self.client, p.POSITION_CONTROL
        for index, target, speed, force, max_speed in zip(self.joint_indices, targets[0], targets[1],
                                                          EFFORT_LIMITS, self._motor_speed_values):
            p.setJointMotorControl2(
                body, index, control, targetPosition=target, targetVelocity=speed, force=force,
                positionGain=POSITION_GAIN, velocityGain=VELOCITY_GAIN, maxVelocity=max_speed,
                physicsClientId=client)

    # --- validation -------------------------------------------------------------------------

    def _checked_vector(self, values: Sequence[float], what: str) -> Vector:
        vector = np.asarray(values, dtype=float)
        if vector.shape != (len(JOINT_NAMES),):
            raise CommandError(f"{what}: need {len(JOINT_NAMES)} values {JOINT_NAMES}, got {len(vector)}")
        if not np.all(np.isfinite(vector)):
            raise CommandError(f"{what}: values must be finite, got {list(vector)}")
        return vector

    def _check_limits(self, q: Vector, what: str, slots: Optional[Sequence[int]] = None) -> None:
        slots = list(range(len(JOINT_NAMES))) if slots is None else list(slots)
        for value, slot in zip(q, slots):
            if not self._lower[slot] - _LIMIT_TOLERANCE <= value <= self._upper[slot] + _LIMIT_TOLERANCE:
                raise CommandError(f"{what}: {JOINT_NAMES[slot]} = {value:.6g} is outside its limits "
                                   f"[{self._lower[slot]:.6g}, {self._upper[slot]:.6g}]")

    def _checked_names(self, joint_names: Sequence[str]) -> List[int]:
        if len(joint_names) == 0:
            raise CommandError("trajectory has no joint_names")
        unknown = [name for name in joint_names if name not in self._name_to_slot]
        if unknown:
            raise CommandError(f"unknown joint names {unknown}; known: {list(JOINT_NAMES)}")
        if len(set(joint_names)) != len(joint_names):
            raise CommandError(f"joint_names has duplicates: {list(joint_names)}")
        return [self._name_to_slot[name] for name in joint_names]

    def _checked_points(self, joint_names: Sequence[str], points: Sequence[TrajectoryPoint]) -> bool:
        """Validate the points; return True when they carry velocities."""
        if len(points) == 0:
            raise CommandError("trajectory has no points")
        slots = [self._name_to_slot[name] for name in joint_names]
        with_velocities = [len(point.velocities) > 0 for point in points]
        if any(with_velocities) and not all(with_velocities):
            raise CommandError("either every trajectory point carries velocities or none does")
        previous_s = -math.inf
        for number, point in enumerate(points):
            where = f"point {number}"
            count = len(joint_names)
            if len(point.positions) != count:
                raise CommandError(f"{where}: {len(point.positions)} positions for {count} joint_names")
            if point.velocities and len(point.velocities) != count:
                raise CommandError(f"{where}: {len(point.velocities)} velocities for {count} joint_names")
            values = list(point.positions) + list(point.velocities) + [point.time_from_start_s]
            if not all(math.isfinite(float(value)) for value in values):
                raise CommandError(f"{where}: values must be finite")
            if point.time_from_start_s < 0.0:
                raise CommandError(f"{where}: time_from_start_s {point.time_from_start_s} is negative")
            if point.time_from_start_s <= previous_s:
                raise CommandError(f"{where}: time_from_start_s {point.time_from_start_s} does not increase "
                                   f"(previous {previous_s})")
            previous_s = point.time_from_start_s
            self._check_limits(np.asarray(point.positions, dtype=float), where, slots)
        return all(with_velocities)
