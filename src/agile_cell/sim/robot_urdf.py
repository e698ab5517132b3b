"""Writes ``urdf/ur10_rail.urdf``: a UR10 from its standard DH parameters on a linear rail.

Each arm link frame is the DH frame i-1 moved by ``Tz(d_i) Rz(q_i)``: joint i turns
about the link's z, so ``forward()`` of :mod:`agile_cell.kinematics.ur10` is exactly
base_link -> tool0 of this URDF. Shapes are cylinders and boxes; masses are UR10's.

The checked-in file is this module's output; regenerate it with
``python -m agile_cell.sim.robot_urdf``.
"""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

from agile_cell.cell import layout, ur10_spec
from agile_cell.cell.poses import Vec3

URDF_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "urdf", "ur10_rail.urdf")
ROBOT_NAME = "ur10_rail"

RAIL_LINK = "linear_arm_actuator"
ARM_LINKS: Tuple[str, ...] = ("base_link", "shoulder_link", "upper_arm_link", "forearm_link",
                              "wrist_1_link", "wrist_2_link", "wrist_3_link")
TOOL0_LINK = "tool0"
SUCTION_LINK = "vacuum_gripper_link"
RAIL_LENGTH_M = 4.0

# Motor effort limits (N for the rail, N m for the arm), rail first. Stronger than the
# real UR10 (330/150/56 N m) so the position controller tracks stiffly under load.
EFFORT_LIMITS: Tuple[float, ...] = (3000.0, 2000.0, 2000.0, 1000.0, 300.0, 300.0, 300.0)

HALF_PI = math.pi / 2


@dataclass(frozen=True)
class Shape:
    """One visual + collision element: a cylinder (radius, length along its z) or a box."""

    xyz: Vec3
    rpy: Vec3
    cylinder: Optional[Tuple[float, float]] = None
    box: Optional[Vec3] = None


@dataclass(frozen=True)
class LinkSpec:
    """A link: its mass, its shapes, and the shape whose centre carries the inertia."""

    name: str
    mass_kg: float
    shapes: Tuple[Shape, ...]
    color_rgba: Vec3 = (0.7, 0.7, 0.7)


def _along_x(x_from: float, x_to: float, radius: float) -> Shape:
    return Shape(((x_from + x_to) / 2, 0.0, 0.0), (0.0, HALF_PI, 0.0), cylinder=(radius, abs(x_to - x_from)))


def _along_z(z_from: float, z_to: float, radius: float) -> Shape:
    return Shape((0.0, 0.0, (z_from + z_to) / 2), (0.0, 0.0, 0.0), cylinder=(radius, abs(z_to - z_from)))


def link_specs() -> List[LinkSpec]:
    """Every link, root first, in the joint order of :func:`joint_specs`."""
    d4, d5 = ur10_spec.D4, ur10_spec.D5
    grey, blue, dark = (0.7, 0.7, 0.7), (0.35, 0.55, 0.85), (0.2, 0.2, 0.2)
    return [
        LinkSpec(RAIL_LINK, 100.0, (Shape((0.0, 0.0, -0.1), (0.0, 0.0, 0.0), box=(0.2, RAIL_LENGTH_M, 0.1)),),
                 dark),
        LinkSpec("base_link", 8.0, (Shape((0.0, 0.0, -0.025), (0.0, 0.0, 0.0), box=(0.25, 0.25, 0.05)),
                                    _along_z(0.0, 0.08, 0.08)), grey),
        LinkSpec("shoulder_link", 7.778, (_along_z(-0.08, 0.08, 0.075),
                                          Shape((0.0, 0.0, 0.0), (HALF_PI, 0.0, 0.0), cylinder=(0.075, 0.18))),
                 blue),
        LinkSpec("upper_arm_link", 12.93, (_along_x(0.0, ur10_spec.A2, 0.06),), grey),
        LinkSpec("forearm_link", 3.87, (_along_x(0.0, ur10_spec.A3, 0.045), Shape(
            (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), cylinder=(0.055, 0.12))), blue),
        LinkSpec("wrist_1_link", 1.96, (_along_z(-d4, 0.04, 0.045),), grey),
        LinkSpec("wrist_2_link", 1.96, (_along_z(-d5, 0.045, 0.045),), blue),
        LinkSpec("wrist_3_link", 0.202, (_along_z(-0.045, 0.0, 0.045),), grey),
        LinkSpec(TOOL0_LINK, 0.01, (), grey),
        LinkSpec(SUCTION_LINK, 0.1, (_along_z(-ur10_spec.SUCTION_CUP_LENGTH_M, 0.0, ur10_spec.SUCTION_CUP_RADIUS_M),),
                 dark),
    ]


