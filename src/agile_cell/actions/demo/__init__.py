"""The demo around the planning system.

The supervisor node (:mod:`demo_supervisor_node`: starts the trial, reports it, writes the outputs)
wires ROS to :mod:`progress` (pure: the trial as it goes, its console lines) and :mod:`startup` (pure:
when the demo was launched, ending the launch); its parameters are :mod:`demo_supervisor_config`.
KPIs: :mod:`kpi` and :mod:`replans` (pure). The calibration of the duration model: :mod:`calibration`
(pure; CLI :mod:`calibrate_cli`).

It watches topics and calls the competition services only. May import the shared
``agile_cell.actions`` modules and the messages; not ``sim``, ``gear``, ``kinematics``.
"""
