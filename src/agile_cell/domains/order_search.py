"""Local search over the order of a plan's arm work and belt moves, for the cell model
(``pddl/domain.pddl``, the decoder of ``cell_order``) and the seed paper's (``pddl/paper``, the
decoder of ``paper_order``); other domains are left alone.

A decoder abstracts a valid plan to a sequence of *tokens* (its arm work and belt moves in start
order), turns a token sequence back into a list-scheduled plan, and proposes neighbouring
sequences. :func:`improve_order` does first-improvement hill climbing with plateau moves on the
token sequence, restarting from random kicks of the best; every new best is checked with the
project's validator, and the search keeps the best valid plan. A plan with an action the decoder
does not know is returned as it is. :func:`improve_from_both` also searches from the
decomposition by order, and :data:`CELL_ORDER_SEARCH` and :data:`PAPER_ORDER_SEARCH` are it as the
planner interface's plan improvers (``~plan_improvers``). Pure Python, no ROS.
"""
from __future__ import annotations

import random
import time
from dataclasses import dataclass
from typing import Callable, Optional

from agile_cell.domains.cell_order import CellDecoder, constructive_tokens, is_cell_domain, walk_tokens
from agile_cell.domains.paper_order import PaperDecoder, is_paper_domain
from agile_cell.domains.paper_order import constructive_tokens as paper_constructive_tokens
from agile_cell.planning.pddl.model import Domain, Problem
from agile_cell.planning.plan import Plan
from agile_cell.planning.planner.repair import DEFAULT_SEPARATION_S

Validator = Callable[[Plan], object]


def walk_plan(domain: Domain, problem: Problem, deadline_s: Optional[float] = None,
              clock: Callable[[], float] = time.monotonic, upper_s: Optional[float] = None,
              beam: Optional[int] = None) -> Optional[Plan]:
    """:func:`walk_tokens` decoded and list-scheduled (the cell model); None where they do not apply.
    Where the path is exact, the plan is the walk-aware bound plus the dispatcher's separations."""
    decoder = make_decoder(domain, problem)
    if not isinstance(decoder, CellDecoder):
        return None
    tokens = walk_tokens(decoder, deadline_s, clock, upper_s, beam)
    result = decoder.evaluate(tokens) if tokens is not None else None
    return decoder.to_plan(result[1], result[2], "walk-aware path") if result is not None else None


def make_decoder(domain: Domain, problem: Problem, separation_s: float = DEFAULT_SEPARATION_S):
    """The decoder for ``domain`` (``CellDecoder`` or ``paper_order.PaperDecoder``), None for others."""
    if is_cell_domain(domain):
        return CellDecoder(domain, problem, separation_s)
    if is_paper_domain(domain):
        return PaperDecoder(domain, problem, separation_s)
    return None


def constructive_plan(domain: Domain, problem: Problem) -> Optional[Plan]:
    """The plan of the decomposition by order (:func:`constructive_tokens` for the cell,
    ``paper_order.constructive_tokens`` for the paper model), list-scheduled; None for other
    domains or when the construction does not apply."""
    decoder = make_decoder(domain, problem)
    if decoder is None:
        return None
    tokens = constructive_tokens(decoder) if isinstance(decoder, CellDecoder) else paper_constructive_tokens(decoder)
    result = decoder.evaluate(tokens) if tokens is not None else None
    return decoder.to_plan(result[1], result[2], "constructive (by order)") if result is not None else None


@dataclass(frozen=True)
class SearchResult:
    """The best valid plan found (``plan`` is the input when nothing better was found)."""
    plan: Plan
    start_makespan: float
    decoded_makespan: Optional[float]
    evaluations: int
    improvements: int
    elapsed_s: float



