"""The product end to end over the cell's ROS interface: three jobs, one subpackage and one node each.

* :mod:`~agile_cell.actions.population`: sensors and orders -> the knowledge base
  (node ``knowledge_population``);
* :mod:`~agile_cell.actions.interfaces`: the five PDDL action interfaces that drive the cell
  (node ``cell_actions``);
* :mod:`~agile_cell.actions.demo`: the demo supervisor, KPIs and duration calibration
  (node ``demo_supervisor``, CLI ``calibrate_durations``).

Shared by them, here: :mod:`cell_model` (the planning model of the cell: stations, belt
offsets, durations), :mod:`model_source` (that model from ``agile_cell.cell`` and the
kinematics), :mod:`duration_model`, :mod:`part_registry` (sensed-part registry), :mod:`orders` (slots,
box assignment), :mod:`sensing` (camera images -> parts and box contents), :mod:`world_model`
(the latched ``/knowledge_population/cell_model`` topic's content), :mod:`messages` (message <-> plain
types), :mod:`cell_io` (the cell's topics, services and TF), :mod:`errors`.

May import: ``agile_cell.cell``, ``agile_cell.kinematics``, ``agile_cell.planning`` (its ROS
action-interface base and KB client), the messages; never ``agile_cell.sim`` or
``agile_cell.gear`` (the cell is driven through its ROS interface only). No node module imports
another node module.
"""
