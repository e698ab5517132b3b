"""agile_cell.viz: the plan picture's data (both models), its drawing, the CLI and the live node's pure parts."""
import shutil
import threading

import pytest

from agile_cell.planning.pddl.parser import parse_problem
from agile_cell.planning.plan import parse_plan_text
from agile_cell.viz.adapters import PAPER_PLACE_NAMES, PLACE_NAMES, belt_offset, place_index
from agile_cell.viz.cli import plot_plan_main
from agile_cell.viz.errors import RenderError
from agile_cell.viz.execution import ExecutionTracker, as_executed_plan, plan_from_dispatches, plan_from_esterel
from agile_cell.viz.frames import LatestFrameWorker
from agile_cell.viz.plan_picture import choose_labels, draw_plan, merge_short_steps
from agile_cell.viz.timeline import (ARM, BOX, PICK, PLACE, Marker, ParallelStep, Segment, Transfer,
                                     build_timeline, parallel_counts, plan_from_steps)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

# ---- the paper model: two boxes moved together, the arm rides shippingbox1 ----------------
PAPER_PLAN = """
0.000: (ur_pick ur yellowbox3 yellowbox3 disk7)  [1.500]
0.000: (shippingbox_move shippingbox1 shippingbox2 yellowbox1 yellowbox2 yellowbox2 yellowbox3)  [2.000]
1.500: (ur_move ur yellowbox3 shippingbox1)  [3.000]
4.500: (ur_place ur shippingbox1 shippingbox2 disk7)  [3.000]
5.000: (shippingbox_move shippingbox1 shippingbox2 yellowbox2 yellowbox3 yellowbox3 yellowbox4)  [2.000]
8.000: (ur_move ur shippingbox1 yellowbox5)  [2.000]
9.000: (drone_fly d)  [0.500]
"""
PAPER_PROBLEM = """(define (problem p) (:domain ariac)
  (:objects ur - ur yellowbox1 yellowbox2 yellowbox3 yellowbox4 yellowbox5 - yellowbox
            shippingbox1 shippingbox2 - shippingbox disk7 - piece)
  (:init (ur_at ur yellowbox3) (shippingbox_at shippingbox1 yellowbox1) (shippingbox_at shippingbox2 yellowbox2)
         (is_in disk7 yellowbox3))
  (:goal (and (is_in disk7 shippingbox2))))"""

# ---- the cell model: the belt moves every box, a box is shipped, one unknown action -------
CELL_PLAN = """
0.000: (ur_move ur10 station_bin3 station_bin2)  [2.000]
2.000: (ur_pick ur10 station_bin2 part_gear_1 gear_part bin2)  [3.000]
0.000: (shippingbox_move belt_offset_0 belt_offset_m1)  [4.000]
5.000: (ur_move ur10 station_bin2 station_bin3)  [2.000]
7.000: (ur_place ur10 station_bin3 gear_part box0_slot0 shipping_box_0 belt_offset_m1)  [3.000]
10.000: (shippingbox_move belt_offset_m1 belt_offset_2)  [6.000]
16.000: (ship_box shipping_box_0 belt_offset_2)  [5.000]
12.000: (unknown_thing ur10)  [1.000]
"""
CELL_PROBLEM = """(define (problem c) (:domain agile_cell)
  (:objects ur10 - arm station_bin2 station_bin3 - station bin2 - bin shipping_box_0 shipping_box_1 - shippingbox
            belt_offset_m1 belt_offset_0 belt_offset_2 - offset)
  (:init (arm_at ur10 station_bin3) (belt_at belt_offset_0) (can_ship shipping_box_0 belt_offset_2))
  (:goal (and (shipped shipping_box_0))))"""


def paper_timeline(**kwargs):
    return build_timeline(parse_plan_text(PAPER_PLAN), problem=parse_problem(PAPER_PROBLEM), **kwargs)


def cell_timeline(**kwargs):
    return build_timeline(parse_plan_text(CELL_PLAN), problem=parse_problem(CELL_PROBLEM),
                          places={"shipping_box_1": 3}, **kwargs)


