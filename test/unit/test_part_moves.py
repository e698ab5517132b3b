"""The trial key ``part_moves`` (an agile_cell extension for continuous sensing): parsed with the
trial's checks, carried out once at its time in the simulated world."""
import os

import pytest

from agile_cell.sim.errors import TrialError
from agile_cell.sim.part_moves import PartMoveSchedule
from agile_cell.sim.trial import load_trial_text

TRIALS = os.path.join(os.path.dirname(__file__), "..", "..", "config", "trials")


def default_text():
    with open(os.path.join(TRIALS, "default.yaml"), encoding="utf-8") as stream:
        return stream.read()


def test_moves_are_parsed_sorted_by_time_in_the_bin_frame():
    trial = load_trial_text(default_text() + """
part_moves:
  - {time: 12, part: disk_part_8, to: away}
  - {time: 5, part: disk_part_14, to: {bin: bin1, xyz: [0.125, 0.175, 0]}}
""")
    first, second = trial.part_moves
    assert (first.time_s, first.part, first.bin) == (5.0, "disk_part_14", "bin1")
    assert first.xyz_in_bin[:2] == pytest.approx((0.0, 0.0), abs=0.02)   # the bin's centre
    assert (second.time_s, second.part, second.bin) == (12.0, "disk_part_8", None)


@pytest.mark.parametrize("bad, key", [
    ("part_moves: 3", "part_moves"),
    ("part_moves:\n  - {time: 1, part: nope, to: away}", "part_moves[0].part"),
    ("part_moves:\n  - {time: -1, part: disk_part_1, to: away}", "part_moves[0].time"),
    ("part_moves:\n  - {time: 1, part: disk_part_1, to: {bin: bin9, xyz: [0, 0, 0]}}", "part_moves[0].to.bin"),
    ("part_moves:\n  - {time: 1, part: disk_part_1}", "part_moves[0]"),
])
def test_a_bad_move_names_its_key(bad, key):
    with pytest.raises(TrialError, match=key.replace("[", r"\[").replace("]", r"\]")):
        load_trial_text(default_text() + "\n" + bad + "\n")


def test_each_move_is_handed_out_once_when_due():
    trial = load_trial_text(default_text() + """
part_moves:
  - {time: 2, part: disk_part_8, to: away}
  - {time: 1, part: disk_part_9, to: away}
""")
    schedule = PartMoveSchedule(trial.part_moves)
    assert schedule.due(0.5) == []
    assert [m.part for m in schedule.due(1.0)] == ["disk_part_9"]
    assert [m.part for m in schedule.due(5.0)] == ["disk_part_8"]
    assert schedule.due(9.0) == [] and schedule.pending == 0


def test_the_cell_moves_the_part_at_its_time_and_the_cameras_see_it():
    from agile_cell.sim.cell import Cell   # pybullet, headless
    trial = load_trial_text(default_text() + """
part_moves:
  - {time: 0.2, part: disk_part_11, to: away}
  - {time: 0.2, part: disk_part_2, to: {bin: bin1, xyz: [0.275, 0.175, 0]}}
""")
    cell = Cell(trial, settle_s=0.3)
    try:
        def disks_seen(camera):
            return len([m for m in cell.logical_camera(camera).models if m.type == "disk_part"])
        before = {b: disks_seen(f"logical_camera_{b}") for b in ("bin1", "bin3", "bin5")}
        assert cell.start_competition()[0]
        cell.step_until(lambda: bool(cell.part_mover.done and len(cell.part_mover.done) == 2), 2.0)
        cell.step(300)
        after = {b: disks_seen(f"logical_camera_{b}") for b in ("bin1", "bin3", "bin5")}
        assert after == {"bin1": before["bin1"] + 1, "bin3": before["bin3"] - 1, "bin5": before["bin5"] - 1}
        assert sorted(m.part for m in cell.part_mover.done) == ["disk_part_11", "disk_part_2"]   # bin3's, bin5's
        assert len(cell.events) == 2          # one line each for the cell's log
    finally:
        cell.close()
