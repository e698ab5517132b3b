"""ROSPlan-equivalent knowledge base core: items, the store and the problem writer. No rospy."""
from agile_cell.planning.knowledge.items import (
    ASSIGN_OPS, Fact, FormulaGoal, FunctionValue, Goal, Inequality, Instance, Knowledge, Metric,
    TimedKnowledge, Update, UpdateType)
from agile_cell.planning.knowledge.problem_writer import (
    ProblemSnapshot, snapshot_from_store, to_problem, write_problem_text)
from agile_cell.planning.knowledge.goals import flatten_goal
from agile_cell.planning.knowledge.store import KnowledgeStore

__all__ = [
    "ASSIGN_OPS", "Fact", "FormulaGoal", "FunctionValue", "Goal", "Inequality", "Instance",
    "Knowledge", "KnowledgeStore", "Metric", "ProblemSnapshot", "TimedKnowledge", "Update",
    "UpdateType", "flatten_goal", "snapshot_from_store", "to_problem", "write_problem_text",
]
