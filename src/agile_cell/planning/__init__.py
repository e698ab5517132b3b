"""The ROSPlan-equivalent planning system, independent of this cell: PDDL 2.1 (:mod:`pddl`), the
knowledge store and problem writer (:mod:`knowledge`), planner runner and anytime portfolio
(:mod:`planner`), plan parsing, esterel graphs, dispatch, the planning loop and typed outcomes
(:mod:`outcomes`); :mod:`ros` holds the ROSPlan-named nodes (the only modules importing rospy).

Imports nothing of ``cell``, ``sim``, ``gear``, ``actions``, ``kinematics`` or ``viz``.
"""
