"""Outcomes as types (no rospy): what a planner call, a dispatch and an action came to.

Code branches on these; the messages that go with them are for people (never parse them).
"""
from __future__ import annotations

from enum import Enum


class PlanStatus(Enum):
    """How a planner call ended."""

    SOLVED = "solved"                  # a valid plan
    NO_PLAN = "no_plan"                # no plan within the budget (or the planner proved none)
    ALL_INVALID = "all_invalid"        # plans found, none valid (and none repaired)
    CANCELLED = "cancelled"            # stopped before it found a valid plan
    PLANNER_ERROR = "planner_error"    # the planner could not run
    BAD_INPUT = "bad_input"            # no domain, or the domain or problem cannot be read
    REFUSED = "refused"                # the planner command's program is not allowed (~allowed_planners)


class DispatchStatus(Enum):
    """How a dispatch ended."""

    SUCCEEDED = "succeeded"                      # every action succeeded
    ACTION_FAILED = "action_failed"              # an action reported ACTION_FAILED or PRECONDITION_FALSE
    PRECONDITION_FALSE = "precondition_false"    # the dispatcher's own condition check stayed false
    TIMED_OUT = "timed_out"                      # an action ran past its timeout
    CANCELLED = "cancelled"                      # cancelled from outside


class ActionStatus(Enum):
    """How one action interface call ended."""

    SUCCEEDED = "succeeded"
    FAILED = "failed"                  # the action's own checks failed
    HALTED = "halted"                  # stopped at a safe point (cancel, or another action failed)


class ReplanCause(Enum):
    """Why a cycle of the planning loop was followed by another (PlanningCycle ``cause``)."""

    ACTION_FAILED = "action_failed"            # an action reported ACTION_FAILED / PRECONDITION_FALSE
    DISPATCH_FAILED = "dispatch_failed"        # the dispatch failed with no failed action (timeout, cancel)
    GOAL_NOT_ACHIEVED = "goal_not_achieved"    # the plan ran to its end but the goal does not hold
    NO_PLAN = "no_plan"                        # the planner gave no (valid) plan
    GOALS_CHANGED = "goals_changed"            # the goals changed (a new order, an update)
    WORLD_CHANGED = "world_changed"            # continuous sensing: the world differs where the plan relies on it
    PEER_LOST = "peer_lost"                    # a peer node's service is gone (it came back)
    STEP_FAILED = "step_failed"                # generating or parsing failed
