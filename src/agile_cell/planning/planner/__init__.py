"""Planner interface core: command templates, running LPG-td (or any planner) safely, anytime portfolio.

Pure python, no rospy. ``run_planner`` runs one planner process and collects its plans;
``AnytimePlanner`` runs several seeds in parallel, validates (and repairs, ``repair``) every plan
and keeps the best. ``improvers`` declares the extension point for domain-specific plan improvers
(the planner interface's ``~plan_improvers``); the core knows no domain, and imports only
``agile_cell.planning``.
"""
