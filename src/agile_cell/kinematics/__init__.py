"""Pure-numpy kinematics of the cell's robot (no ROS, no PyBullet): see :mod:`agile_cell.kinematics.ur10`."""
