"""agile_cell.viz.convergence: the LPG-td convergence study (figure 5.1) end to end and its summary."""
import csv
import io
import shutil
import sys
from pathlib import Path

import pytest

from agile_cell.viz.convergence import (CSV_COLUMNS, PORTFOLIO_RUN, SolutionRecord, StudySettings, format_summary,
                                        main, plot_convergence, run_study, summarize, write_csv)
from agile_cell.viz.errors import VizError

DATA = Path(__file__).resolve().parents[1] / "data"
DOMAIN = str(DATA / "planner" / "minicell_domain.pddl")
PROBLEM = str(DATA / "planner" / "minicell_problem.pddl")
FAKE = f"{sys.executable} {DATA / 'planner' / 'fake_planner.py'}"
REPLAY = DATA / "lpg_outputs" / "minicell_n5_seed1"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def fake_settings(**overrides):
    template = f"{FAKE} -o DOMAIN -f PROBLEM -n 2 -cputime TIMEOUT -seed SEED -out OUTPUT --replay {REPLAY}"
    values = dict(domain_path=DOMAIN, problem_path=PROBLEM, runs=2, solutions=2, time_limit_s=0.5, workers=2,
                  command_template=template, portfolio_command_template=template, portfolio_time_s=0.4)
    values.update(overrides)
    return StudySettings(**values)


def read_rows(path):
    with open(path, newline="") as handle:
        reader = csv.DictReader(handle)
        return reader.fieldnames, list(reader)


def test_study_with_a_fake_planner_writes_the_csv_and_the_png(tmp_path):
    progress = io.StringIO()
    result = run_study(fake_settings(), stream=progress)
    csv_path = write_csv(result.records, str(tmp_path / "convergence.csv"))
    png_path = plot_convergence(result, str(tmp_path / "convergence.png"), reference_makespan=9.0)
    columns, rows = read_rows(csv_path)
    assert tuple(columns) == CSV_COLUMNS
    lpg_rows = [r for r in rows if r["run"] != PORTFOLIO_RUN]
    assert [(r["run"], r["seed"], r["solution_index"]) for r in lpg_rows] == [
        ("1", "1", "1"), ("1", "1", "2"), ("2", "2", "1"), ("2", "2", "2")]  # M = 2 solutions per run
    assert [float(r["makespan"]) for r in lpg_rows[:2]] == pytest.approx([13.0, 9.0], abs=0.01)  # the replay
    assert all(r["valid"] in ("true", "false") for r in lpg_rows)
    portfolio = [r for r in rows if r["run"] == PORTFOLIO_RUN]
    assert portfolio and all(r["valid"] == "true" for r in portfolio)
    assert Path(png_path).read_bytes()[:8] == PNG_MAGIC
    assert "LPG-td runs |" in progress.getvalue() and "\r" in progress.getvalue()


def test_study_without_portfolio_and_validation(tmp_path):
    result = run_study(fake_settings(portfolio=False, validate=False))
    assert result.portfolio_records() == []
    assert {r.valid for r in result.records} == {None}


def test_bad_settings_are_reported():
    with pytest.raises(VizError, match="no such file"):
        run_study(fake_settings(problem_path="/nonexistent/problem.pddl"))
    with pytest.raises(VizError, match="runs"):
        run_study(fake_settings(runs=0))


def record(run, index, makespan, valid=True, time_s=None):
    return SolutionRecord(str(run), run, index, time_s if time_s is not None else float(index), float(index),
                          makespan, makespan if valid else None, valid, "lpg")


def test_summary_finds_first_best_and_the_solution_within_one_percent():
    records = [record(1, 1, 120.0, False), record(1, 2, 80.0), record(1, 3, 60.2),
               record(2, 1, 100.0), record(2, 2, 60.0, False), record(2, 3, 60.0, False),
               SolutionRecord(PORTFOLIO_RUN, 1, 1, 0.3, 0.3, 90.0, 90.0, True, "anytime"),
               SolutionRecord(PORTFOLIO_RUN, 2, 2, 4.0, 4.0, 61.0, 61.0, True, "anytime")]
    summary = summarize(records, runs=3)
    assert summary.runs == 3 and summary.runs_with_solution == 2 and summary.solutions == 6
    assert summary.first_makespans == {"1": 120.0, "2": 100.0}
    assert summary.best_makespan == 60.0 and summary.best_at.run == "2" and summary.best_at.solution_index == 2
    assert summary.best_valid_makespan == 60.2
    assert summary.reached_best == {"1": 3, "2": 2}  # 60.2 is within 1 % of 60
    assert summary.reached_own_best == {"1": 3, "2": 2}
    assert summary.portfolio_best.makespan == 61.0 and summary.portfolio_improvements == 2
    text = format_summary(summary)
    assert "first solution makespan: median 110.0" in text and "best makespan 60.0" in text


def test_main_reports_a_missing_problem_without_traceback(tmp_path, capsys):
    assert main(["--problem", str(tmp_path / "missing.pddl"), "--out-dir", str(tmp_path), "--no-progress"]) == 1
    error = capsys.readouterr().err
    assert "no such file" in error and "Traceback" not in error


@pytest.mark.requires("lpg")
def test_main_runs_real_lpg_on_a_tiny_domain(tmp_path, capsys):
    status = main(["--domain", DOMAIN, "--problem", PROBLEM, "--runs", "2", "--solutions", "2", "--time-limit-s",
                   "0.5", "--portfolio-time-s", "0.5", "--workers", "2", "--out-dir", str(tmp_path), "--no-progress"])
    assert status == 0
    columns, rows = read_rows(tmp_path / "convergence.csv")
    assert tuple(columns) == CSV_COLUMNS
    assert {r["run"] for r in rows} >= {"1", "2"}
    assert (tmp_path / "convergence.png").read_bytes()[:8] == PNG_MAGIC
    assert "first solution makespan" in capsys.readouterr().out
