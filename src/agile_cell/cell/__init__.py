"""The one description of the cell, below everything else: what sim, kinematics, actions and viz
all mean by "the cell".

:mod:`layout` (bins, belt positions, stations, boxes, the drone, in the world frame),
:mod:`poses` (the one ``Vec3``/``Quat``/``Pose`` and their maths), :mod:`part_types` (the one ARIAC part
table), :mod:`footprints` (a part's outline on a floor, and how far two overlap), :mod:`ur10_spec` (the UR10's joint
names, limits, DH as numbers), :mod:`naming` (stations, belt offsets, places as
PDDL names). Plain python: imports nothing of the project, nor ROS, PyBullet or numpy.
"""
