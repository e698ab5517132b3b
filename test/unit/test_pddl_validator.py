"""Tests of the PDDL 2.1 temporal plan validator on hand-made valid and invalid plans."""
import re
from pathlib import Path
from typing import List

import pytest

from agile_cell.planning.pddl.model import And, Atom, FluentRef
from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_domain, parse_problem
from agile_cell.planning.pddl.state import initial_state
from agile_cell.planning.pddl.validator import PlanStep, ValidationResult, validate_plan

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "pddl" / "paper"
DATA = REPO / "test" / "data"
_PLAN_LINE = re.compile(r"^\s*([0-9.]+)\s*:\s*\(([^)]*)\)\s*\[([0-9.]+)\]")


def _read_plan(text: str) -> List[PlanStep]:
    """``t: (ACTION ARGS) [d])`` lines (LPG's format, stray ')' included) as PlanSteps."""
    steps = []
    for line in text.lower().splitlines():
        match = _PLAN_LINE.match(line)
        if match:
            name, *args = match.group(2).split()
            steps.append(PlanStep(float(match.group(1)), name, tuple(args), float(match.group(3))))
    return steps


@pytest.fixture(scope="module")
def paper():
    domain = load_domain(PAPER / "domain.pddl")
    return domain, load_problem(PAPER / "problem.pddl", domain)


@pytest.fixture(scope="module")
def printed():
    domain = load_domain(PAPER / "domain_as_printed.pddl")
    return domain, load_problem(PAPER / "problem_as_printed.pddl", domain)


@pytest.fixture(scope="module")
def optimal() -> List[PlanStep]:
    return _read_plan((DATA / "paper" / "optimal_plan.txt").read_text())


def _own(name: str):
    domain = load_domain(DATA / name / "domain.pddl")
    return domain, load_problem(DATA / name / "problem.pddl", domain)


def _replace(plan: List[PlanStep], index: int, **changes) -> List[PlanStep]:
    step = plan[index]
    values = dict(start_time_s=step.start_time_s, name=step.name, args=step.args, duration_s=step.duration_s)
    values.update(changes)
    return plan[:index] + [PlanStep(**values)] + plan[index + 1:]


def _invalid(result: ValidationResult, *fragments: str) -> None:
    assert not result.valid, "the plan should be invalid"
    for fragment in fragments:
        assert fragment in result.reason, result.reason


# ---- the paper domain ------------------------------------------------------------------------


def test_optimal_paper_plan_is_valid(paper, optimal):
    domain, problem = paper
    result = validate_plan(domain, problem, optimal)
    assert result.valid and result.reason == "valid" and result.failed_step is None
    assert result.makespan == pytest.approx(62.531)
    assert result.metric_value == pytest.approx(result.makespan)
    assert Atom("is_in", ("disk1", "shippingbox1")) in result.final_state.facts
    assert result.final_state.value(FluentRef("abs_x_position", ("shippingbox1",))) == 2.0


def test_plan_order_and_tuple_input_do_not_matter(paper, optimal):
    domain, problem = paper
    as_tuples = [(s.start_time_s, s.name.upper(), tuple(a.upper() for a in s.args), s.duration_s)
                 for s in reversed(optimal)]
    assert validate_plan(domain, problem, as_tuples).valid


def test_missing_actions(paper, optimal):
    domain, problem = paper
    no_pick = validate_plan(domain, problem, optimal[1:])
    _invalid(no_pick, "step 1 (ur_place ur yellowbox3 shippingbox2 disk7) at 2.002:",
             "at start condition not satisfied: (is_ur_carry ur disk7)")
    assert no_pick.failed_step == 1
    no_belt_move = validate_plan(domain, problem, optimal[:1] + optimal[2:])
    _invalid(no_belt_move, "step 1 (ur_place ur yellowbox3 shippingbox2 disk7)",
             "duration 3 does not satisfy", "= 4.5 evaluated at its start")
    assert no_belt_move.failed_step == 1
    exact_duration = _replace(optimal[:1] + optimal[2:], 1, duration_s=4.5)
    _invalid(validate_plan(domain, problem, exact_duration), "over all condition violated",
             "right after its start", "(is_reachable yellowbox3 shippingbox2)")


