"""ROS messages of a team's ray sensors (:mod:`agile_cell.sim.team_sensors`), as GEAR's plugins
send them: ``sensor_msgs/Range`` (proximity sensor), ``sensor_msgs/LaserScan`` (laser profiler),
``sensor_msgs/PointCloud`` (depth camera), each in ``<name>_frame`` stamped with the sample's
sim time. A ray that hits nothing reads ``inf`` (REP 117's "no return") and gives no point."""
from __future__ import annotations

from typing import Any, Dict, Type

from geometry_msgs.msg import Point32
from sensor_msgs.msg import LaserScan, PointCloud, Range
from std_msgs.msg import Header

from agile_cell.gear.conversions import frame_name, time_msg
from agile_cell.sim.team_sensors import RAY_GEOMETRY, RayReading

MESSAGE_TYPES: Dict[str, Type[Any]] = {
    "proximity_sensor": Range, "laser_profiler": LaserScan, "depth_camera": PointCloud}


def ray_message(name: str, kind: str, reading: RayReading) -> Any:
    """The message of sensor ``name`` (type ``kind``) for one reading."""
    header = Header(stamp=time_msg(reading.stamp_s), frame_id=frame_name(name))
    geometry = RAY_GEOMETRY[kind]
    if kind == "proximity_sensor":
        return Range(header=header, radiation_type=Range.INFRARED, field_of_view=geometry.angles[0],
                     min_range=geometry.min_m, max_range=geometry.max_m, range=reading.nearest_m)
    if kind == "laser_profiler":
        angle_min, angle_max, increment = geometry.angles
        return LaserScan(header=header, angle_min=angle_min, angle_max=angle_max,
                         angle_increment=increment, time_increment=0.0,
                         scan_time=1.0 / geometry.rate_hz, range_min=geometry.min_m,
                         range_max=geometry.max_m, ranges=list(reading.ranges_m), intensities=[])
    if kind == "depth_camera":
        return PointCloud(header=header, points=[Point32(x=x, y=y, z=z) for x, y, z in reading.points])
    raise ValueError(f"not a ray sensor type: {kind}")
