"""The cell's five action interfaces (``ur_move``, ``ur_pick``, ``ur_place``, ``shippingbox_move``,
``ship_box``) in one node, :mod:`cell_actions_node`.

:mod:`action_base` (what the handlers share), one module per handler, :mod:`coordination`
(halt and re-sense, pure), :mod:`motion_executor`, :mod:`prefetch` / :mod:`lookahead` (the next
arm motion planned in the background). May import the shared ``agile_cell.actions`` modules,
``agile_cell.cell``, ``agile_cell.kinematics``, ``agile_cell.planning.ros.action_interface``;
never ``agile_cell.sim`` or ``agile_cell.gear``.
"""
