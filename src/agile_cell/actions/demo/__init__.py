"""The demo around the planning system: the supervisor node (:mod:`demo_supervisor_node`: starts
the trial, reports it, writes the outputs), KPIs (:mod:`kpi`, pure) and the calibration of the
duration model (:mod:`calibration`, pure; CLI :mod:`calibrate_cli`).

It watches topics and calls the competition services only. May import the shared
``agile_cell.actions`` modules and the messages; not ``sim``, ``gear``, ``kinematics``.
"""
