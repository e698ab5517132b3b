"""Running a planner from a command template: substitution, no shell, timeouts, crashes, LPG output collection."""
import json
import os
import shlex
import shutil
import sys
import threading
import time

import pytest

from agile_cell.planning.errors import PlannerError
from agile_cell.planning.planner.command import build_argv, format_time_budget, run_command
from agile_cell.planning.planner.lpg import run_lpg_once, run_planner

DATA = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "data"))
PLANNER_DATA = os.path.join(DATA, "planner")
LPG_OUTPUTS = os.path.join(DATA, "lpg_outputs")
FAKE = os.path.join(PLANNER_DATA, "fake_planner.py")
DOMAIN = os.path.join(PLANNER_DATA, "minicell_domain.pddl")
PROBLEM = os.path.join(PLANNER_DATA, "minicell_problem.pddl")
needs_lpg = pytest.mark.requires("lpg")


def fake_template(*options):
    """A template running the fake planner with LPG's placeholders and the given options."""
    words = [sys.executable, FAKE] + list(options)
    return " ".join(shlex.quote(w) for w in words) + " -o DOMAIN -f PROBLEM -n 5 -cputime TIMEOUT -seed SEED -out OUTPUT"


def replay(name):
    return os.path.join(LPG_OUTPUTS, name)


