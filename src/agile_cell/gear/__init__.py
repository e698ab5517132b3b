"""GEAR-like ROS 1 interface over the simulated cell (ARIAC 2018 topic, service and message names).

Pure parts (no rospy): :mod:`~agile_cell.gear.config` (the node's validated parameters),
:mod:`~agile_cell.gear.conversions` (sim values -> ARIAC messages, frame names),
:mod:`~agile_cell.gear.timing` (sim-time schedules, real-time pacing) and
:mod:`~agile_cell.gear.sim_queue` (callback threads -> simulation thread). ROS glue:
:mod:`~agile_cell.gear.publishers` (topics; :mod:`~agile_cell.gear.order_topic` sends every announced
order to a late subscriber), :mod:`~agile_cell.gear.tf_frames` (TF),
:mod:`~agile_cell.gear.services` (services, arm commands), :mod:`~agile_cell.gear.sim_clock`
(the node's own sim time), :mod:`~agile_cell.gear.cell_loop` (one loop iteration over all of
them) and the node :class:`agile_cell.gear.cell_node.CellNode`. :mod:`~agile_cell.gear.bench`
(``scripts/bench_sim``, with its client :mod:`~agile_cell.gear.bench_listener`) times the loop.
"""
