"""Pure-numpy kinematics of the cell's robot (no ROS, no PyBullet): UR10 forward/inverse kinematics
(:mod:`ur10`), grasps, collision clearance against the cell's geometry, pick/place/rail motions
and their durations (:mod:`motion`, :mod:`trajectory`).

May import :mod:`agile_cell.cell` and numpy only.
"""