@pytest.mark.parametrize("name, index", [("left_nomansland", 0), ("bin1", 1), ("yellowbox3", 3),
                                         ("station_bin5", 5), ("right_nomansland", 6), ("shippingbox1", None),
                                         ("conv_location_bad", None)])
def test_place_index(name, index):
    assert place_index(name) == index


@pytest.mark.parametrize("name, offset", [("belt_offset_m2", -2), ("belt_offset_m1", -1), ("belt_offset_0", 0),
                                          ("belt_offset_2", 2), ("BELT_OFFSET_1", 1), ("bin2", None)])
def test_belt_offset(name, offset):
    assert belt_offset(name) == offset


def test_paper_model_box_paths_follow_both_box_moves():
    timeline = paper_timeline()
    assert timeline.model == "paper"
    assert timeline.place_labels == PAPER_PLACE_NAMES
    assert timeline.track("shippingbox1").kind == BOX
    assert timeline.track("shippingbox1").segments == (
        Segment(0.0, 1.0, 2.0, 2.0, 1), Segment(2.0, 2.0, 5.0, 2.0), Segment(5.0, 2.0, 7.0, 3.0, 4),
        Segment(7.0, 3.0, 10.0, 3.0))
    assert timeline.track("shippingbox2").segments == (
        Segment(0.0, 2.0, 2.0, 3.0, 1), Segment(2.0, 3.0, 5.0, 3.0), Segment(5.0, 3.0, 7.0, 4.0, 4),
        Segment(7.0, 4.0, 10.0, 4.0))


def test_paper_model_arm_moves_to_a_box_and_rides_it():
    arm = paper_timeline().track("ur")
    assert arm.kind == ARM
    assert arm.segments == (
        Segment(0.0, 3.0, 1.5, 3.0),            # at yellowbox3 (problem), picking
        Segment(1.5, 3.0, 4.5, 2.0, 2),         # ur_move to shippingbox1, which is at yellowbox2 by then
        Segment(4.5, 2.0, 5.0, 2.0),            # at shippingbox1 ...
        Segment(5.0, 2.0, 7.0, 3.0),            # ... riding it while the belt moves
        Segment(7.0, 3.0, 8.0, 3.0),
        Segment(8.0, 3.0, 10.0, 5.0, 5))        # ur_move to yellowbox5


def test_paper_model_arrows_parallel_band_and_unknown_actions():
    timeline = paper_timeline()
    assert timeline.transfers == (
        Transfer(PICK, 0, "disk7", 0.0, 3.0, 1.5, 3.0, "yellowbox3"),
        Transfer(PLACE, 3, "disk7", 4.5, 2.0, 7.5, 4.0, "shippingbox2"))  # into shippingbox2 where it is at 7.5
    assert timeline.parallel == (
        ParallelStep(0.0, 2.0, 2), ParallelStep(2.0, 5.0, 1), ParallelStep(5.0, 7.0, 2), ParallelStep(7.0, 7.5, 1),
        ParallelStep(7.5, 8.0, 0), ParallelStep(8.0, 9.0, 1), ParallelStep(9.0, 9.5, 2), ParallelStep(9.5, 10.0, 1))
    assert timeline.unknown_actions == ("(drone_fly d)",)
    assert timeline.max_parallel == 2
    assert timeline.lanes == ("arm ur", "belt", "other")
    assert timeline.notes == ()


def test_paper_model_without_problem_guesses_the_papers_layout_and_says_so():
    timeline = build_timeline(parse_plan_text("0.0: (ur_place ur shippingbox1 shippingbox1 disk1) [1.5]\n"))
    assert timeline.track("ur").segments == (Segment(0.0, 1.0, 1.5, 1.0),)
    assert timeline.track("shippingbox1").segments == (Segment(0.0, 1.0, 1.5, 1.0),)
    assert any("shippingbox1" in note and "guessed" in note for note in timeline.notes)


