"""Planner interface core: command templates, running LPG-td (or any planner) safely, anytime portfolio.

Pure python, no rospy. ``run_planner`` runs one planner process and collects its plans;
``AnytimePlanner`` runs several seeds in parallel, validates (and repairs) every plan and keeps the best.
"""
