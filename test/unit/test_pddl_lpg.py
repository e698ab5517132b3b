"""LPG-td 1.4 plans for the IPC, paper and test domains pass the validator (lpg required; IPC data from ../shared)."""
import re
import shutil
import subprocess
from pathlib import Path
from typing import List, Sequence

import pytest

from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.pddl.validator import PlanStep, validate_plan
from agile_cell.planning.pddl.writer import write_domain, write_problem

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "pddl" / "paper"
DATA = REPO / "test" / "data"
LPG = shutil.which("lpg")
OPTIMUM_PAPER_S = 62.5  # exhaustive search, see pddl/paper/README.md

pytestmark = pytest.mark.requires("lpg")
_PLAN_LINE = re.compile(r"^\s*([0-9.]+)\s*:\s*\(([^)]*)\)\s*\[([0-9.]+)\]")


def _read_plan(text: str) -> List[PlanStep]:
    """``0.0003:   (FLY PLANE1 CITY0 CITY1) [3.4242])`` lines, lowercased; the stray ')' is ignored."""
    steps = []
    for line in text.lower().splitlines():
        match = _PLAN_LINE.match(line)
        if match:
            name, *args = match.group(2).split()
            steps.append(PlanStep(float(match.group(1)), name, tuple(args), float(match.group(3))))
    return steps


def _lpg(domain: Path, problem: Path, folder: Path, options: Sequence[str]) -> List[List[PlanStep]]:
    """Runs LPG in ``folder`` and returns its plans (one per .SOL file, in solution order)."""
    command = [LPG, "-o", str(domain), "-f", str(problem), *options, "-seed", "1", "-out", str(folder / "plan")]
    subprocess.run(command, cwd=folder, capture_output=True, text=True, timeout=120, check=False)
    files = sorted(folder.glob("plan*.SOL"), key=lambda p: int(re.sub(r"\D", "", p.stem) or 0))
    return [_read_plan(f.read_text()) for f in files]


IPC_CASES = [(name, p) for name in ("depots", "driverlog", "elevators", "rovers", "satellite", "zenotravel")
             for p in ("p01", "p02")]


@pytest.mark.parametrize("name, problem_name", IPC_CASES, ids=[f"{n}-{p}" for n, p in IPC_CASES])
def test_lpg_plans_for_ipc_problems_are_valid(tmp_path, ipc_root, name, problem_name):
    domain_path, problem_path = ipc_root / name / "domain.pddl", ipc_root / name / f"{problem_name}.pddl"
    assert problem_path.is_file(), f"{problem_path} is missing from the IPC data"
    domain = load_domain(domain_path)
    problem = load_problem(problem_path, domain)
    plans = _lpg(domain_path, problem_path, tmp_path, ["-speed", "-cputime", "10"])
    assert plans and plans[0], "LPG found no plan"
    result = validate_plan(domain, problem, plans[0])
    assert result.valid, result.reason
    assert result.metric_value is not None


@pytest.mark.parametrize("name", ["satellite_like", "rovers_like", "depots_like"])
def test_lpg_plans_for_own_test_domains_are_valid(tmp_path, name):
    domain_path, problem_path = DATA / name / "domain.pddl", DATA / name / "problem.pddl"
    domain = load_domain(domain_path)
    problem = load_problem(problem_path, domain)
    plans = _lpg(domain_path, problem_path, tmp_path, ["-speed", "-cputime", "5"])
    assert plans and plans[0], "LPG found no plan"
    result = validate_plan(domain, problem, plans[0])
    assert result.valid, result.reason


def test_lpg_plans_for_the_paper_domain_are_valid_and_not_better_than_the_optimum(tmp_path):
    domain_path, problem_path = PAPER / "domain.pddl", PAPER / "problem.pddl"
    domain = load_domain(domain_path)
    problem = load_problem(problem_path, domain)
    plans = _lpg(domain_path, problem_path, tmp_path, ["-n", "3", "-cputime", "20"])
    assert len(plans) == 3
    for plan in plans:
        result = validate_plan(domain, problem, plan)
        assert result.valid, result.reason
        assert result.makespan >= OPTIMUM_PAPER_S


def test_lpg_plans_for_the_printed_paper_domain_read_stale_box_positions(tmp_path):
    domain_path, problem_path = PAPER / "domain_as_printed.pddl", PAPER / "problem_as_printed.pddl"
    domain = load_domain(domain_path)
    problem = load_problem(problem_path, domain)
    plans = _lpg(domain_path, problem_path, tmp_path, ["-n", "3", "-cputime", "20"])
    results = [validate_plan(domain, problem, plan) for plan in plans]
    invalid = [r for r in results if not r.valid]
    assert invalid, "expected LPG's stale-duration plans on the printed domain"
    assert all("does not satisfy (= ?duration" in r.reason for r in invalid)


@pytest.mark.parametrize("folder", [PAPER, DATA / "rovers_like"], ids=["paper", "rovers_like"])
def test_lpg_solves_the_written_domain_and_problem(tmp_path, folder):
    domain = load_domain(folder / "domain.pddl")
    problem = load_problem(folder / "problem.pddl", domain)
    (tmp_path / "domain.pddl").write_text(write_domain(domain))
    (tmp_path / "problem.pddl").write_text(write_problem(problem))
    plans = _lpg(tmp_path / "domain.pddl", tmp_path / "problem.pddl", tmp_path, ["-speed", "-cputime", "10"])
    assert plans and plans[0], "LPG found no plan for the written files"
    result = validate_plan(domain, problem, plans[0])
    assert result.valid, result.reason
