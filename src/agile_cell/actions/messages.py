"""Conversions between the cell's ROS messages and the action layer's plain types (one place).

Only message *values* are touched here (no topics, no services): the nodes and the action
interfaces call these on what they receive.
"""
from __future__ import annotations

from agile_cell.actions.orders import OrderSpec, ProductSpec, ShipmentSpec
from agile_cell.actions.sensing import CameraView
from agile_cell.cell.poses import Pose
from agile_cell.msg import LogicalCameraImage, Order


def pose_of_msg(pose) -> Pose:
    """(xyz, quat) of a geometry_msgs/Pose."""
    return ((pose.position.x, pose.position.y, pose.position.z),
            (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w))


def view_of_msg(msg: LogicalCameraImage) -> CameraView:
    """A CameraView of a LogicalCameraImage."""
    return CameraView(pose_of_msg(msg.pose), tuple((m.type, pose_of_msg(m.pose)) for m in msg.models))


def order_spec_of(msg: Order) -> OrderSpec:
    """An OrderSpec of an ARIAC Order message."""
    shipments = []
    for shipment in msg.shipments:
        products = []
        for product in shipment.products:
            xyz, quat = pose_of_msg(product.pose)
            products.append(ProductSpec(product.type.strip().lower(), xyz, quat))
        shipments.append(ShipmentSpec(shipment.shipment_type, tuple(products)))
    return OrderSpec(msg.order_id, tuple(shipments))
