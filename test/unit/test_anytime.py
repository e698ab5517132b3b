"""Anytime portfolio (seeds in parallel, validation, repair, best plan) and the LPG plan rescheduler."""
import os
import shlex
import sys
import threading
from types import SimpleNamespace

import pytest

from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.plan import parse_plan_text, retimed_plan
from agile_cell.planning.planner.anytime import AnytimePlanner, make_checked_planner
from agile_cell.planning.planner.repair import make_repairer, make_validator, reschedule, with_model_durations
from agile_cell.planning.outcomes import PlanStatus

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "test", "data")
PLANNER_DATA = os.path.join(DATA, "planner")
LPG_OUTPUTS = os.path.join(DATA, "lpg_outputs")
FAKE = os.path.join(PLANNER_DATA, "fake_planner.py")
DOMAIN = os.path.join(PLANNER_DATA, "minicell_domain.pddl")
PROBLEM = os.path.join(PLANNER_DATA, "minicell_problem.pddl")
needs_lpg = pytest.mark.requires("lpg")


@pytest.fixture(scope="module")
def models():
    domain = load_domain(DOMAIN)
    return domain, load_problem(PROBLEM, domain)


def fake_template(*options, seed=True):
    words = [sys.executable, FAKE] + list(options)
    tail = " -o DOMAIN -f PROBLEM -n 5 -cputime TIMEOUT" + (" -seed SEED" if seed else "") + " -out OUTPUT"
    return " ".join(shlex.quote(w) for w in words) + tail


def replays(*pairs):
    options = []
    for seed, name in pairs:
        options += ["--replay", f"{seed}={os.path.join(LPG_OUTPUTS, name)}"]
    return options


def accept_short_plans(limit):
    """A fake validator: plans with makespan <= limit are valid, metric = makespan."""
    def validate(plan):
        ok = plan.makespan <= limit
        return SimpleNamespace(valid=ok, reason="valid" if ok else f"makespan {plan.makespan} > {limit}",
                               metric_value=plan.makespan if ok else None)
    return validate


def test_best_valid_plan_over_seeds_with_every_improvement_reported(models):
    domain, problem = models
    calls = []
    planner = AnytimePlanner(fake_template(*replays((1, "minicell_n5_seed1"), (2, "minicell_n5_seed4"))),
                             validate=make_validator(domain, problem), repair=make_repairer(domain, problem),
                             max_planning_time_s=20.0, workers=2, seeds=[1, 2],
                             on_improvement=lambda t, plan, metric: calls.append((t, metric)))
    result = planner.plan(DOMAIN, PROBLEM)
    assert result.success
    assert result.metric == pytest.approx(9.0025)
    assert make_validator(domain, problem)(result.plan).valid
    assert result.plan.metric == result.metric
    metrics = [m for _, m in calls]
    assert metrics == sorted(metrics, reverse=True) and len(set(metrics)) == len(metrics)
    assert [i.metric for i in result.improvements] == metrics
    assert result.plans_total == 6 and result.plans_invalid == 0 and result.plans_repaired == 3
    assert sorted(run.seed for run in result.runs) == [1, 2]


def test_invalid_plans_are_dropped_without_a_repairer():
    planner = AnytimePlanner(fake_template(*replays((1, "minicell_n5_seed1"))), validate=accept_short_plans(10.0),
                             max_planning_time_s=20.0, seeds=[1])
    result = planner.plan(DOMAIN, PROBLEM)
    assert result.metric == pytest.approx(9.0025)
    assert (result.plans_total, result.plans_valid, result.plans_invalid) == (2, 1, 1)
    assert result.first_plan_at_s <= result.first_valid_at_s


def test_no_valid_plan_gives_none_and_the_first_reason():
    planner = AnytimePlanner(fake_template(*replays((1, "minicell_n5_seed1"))), validate=accept_short_plans(1.0),
                             max_planning_time_s=20.0, seeds=[1])
    result = planner.plan(DOMAIN, PROBLEM)
    assert result.plan is None and not result.success
    assert result.status is PlanStatus.ALL_INVALID
    assert "all invalid" in result.reason and "> 1.0" in result.reason


