"""The simulated ARIAC-2018-style cell in PyBullet (no ROS): world, UR10 on its rail, vacuum gripper,
belt, break beams, logical and quality-control cameras, drone, the trial loader and ARIAC's scorer;
:class:`~agile_cell.sim.cell.Cell` is the facade the GEAR-like node wraps.

May import :mod:`agile_cell.cell`, PyBullet and numpy; never rospy, ``gear``, ``planning``,
``actions``, ``kinematics`` or ``viz``.
"""
