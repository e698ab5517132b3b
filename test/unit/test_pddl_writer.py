"""Tests of the PDDL writer: readable output and parse(write(parse(x))) == parse(x)."""
import re
from pathlib import Path

import pytest

from agile_cell.planning.pddl.model import And, Atom, Domain, Problem
from agile_cell.planning.pddl.parser import load_domain, load_problem, parse_domain, parse_problem
from agile_cell.planning.pddl.writer import format_number, write_domain, write_problem

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "pddl" / "paper"
DATA = REPO / "test" / "data"

OWN_CASES = [(PAPER / "domain.pddl", [PAPER / "problem.pddl"]),
             (PAPER / "domain_as_printed.pddl", [PAPER / "problem_as_printed.pddl"])] + \
            [(DATA / n / "domain.pddl", [DATA / n / "problem.pddl"]) for n in ("satellite_like", "rovers_like",
                                                                                "depots_like")]


def _normalized(text: str) -> str:
    return re.sub(r"\s+", " ", text).replace("( ", "(").replace(" )", ")")


def _assert_round_trip(domain_path: Path, problem_paths) -> None:
    domain = load_domain(domain_path)
    assert parse_domain(write_domain(domain)) == domain
    for problem_path in problem_paths:
        problem = load_problem(problem_path, domain)
        assert parse_problem(write_problem(problem), domain) == problem


@pytest.mark.parametrize("domain_path, problem_paths", OWN_CASES,
                         ids=["paper", "paper_as_printed", "satellite_like", "rovers_like", "depots_like"])
def test_round_trip_of_project_domains(domain_path, problem_paths):
    _assert_round_trip(domain_path, problem_paths)


@pytest.mark.parametrize("name", ["depots", "driverlog", "elevators", "rovers", "satellite", "zenotravel"])
def test_round_trip_of_ipc_domains(ipc_root, name):
    folder = ipc_root / name
    assert (folder / "domain.pddl").is_file(), f"{folder}/domain.pddl is missing from the IPC data"
    _assert_round_trip(folder / "domain.pddl", [folder / "p01.pddl", folder / "p02.pddl"])


def test_domain_text_is_readable_pddl():
    text = write_domain(load_domain(PAPER / "domain.pddl"))
    normalized = _normalized(text)
    assert text.startswith("(define (domain ariac)\n  (:requirements :typing :durative-actions :fluents)\n")
    assert "(:types ur location piece - object shippingbox yellowbox - location)" in normalized
    assert "(abs_x_position ?location - location) - number" in normalized
    assert "(:durative-action ur_pick :parameters (?ur - ur ?locationa ?locationb - location ?piece - piece)" \
        in normalized
    assert "(over all (is_reachable ?locationa ?locationb))" in normalized
    assert "(at start (not (is_ur_available ?ur)))" in normalized
    assert "\n    :condition (and\n      (at start (ur_at ?ur ?from))\n" in text


def test_problem_text_is_readable_pddl():
    domain = load_domain(PAPER / "domain.pddl")
    text = write_problem(load_problem(PAPER / "problem.pddl", domain))
    normalized = _normalized(text)
    assert "(:objects ur - ur left_nomansland yellowbox1" in normalized
    assert "(= (abs_x_position shippingbox2) 3)" in normalized
    assert "(:goal (and (is_in disk1 shippingbox1)" in normalized
    assert text.rstrip().endswith("(:metric minimize (total-time))\n)")


def test_writer_handles_models_built_in_code():
    domain = Domain(name="d", predicates=[], types={})
    assert parse_domain(write_domain(domain)) == domain
    problem = Problem(name="p", domain_name="d", objects=[("a", "object"), ("b", "object")],
                      init_facts=[Atom("q", ("a",))], goal=And((Atom("q", ("b",)),)))
    assert parse_problem(write_problem(problem)) == problem
    mixed = Problem(name="p", domain_name="d", objects=[("a", "object"), ("t1", "truck")])
    assert parse_problem(write_problem(mixed)).objects == mixed.objects


@pytest.mark.parametrize("value, text", [(3.0, "3"), (-1.0, "-1"), (0.25, "0.25"), (1.5e-7, "0.00000015"),
                                         (62.5310001, "62.5310001")])
def test_numbers_are_written_short_without_exponents(value, text):
    """LPG-td rejects exponent notation; 9 decimals are exact for every duration and position."""
    assert format_number(value) == text
    assert float(format_number(value)) == value


def test_non_finite_numbers_are_refused():
    with pytest.raises(ValueError):
        format_number(float("inf"))