def test_no_plan_and_crash_are_explained():
    planner = AnytimePlanner(fake_template(*replays((1, "minicell_unsolvable_n1_seed1"), (2, "crash_n1_seed1"))),
                             validate=accept_short_plans(100.0), max_planning_time_s=20.0, seeds=[1, 2])
    result = planner.plan(DOMAIN, PROBLEM)
    assert result.plan is None
    assert result.reason.startswith("no plan found")
    assert result.status is PlanStatus.NO_PLAN
    assert "crashed (SIGSEGV)" in result.reason and "exit code 1" in result.reason


def test_planners_are_stopped_at_the_deadline():
    planner = AnytimePlanner(fake_template("--hang", *replays((1, "minicell_n5_seed1"), (2, "minicell_n5_seed4"))),
                             validate=accept_short_plans(100.0), max_planning_time_s=2.0, workers=2, seeds=[1, 2, 3])
    result = planner.plan(DOMAIN, PROBLEM)
    assert result.success and result.metric == pytest.approx(9.0025)
    assert result.runs and all(run.cancelled for run in result.runs)


def test_restarts_give_each_seed_a_short_run_and_keep_the_best():
    # one worker, runs that never end by themselves: without restarts only seed 1 would run
    planner = AnytimePlanner(fake_template("--hang", *replays((1, "minicell_n5_seed1"), (2, "minicell_n5_seed4"))),
                             validate=accept_short_plans(100.0), max_planning_time_s=4.0, workers=1, seeds=[1, 2],
                             restart_s=1.0)
    result = planner.plan(DOMAIN, PROBLEM)
    assert len(result.runs) == 2 and result.success
    assert result.metric == pytest.approx(9.0025)
    with pytest.raises(ValueError):
        AnytimePlanner(fake_template(), max_planning_time_s=4.0, restart_s=0.0)


def test_stop_at_metric_ends_the_search_early():
    planner = AnytimePlanner(fake_template("--hang", *replays((1, "minicell_n5_seed1"))),
                             validate=accept_short_plans(100.0), max_planning_time_s=60.0, seeds=[1],
                             stop_at_metric=9.5)
    result = planner.plan(DOMAIN, PROBLEM)
    assert result.metric == pytest.approx(9.0025) and all(run.cancelled for run in result.runs)


def test_cancel_event_ends_the_search():
    cancel = threading.Event()
    planner = AnytimePlanner(fake_template("--hang", *replays((1, "minicell_n5_seed1"))),
                             validate=accept_short_plans(100.0), max_planning_time_s=60.0, seeds=[1],
                             on_improvement=lambda t, plan, metric: cancel.set())
    result = planner.plan(DOMAIN, PROBLEM, cancel_event=cancel)
    assert result.cancelled and result.success and result.reason.startswith("cancelled")


def test_template_without_seed_runs_once():
    planner = AnytimePlanner(fake_template("--replay", os.path.join(LPG_OUTPUTS, "minicell_n5_seed1"), seed=False),
                             validate=accept_short_plans(100.0), max_planning_time_s=20.0, workers=4)
    assert planner.workers == 1
    result = planner.plan(DOMAIN, PROBLEM)
    assert len(result.runs) == 1 and result.success


# ---- rescheduling LPG's invalid plans --------------------------------------------------------

def test_reschedule_repairs_a_stale_duration(models):
    domain, problem = models
    validate = make_validator(domain, problem)
    with open(os.path.join(LPG_OUTPUTS, "minicell_n5_seed1", "plan_1.SOL")) as handle:
        lpg_plan = parse_plan_text(handle.read())
    assert not validate(lpg_plan).valid  # arm_move declared 5.0 at 1.5007; the box is still at x = 1 then
    fixed = reschedule(lpg_plan, domain, problem, mode="interference")
    assert validate(fixed).valid
    assert sorted((a.name, a.args) for a in fixed.actions) == sorted((a.name, a.args) for a in lpg_plan.actions)
    arm_move = next(a for a in fixed.actions if a.name == "arm_move" and a.args == ("ur", "bin1", "box1"))
    belt_move = next(a for a in fixed.actions if a.name == "belt_move")
    assert arm_move.start_s > belt_move.end_s and arm_move.duration_s == pytest.approx(5.0)


