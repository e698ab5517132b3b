"""Paths and figures the planner tests share: the models, the default trial's cell problem and a
valid plan for it, and that problem's cheapest pick and place (seconds)."""
import os

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "test", "data")
CELL_DOMAIN = os.path.join(ROOT, "pddl", "domain.pddl")
PAPER = os.path.join(ROOT, "pddl", "paper")
CELL_PROBLEM = os.path.join(DATA, "planner", "cell_default_problem.pddl")
CELL_PLAN = os.path.join(DATA, "planner", "cell_default_plan.pddl")
PICK_S, PLACE_S = 2.718671478, 3.061018602
