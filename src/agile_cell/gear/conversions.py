"""Sim values <-> ARIAC 2018 messages, and the interface's frame names (no rospy, no PyBullet).

Frames (TF, all children of ``world`` unless said):

* ``bin1_frame``..``bin5_frame``: centre of the tilted bin floor's top surface (static);
* ``belt_frame``: belt centre line on its top surface (static);
* ``<sensor>_frame``: every break beam, logical camera and quality-control sensor (static);
* ``shipping_box_<k>_frame``: the **box frame** of a box still in the cell, i.e. the centre of
  its base's top surface, x across the belt, y along it, z up; order product poses
  (``/ariac/orders``) and box contents (``/ariac/shipping_boxes``) are given in it (dynamic);
* ``<camera>_<model>_frame``, child of ``<camera>_frame``: a model the logical camera sees,
  e.g. ``logical_camera_bin1_disk_part_3_frame`` or ``logical_camera_belt_bin1_shipping_box_0_frame``
  (ARIAC names them so, with the model name); the QC sensors publish
  ``quality_control_sensor_<n>_model_<k>_frame`` (anonymous, k counts from 1 in the image).
"""
from __future__ import annotations

import math
from typing import Iterable, List, Sequence

import genpy
from geometry_msgs.msg import Point, Pose, Quaternion, Transform, TransformStamped, Vector3
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory

from osrf_gear.msg import (
    DetectedProduct, LogicalCameraImage, Model, Order, Product, Proximity, Shipment, ShippingBoxContents, StorageUnit)
from agile_cell.sim.arm import TrajectoryPoint
from agile_cell.cell.layout import BREAK_BEAM_MAX_RANGE_M
from agile_cell.cell.poses import Pose as SimPose
from agile_cell.sim.sensors import CameraImage
from agile_cell.sim.trial_model import OrderSpec
from agile_cell.sim.world import ContentItem

WORLD_FRAME = "world"
VACUUM_GRIPPER_JOINT = "vacuum_gripper_joint"     # ARIAC's dummy joint in /ariac/joint_states
BOX_BASE_SUFFIX = "::box_base"
BREAK_BEAM_MIN_RANGE_M = 0.0


# ---- names -----------------------------------------------------------------------------------
def frame_name(name: str) -> str:
    """TF frame of a bin, sensor, box or the belt: ``<name>_frame``."""
    return f"{name}_frame"


def camera_model_frame(camera: str, model: str) -> str:
    """ARIAC's frame of a model seen by a camera: ``<camera>_<model>_frame``."""
    return f"{camera}_{model}_frame"


def box_link_name(box_name: str) -> str:
    """ARIAC's ``shipping_box`` field: ``shipping_box_0::box_base``."""
    return box_name + BOX_BASE_SUFFIX


def box_name_from_id(shipping_box_id: str) -> str:
    """``shipping_box_0::box_base`` (ARIAC's id) or ``shipping_box_0`` -> ``shipping_box_0``."""
    return shipping_box_id.strip().split("::", 1)[0]


def topic_of(sensor_name: str) -> str:
    """ARIAC's sensor topic: ``/ariac/<name>``."""
    return f"/ariac/{sensor_name}"


# ---- time and poses ------------------------------------------------------------------------------
def time_msg(seconds: float) -> genpy.Time:
    """A ROS time from sim seconds."""
    return genpy.Time.from_sec(max(float(seconds), 0.0))


def clock_msg(seconds: float) -> Clock:
    """/clock message."""
    return Clock(clock=time_msg(seconds))


def pose_msg(xyz: Sequence[float], quat_xyzw: Sequence[float]) -> Pose:
    """geometry_msgs/Pose from a position and an (x, y, z, w) quaternion."""
    return Pose(position=Point(*[float(v) for v in xyz]),
                orientation=Quaternion(*[float(v) for v in quat_xyzw]))


def pose_tuple(pose: Pose) -> SimPose:
    """(xyz, quat_xyzw) of a geometry_msgs/Pose."""
    position, orientation = pose.position, pose.orientation
    return ((position.x, position.y, position.z),
            (orientation.x, orientation.y, orientation.z, orientation.w))


def transform_msg(parent: str, child: str, xyz: Sequence[float], quat_xyzw: Sequence[float],
                  stamp_s: float) -> TransformStamped:
    """A TF transform ``parent`` -> ``child`` (the child's pose in the parent)."""
    return TransformStamped(
        header=Header(stamp=time_msg(stamp_s), frame_id=parent), child_frame_id=child,
        transform=Transform(translation=Vector3(*[float(v) for v in xyz]),
                            rotation=Quaternion(*[float(v) for v in quat_xyzw])))


