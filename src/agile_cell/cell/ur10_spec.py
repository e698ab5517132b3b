"""The UR10 on its rail as numbers: joint names, position and velocity limits, DH parameters,
the suction cup and where the arm's base sits (no numpy; ``kinematics.ur10`` computes with them
and ``sim.robot_urdf`` writes the URDF from them).

``base_link`` is the standard UR Denavit-Hartenberg base frame; on the rail it sits at
``RAIL_ORIGIN_XYZ + (0, rail, 0)`` with the world's orientation (``BASE_YAW_RAD`` = 0).
Joint order everywhere: the rail first, then the six arm joints.
"""
from __future__ import annotations

import math
from typing import Tuple

from agile_cell.cell import layout
from agile_cell.cell.poses import Vec3

# Standard UR10 DH parameters (m, rad): T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
D1 = 0.1273
A2 = -0.612
A3 = -0.5723
D4 = 0.163941
D5 = 0.1157
D6 = 0.0922
DH_D: Tuple[float, ...] = (D1, 0.0, 0.0, D4, D5, D6)
DH_A: Tuple[float, ...] = (0.0, A2, A3, 0.0, 0.0, 0.0)
DH_ALPHA: Tuple[float, ...] = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)

ARM_JOINT_NAMES: Tuple[str, ...] = (
    "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
    "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
RAIL_JOINT_NAME = "linear_arm_actuator_joint"
JOINT_NAMES: Tuple[str, ...] = (RAIL_JOINT_NAME,) + ARM_JOINT_NAMES

TWO_PI = 2.0 * math.pi
# Position limits (rail in m, arm in rad) and velocity limits (m/s, rad/s), rail first.
LOWER_LIMITS: Tuple[float, ...] = (-layout.RAIL_LIMIT_M, -TWO_PI, -TWO_PI, -math.pi, -TWO_PI, -TWO_PI,
                                   -TWO_PI)
UPPER_LIMITS: Tuple[float, ...] = (layout.RAIL_LIMIT_M, TWO_PI, TWO_PI, math.pi, TWO_PI, TWO_PI, TWO_PI)
VELOCITY_LIMITS: Tuple[float, ...] = (layout.RAIL_VELOCITY_LIMIT_MPS,
                                      math.radians(120.0), math.radians(120.0), math.radians(120.0),
                                      math.radians(180.0), math.radians(180.0), math.radians(180.0))

# Suction cup (fixed on tool0): its face lies this far along tool0 +z.
SUCTION_CUP_RADIUS_M = 0.02
SUCTION_CUP_LENGTH_M = 0.03
TOOL0_TO_SUCTION_FACE_M = SUCTION_CUP_LENGTH_M

BASE_YAW_RAD = 0.0
# World position of base_link with the rail at 0 (the cell's rail centre).
RAIL_ORIGIN_XYZ: Vec3 = (layout.RAIL_X_M, layout.RAIL_Y_CENTER_M, layout.RAIL_Z_M)
RAIL_ROOT_LINK = "linear_arm_actuator"   # the root link of the robot's URDF (sim/urdf/ur10_rail.urdf)
