"""The fact, fluent and timed-literal tables of the store, and their updates.

Facts are keyed ``(predicate, args) -> is_negative`` (an explicitly-false fact is stored too),
fluents ``(function, args) -> value``. A ground REMOVE is one dict lookup; a pattern with
wildcards (ROSPlan's comparator, see ``matching``) scans the table.
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Dict

from agile_cell.planning.errors import KnowledgeError
from agile_cell.planning.knowledge.checks import DomainChecks
from agile_cell.planning.knowledge.items import ASSIGN_OPS, Fact, FunctionValue, Knowledge, TimedKnowledge
from agile_cell.planning.knowledge.limits import MAX_MAGNITUDE
from agile_cell.planning.knowledge.matching import Key, close, is_ground, key_matches
from agile_cell.planning.pddl.model import Domain
from agile_cell.planning.pddl.operators import assign

Facts = Dict[Key, bool]
Fluents = Dict[Key, float]
Timed = Dict[TimedKnowledge, None]  # an insertion-ordered set


def add_fact(facts: Facts, fact: Fact, checks: DomainChecks) -> bool:
    """Add a checked fact, or flip its stored polarity; True if that changed something."""
    checks.fact(fact)
    key = (fact.predicate, fact.args)
    if facts.get(key) == fact.is_negative:
        return False
    facts[key] = fact.is_negative  # new, or a polarity flip in place
    return True


def remove_fact(facts: Facts, pattern: Fact, checks: DomainChecks, domain: Domain) -> bool:
    """Remove the facts matching ``pattern`` (``is_negative`` must match); True if one was."""
    checks.fact(pattern, wildcards=True)
    if is_ground(pattern.predicate, pattern.args, domain.predicate(pattern.predicate)):
        key = (pattern.predicate, pattern.args)
        if facts.get(key) != pattern.is_negative:
            return False
        del facts[key]
        return True
    doomed = [k for k, negative in facts.items()
              if negative == pattern.is_negative and key_matches(pattern.predicate, pattern.args, k)]
    for key in doomed:
        del facts[key]
    return bool(doomed)


def add_function(fluents: Fluents, value: FunctionValue, checks: DomainChecks) -> bool:
    """Apply a checked numeric update (``value.assign_op``); True if the value changed.

    A non-assign update of a fluent without a value is refused, as is a result beyond
    ``MAX_MAGNITUDE``."""
    checks.function(value)
    if value.assign_op not in ASSIGN_OPS:
        raise KnowledgeError(f"unsupported assign_op '{value.assign_op}' "
                             f"(one of {', '.join(ASSIGN_OPS)})")
    key = (value.function, value.args)
    shown = "(" + " ".join(key[:1] + key[1]) + ")"
    old = fluents.get(key)
    if old is None and value.assign_op != "assign":
        raise KnowledgeError(f"cannot {value.assign_op} {shown}: it has no value yet [hint: "
                             f"assign it first]")
    if value.assign_op == "scale-down" and value.value == 0:
        raise KnowledgeError(f"scale-down of {shown} by zero")
    new = assign(value.assign_op, old, value.value)
    if not (math.isfinite(new) and abs(new) <= MAX_MAGNITUDE):
        raise KnowledgeError(f"{shown} would become {new}, beyond the accepted magnitude "
                             f"{MAX_MAGNITUDE:g}")
    fluents[key] = new
    return old != new


def remove_function(fluents: Fluents, pattern: FunctionValue, checks: DomainChecks,
                    domain: Domain) -> bool:
    """Remove the fluents matching ``pattern``; True if one was."""
    checks.function(replace(pattern, value=0.0), wildcards=True)
    if is_ground(pattern.function, pattern.args, domain.function(pattern.function)):
        return fluents.pop((pattern.function, pattern.args), None) is not None
    doomed = [k for k in fluents if key_matches(pattern.function, pattern.args, k)]
    for key in doomed:
        del fluents[key]
    return bool(doomed)


def remove_timed(timed: Timed, pattern: Knowledge, time_s: float) -> bool:
    """Remove the pending timed literals at ``time_s`` matching ``pattern``; True if one was."""
    doomed = [t for t in timed if close(t.time_s, time_s) and _timed_matches(pattern, t.item)]
    for item in doomed:
        del timed[item]
    return bool(doomed)


def _timed_matches(pattern: Knowledge, item: Knowledge) -> bool:
    if isinstance(pattern, Fact) and isinstance(item, Fact):
        return pattern.is_negative == item.is_negative and key_matches(
            pattern.predicate, pattern.args, (item.predicate, item.args))
    if isinstance(pattern, FunctionValue) and isinstance(item, FunctionValue):
        return key_matches(pattern.function, pattern.args, (item.function, item.args))
    return False
