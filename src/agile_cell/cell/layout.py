"""Geometry of the ARIAC-2018-style cell (world frame, metres, radians).

World axes: +y runs along the belt, +x points from the bins across the rail to the belt,
+z up. The bins are ARIAC 2018's (x = -0.775, 0.81 m apart, tilted 0.19 rad toward the arm).
Logical belt positions (the paper's "yellowbox-position" 1..7) sit beside each bin, with a
no-man's-land position beyond each end. Deviation from ARIAC, documented: the belt runs both
ways (the paper's change) and the drone collects at ``right_nomansland`` (the +y end), so a
negative power moves boxes toward +y, to the drone.
"""
from __future__ import annotations

from typing import Dict, Tuple

from agile_cell.cell.poses import Vec3

BIN_NAMES: Tuple[str, ...] = ("bin1", "bin2", "bin3", "bin4", "bin5")
BIN_SPACING_M = 0.81
BIN_X_M = -0.775
BIN_Y_M: Dict[str, float] = {"bin1": -0.49, "bin2": 0.32, "bin3": 1.13, "bin4": 1.94, "bin5": 2.75}
BIN_Z_M = 0.75                       # bin origin (floor of the bin frame)
BIN_RPY: Vec3 = (0.0, -0.19, 3.141592653589793)  # ARIAC 2018 tilt toward the arm
# The bin frame the cell uses (TF bin<N>_frame, trial xyz_in_bin): same tilted floor as BIN_RPY,
# but x along world +x (toward the rail) and y along world +y, as config/trials/README.md says.
BIN_FRAME_RPY: Vec3 = (0.0, 0.19, 0.0)
BIN_DEPTH_M = 0.5                    # along x
BIN_WIDTH_M = 0.62                   # along y
BIN_WALL_HEIGHT_M = 0.10
BIN_FLOOR_THICKNESS_M = 0.02
BIN_WALL_THICKNESS_M = 0.02

# Logical belt positions, left to right (the paper's yellowbox-position 1..7).
BELT_POSITIONS: Tuple[str, ...] = (
    "left_nomansland", "bin1", "bin2", "bin3", "bin4", "bin5", "right_nomansland")
BELT_POSITION_Y_M: Dict[str, float] = {
    "left_nomansland": -0.49 - BIN_SPACING_M,
    "bin1": -0.49, "bin2": 0.32, "bin3": 1.13, "bin4": 1.94, "bin5": 2.75,
    "right_nomansland": 2.75 + BIN_SPACING_M,
}

BELT_X_M = 0.80                      # belt centre line
BELT_WIDTH_M = 0.75
BELT_Y_MIN_M = -2.2
BELT_Y_MAX_M = 4.4
BELT_TOP_Z_M = 0.58
BELT_SPEED_MPS_AT_FULL_POWER = 0.2   # ARIAC: 0.2 m/s x power/100
BELT_SLAB_THICKNESS_M = 0.10

SHIPPING_BOX_OUTER_M: Vec3 = (0.5, 0.7, 0.123)   # x across belt, y along belt, wall height
SHIPPING_BOX_BASE_THICKNESS_M = 0.01
SHIPPING_BOX_WALL_THICKNESS_M = 0.01
SHIPPING_BOX_TYPE = "shipping_box"

RAIL_X_M = 0.0                       # linear actuator along +y
RAIL_Y_CENTER_M = 1.13
RAIL_Z_M = 0.90                      # UR10 base_link height on the carriage
RAIL_LIMIT_M = 1.8                   # linear_arm_actuator_joint limits +-1.8 m (ARIAC)
RAIL_VELOCITY_LIMIT_MPS = 1.0

# Break beams: one across the belt at every logical position, 0.05 m above the belt top.
BREAK_BEAM_Z_M = BELT_TOP_Z_M + 0.05
BREAK_BEAM_MAX_RANGE_M = 1.0

DRONE_POSITION = "right_nomansland"

# Quality control (ARIAC's quality_control_sensor_1/_2): over these belt positions, in sensor
# order. Every box passes the last one on its way to the drone (it lies between every start
# position and DRONE_POSITION), so every box can be checked before it ships.
QUALITY_CONTROL_POSITIONS: Tuple[str, ...] = ("bin3", "bin5")

# Discard points (ur_discard): where the arm lets go of a part it must get rid of (a faulty or
# unwanted product taken out of a box). One per station, on the floor between the rail and the
# bins, beside the bin the station stands at: DISCARD_X_M lies midway between the rail's body
# (|x| <= 0.1) and the bins' rail-side edge (x = BIN_X_M + BIN_DEPTH_M / 2 = -0.525), so a part
# let go DISCARD_RELEASE_Z_M above the floor falls clear of both onto the floor (z = 0), outside
# every bin and far from the belt (x >= 0.425). No camera sees it there: a bin camera's view
# ends 1 m below it (0.75 m above its bin floor, z ~ 1.5), i.e. at z ~ 0.5, and the belt cameras
# look at the belt. ARIAC scores shipments only: a part on the floor never counts against one.
DISCARD_X_M = -0.33
DISCARD_RELEASE_Z_M = 0.40          # the part's bottom when the gripper lets go


def discard_point(bin_name: str) -> Vec3:
    """The floor point (world, z = 0) under which station ``station_<bin_name>`` drops a part:
    beside that bin, between the rail and the bins."""
    return (DISCARD_X_M, BIN_Y_M[bin_name], 0.0)