# ---- orders and boxes ----------------------------------------------------------------------------
def order_msg(order: OrderSpec) -> Order:
    """/ariac/orders message: one Shipment per shipment type, product poses in the box frame."""
    products = [Product(type=product.type, pose=pose_msg(product.xyz, product.quat_xyzw))
                for product in order.products]
    return Order(order_id=order.order_id,
                 shipments=[Shipment(shipment_type=shipment_type, products=list(products))
                            for shipment_type in order.shipment_types()])


def box_contents_msg(box_name: str, items: Iterable[ContentItem]) -> ShippingBoxContents:
    """/ariac/shipping_boxes message of one box (poses in the box frame)."""
    return ShippingBoxContents(
        shipping_box=box_link_name(box_name),
        products=[DetectedProduct(type=item.type, is_faulty=item.is_faulty,
                                  pose=pose_msg(item.xyz, item.quat_xyzw)) for item in items])


def storage_units(unit_ids: Iterable[str]) -> List[StorageUnit]:
    """GetMaterialLocations answer: ``bin1``..``bin5`` / ``belt``."""
    return [StorageUnit(unit_id=unit_id) for unit_id in unit_ids]


# ---- sensors ---------------------------------------------------------------------------------------
def camera_image_msg(image: CameraImage) -> LogicalCameraImage:
    """LogicalCameraImage: models in the camera frame, the camera pose in world."""
    return LogicalCameraImage(
        models=[Model(type=model.type, pose=pose_msg(model.xyz, model.quat_xyzw))
                for model in image.models],
        pose=pose_msg(image.camera_xyz, image.camera_quat_xyzw))


def camera_model_transforms(camera: str, image: CameraImage, stamp_s: float,
                            anonymous: bool = False) -> List[TransformStamped]:
    """``<camera>_frame`` -> ``<camera>_<model>_frame`` for every model in the image
    (``<camera>_model_<k>_frame`` when ``anonymous``, as the QC sensors)."""
    transforms = []
    for index, model in enumerate(image.models, start=1):
        child = f"{camera}_model_{index}_frame" if anonymous else camera_model_frame(camera, model.name)
        transforms.append(transform_msg(frame_name(camera), child, model.xyz, model.quat_xyzw,
                                        stamp_s))
    return transforms


def proximity_msg(beam_name: str, detected: bool, stamp_s: float) -> Proximity:
    """Break-beam reading: frame ``<beam>_frame``, stamp = the sample's sim time."""
    return Proximity(header=Header(stamp=time_msg(stamp_s), frame_id=frame_name(beam_name)),
                     object_detected=bool(detected), min_range=BREAK_BEAM_MIN_RANGE_M,
                     max_range=BREAK_BEAM_MAX_RANGE_M)


# ---- arm -------------------------------------------------------------------------------------------
def joint_state_msg(stamp_s: float, names: Sequence[str], positions: Sequence[float],
                    velocities: Sequence[float], efforts: Sequence[float]) -> JointState:
    """/ariac/joint_states: the seven joints plus ARIAC's dummy ``vacuum_gripper_joint`` (0)."""
    return JointState(header=Header(stamp=time_msg(stamp_s)),
                      name=list(names) + [VACUUM_GRIPPER_JOINT],
                      position=[float(v) for v in positions] + [0.0],
                      velocity=[float(v) for v in velocities] + [0.0],
                      effort=[float(v) for v in efforts] + [0.0])


def trajectory_points(trajectory: JointTrajectory, delay_s: float = 0.0) -> List[TrajectoryPoint]:
    """The cell's points of a JointTrajectory, each ``delay_s`` later (velocities optional)."""
    return [TrajectoryPoint(point.time_from_start.to_sec() + delay_s,
                            tuple(float(v) for v in point.positions),
                            tuple(float(v) for v in point.velocities))
            for point in trajectory.points]


def trajectory_delay_s(stamp_s: float, now_s: float) -> float:
    """How long to wait before a trajectory starts: ROS's ``header.stamp`` rule, where 0 means
    "now"; a stamp in the past also starts now (its points keep their times from now)."""
    if stamp_s <= 0.0 or not math.isfinite(stamp_s):
        return 0.0
    return max(stamp_s - now_s, 0.0)