def test_shifted_start(paper, optimal):
    domain, problem = paper
    result = validate_plan(domain, problem, _replace(optimal, 2, start_time_s=1.0))
    _invalid(result, "step 2 (ur_place ur yellowbox3 shippingbox2 disk7) at 1:",
             "at start condition not satisfied: (is_ur_carry ur disk7)")
    assert result.failed_step == 2


def test_wrong_duration(paper, optimal):
    domain, problem = paper
    result = validate_plan(domain, problem, _replace(optimal, 0, duration_s=3.0))
    _invalid(result, "step 0 (ur_pick ur yellowbox3 yellowbox3 disk7)", "duration 3 does not satisfy",
             "= 1.5 evaluated at its start")
    assert result.failed_step == 0
    assert validate_plan(domain, problem, _replace(optimal, 0, duration_s=1.5004)).valid, "LPG's rounding is fine"


def test_belt_move_during_a_place_breaks_its_over_all_condition(paper, optimal):
    domain, problem = paper
    assert optimal[8].name == "shippingbox_move" and optimal[6].name == "ur_place"
    result = validate_plan(domain, problem, _replace(optimal, 8, start_time_s=12.0))
    _invalid(result, "step 6 (ur_place ur yellowbox3 shippingbox2 disk9)", "over all condition violated at 12",
             "after start of step 8 (shippingbox_move", "(is_not_moving shippingbox2)")
    assert result.failed_step == 6


def test_unmet_goal_names_the_missing_facts(paper, optimal):
    domain, problem = paper
    result = validate_plan(domain, problem, optimal[:-1])
    _invalid(result, "goal not satisfied", "(is_in disk3 shippingbox1)", "(is_precise disk3 shippingbox1)")
    assert result.failed_step is None and result.metric_value is None
    assert "(is_in disk2 shippingbox1)" not in result.reason


@pytest.mark.parametrize("step, fragment", [
    (PlanStep(0.0, "ur_pick", ("ur", "yellowbox3", "yellowbox3", "shippingbox1"), 1.5),
     "object 'shippingbox1' has type shippingbox, but parameter ?piece needs piece"),
    (PlanStep(0.0, "ur_pick", ("ur", "yellowbox3", "disk7"), 1.5), "takes 4 argument(s), got 3"),
    (PlanStep(0.0, "ur_fly", ("ur",), 1.0), "unknown action 'ur_fly'"),
    (PlanStep(0.0, "ur_move", ("ur", "yellowbox3", "mars"), 1.0), "unknown object 'mars'"),
    (PlanStep(0.0, "ur_move", ("ur", "yellowbox3", "yellowbox4"), 0.0), "must be positive"),
    (PlanStep(-1.0, "ur_move", ("ur", "yellowbox3", "yellowbox4"), 2.0), "start time must be >= 0"),
])
def test_bad_steps_are_rejected_before_simulation(paper, optimal, step, fragment):
    domain, problem = paper
    result = validate_plan(domain, problem, optimal + [step])
    _invalid(result, fragment)
    assert result.failed_step == len(optimal)


def test_overlapping_picks_are_a_loophole_of_the_printed_domain_only(paper, printed):
    picks = [PlanStep(0.0, "ur_pick", ("ur", "yellowbox3", "yellowbox3", "disk7"), 1.5),
             PlanStep(0.5, "ur_pick", ("ur", "yellowbox3", "yellowbox3", "disk8"), 1.5)]
    domain, problem = printed
    result = validate_plan(domain, (initial_state(problem, domain), None), picks)
    assert result.valid
    assert {Atom("is_ur_carry", ("ur", "disk7")), Atom("is_ur_carry", ("ur", "disk8"))} <= result.final_state.facts
    domain, problem = paper
    _invalid(validate_plan(domain, (initial_state(problem, domain), None), picks),
             "step 1", "(is_ur_available ur)")