def test_cell_model_boxes_ride_the_belt_and_a_box_is_shipped():
    timeline = cell_timeline()
    assert timeline.model == "cell"
    assert timeline.place_labels == PLACE_NAMES
    # can_ship shipping_box_0 belt_offset_2: at right_nomansland (6) at offset 2, so it starts at 4
    assert timeline.track("shipping_box_0").segments == (
        Segment(0.0, 4.0, 4.0, 3.0, 1), Segment(4.0, 3.0, 10.0, 3.0), Segment(10.0, 3.0, 16.0, 6.0, 5),
        Segment(16.0, 6.0, 21.0, 6.0, 7))
    assert timeline.track("shipping_box_1").segments == (  # places: starts at 3
        Segment(0.0, 3.0, 4.0, 2.0, 1), Segment(4.0, 2.0, 10.0, 2.0), Segment(10.0, 2.0, 16.0, 5.0, 5),
        Segment(16.0, 5.0, 21.0, 5.0))
    assert timeline.markers == (Marker(21.0, 6.0, "shipping_box_0 shipped", 7),)


def test_cell_model_arm_arrows_and_parallel_band():
    timeline = cell_timeline()
    assert timeline.track("ur10").segments == (
        Segment(0.0, 3.0, 2.0, 2.0, 0), Segment(2.0, 2.0, 5.0, 2.0), Segment(5.0, 2.0, 7.0, 3.0, 3),
        Segment(7.0, 3.0, 21.0, 3.0))
    assert timeline.transfers == (
        Transfer(PICK, 2, "gear_part", 2.0, 2.0, 5.0, 2.0, "bin2"),
        Transfer(PLACE, 4, "box0_slot0", 7.0, 3.0, 10.0, 3.0, "shipping_box_0"))
    assert timeline.parallel == (ParallelStep(0.0, 4.0, 2), ParallelStep(4.0, 12.0, 1), ParallelStep(12.0, 13.0, 2),
                                 ParallelStep(13.0, 21.0, 1))
    assert timeline.unknown_actions == ("(unknown_thing ur10)",)
    assert [bar.kind for bar in timeline.actions] == ["move", "belt", "pick", "move", "place", "belt", "unknown",
                                                      "ship"]
    assert timeline.lanes == ("arm ur10", "belt", "drone", "other")


def test_cell_model_without_problem_takes_box_starts_from_the_plan():
    plan = parse_plan_text(
        "0.0: (ur_place ur10 station_bin2 gear_part s1 shipping_box_1 belt_offset_0) [2]\n"
        "2.0: (shippingbox_move belt_offset_0 belt_offset_1) [1]\n"
        "3.0: (ship_box shipping_box_0 belt_offset_1) [1]\n")
    timeline = build_timeline(plan)
    assert timeline.track("shipping_box_0").segments[0] == Segment(0.0, 5.0, 2.0, 5.0)  # 6 - 1
    assert timeline.track("shipping_box_1").segments[0] == Segment(0.0, 2.0, 2.0, 2.0)  # beside station_bin2
    assert timeline.track("ur10").segments == (Segment(0.0, 2.0, 4.0, 2.0),)  # starts where it first works
    assert len(timeline.notes) == 2


def test_horizon_extends_the_paths_but_not_the_makespan():
    timeline = build_timeline(parse_plan_text(CELL_PLAN), problem=parse_problem(CELL_PROBLEM), horizon_s=30.0)
    assert timeline.makespan_s == 21.0 and timeline.end_s == 30.0
    assert timeline.track("ur10").segments[-1] == Segment(7.0, 3.0, 30.0, 3.0)
    assert timeline.parallel[-1] == ParallelStep(21.0, 30.0, 0)


def test_box_without_any_start_is_not_drawn_and_noted():
    timeline = build_timeline(parse_plan_text(CELL_PLAN), problem=parse_problem(CELL_PROBLEM))
    assert timeline.track("shipping_box_1") is None
    assert any("shipping_box_1" in note for note in timeline.notes)


def test_unknown_actions_are_counted_and_listed():
    timeline = build_timeline(parse_plan_text("0.0: (a x) [2]\n1.0: (b y) [2]\n"))
    assert timeline.model == "unknown"
    assert timeline.tracks == () and timeline.transfers == ()
    assert timeline.parallel == (ParallelStep(0.0, 1.0, 1), ParallelStep(1.0, 2.0, 2), ParallelStep(2.0, 3.0, 1))
    assert timeline.unknown_actions == ("(a x)", "(b y)")