def improve_order(plan: Plan, domain: Domain, problem: Problem, validate: Validator, time_budget_s: float,
                  seed: int = 0, clock: Callable[[], float] = time.monotonic,
                  max_evaluations: Optional[int] = None, patience: int = 300, kick_moves: int = 3) -> SearchResult:
    """Hill climbing on ``plan``'s token sequence for ``time_budget_s`` (or ``max_evaluations``),
    restarting from ``kick_moves`` random moves of the best sequence after ``patience`` evaluations
    without a new best; returns the best plan the validator accepts (``plan`` itself if none is
    better)."""
    started = clock()
    decoder = make_decoder(domain, problem)
    tokens = decoder.tokens(plan) if decoder is not None else None
    if tokens is None:
        return SearchResult(plan, plan.makespan, None, 0, 0, clock() - started)
    rng = random.Random(seed)
    units = decoder.units(tokens)
    best_plan, best_makespan = plan, plan.makespan
    first = decoder.evaluate(tokens)
    current_cost = first[0] if first is not None else float("inf")
    evaluations, improvements = 1, 0
    if first is not None and first[0] < best_makespan - 1e-6:
        candidate = decoder.to_plan(first[1], first[2], f"{plan.source} order search".strip())
        if getattr(validate(candidate), "valid", False):
            best_plan, best_makespan, improvements = candidate, first[0], 1
    best_units, stale = units, 0
    while clock() - started < time_budget_s and (max_evaluations is None or evaluations < max_evaluations):
        if stale >= patience:  # iterated local search: restart from a random kick of the best sequence
            units, stale = best_units, 0
            for _ in range(kick_moves):
                units = decoder.neighbour(units, rng)
            kicked = decoder.evaluate([t for unit in units for t in unit])
            evaluations += 1
            current_cost = kicked[0] if kicked is not None else float("inf")
            continue
        candidate_units = decoder.neighbour(units, rng)
        result = decoder.evaluate([t for unit in candidate_units for t in unit])
        evaluations += 1
        stale += 1
        if result is None or result[0] > current_cost + 1e-9:
            continue
        units, current_cost = candidate_units, result[0]
        if result[0] < best_makespan - 1e-6:
            candidate = decoder.to_plan(result[1], result[2], f"{plan.source} order search".strip())
            if getattr(validate(candidate), "valid", False):
                best_plan, best_makespan, best_units, stale = candidate, result[0], candidate_units, 0
                improvements += 1
    return SearchResult(best_plan, plan.makespan, first[0] if first is not None else None, evaluations,
                        improvements, clock() - started)


#: Share of :func:`improve_from_both`'s budget spent on the search from the constructive plan.
CONSTRUCTIVE_SHARE = 0.6
#: states kept per layer of ``walk_aware``'s path when it is only a start: wide enough to keep the
#: exact path on the default trial's problem, in a fraction of the exact search's time (a narrower
#: beam gave a longer plan there)
WALK_BEAM = 500


def improve_from_both(plan: Plan, domain: Domain, problem: Problem, validate: Validator, time_budget_s: float,
                      seed: int = 0, clock: Callable[[], float] = time.monotonic, walk_share: float = 0.0) -> Plan:
    """The order search from two starts: ``CONSTRUCTIVE_SHARE`` of the budget from
    :func:`constructive_plan` (a different basin from a planner's plan, from which the search reaches
    shorter plans in the same time), the rest from the shorter of that result and ``plan``. Returns
    the shortest valid plan (``plan`` if nothing is shorter).

    ``walk_share`` > 0 (the cell model): the first start is the shorter of that and :func:`walk_plan`
    (``walk_aware``'s path, the best ``WALK_BEAM`` states a layer) if the path is found within that
    share of the budget: a plan at about the walk-aware bound. Off by default: that plan fills the
    first order's box first, so when that order is replaced soon after (the ``order_update`` trial)
    the cell takes those parts out again and the trial ends later than without it."""
    started = clock()
    share_end = started + CONSTRUCTIVE_SHARE * time_budget_s
    walk = walk_plan(domain, problem, deadline_s=started + walk_share * time_budget_s, clock=clock,
                     upper_s=plan.makespan, beam=WALK_BEAM) if walk_share > 0 else None
    starts = [constructive_plan(domain, problem), walk]
    valid = [s for s in starts if s is not None and getattr(validate(s), "valid", False)]
    best = plan
    if valid:
        start = min(valid, key=lambda s: s.makespan)
        if start.makespan < best.makespan - 1e-6:
            best = start
        if share_end > clock():
            searched = improve_order(start, domain, problem, validate, share_end - clock(), seed=seed, clock=clock).plan
            if searched.makespan < best.makespan - 1e-6:
                best = searched
    rest_s = time_budget_s - (clock() - started)
    if rest_s > 0:
        best = improve_order(best, domain, problem, validate, rest_s, seed=seed + 1, clock=clock).plan
    return best


@dataclass(frozen=True)
class OrderSearch:
    """:func:`improve_from_both` as a ``PlanImprover`` for the domains ``accepts`` recognises."""
    name: str
    accepts: Callable[[Domain], bool]

    def recognises(self, domain: Domain) -> bool:
        return self.accepts(domain)

    def improve(self, plan: Plan, domain: Domain, problem: Problem, validate: Validator, budget_s: float) -> Plan:
        return improve_from_both(plan, domain, problem, validate, budget_s)


CELL_ORDER_SEARCH = OrderSearch("cell order search", is_cell_domain)
PAPER_ORDER_SEARCH = OrderSearch("paper order search", is_paper_domain)
#: the improvers of this module, in the order the planner interface tries them
ORDER_SEARCHES = (CELL_ORDER_SEARCH, PAPER_ORDER_SEARCH)
#: the specs of ORDER_SEARCHES for the planner interface's ``~plan_improvers`` (the launch files' default)
IMPROVER_SPECS = tuple(f"{__name__}:{name}" for name in ("CELL_ORDER_SEARCH", "PAPER_ORDER_SEARCH"))