def test_keep_order_repairs_the_paper_domain_plans_lpg_got_wrong():
    domain = load_domain(os.path.join(ROOT, "pddl", "paper", "domain_as_printed.pddl"))
    problem = load_problem(os.path.join(ROOT, "pddl", "paper", "problem_as_printed.pddl"), domain)
    validate = make_validator(domain, problem)
    for name in ("plan_1.SOL", "plan_2.SOL", "plan_3.SOL"):
        with open(os.path.join(LPG_OUTPUTS, "paper_as_printed_n3_seed1", name)) as handle:
            lpg_plan = parse_plan_text(handle.read())
        assert not validate(lpg_plan).valid
        fixed = reschedule(lpg_plan, domain, problem, mode="keep_order")
        assert validate(fixed).valid, name
    # the pick LPG overlaps with a belt move stays inside it (required concurrency is kept)
    belt = next(a for a in fixed.actions if a.name == "shippingbox_move")
    assert any(a.name == "ur_pick" and belt.start_s < a.start_s < belt.end_s for a in fixed.actions)


def test_sequential_reschedule_never_overlaps(models):
    domain, problem = models
    with open(os.path.join(LPG_OUTPUTS, "minicell_n5_seed4", "plan_1.SOL")) as handle:
        lpg_plan = parse_plan_text(handle.read())
    fixed = reschedule(lpg_plan, domain, problem, mode="sequential")
    for before, after in zip(fixed.actions, fixed.actions[1:]):
        assert after.start_s > before.end_s
    assert make_validator(domain, problem)(fixed).valid


def test_repairer_offers_distinct_candidates(models):
    domain, problem = models
    with open(os.path.join(LPG_OUTPUTS, "minicell_n5_seed4", "plan_1.SOL")) as handle:
        candidates = make_repairer(domain, problem)(parse_plan_text(handle.read()))
    assert 1 <= len(candidates) <= 4
    assert len({c.actions for c in candidates}) == len(candidates)


# ---- the real LPG-td binary ----------------------------------------------------------------

@needs_lpg
def test_real_lpg_portfolio_returns_a_valid_plan(models):
    domain, problem = models
    validate = make_validator(domain, problem)
    result = make_checked_planner(domain, problem, max_planning_time_s=1.5, workers=2).plan(DOMAIN, PROBLEM)
    assert result.success and validate(result.plan).valid
    assert result.improvements[-1].metric == result.metric
    assert result.metric <= result.improvements[0].metric


@needs_lpg
def test_valid_plans_are_tightened_by_rescheduling():
    """A valid plan with slack is replaced by its rescheduled copy when that validates and is shorter."""
    from agile_cell.planning.planner.anytime import _Progress
    domain_path = os.path.join(DATA, "depots_like", "domain.pddl")
    problem_path = os.path.join(DATA, "depots_like", "problem.pddl")
    domain = load_domain(domain_path)
    problem = load_problem(problem_path, domain)
    validate = make_validator(domain, problem)
    found = make_checked_planner(domain, problem, max_planning_time_s=1.0, workers=1).plan(domain_path, problem_path)
    assert found.success
    # The same actions, each started later than needed: still valid, but with slack.
    slack = parse_plan_text("\n".join(
        f"{a.start_s + 2.0 * (a.action_id + 1):.4f}: {a.signature()} [{a.duration_s:.4f}]"
        for a in found.plan.actions))
    assert validate(slack).valid
    planner = AnytimePlanner(validate=validate, repair=make_repairer(domain, problem))
    progress = _Progress()
    assert planner._consider(slack, 1, 0.0, {}, progress, None)
    assert validate(progress.best_plan).valid
    assert progress.best_plan.makespan < slack.makespan - 1.0


@needs_lpg
def test_published_plans_carry_the_models_durations_exactly(models, tmp_path):
    """LPG prints 4 decimals; a strict validator compares durations exactly. Every published plan has
    the durations the domain evaluates, and its text reads back to the same values."""
    from agile_cell.planning.plan import format_plan_text
    domain, problem = models
    result = make_checked_planner(domain, problem, max_planning_time_s=1.5, workers=2).plan(DOMAIN, PROBLEM)
    assert result.success
    exact = with_model_durations(result.plan, domain, problem)
    assert [a.duration_s for a in result.plan.actions] == [a.duration_s for a in exact.actions]
    reread = parse_plan_text(format_plan_text(result.plan))
    assert [(a.start_s, a.duration_s) for a in reread.actions] == \
        [(round(a.start_s, 9), round(a.duration_s, 9)) for a in result.plan.actions]


