"""The product end to end: knowledge population, the cell's action interfaces, the demo.

Pure (no rospy, unit-tested): :mod:`naming`, :mod:`cell_model` (stations, belt offsets),
:mod:`parts` (sensed-part registry), :mod:`orders` (slots, box assignment), :mod:`sensing`,
:mod:`population` (knowledge items for ``pddl/domain.pddl``), :mod:`coordination` (halt and
re-sense), :mod:`kpi`, :mod:`calibration`, :mod:`geometry`. From the kinematics:
:mod:`model_source`. ROS glue: :mod:`cell_io`, :mod:`motion_executor`, the handlers
:mod:`ur_move`, :mod:`ur_pick`, :mod:`ur_place`, :mod:`shippingbox_move`, :mod:`ship_box`
(with :mod:`prefetch` / :mod:`lookahead`), and the nodes :mod:`population_node`,
:mod:`interfaces_node`, :mod:`supervisor`.
"""
