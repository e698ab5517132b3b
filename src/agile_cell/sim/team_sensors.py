"""A team's sensor layout (a trial's ``sensors`` entry): logical cameras and PyBullet ray sensors.

Each sensor's frame is ``<name>_frame`` at the pose the team gives, in world. As in Gazebo, a
sensor looks along its frame's +x. Rates, ranges and fields of view are GEAR 2.1.7's (its sensor
templates), so a team's layout sees what it saw in GEAR:

================  =======  ==========================================================
type              rate     rays / view
================  =======  ==========================================================
logical_camera    10 Hz    frustum near 0.2, far 0.55 m, hfov 1.0 rad, aspect 1.3
break_beam        20 Hz    one ray 0..1 m; ``object_detected`` when it hits anything
proximity_sensor  10 Hz    5 x 5 rays within +-0.0625 rad, 0.01..0.15 m; the nearest hit
laser_profiler    30 Hz    400 rays in the x-y plane within +-0.35 rad, 0.181..0.725 m
depth_camera       5 Hz    50 x 50 rays, +-0.3 rad about z, +-0.4 rad about y, 0.4..1.0 m
================  =======  ==========================================================

The break beam rate is the cell's own (:data:`agile_cell.sim.sensors.BREAK_BEAM_RATE_HZ`, GEAR's
``time_delay`` of 0.05 s). Ranges come from one ``p.rayTestBatch`` per sensor sample.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Sequence, Tuple

import numpy as np
import pybullet as p

from agile_cell.cell.poses import Quat, Vec3
from agile_cell.sim.sensors import BREAK_BEAM_RATE_HZ, CameraSpec, PeriodicSensor
from agile_cell.sim.trial_model import SensorSpec

LOGICAL_CAMERA_NEAR_M = 0.2
LOGICAL_CAMERA_FAR_M = 0.55
LOGICAL_CAMERA_HFOV_RAD = 1.0
LOGICAL_CAMERA_ASPECT = 1.3
LOGICAL_CAMERA_RATE_HZ = 10.0


@dataclass(frozen=True)
class RayGeometry:
    """The rays of one sensor type, in its frame: unit directions plus the range window."""

    rate_hz: float
    min_m: float
    max_m: float
    directions: Tuple[Vec3, ...]
    #: laser: (angle_min, angle_max, angle_increment); proximity: field of view; else unused
    angles: Tuple[float, ...] = ()


def _fan(yaw_min: float, yaw_max: float, yaw_count: int,
         pitch_min: float = 0.0, pitch_max: float = 0.0, pitch_count: int = 1) -> Tuple[Vec3, ...]:
    """Directions of a grid of rays about +x: yaw about z (row), pitch about y (column)."""
    yaws = np.linspace(yaw_min, yaw_max, yaw_count) if yaw_count > 1 else np.array([0.0])
    pitches = np.linspace(pitch_min, pitch_max, pitch_count) if pitch_count > 1 else np.array([0.0])
    directions = []
    for pitch in pitches:
        for yaw in yaws:
            directions.append((math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw),
                               -math.sin(pitch)))
    return tuple(directions)


LASER_HALF_ANGLE_RAD = 0.35
LASER_SAMPLES = 400
RAY_GEOMETRY: Dict[str, RayGeometry] = {
    "break_beam": RayGeometry(BREAK_BEAM_RATE_HZ, 0.0, 1.0, ((1.0, 0.0, 0.0),)),
    "proximity_sensor": RayGeometry(10.0, 0.01, 0.15, _fan(-0.0625, 0.0625, 5, -0.0625, 0.0625, 5),
                                    (0.125,)),
    "laser_profiler": RayGeometry(30.0, 0.181, 0.725,
                                  _fan(-LASER_HALF_ANGLE_RAD, LASER_HALF_ANGLE_RAD, LASER_SAMPLES),
                                  (-LASER_HALF_ANGLE_RAD, LASER_HALF_ANGLE_RAD,
                                   2 * LASER_HALF_ANGLE_RAD / (LASER_SAMPLES - 1))),
    "depth_camera": RayGeometry(5.0, 0.4, 1.0, _fan(-0.3, 0.3, 50, -0.4, 0.4, 50)),
}


@dataclass(frozen=True)
class RayReading:
    """One sample of a ray sensor: per-ray distance (``inf`` for no hit) and hit points in the
    sensor frame, stamped in sim seconds."""

    stamp_s: float
    ranges_m: Tuple[float, ...]
    points: Tuple[Vec3, ...]

    @property
    def nearest_m(self) -> float:
        """The shortest range (``inf`` when nothing is hit)."""
        return min(self.ranges_m) if self.ranges_m else math.inf


class RaySensor(PeriodicSensor):
    """One team ray sensor; :meth:`update` after each physics step."""

    def __init__(self, client: int, spec: SensorSpec) -> None:
        self.client = client
        self.spec = spec
        self.geometry = RAY_GEOMETRY[spec.type]
        self.period_s = 1.0 / self.geometry.rate_hz
        self.pose: Tuple[Vec3, Quat] = (spec.xyz, spec.quat_xyzw)
        matrix = np.array(p.getMatrixFromQuaternion(spec.quat_xyzw)).reshape(3, 3)
        origin = np.asarray(spec.xyz, dtype=float)
        directions = np.asarray(self.geometry.directions, dtype=float)
        world_dirs = directions @ matrix.T
        self._from = [tuple(origin + d * self.geometry.min_m) for d in world_dirs]
        self._to = [tuple(origin + d * self.geometry.max_m) for d in world_dirs]
        self._next_sample_s = 0.0
        self.reading = RayReading(-1.0, (), ())

    @property
    def name(self) -> str:
        """The team's sensor name (topic ``/ariac/<name>``)."""
        return self.spec.name

    @property
    def type(self) -> str:
        """GEAR's sensor type, e.g. ``laser_profiler``."""
        return self.spec.type

    def ray_segments(self) -> List[Tuple[Vec3, Vec3]]:
        """All rays (from, to) in world, for drawing."""
        return list(zip(self._from, self._to))

    def sample(self, now_s: float) -> RayReading:
        """Cast every ray now."""
        hits = p.rayTestBatch(self._from, self._to, physicsClientId=self.client)
        span_m = self.geometry.max_m - self.geometry.min_m
        ranges: List[float] = []
        points: List[Vec3] = []
        for hit, direction in zip(hits, self.geometry.directions):
            if hit[0] < 0:
                ranges.append(math.inf)
                continue
            distance_m = self.geometry.min_m + float(hit[2]) * span_m
            ranges.append(distance_m)
            points.append(tuple(float(c) * distance_m for c in direction))
        self.reading = RayReading(now_s, tuple(ranges), tuple(points))
        return self.reading