def test_the_portfolio_keeps_the_improvers_plan_when_it_validates_and_is_shorter():
    template = fake_template(*replays((1, "minicell_n5_seed1")))

    def validate(plan):
        return SimpleNamespace(valid=True, reason="valid", metric_value=plan.makespan)
    budgets = []

    def halve(plan, budget_s):
        budgets.append(budget_s)
        return retimed_plan(plan, [(a.start_s / 2, a.duration_s / 2) for a in plan.actions])
    planner = AnytimePlanner(template, validate=validate, max_planning_time_s=20.0, workers=1, seeds=[1],
                             improve=halve, improve_time_s=5.0)
    result = planner.plan(DOMAIN, PROBLEM)
    assert len(budgets) == 1 and 0 < budgets[0] <= 5.0
    assert result.searched_from is not None and result.metric == pytest.approx(result.searched_from / 2)
    assert result.improvements[-1].metric == result.metric and result.plan.planner_seed == 1
    with pytest.raises(ValueError):
        AnytimePlanner(template, max_planning_time_s=2.0, improve=halve, improve_time_s=2.0)


def test_without_a_plan_at_the_search_time_the_planners_go_on():
    """The planners stop early for the improver only once there is a plan to improve."""
    template = fake_template("--delay-s", "4", *replays((1, "minicell_n5_seed1")))
    budgets = []

    def keep(plan, budget_s):
        budgets.append(budget_s)
        return plan
    planner = AnytimePlanner(template, validate=lambda plan: SimpleNamespace(valid=True, reason="", metric_value=1.0),
                             max_planning_time_s=10.0, workers=1, seeds=[1], improve=keep, improve_time_s=8.0)
    result = planner.plan(DOMAIN, PROBLEM)
    assert result.success  # the first plan comes after the planners' early stop (2 s), and is kept
    assert len(budgets) == 1 and budgets[0] < 8.0 and result.searched_from == 1.0


# ---- improvers ------------------------------------------------------------------------------

class HalvingImprover:
    """A PlanImprover for the domains named ``domain_name``: every plan twice as fast."""

    def __init__(self, domain_name):
        self.name, self.domain_name, self.budgets = "halving", domain_name, []

    def recognises(self, domain):
        return domain.name == self.domain_name

    def improve(self, plan, domain, problem, validate, budget_s):
        self.budgets.append(budget_s)
        return retimed_plan(plan, [(a.start_s / 2, a.duration_s / 2) for a in plan.actions])


def test_the_checked_planner_gives_the_budgets_end_to_the_improver_that_recognises_the_domain(models):
    domain, problem = models
    other, mine = HalvingImprover("no such domain"), HalvingImprover(domain.name)
    template = fake_template(*replays((1, "minicell_n5_seed1")))
    planner = make_checked_planner(domain, problem, template, max_planning_time_s=20.0, workers=1, seeds=[1],
                                   repair_plans=False, improvers=(other, mine), improve_s=5.0)
    plan = parse_plan_text(open(os.path.join(LPG_OUTPUTS, "minicell_n5_seed1", "plan")).read())
    assert planner.improve_time_s == 5.0
    assert planner.improve(plan, 1.0).makespan == pytest.approx(plan.makespan / 2)
    assert other.budgets == [] and mine.budgets == [1.0]


def test_the_checked_planner_runs_no_improver_without_a_budget_or_a_match(models):
    domain, problem = models
    template = fake_template(*replays((1, "minicell_n5_seed1")))
    unmatched = make_checked_planner(domain, problem, template, improvers=(HalvingImprover("x"),), improve_s=2.0)
    unbudgeted = make_checked_planner(domain, problem, template, improvers=(HalvingImprover(domain.name),))
    assert unmatched.improve is None and unbudgeted.improve is None
    halved = make_checked_planner(domain, problem, template, max_planning_time_s=4.0,
                                  improvers=(HalvingImprover(domain.name),), improve_s=3.0)
    assert halved.improve_time_s == 2.0  # at most half the budget