def test_duration_uses_the_fluent_value_at_the_start(printed):
    """A belt move assigns the box X at its end (t=2); an arm move starting before reads the old X."""
    domain, problem = printed
    state = initial_state(problem, domain)
    belt = PlanStep(0.0, "shippingbox_move", ("shippingbox1", "shippingbox2", "yellowbox1", "yellowbox2",
                                              "yellowbox2", "yellowbox3"), 2.0)

    def arm(start_s: float, duration_s: float) -> PlanStep:
        return PlanStep(start_s, "ur_move", ("ur", "yellowbox3", "shippingbox2"), duration_s)

    early_with_new_x = validate_plan(domain, (state, None), [belt, arm(1.0, 2.0)])
    _invalid(early_with_new_x, "step 1 (ur_move ur yellowbox3 shippingbox2)", "duration 2 does not satisfy",
             "= 6 evaluated at its start")
    assert validate_plan(domain, (state, None), [belt, arm(1.0, 6.0)]).valid
    assert validate_plan(domain, (state, None), [belt, arm(2.5, 2.0)]).valid


def test_state_and_goal_input_checks_the_goal(paper):
    domain, problem = paper
    state = initial_state(problem, domain)
    goal = And((Atom("ur_at", ("ur", "yellowbox4")),))
    move = [PlanStep(0.0, "ur_move", ("ur", "yellowbox3", "yellowbox4"), 2.0)]
    result = validate_plan(domain, (state, goal), move)
    assert result.valid and result.metric_value is None and result.makespan == 2.0
    _invalid(validate_plan(domain, (state, goal), []), "goal not satisfied", "(ur_at ur yellowbox4)")
    untyped = state.copy()
    untyped.objects = {}
    assert validate_plan(domain, (untyped, goal), move).valid


# ---- the project's test domains --------------------------------------------------------------

DEPOTS_PLAN = """
0.0002:   (DRIVE CART1 DOCK1 RACK1) [10.0000])
0.0002:   (LIFT CRANE1 CRATE1 RACK1) [1.5000])
10.0005:   (LOAD CRANE1 CRATE1 CART1 RACK1) [6.0000])
0.0003:   (LIFT CRANE2 CRATE2 RACK2) [2.0000])
2.0005:   (LOAD CRANE2 CRATE2 CART2 RACK2) [3.0000])
5.0010:   (DRIVE CART2 RACK2 RACK1) [5.0000])
10.0012:   (DRIVE CART2 RACK1 DOCK1) [10.0000])
20.0015:   (UNLOAD CRANE0 CRATE2 CART2 DOCK1) [2.2500])
22.2517:   (DROP CRANE0 CRATE2 DOCK1) [1.0000])
16.0010:   (DRIVE CART1 RACK1 DOCK1) [10.0000])
26.0012:   (UNLOAD CRANE0 CRATE1 CART1 DOCK1) [3.0000])
29.0015:   (DROP CRANE0 CRATE1 DOCK1) [1.0000])
30.0017:   (SEAL CRATE1 DOCK1) [0.0000])
23.2520:   (SEAL CRATE2 DOCK1) [0.0000])
"""


def test_depots_like_plan_with_plain_actions():
    domain, problem = _own("depots_like")
    plan = _read_plan(DEPOTS_PLAN)
    result = validate_plan(domain, problem, plan)
    assert result.valid and result.makespan == pytest.approx(30.0017)
    seal_without_duration = [(s.start_time_s, s.name, s.args) if s.name == "seal" else s for s in plan]
    assert validate_plan(domain, problem, seal_without_duration).valid
    early_seal = _replace(plan, 13, start_time_s=20.0)
    _invalid(validate_plan(domain, problem, early_seal), "step 13 (seal crate2 dock1) at 20:",
             "precondition not satisfied: (crate_at crate2 dock1)")


