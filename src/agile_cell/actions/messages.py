"""Conversions between the cell's ROS messages and the action layer's plain types (one place).

Only message *values* are touched here (no topics, no services): the nodes and the action
interfaces call these on what they receive.
"""
from __future__ import annotations

from geometry_msgs.msg import Point, Quaternion
from geometry_msgs.msg import Pose as PoseMsg

from agile_cell.actions.box_contents import Stray
from agile_cell.actions.orders import OrderSpec, ProductSpec, ShipmentSpec, Slot
from agile_cell.actions.part_registry import PartRecord
from agile_cell.actions.sensing import CameraView
from agile_cell.actions.world_model import BoxInfo, WorldModel
from agile_cell.cell.poses import Pose
from agile_cell.msg import CellBox, CellModel, CellPart, CellSlot, CellStray
from osrf_gear.msg import LogicalCameraImage, Order


def pose_of_msg(pose) -> Pose:
    """(xyz, quat) of a geometry_msgs/Pose."""
    return ((pose.position.x, pose.position.y, pose.position.z),
            (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w))


def pose_msg(xyz, quat) -> PoseMsg:
    """A geometry_msgs/Pose of (xyz, quat)."""
    return PoseMsg(position=Point(*(float(v) for v in xyz)), orientation=Quaternion(*(float(v) for v in quat)))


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


def cell_model_msg(model: WorldModel) -> CellModel:
    """The CellModel message of a WorldModel (sorted by name)."""
    return CellModel(
        parts=[CellPart(name=r.name, type=r.type, bin=r.bin, pose=pose_msg(r.xyz, r.quat))
               for _, r in sorted(model.parts.items())],
        slots=[CellSlot(name=s.name, box=s.box, shipment_type=s.shipment_type, type=s.type,
                        pose=pose_msg(s.xyz, s.quat)) for _, s in sorted(model.slots.items())],
        boxes=[CellBox(name=b.name, shipment_type=b.shipment_type, start_position=b.start_position)
               for _, b in sorted(model.boxes.items())],
        strays=[CellStray(name=r.name, box=r.box, type=r.type, faulty=r.faulty, blocks=r.blocks,
                          pose=pose_msg(r.xyz, r.quat)) for _, r in sorted(model.strays.items())],
        belt_offsets=list(model.belt_offsets))


def world_model_of(msg: CellModel) -> WorldModel:
    """The WorldModel of a CellModel message."""
    parts = {}
    for part in msg.parts:
        xyz, quat = pose_of_msg(part.pose)
        parts[part.name] = PartRecord(part.name, part.type, part.bin, xyz, quat)
    slots = {}
    for slot in msg.slots:
        xyz, quat = pose_of_msg(slot.pose)
        slots[slot.name] = Slot(slot.name, slot.box, slot.shipment_type, slot.type, xyz, quat)
    boxes = {box.name: BoxInfo(box.name, box.shipment_type, box.start_position) for box in msg.boxes}
    strays = {}
    for stray in msg.strays:
        xyz, quat = pose_of_msg(stray.pose)
        strays[stray.name] = Stray(stray.name, stray.box, stray.type, bool(stray.faulty), stray.blocks, xyz, quat)
    return WorldModel(parts, slots, boxes, tuple(msg.belt_offsets), strays)
