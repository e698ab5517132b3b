"""The five ARIAC product shapes (the table in ``agile_cell.cell.part_types``) as PyBullet bodies.

Frame convention: a part's *frame* is the centre of its bottom face, z along the part's axis
(up when it lies as spawned). A part resting on a surface therefore has frame z = surface z,
and an order pose ``xyz: [x, y, 0]`` in the box frame means "lying on the box base at x, y".
PyBullet's base pose of the body is its centre of mass, half a height above that frame;
:func:`part_frame_pose` and :func:`body_pose_for_part_frame` convert between the two.

Every part carries a small dark mark on its top face at +x, so its yaw can be seen and a
flipped part (roll pi, mark underneath) can be told from an upright one.
"""
from __future__ import annotations

from typing import Sequence, Tuple

import pybullet as p

from agile_cell.cell.part_types import PartShape, UnknownPartType
from agile_cell.cell.part_types import part_shape as _cell_part_shape
from agile_cell.cell.poses import Quat, Vec3
from agile_cell.sim.errors import SimError

PART_MASS_KG = 0.5
PART_LATERAL_FRICTION = 1.0
MARK_RGBA = (0.1, 0.1, 0.1, 1.0)
MARK_SIZE_M = 0.008


def part_shape(part_type: str) -> PartShape:
    """The shape of ``part_type`` (``cell.part_types``); raises SimError for an unknown type."""
    try:
        return _cell_part_shape(part_type)
    except UnknownPartType as error:
        raise SimError(str(error)) from None


def part_frame_pose(com_xyz: Sequence[float], quat: Sequence[float],
                    shape: PartShape) -> Tuple[Vec3, Quat]:
    """Part frame (bottom centre) pose from the body's centre-of-mass pose."""
    xyz, q = p.multiplyTransforms(com_xyz, quat, (0.0, 0.0, -shape.half_height_m), (0, 0, 0, 1))
    return tuple(xyz), tuple(q)


def body_pose_for_part_frame(frame_xyz: Sequence[float], quat: Sequence[float],
                             shape: PartShape) -> Tuple[Vec3, Quat]:
    """Centre-of-mass pose that puts the part frame at ``frame_xyz``, ``quat``."""
    xyz, q = p.multiplyTransforms(frame_xyz, quat, (0.0, 0.0, shape.half_height_m), (0, 0, 0, 1))
    return tuple(xyz), tuple(q)


def _main_collision(client: int, shape: PartShape) -> int:
    if shape.radius_m is not None:
        return p.createCollisionShape(p.GEOM_CYLINDER, radius=shape.radius_m,
                                      height=shape.height_m, physicsClientId=client)
    half = (shape.size_xy_m[0] / 2.0, shape.size_xy_m[1] / 2.0, shape.half_height_m)
    return p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)


def _visual(client: int, shape: PartShape) -> int:
    mark_half = (MARK_SIZE_M, MARK_SIZE_M / 2.0, 0.001)
    mark_pos = (shape.mark_offset_x_m, 0.0, shape.half_height_m + 0.001)
    if shape.radius_m is not None:
        main = dict(shapeType=p.GEOM_CYLINDER, radius=shape.radius_m, length=shape.height_m,
                    halfExtents=(0, 0, 0))
    else:
        main = dict(shapeType=p.GEOM_BOX, radius=0.0, length=0.0,
                    halfExtents=(shape.size_xy_m[0] / 2.0, shape.size_xy_m[1] / 2.0,
                                 shape.half_height_m))
    return p.createVisualShapeArray(
        shapeTypes=[main["shapeType"], p.GEOM_BOX],
        radii=[main["radius"], 0.0],
        lengths=[main["length"], 0.0],
        halfExtents=[main["halfExtents"], mark_half],
        rgbaColors=[shape.rgba, MARK_RGBA],
        visualFramePositions=[(0.0, 0.0, 0.0), mark_pos],
        physicsClientId=client)


def create_part_body(client: int, part_type: str, frame_xyz: Sequence[float],
                     quat: Sequence[float]) -> int:
    """Spawn one product with its part frame at ``frame_xyz``/``quat`` (world); returns body id."""
    shape = part_shape(part_type)
    com_xyz, com_quat = body_pose_for_part_frame(frame_xyz, quat, shape)
    body = p.createMultiBody(baseMass=PART_MASS_KG,
                             baseCollisionShapeIndex=_main_collision(client, shape),
                             baseVisualShapeIndex=_visual(client, shape),
                             basePosition=com_xyz, baseOrientation=com_quat,
                             physicsClientId=client)
    p.changeDynamics(body, -1, lateralFriction=PART_LATERAL_FRICTION, physicsClientId=client)
    return body
