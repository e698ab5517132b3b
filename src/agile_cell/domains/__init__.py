"""This cell's and the seed paper's planning models: what the generic planning core does not know.

``planning/`` plans for any PDDL domain. The modules here know two of them, the cell's
(``pddl/domain.pddl``) and the seed paper's (``pddl/paper/domain.pddl``), by their operators:

* ``order_search``: local search over a valid plan's order of arm work and belt moves, through
  the decoders of ``cell_order`` (the cell's) and ``paper_order`` (the paper's), both scheduling
  through ``list_schedule``. Its ``CELL_ORDER_SEARCH`` and ``PAPER_ORDER_SEARCH`` are the plan
  improvers the planner interface loads through ``~plan_improvers`` (``planning/planner/improvers.py``);
* ``bounds``: lower bounds on the makespan (``arm_work`` for both models; ``belt_aware`` and
  ``walk_aware`` tighter ones for the cell);
* ``generate``: cell problems of any size, shaped like the default trial's;
* ``bench`` and ``bench_suite``: ``scripts/bench_planner`` (plain LPG-td against the portfolio;
  ``--suite``: bounds, gaps and each technique's share).

Imports ``agile_cell.planning`` (and, in the benchmarks' defaults, ``agile_cell.package_paths``);
``planning/`` imports nothing of it. Pure Python, no ROS.
"""
