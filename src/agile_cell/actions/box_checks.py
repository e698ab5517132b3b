"""What the repair actions read off the sensors about one box (pure): which quality-control
sensor looks at it, the faulty products it reports there, and where a stray lies now.

A quality-control sensor (ARIAC's ``quality_control_sensor_<n>``, over the belt positions of
``layout.QUALITY_CONTROL_POSITIONS`` in sensor order) reports only faulty products, as models
of type "model"; a model lying on the base of the box that rests under it is a faulty product
in that box. Poses are given in the box frame (the frame the orders and strays use).
"""
from __future__ import annotations

from typing import Iterable, List, Optional, Sequence, Tuple

from agile_cell.actions.sensing import CameraView, box_products
from agile_cell.cell import layout
from agile_cell.cell.poses import Pose, compose, distance, planar_distance

QC_SENSOR_PREFIX = "quality_control_sensor_"
#: A box this close (along the belt) to a sensor's belt position rests under it.
UNDER_SENSOR_TOLERANCE_M = 0.05


def quality_control_sensors() -> Tuple[str, ...]:
    """``quality_control_sensor_1``, ``_2``, ...: one per position in QUALITY_CONTROL_POSITIONS."""
    return tuple(f"{QC_SENSOR_PREFIX}{index}" for index in range(1, len(layout.QUALITY_CONTROL_POSITIONS) + 1))


def sensor_over(box_y_m: float, tolerance_m: float = UNDER_SENSOR_TOLERANCE_M) -> Optional[str]:
    """The quality-control sensor above a box whose frame is at world ``y`` (None: under none)."""
    for sensor, position in zip(quality_control_sensors(), layout.QUALITY_CONTROL_POSITIONS):
        if abs(layout.BELT_POSITION_Y_M[position] - box_y_m) <= tolerance_m:
            return sensor
    return None


def faulty_poses_in_box(view: CameraView, box_frame: Pose) -> List[Pose]:
    """Box-frame poses of the products a quality-control image reports lying in the box at ``box_frame``."""
    models = [(model_type, world) for model_type, world in view.world_models()
              if model_type != layout.SHIPPING_BOX_TYPE]
    return [product.pose for product in box_products(models, box_frame)]


def faulty_near(faulty: Sequence[Pose], xyz_in_box: Sequence[float], tolerance_m: float) -> Optional[Pose]:
    """The faulty pose (box frame) within ``tolerance_m`` (xy) of ``xyz_in_box``, nearest first (None: none)."""
    near = [pose for pose in faulty if planar_distance(pose[0], xyz_in_box) <= tolerance_m]
    return min(near, key=lambda pose: planar_distance(pose[0], xyz_in_box)) if near else None


def nearest_product(products: Iterable[Tuple[str, Pose]], part_type: str, expected_world: Pose,
                    max_distance_m: float) -> Optional[Pose]:
    """The world pose of the ``part_type`` product nearest ``expected_world`` within ``max_distance_m``."""
    found = [world for model_type, world in products
             if model_type == part_type and distance(world[0], expected_world[0]) <= max_distance_m]
    return min(found, key=lambda world: distance(world[0], expected_world[0])) if found else None


def stray_world_pose(box_frame: Pose, stray_pose_in_box: Pose) -> Pose:
    """Where a stray recorded at ``stray_pose_in_box`` lies in world while the box is at ``box_frame``."""
    return compose(box_frame, stray_pose_in_box)


def describe_poses(poses: Sequence[Pose]) -> str:
    """``(x, y)`` in cm of each pose, for messages: ``(9.0, -20.0) cm, (0.0, 15.0) cm``."""
    return ", ".join(f"({pose[0][0] * 100:.1f}, {pose[0][1] * 100:.1f}) cm" for pose in poses)