def test_depots_like_drive_away_during_a_load():
    domain, problem = _own("depots_like")
    plan = _replace(_read_plan(DEPOTS_PLAN), 9, start_time_s=12.0)
    result = validate_plan(domain, problem, plan)
    _invalid(result, "step 2 (load crane1 crate1 cart1 rack1)", "over all condition violated at 12",
             "(cart_at cart1 rack1)")
    assert result.failed_step == 2


def test_depots_like_simultaneous_interfering_happenings():
    domain, problem = _own("depots_like")
    plan = _replace(_read_plan(DEPOTS_PLAN), 13, start_time_s=23.2517)
    _invalid(validate_plan(domain, problem, plan), "simultaneous happenings interfere at 23.2517",
             "end of step 8 (drop crane0 crate2 dock1)", "step 13 (seal crate2 dock1)")


ROVERS_PLAN = """
0.0002: (FLY BETA BASE MEADOW) [5.0000]
5.0005: (SURVEY BETA MEADOW) [6.0000]
11.0010: (FLY BETA MEADOW BASE) [5.0000]
16.0012: (UPLOAD BETA BASE MEADOW) [3.0000]
0.0002: (FLY ALPHA BASE LAKE) [6.0000]
6.0005: (SURVEY ALPHA LAKE) [6.0000]
12.0007: (FLY ALPHA LAKE BASE) [6.0000]
18.0010: (CHARGE ALPHA BASE) [13.5000]
19.0015: (UPLOAD ALPHA BASE LAKE) [3.0000]
31.5015: (FLY ALPHA BASE RIDGE) [8.0000]
39.5020: (SURVEY ALPHA RIDGE) [6.0000]
45.5025: (FLY ALPHA RIDGE BASE) [8.0000]
53.5030: (UPLOAD ALPHA BASE RIDGE) [3.0000]
"""


def test_rovers_like_numeric_effects_duration_in_effect_and_metric():
    domain, problem = _own("rovers_like")
    result = validate_plan(domain, problem, _read_plan(ROVERS_PLAN))
    assert result.valid, result.reason
    state = result.final_state
    assert state.value(FluentRef("battery", ("alpha",))) == pytest.approx(60 - 16 - 10 - 16)
    assert state.value(FluentRef("battery", ("beta",))) == pytest.approx(30 - 10 - 10 - 10)
    assert state.value(FluentRef("uploads")) == 3.0
    energy = state.value(FluentRef("energy_used"))
    assert energy == pytest.approx(12 + 10 + 12 + 16 + 10 + 16 + 10 + 10 + 10)
    assert result.metric_value == pytest.approx(result.makespan + 0.1 * energy)


def test_rovers_like_numeric_condition_reports_the_values():
    domain, problem = _own("rovers_like")
    plan = [step for step in _read_plan(ROVERS_PLAN) if step.name != "charge"]
    result = validate_plan(domain, problem, plan)
    _invalid(result, "step 8 (fly alpha base ridge) at 31.5015", "(>= (battery alpha) (drain base ridge))",
             "(battery alpha) = 6, (drain base ridge) = 16")


def test_rovers_like_shared_radio_token():
    domain, problem = _own("rovers_like")
    plan = _replace(_read_plan(ROVERS_PLAN), 8, start_time_s=17.0)
    _invalid(validate_plan(domain, problem, plan), "step 8 (upload alpha base lake)", "(radio_free)")


SATELLITE_PLAN = """
0.0002:   (SLEW NORTH ZENITH VEGA) [4.0000])
0.0003:   (COOL CCD NORTH) [3.0000])
4.0005:   (EXPOSE NORTH CCD VEGA) [10.0000])
0.0002:   (COOL IR SOUTH) [5.0000])
0.0002:   (SLEW SOUTH ZENITH ANDROMEDA) [6.0000])
6.0005:   (EXPOSE SOUTH IR ANDROMEDA) [12.5000])
18.5010:   (SLEW SOUTH ANDROMEDA DENEB) [3.0000])
18.5012:   (COOL IR SOUTH) [5.0000])
23.5015:   (EXPOSE SOUTH IR DENEB) [8.0000])
14.0010:   (SLEW NORTH VEGA ZENITH) [4.0000])
18.0015:   (PARK NORTH) [1.0000])
31.5020:   (SLEW SOUTH DENEB ZENITH) [5.0000])
36.5025:   (PARK SOUTH) [1.0000])
"""


