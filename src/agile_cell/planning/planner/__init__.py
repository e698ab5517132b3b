"""Planner interface core: command templates, running LPG-td (or any planner) safely, anytime portfolio.

Pure python, no rospy. ``run_planner`` runs one planner process and collects its plans;
``AnytimePlanner`` runs several seeds in parallel, validates (and repairs) every plan and keeps the best.
``order_search`` shortens a plan of the cell or the paper model (``paper_order``'s decoder) by local
search over its order, both decoding through ``list_schedule``; ``bound`` computes lower bounds
on the makespan (for the cell, ``belt_bound`` a tighter one that counts the belt and ``walk_bound``
the tightest: the arm's walk between places too), ``generate`` writes cell problems of any size
(benchmarks). Imports only
``agile_cell.planning`` (and, in the benchmarks' command-line defaults, ``agile_cell.package_paths``).
"""