class TeamBreakBeams:
    """A team's break beams, with :class:`agile_cell.sim.sensors.BreakBeams`' interface."""

    def __init__(self, client: int, specs: Sequence[SensorSpec]) -> None:
        self._sensors = {spec.name: RaySensor(client, spec) for spec in specs}
        self.names = tuple(self._sensors)
        self.stamp_s = -1.0

    @property
    def states(self) -> Dict[str, bool]:
        """Latest sampled ``object_detected`` of each beam."""
        return {name: sensor.reading.nearest_m < math.inf for name, sensor in self._sensors.items()}

    def sensor_pose(self, name: str) -> Tuple[Vec3, Quat]:
        """Pose of ``<name>_frame`` in world (the ray leaves along its +x)."""
        return self._sensors[name].pose

    def ray_segments(self) -> List[Tuple[Vec3, Vec3]]:
        return [segment for sensor in self._sensors.values() for segment in sensor.ray_segments()]

    def update(self, now_s: float) -> bool:
        """Sample the beams whose period has elapsed; True when one was sampled."""
        sampled = [sensor.update(now_s) for sensor in self._sensors.values()]
        if any(sampled):
            self.stamp_s = now_s
        return any(sampled)

    def sample(self, now_s: float) -> None:
        """Cast every beam now."""
        for sensor in self._sensors.values():
            sensor.sample(now_s)
        self.stamp_s = now_s


def team_camera_specs(specs: Sequence[SensorSpec]) -> List[CameraSpec]:
    """The team's logical cameras with GEAR's frustum."""
    return [CameraSpec(spec.name, spec.xyz, spec.quat_xyzw, near_m=LOGICAL_CAMERA_NEAR_M,
                       far_m=LOGICAL_CAMERA_FAR_M, hfov_rad=LOGICAL_CAMERA_HFOV_RAD,
                       aspect=LOGICAL_CAMERA_ASPECT)
            for spec in specs if spec.type == "logical_camera"]


def team_ray_sensors(client: int, specs: Sequence[SensorSpec]) -> Dict[str, RaySensor]:
    """Proximity sensors, laser profilers and depth cameras (break beams: TeamBreakBeams)."""
    return {spec.name: RaySensor(client, spec) for spec in specs
            if spec.type in RAY_GEOMETRY and spec.type != "break_beam"}