def test_satellite_like_plan_and_over_all_cooling():
    domain, problem = _own("satellite_like")
    plan = _read_plan(SATELLITE_PLAN)
    result = validate_plan(domain, problem, plan)
    assert result.valid, result.reason
    assert result.makespan == pytest.approx(37.5025)
    too_early = _replace(plan, 8, start_time_s=21.5015)
    _invalid(validate_plan(domain, problem, too_early), "step 8 (expose south ir deneb)", "over all",
             "right after its start", "(cooled ir)")
    same_target = _replace(plan, 6, args=("south", "andromeda", "andromeda"))
    _invalid(validate_plan(domain, problem, same_target), "step 6", "(not (= andromeda andromeda))")


LAMP_DOMAIN = """
(define (domain lamp) (:requirements :durative-actions :fluents :timed-initial-literals :duration-inequalities)
  (:predicates (daylight) (lamp_on) (photo) (ready))
  (:functions (shots))
  (:durative-action switch_on :parameters ()
    :duration (and (>= ?duration 2) (<= ?duration 5))
    :condition (at start (ready)) :effect (at end (lamp_on)))
  (:durative-action shoot :parameters ()
    :duration (= ?duration 3)
    :condition (and (at start (ready)) (at end (lamp_on)))
    :effect (and (at end (photo)) (at end (increase (shots) 1))))
  (:action prepare :parameters () :precondition (daylight) :effect (ready)))
"""
LAMP_PROBLEM = """
(define (problem evening) (:domain lamp)
  (:init (= (shots) 0) (at 10 (daylight)) (at 20 (not (daylight))))
  (:goal (photo))
  (:metric minimize (+ (* 2 (total-time)) (shots))))
"""


@pytest.fixture(scope="module")
def lamp():
    domain = parse_domain(LAMP_DOMAIN)
    return domain, parse_problem(LAMP_PROBLEM, domain)


def _lamp_plan(prepare_s=10.5, switch_s=11.0, switch_d=2.0, shoot_s=10.6):
    return [PlanStep(prepare_s, "prepare"), PlanStep(switch_s, "switch_on", (), switch_d),
            PlanStep(shoot_s, "shoot", (), 3.0)]


def test_lamp_timed_literals_at_end_conditions_and_duration_inequalities(lamp):
    domain, problem = lamp
    result = validate_plan(domain, problem, _lamp_plan())
    assert result.valid, result.reason
    assert result.makespan == pytest.approx(13.6)
    assert result.metric_value == pytest.approx(2 * 13.6 + 1)
    _invalid(validate_plan(domain, problem, _lamp_plan(prepare_s=5.0)), "step 0 (prepare) at 5:",
             "precondition not satisfied: (daylight)")
    _invalid(validate_plan(domain, problem, _lamp_plan(prepare_s=20.5, switch_s=21, shoot_s=21)), "(daylight)")
    _invalid(validate_plan(domain, problem, _lamp_plan(switch_s=12.0)), "step 2 (shoot)",
             "at end condition not satisfied (happening at 13.6): (lamp_on)")
    _invalid(validate_plan(domain, problem, _lamp_plan(switch_d=1.0)), "step 1 (switch_on)",
             "duration 1 does not satisfy (>= ?duration 2)")
    assert validate_plan(domain, problem, _lamp_plan(switch_d=2.5)).valid
    _invalid(validate_plan(domain, problem, _lamp_plan(switch_s=10.5)), "simultaneous happenings interfere",
             "step 0 (prepare)", "start of step 1 (switch_on)", "(ready)")


def test_empty_plan(lamp):
    domain, problem = lamp
    result = validate_plan(domain, problem, [])
    _invalid(result, "goal not satisfied at the end of the plan: (photo)")
    assert result.makespan == 0.0
