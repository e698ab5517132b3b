"""The cell as RViz markers (pure: no rospy): bins, belt, shipping boxes and parts as boxes and
cylinders in the ``world`` frame, sized from :mod:`agile_cell.cell` (the one description of the
cell) and placed at the simulation's poses. :func:`marker_array_msg` turns them into a
``visualization_msgs/MarkerArray`` (imported on use).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Mapping, Tuple

from agile_cell.cell import layout
from agile_cell.cell.part_types import part_shape
from agile_cell.cell.poses import Pose, Quat, Vec3, rotate_vector

WORLD_FRAME = "world"
CUBE, CYLINDER = "cube", "cylinder"
BIN_RGBA = (0.95, 0.8, 0.1, 0.6)
BELT_RGBA = (0.2, 0.2, 0.2, 1.0)
BOX_RGBA = (0.72, 0.55, 0.35, 0.5)


@dataclass(frozen=True)
class MarkerSpec:
    """One marker: ``ns``/``marker_id`` identify it; pose of its centre in ``frame``."""
    ns: str
    marker_id: int
    shape: str
    frame: str
    xyz: Vec3
    quat: Quat
    scale: Vec3
    rgba: Tuple[float, float, float, float]


def _lifted(pose: Pose, dz_m: float) -> Pose:
    """``pose`` moved ``dz_m`` along its own z (a frame at a bottom face -> the solid's centre)."""
    xyz, quat = pose
    dx, dy, dz = rotate_vector(quat, (0.0, 0.0, dz_m))
    return (xyz[0] + dx, xyz[1] + dy, xyz[2] + dz), quat


def cell_markers(bin_poses: Mapping[str, Pose], belt_pose: Pose, box_poses: Mapping[str, Pose],
                 parts: Mapping[str, Tuple[str, Pose]]) -> List[MarkerSpec]:
    """Markers for the scene; ``parts`` maps a part name to (type, pose of its frame)."""
    markers: List[MarkerSpec] = []
    for index, (name, pose) in enumerate(sorted(bin_poses.items())):
        xyz, quat = _lifted(pose, layout.BIN_WALL_HEIGHT_M / 2.0)
        markers.append(MarkerSpec("bins", index, CUBE, WORLD_FRAME, xyz, quat,
                                  (layout.BIN_DEPTH_M, layout.BIN_WIDTH_M, layout.BIN_WALL_HEIGHT_M), BIN_RGBA))
    xyz, quat = _lifted(belt_pose, -layout.BELT_SLAB_THICKNESS_M / 2.0)
    markers.append(MarkerSpec("belt", 0, CUBE, WORLD_FRAME, xyz, quat,
                              (layout.BELT_WIDTH_M, layout.BELT_Y_MAX_M - layout.BELT_Y_MIN_M,
                               layout.BELT_SLAB_THICKNESS_M), BELT_RGBA))
    for name, pose in sorted(box_poses.items()):
        xyz, quat = _lifted(pose, layout.SHIPPING_BOX_OUTER_M[2] / 2.0)
        markers.append(MarkerSpec("shipping_boxes", _index(name), CUBE, WORLD_FRAME, xyz, quat,
                                  layout.SHIPPING_BOX_OUTER_M, BOX_RGBA))
    for index, (name, (part_type, pose)) in enumerate(sorted(parts.items())):
        shape = part_shape(part_type)
        xyz, quat = _lifted(pose, shape.half_height_m)
        if shape.radius_m is not None:
            scale = (2 * shape.radius_m, 2 * shape.radius_m, shape.height_m)
            kind = CYLINDER
        else:
            scale = (shape.size_xy_m[0], shape.size_xy_m[1], shape.height_m)
            kind = CUBE
        markers.append(MarkerSpec("parts", index, kind, WORLD_FRAME, xyz, quat, scale, shape.rgba))
    return markers


def _index(name: str) -> int:
    digits = "".join(ch for ch in name if ch.isdigit())
    return int(digits) if digits else 0


def marker_array_msg(markers: List[MarkerSpec], stamp_s: float, lifetime_s: float):
    """A visualization_msgs/MarkerArray: a DELETEALL first (parts shipped or gone disappear), then
    every marker with ``lifetime_s``."""
    import rospy
    from visualization_msgs.msg import Marker, MarkerArray

    stamp = rospy.Time.from_sec(stamp_s)
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id = WORLD_FRAME
    items = [clear]
    for spec in markers:
        marker = Marker(ns=spec.ns, id=spec.marker_id, action=Marker.ADD,
                        type=Marker.CUBE if spec.shape == CUBE else Marker.CYLINDER,
                        lifetime=rospy.Duration.from_sec(lifetime_s), frame_locked=False)
        marker.header.frame_id, marker.header.stamp = spec.frame, stamp
        marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = spec.xyz
        (marker.pose.orientation.x, marker.pose.orientation.y, marker.pose.orientation.z,
         marker.pose.orientation.w) = spec.quat
        marker.scale.x, marker.scale.y, marker.scale.z = spec.scale
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = spec.rgba
        items.append(marker)
    return MarkerArray(markers=items)

