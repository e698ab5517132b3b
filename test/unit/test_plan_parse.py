"""Plan text parsing and formatting: ROSPlan/POPF lines and LPG-td's captured raw output."""
import os

import pytest

from agile_cell.planning.errors import PlanParseError
from agile_cell.planning.plan import (format_plan_text, is_action_line, make_plan, parse_plan_blocks,
                                      parse_plan_text)

DATA = os.path.join(os.path.dirname(__file__), "..", "data")
LPG_OUTPUTS = os.path.join(DATA, "lpg_outputs")


def read(*parts):
    with open(os.path.join(*parts)) as handle:
        return handle.read()


def test_rosplan_line_is_parsed():
    plan = parse_plan_text("0.000: (movetob ball)  [0.001]\n")
    assert len(plan.actions) == 1
    action = plan.actions[0]
    assert (action.action_id, action.name, action.args, action.start_s, action.duration_s) == (
        0, "movetob", ("ball",), 0.0, 0.001)


def test_lpg_sol_file_is_lowercased_sorted_and_renumbered():
    plan = parse_plan_text(read(LPG_OUTPUTS, "depots_p01_n3_seed1", "plan_1.SOL"))
    assert len(plan.actions) == 12
    starts = [a.start_s for a in plan.actions]
    assert starts == sorted(starts)
    assert [a.action_id for a in plan.actions] == list(range(12))
    assert all(a.name == a.name.lower() and all(x == x.lower() for x in a.args) for a in plan.actions)
    # the file lists "43.0013: (DRIVE TRUCK1 DEPOT0 DISTRIBUTOR1)" before "2.2232: (DRIVE TRUCK0 ...)"
    names = [(a.name, a.args[0]) for a in plan.actions]
    assert names.index(("drive", "truck0")) < names.index(("drive", "truck1"))


def test_lpg_stray_parenthesis_and_duration_are_read():
    plan = parse_plan_text("0.0003:   (UR_MOVE UR A B) [2.0000])\n")
    assert plan.actions[0].signature() == "(ur_move ur a b)"
    assert plan.actions[0].duration_s == pytest.approx(2.0)


def test_lpg_header_gives_seed_and_reported_makespan():
    plan = parse_plan_text(read(LPG_OUTPUTS, "minicell_n5_seed1", "plan_1.SOL"))
    assert plan.planner_seed == 1
    assert plan.planner_makespan == pytest.approx(13.0)
    assert plan.planner_cpu_time_s == pytest.approx(0.01)


def test_makespan_is_latest_end_not_lpg_duration_line():
    # depots p01: LPG prints "Duration: 44.625" but the plan ends at 53.18 (effects at start of unload)
    plan = parse_plan_text(read(LPG_OUTPUTS, "depots_p01_n3_seed1", "plan_2.SOL"))
    assert plan.makespan == pytest.approx(max(a.start_s + a.duration_s for a in plan.actions))
    assert plan.makespan == pytest.approx(53.1821, abs=1e-3)


def test_equal_start_times_keep_file_order():
    plan = parse_plan_text("1.0: (b x) [1]\n0.5: (a x) [1]\n1.0: (c x) [1]\n")
    assert [a.name for a in plan.actions] == ["a", "b", "c"]
    assert [a.action_id for a in plan.actions] == [0, 1, 2]


def test_lpg_stdout_plan_block_is_accepted():
    text = read(LPG_OUTPUTS, "depots_p01_speed_seed1", "stdout.txt")
    blocks = parse_plan_blocks(text)
    assert len(blocks) == 1
    assert len(blocks[0].actions) == 12
    assert blocks[0].actions[0].duration_s == pytest.approx(1.0)


def test_popf_log_gives_one_plan_per_block():
    text = read(DATA, "planner", "popf_style_output.txt")
    blocks = parse_plan_blocks(text)
    assert [len(b.actions) for b in blocks] == [5, 4]
    assert [b.metric for b in blocks] == [pytest.approx(12.004), pytest.approx(9.003)]
    assert parse_plan_text(text).actions == blocks[0].actions  # like ROSPlan: the first block


def test_line_without_duration_gets_rosplan_instant_duration():
    plan = parse_plan_text("0: (undock kenny)\n")
    assert plan.actions[0].duration_s == pytest.approx(0.001)


def test_no_action_lines_is_an_empty_plan():
    text = read(LPG_OUTPUTS, "minicell_unsolvable_n1_seed1", "plan_1.SOL")
    plan = parse_plan_text(text)
    assert plan.actions == ()
    assert plan.makespan == 0.0


@pytest.mark.parametrize("line", ["0.5: (pick ur part1 [1.5]", "1.0: ( ) [1.0]", "-1.0: (a b) [1.0]"])
def test_malformed_action_line_raises(line):
    with pytest.raises(PlanParseError):
        parse_plan_text(line + "\n")


def test_header_and_prose_lines_are_not_actions():
    assert not is_action_line("   Time: (ACTION) [action Duration; action Cost]")
    assert not is_action_line("; Time 0.02")
    assert is_action_line(" 0.0000: (drive truck0 a b) [D:1.00; C:0.10]")


def test_format_round_trips_and_matches_rosplan_format():
    plan = parse_plan_text(read(LPG_OUTPUTS, "minicell_n5_seed4", "plan_1.SOL"))
    text = format_plan_text(plan)
    first = text.splitlines()[0]
    assert first == "0.0002: (pick ur part1 bin1)  [1.500]"
    again = parse_plan_text(text)
    assert again.actions == plan.actions
    assert format_plan_text(make_plan([("movetob", ["ball"], 0.0, 0.001)])) == "0.000: (movetob ball)  [0.001]\n"