def test_parallel_counts_ignores_instants_and_merges_equal_steps():
    assert parallel_counts([(0.0, 1.0), (1.0, 2.0), (3.0, 3.0)]) == (ParallelStep(0.0, 2.0, 1),
                                                                      ParallelStep(2.0, 3.0, 0))
    assert parallel_counts([], end_s=2.0) == (ParallelStep(0.0, 2.0, 0),)


def test_plan_from_steps_keeps_the_dispatcher_ids():
    plan = plan_from_steps([(7, "UR_MOVE", ["UR", "A", "B"], 2.0, 1.0), (3, "x", [], 0.0, 1.0)])
    assert [(a.action_id, a.name, a.args) for a in plan.actions] == [(3, "x", ()), (7, "ur_move", ("ur", "a", "b"))]
    assert plan.makespan == 3.0


# ---- drawing ------------------------------------------------------------------------------
def test_choose_labels_skips_overlapping_labels_of_a_row():
    items = [(0.0, 1, "disk1"), (0.1, 1, "disk2"), (0.1, 2, "disk3"), (5.0, 1, "disk4")]
    assert choose_labels(items, px_per_s=10.0, char_px=4.0) == [0, 2, 3]


def test_merge_short_steps_removes_hairline_gaps():
    steps = [ParallelStep(0.0, 1.0, 1), ParallelStep(1.0, 1.0005, 0), ParallelStep(1.0005, 2.0, 1),
             ParallelStep(2.0, 3.0, 2)]
    assert merge_short_steps(steps, 0.01) == [ParallelStep(0.0, 2.0, 1), ParallelStep(2.0, 3.0, 2)]


def test_draw_plan_writes_a_png_with_executed_schedule_and_active_action(tmp_path):
    out = tmp_path / "plan.png"
    executed = {0: (0.0, 2.5), 1: (0.2, 4.0), 2: (2.5, None)}
    path = draw_plan(cell_timeline(), str(out), title="cell", executed=executed, active_action_id=2, now_s=4.5,
                     dpi=40)
    assert path == str(out)
    assert out.read_bytes()[:8] == PNG_MAGIC


def test_draw_plan_into_a_missing_folder_raises_render_error(tmp_path):
    with pytest.raises(RenderError):
        draw_plan(paper_timeline(), str(tmp_path / "missing" / "plan.png"), dpi=40)


def test_plot_plan_cli_draws_a_plan_file(tmp_path, capsys):
    plan_file = tmp_path / "plan.SOL"
    plan_file.write_text("; Version LPG-td-1.4\n0.0003:   (UR_PICK UR YELLOWBOX3 YELLOWBOX3 DISK8) [1.5000])\n"
                         "1.5007:   (UR_MOVE UR YELLOWBOX3 SHIPPINGBOX1) [6.0000])\n")
    problem_file = tmp_path / "problem.pddl"
    problem_file.write_text(PAPER_PROBLEM)
    out = tmp_path / "out.png"
    assert plot_plan_main([str(plan_file), str(out), "--problem", str(problem_file), "--dpi", "40",
                           "__name:=ignored"]) == 0
    assert out.read_bytes()[:8] == PNG_MAGIC


@pytest.mark.parametrize("content, expected", [(None, "cannot read plan file"),
                                               ("no plan here\n", "no plan action lines"),
                                               ("0.0: (a b) [1]\n1.0: (c d) [x\n", "malformed action line")])
def test_plot_plan_cli_reports_bad_input_in_one_line(tmp_path, capsys, content, expected):
    plan_file = tmp_path / "plan.txt"
    if content is not None:
        plan_file.write_text(content)
    assert plot_plan_main([str(plan_file), str(tmp_path / "out.png")]) == 1
    error = capsys.readouterr().err
    assert expected in error and "Traceback" not in error and error.count("\n") == 1


# ---- the live node's pure parts -------------------------------------------------------------
class _KeyValue:
    def __init__(self, value):
        self.key, self.value = "", value


class _Dispatch:
    def __init__(self, action_id, name, args, dispatch_time, duration):
        self.action_id, self.name, self.dispatch_time, self.duration = action_id, name, dispatch_time, duration
        self.parameters = [_KeyValue(a) for a in args]