@dataclass(frozen=True)
class JointSpec:
    """A joint between two consecutive links; ``kind`` is revolute, prismatic or fixed."""

    name: str
    kind: str
    parent: str
    child: str
    xyz: Vec3
    rpy: Vec3
    axis: Vec3 = (0.0, 0.0, 1.0)
    lower: float = 0.0
    upper: float = 0.0
    velocity: float = 0.0
    effort: float = 0.0


def joint_specs() -> List[JointSpec]:
    """The rail joint, the six UR10 joints (DH-derived origins) and the two fixed tool joints."""
    lower, upper, speed = ur10_spec.LOWER_LIMITS, ur10_spec.UPPER_LIMITS, ur10_spec.VELOCITY_LIMITS
    d, a, alpha = ur10_spec.DH_D, ur10_spec.DH_A, ur10_spec.DH_ALPHA
    # The rail runs along world +y whatever the base yaw (the axis is given in the child frame).
    rail_axis = _clean((math.sin(ur10_spec.BASE_YAW_RAD), math.cos(ur10_spec.BASE_YAW_RAD), 0.0))
    joints = [JointSpec(ur10_spec.RAIL_JOINT_NAME, "prismatic", RAIL_LINK, "base_link", (0.0, 0.0, 0.0),
                        (0.0, 0.0, ur10_spec.BASE_YAW_RAD), rail_axis,
                        float(lower[0]), float(upper[0]), float(speed[0]), EFFORT_LIMITS[0])]
    for i, name in enumerate(ur10_spec.ARM_JOINT_NAMES):
        # Origin = Tx(a_{i-1}) Rx(alpha_{i-1}) Tz(d_i): the previous DH tail, then this joint's offset.
        prev_a = a[i - 1] if i > 0 else 0.0
        prev_alpha = alpha[i - 1] if i > 0 else 0.0
        xyz = (prev_a, -math.sin(prev_alpha) * d[i], math.cos(prev_alpha) * d[i])
        joints.append(JointSpec(name, "revolute", ARM_LINKS[i], ARM_LINKS[i + 1], _clean(xyz),
                                (prev_alpha, 0.0, 0.0), (0.0, 0.0, 1.0), float(lower[i + 1]),
                                float(upper[i + 1]), float(speed[i + 1]), EFFORT_LIMITS[i + 1]))
    # DH frame 6 = wrist_3_link frame, since a6 = alpha6 = 0.
    joints.append(JointSpec("wrist_3_link-tool0_fixed_joint", "fixed", "wrist_3_link", TOOL0_LINK,
                            (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
    joints.append(JointSpec("vacuum_gripper_joint", "fixed", TOOL0_LINK, SUCTION_LINK,
                            (0.0, 0.0, ur10_spec.TOOL0_TO_SUCTION_FACE_M), (0.0, 0.0, 0.0)))
    return joints


def _clean(values: Sequence[float]) -> Vec3:
    return tuple(0.0 if abs(v) < 1e-15 else v for v in values)  # type: ignore[return-value]


def _fmt(values: Sequence[float]) -> str:
    return " ".join(f"{v:.15g}" for v in values)


def _cylinder_inertia(mass_kg: float, radius: float, length: float) -> Dict[str, float]:
    side = mass_kg * (3 * radius * radius + length * length) / 12.0
    return {"ixx": side, "iyy": side, "izz": mass_kg * radius * radius / 2.0}


def _box_inertia(mass_kg: float, size: Vec3) -> Dict[str, float]:
    x, y, z = size
    return {"ixx": mass_kg * (y * y + z * z) / 12, "iyy": mass_kg * (x * x + z * z) / 12,
            "izz": mass_kg * (x * x + y * y) / 12}


def _add_link(robot: ElementTree.Element, spec: LinkSpec) -> None:
    link = ElementTree.SubElement(robot, "link", name=spec.name)
    inertial = ElementTree.SubElement(link, "inertial")
    if spec.shapes:
        main = spec.shapes[0]
        ElementTree.SubElement(inertial, "origin", xyz=_fmt(main.xyz), rpy=_fmt(main.rpy))
        moments = (_cylinder_inertia(spec.mass_kg, *main.cylinder) if main.cylinder
                   else _box_inertia(spec.mass_kg, main.box))  # type: ignore[arg-type]
    else:
        ElementTree.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
        moments = {"ixx": 1e-6, "iyy": 1e-6, "izz": 1e-6}
    ElementTree.SubElement(inertial, "mass", value=f"{spec.mass_kg:.15g}")
    ElementTree.SubElement(inertial, "inertia", ixy="0", ixz="0", iyz="0",
                           **{key: f"{value:.6g}" for key, value in moments.items()})
    for tag in ("visual", "collision"):
        for shape in spec.shapes:
            element = ElementTree.SubElement(link, tag)
            ElementTree.SubElement(element, "origin", xyz=_fmt(shape.xyz), rpy=_fmt(shape.rpy))
            geometry = ElementTree.SubElement(element, "geometry")
            if shape.cylinder:
                ElementTree.SubElement(geometry, "cylinder", radius=f"{shape.cylinder[0]:.15g}",
                                       length=f"{shape.cylinder[1]:.15g}")
            else:
                ElementTree.SubElement(geometry, "box", size=_fmt(shape.box))  # type: ignore[arg-type]
            if tag == "visual":
                material = ElementTree.SubElement(element, "material", name=f"{spec.name}_color")
                ElementTree.SubElement(material, "color", rgba=_fmt(tuple(spec.color_rgba) + (1.0,)))


def _add_joint(robot: ElementTree.Element, spec: JointSpec) -> None:
    joint = ElementTree.SubElement(robot, "joint", name=spec.name, type=spec.kind)
    ElementTree.SubElement(joint, "parent", link=spec.parent)
    ElementTree.SubElement(joint, "child", link=spec.child)
    ElementTree.SubElement(joint, "origin", xyz=_fmt(spec.xyz), rpy=_fmt(spec.rpy))
    if spec.kind != "fixed":
        ElementTree.SubElement(joint, "axis", xyz=_fmt(spec.axis))
        ElementTree.SubElement(joint, "limit", lower=f"{spec.lower:.15g}", upper=f"{spec.upper:.15g}",
                               velocity=f"{spec.velocity:.15g}", effort=f"{spec.effort:.15g}")


def urdf_text() -> str:
    """The URDF document as a string."""
    robot = ElementTree.Element("robot", name=ROBOT_NAME)
    robot.append(ElementTree.Comment(
        f" Generated by agile_cell.sim.robot_urdf from the UR10 DH parameters; do not edit. Rail origin in the"
        f" cell: ({layout.RAIL_X_M}, {layout.RAIL_Y_CENTER_M}, {layout.RAIL_Z_M}). "))
    for link in link_specs():
        _add_link(robot, link)
    for joint in joint_specs():
        _add_joint(robot, joint)
    ElementTree.indent(robot, space="  ")
    return '<?xml version="1.0"?>\n' + ElementTree.tostring(robot, encoding="unicode") + "\n"


def write_urdf(path: str = URDF_PATH) -> str:
    """Write the URDF to ``path`` (default: the package's copy) and return the path."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as stream:
        stream.write(urdf_text())
    return path


if __name__ == "__main__":
    print(write_urdf())
