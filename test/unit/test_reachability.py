"""Diagnosing an unsolvable problem: which goal, which missing fact (delete relaxation)."""
from pathlib import Path

from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_problem
from agile_cell.planning.reachability import diagnose_unreachable

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "pddl" / "paper"


def _cell_problem_text() -> str:
    from agile_cell.planning.knowledge.problem_writer import snapshot_from_store, write_problem_text
    from test_population import _paper_store
    return write_problem_text(snapshot_from_store(_paper_store()))


def test_a_solvable_problem_has_no_unreachable_goal():
    domain = load_domain(PAPER / "domain.pddl")
    diagnosis = diagnose_unreachable(domain, load_problem(PAPER / "problem.pddl", domain))
    assert diagnosis.complete and not diagnosis.unreachable


def test_the_start_up_race_is_named_goal_and_missing_belt_facts():
    """A problem written before the belt's state is known (no (belt_at belt_offset_0), no (belt_idle))
    is diagnosed as unreachable, naming the missing belt facts."""
    domain = load_domain(REPO / "pddl" / "domain.pddl")
    text = _cell_problem_text()
    assert "(belt_at belt_offset_0)" in text and "(belt_idle)" in text
    broken = text.replace("(belt_at belt_offset_0)", "").replace("(belt_idle)", "")
    diagnosis = diagnose_unreachable(domain, parse_problem(broken, domain))
    assert diagnosis.unreachable, diagnosis.message
    missing = {atom.predicate for causes in diagnosis.unreachable.values() for atom in causes}
    assert missing & {"belt_idle", "belt_at"}, diagnosis.message
    assert "goal (" in diagnosis.message and "(belt_" in diagnosis.message


def test_the_full_cell_problem_is_reachable():
    domain = load_domain(REPO / "pddl" / "domain.pddl")
    diagnosis = diagnose_unreachable(domain, parse_problem(_cell_problem_text(), domain))
    assert not diagnosis.unreachable, diagnosis.message