def wait_until(condition, timeout_s=5.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return condition()


def process_gone(pid):
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().split(")")[-1].split()[0] == "Z"
    except FileNotFoundError:
        return True


# ---- command templates ---------------------------------------------------------------------

def test_placeholders_are_substituted_into_argv(tmp_path):
    argv = build_argv("planner -o DOMAIN -f PROBLEM -t TIMEOUT -s SEED -p OUTPUT", "d.pddl", "p.pddl",
                      str(tmp_path / "out"), 2.5, 7)
    assert argv == ["planner", "-o", os.path.abspath("d.pddl"), "-f", os.path.abspath("p.pddl"), "-t", "2.5",
                    "-s", "7", "-p", str(tmp_path / "out")]


def test_whole_seconds_are_written_as_integers():
    assert format_time_budget(10.0) == "10"
    assert format_time_budget(0.04) == "0.1"


def test_lpg_out_is_replaced_and_moved_last():
    argv = build_argv("lpg -o DOMAIN -f PROBLEM -out /somewhere/else -n 3", "d", "p", "/run/plan", 1, None)
    assert argv[-2:] == ["-out", "/run/plan"]
    assert "/somewhere/else" not in argv
    assert build_argv("lpg -o DOMAIN -f PROBLEM -speed", "d", "p", "/run/plan")[-2:] == ["-out", "/run/plan"]


@pytest.mark.parametrize("template", ["", "planner DOMAIN PROBLEM > plan.txt", "planner PROBLEM",
                                      "planner DOMAIN PROBLEM -seed SEED", "planner 'DOMAIN PROBLEM"])
def test_bad_templates_are_refused(template):
    with pytest.raises(PlannerError):
        build_argv(template, "d", "p", "/run/plan", 1, None)


def test_template_runs_without_a_shell(tmp_path):
    marker = tmp_path / "marker"
    template = fake_template("--print-argv", f"--note=$(touch {marker})") + " 'a;b'"
    run = run_planner(template, DOMAIN, PROBLEM, 1.0, seed=3)
    argv_line = next(line for line in run.stdout_tail.splitlines() if line.startswith("ARGV: "))
    argv = json.loads(argv_line[len("ARGV: "):])
    assert f"--note=$(touch {marker})" in argv and "a;b" in argv
    assert argv[argv.index("-seed") + 1] == "3" and argv[argv.index("-cputime") + 1] == "1"
    assert not marker.exists()


def test_missing_planner_binary_is_a_planner_error():
    with pytest.raises(PlannerError):
        run_planner("no_such_planner_binary_xyz DOMAIN PROBLEM", DOMAIN, PROBLEM, 1.0)


# ---- collecting LPG's plans (replays of captured runs) -------------------------------------

def test_every_lpg_solution_is_collected_in_order():
    seen = []
    run = run_planner(fake_template("--replay", replay("minicell_n5_seed1")), DOMAIN, PROBLEM, 1.0, seed=1,
                      on_plan=lambda t, plan: seen.append(plan.makespan))
    assert not run.crashed and not run.timed_out and run.returncode == 0
    assert [round(p.makespan, 4) for _, p in run.plans] == [13.0025, 9.0025]
    assert seen == [p.makespan for _, p in run.plans]
    assert [p.planner_cpu_time_s for _, p in run.plans] == [0.01, 0.02]  # "Total time:" lines
    assert all(p.planner_seed == 1 for _, p in run.plans)
    assert run.plans[0][0] <= run.plans[1][0]
    assert run.best[1].makespan == pytest.approx(9.0025)


def test_speed_mode_single_plan_is_found_once():
    run = run_planner(fake_template("--replay", replay("depots_p01_speed_seed1")), DOMAIN, PROBLEM, 1.0, seed=1)
    assert len(run.plans) == 1
    assert len(run.plans[0][1].actions) == 12
    assert run.plans[0][1].planner_cpu_time_s == pytest.approx(0.01)


def test_unreachable_goal_gives_no_plan_and_no_exception():
    run = run_planner(fake_template("--replay", replay("minicell_unsolvable_n1_seed1")), DOMAIN, PROBLEM, 1.0)
    assert run.plans == [] and not run.found
    assert run.returncode == 1 and not run.crashed
    assert any("no plan" in note for note in run.skipped_files)


def test_goal_already_true_gives_an_empty_plan():
    run = run_planner(fake_template("--replay", replay("minicell_goal_holds_n1_seed1")), DOMAIN, PROBLEM, 1.0)
    assert len(run.plans) == 1 and run.plans[0][1].actions == ()


def test_segfault_is_reported_as_crash():
    run = run_planner(fake_template("--replay", replay("crash_n1_seed1")), DOMAIN, PROBLEM, 1.0)
    assert run.crashed and not run.timed_out and run.returncode == -11
    assert "SIGSEGV" in run.describe()


def test_timeout_kills_the_whole_process_group(tmp_path):
    pid_file = tmp_path / "child.pid"
    template = fake_template("--replay", replay("minicell_n5_seed1"), "--hang", "--ignore-term",
                             "--spawn-child", str(pid_file))
    run = run_planner(template, DOMAIN, PROBLEM, 1.0, wall_timeout_s=1.0)
    assert run.timed_out and not run.crashed
    assert wait_until(lambda: pid_file.exists())
    assert wait_until(lambda: process_gone(int(pid_file.read_text())))


def test_children_left_by_a_finished_planner_are_killed(tmp_path):
    pid_file = tmp_path / "child.pid"
    run = run_planner(fake_template("--spawn-child", str(pid_file)), DOMAIN, PROBLEM, 1.0)
    assert run.returncode == 0 and not run.timed_out
    assert wait_until(lambda: process_gone(int(pid_file.read_text())))


def test_cancel_event_stops_the_run():
    cancel = threading.Event()
    template = fake_template("--replay", replay("minicell_n5_seed1"), "--hang")
    run = run_planner(template, DOMAIN, PROBLEM, 30.0, on_plan=lambda t, p: cancel.set(), cancel_event=cancel)
    assert run.cancelled and not run.timed_out and not run.crashed
    assert run.found


def test_stdout_planner_plans_are_read_from_blocks():
    popf = os.path.join(PLANNER_DATA, "popf_style_output.txt")
    template = " ".join(shlex.quote(w) for w in [sys.executable, FAKE, "--popf", popf]) + " -o DOMAIN -f PROBLEM"
    run = run_planner(template, DOMAIN, PROBLEM, 1.0)
    assert [len(p.actions) for _, p in run.plans] == [5, 4]
    assert run.plans[1][1].metric == pytest.approx(9.003)


def test_run_command_reports_exit_code():
    result = run_command([sys.executable, "-c", "import sys; print('hello'); sys.exit(3)"], 5.0)
    assert result.returncode == 3 and not result.crashed and not result.timed_out
    assert result.stdout_tail == "hello"


# ---- the real LPG-td binary ----------------------------------------------------------------

@needs_lpg
def test_real_lpg_plans_are_normalised():
    run = run_planner("lpg -o DOMAIN -f PROBLEM -n 3 -cputime TIMEOUT -seed SEED -out OUTPUT",
                      DOMAIN, PROBLEM, 1.0, seed=4)
    assert run.found and not run.crashed and not run.timed_out
    times = [t for t, _ in run.plans]
    assert times == sorted(times)
    for _, plan in run.plans:
        assert all(a.name == a.name.lower() for a in plan.actions)
        assert [a.start_s for a in plan.actions] == sorted(a.start_s for a in plan.actions)
        assert plan.planner_seed == 4 and plan.planner_cpu_time_s is not None


@needs_lpg
def test_real_lpg_crash_is_a_result():
    run = run_planner("lpg -o DOMAIN -f PROBLEM -n 1 -cputime TIMEOUT -out OUTPUT",
                      os.path.join(PLANNER_DATA, "crash_domain.pddl"), os.path.join(PLANNER_DATA, "crash_problem.pddl"),
                      1.0)
    assert run.crashed and not run.found


@needs_lpg
def test_run_lpg_once_reports_first_and_best_plan():
    result = run_lpg_once(DOMAIN, PROBLEM, cpu_budget_s=0.5, seed=4)
    assert result.n_plans >= 1
    assert result.first_plan_cpu_s is not None and result.first_plan_wall_s is not None
    assert result.best_makespan <= result.first_makespan