class _Node:
    def __init__(self, node_type, action):
        self.node_type, self.action = node_type, action


def test_plans_from_dispatch_messages_keep_ids_and_times():
    dispatches = [_Dispatch(1, "ur_move", ["ur", "yellowbox3", "yellowbox1"], 1.5, 5.0),
                  _Dispatch(0, "ur_pick", ["ur", "yellowbox3", "yellowbox3", "disk7"], 0.0, 1.5)]
    plan = plan_from_dispatches(dispatches)
    assert [(a.action_id, a.start_s, a.duration_s) for a in plan.actions] == [(0, 0.0, 1.5), (1, 1.5, 5.0)]
    esterel = type("Esterel", (), {"nodes": [_Node(2, None), _Node(0, dispatches[0]), _Node(1, dispatches[0]),
                                             _Node(0, dispatches[1])]})()
    assert plan_from_esterel(esterel).actions == plan.actions


def test_execution_tracker_records_times_since_the_first_dispatch():
    plan = plan_from_steps([(0, "a", [], 0.0, 2.0), (1, "b", [], 2.0, 2.0)])
    tracker = ExecutionTracker(plan)
    assert tracker.on_dispatch(0, 100.0)
    assert not tracker.on_dispatch(9, 100.5)  # not in the plan
    assert not tracker.on_feedback(0, 1, 101.0)  # enabled: not an end
    assert not tracker.on_feedback(0, 2, 103.0)
    assert tracker.active_action_id is None
    assert tracker.on_dispatch(1, 103.5)
    assert tracker.executed == {0: (0.0, 3.0), 1: (3.5, None)}
    assert tracker.on_feedback(1, 10, 106.0)  # failed, but ended: the plan is complete
    assert tracker.complete and tracker.failed == {1}


def test_as_executed_plan_retimes_done_running_and_pending_actions():
    plan = plan_from_steps([(0, "a", [], 0.0, 2.0), (1, "b", [], 2.0, 2.0), (2, "c", [], 4.0, 1.0)])
    retimed = as_executed_plan(plan, {0: (0.0, 3.0), 1: (3.5, None)}, now_s=4.0)
    assert [(a.action_id, a.start_s, a.duration_s) for a in retimed.actions] == [
        (0, 0.0, 3.0), (1, 3.5, 2.0), (2, 5.5, 1.0)]  # pending c is shifted by b's lag of 1.5 s


def test_latest_frame_worker_keeps_only_the_newest_pending_request():
    busy, release = threading.Event(), threading.Event()
    rendered = []

    def render(request):
        if request == "first":
            busy.set()
            release.wait(5.0)
        rendered.append(request)

    worker = LatestFrameWorker(render)
    worker.start()
    worker.submit("first")
    assert busy.wait(5.0)
    for request in ("second", "third", "fourth"):
        worker.submit(request)
    release.set()
    assert worker.wait_idle(5.0)
    worker.stop()
    assert rendered == ["first", "fourth"]
    assert worker.dropped == 2


def test_latest_frame_worker_survives_a_failing_render():
    errors = []
    done = []

    def render(request):
        if request == "bad":
            raise ValueError("boom")
        done.append(request)

    worker = LatestFrameWorker(render, on_error=errors.append)
    worker.start()
    worker.submit("bad")
    assert worker.wait_idle(5.0)
    worker.submit("good")
    assert worker.wait_idle(5.0)
    worker.stop()
    assert done == ["good"] and isinstance(errors[0], ValueError)


@pytest.mark.requires("dot")
def test_render_dot_writes_a_png_and_reports_bad_dot(tmp_path):
    from agile_cell.viz.dot_render import dot_to_rgb, render_dot

    out = tmp_path / "graph.png"
    render_dot('digraph plan { 0[ label="plan_start",style=filled,fillcolor=black]; "0" -> "1"; }', str(out))
    assert out.read_bytes()[:8] == PNG_MAGIC
    assert dot_to_rgb("digraph { a -> b }").shape[2] == 3
    with pytest.raises(RenderError, match="dot failed"):
        render_dot("digraph { a -> ", str(tmp_path / "bad.png"))
