"""The demo's launch time (agile_cell.actions.demo.startup) from a fake /proc."""
from __future__ import annotations

import os
import time

import pytest

from agile_cell.actions.demo.startup import launch_age_s, process_age_s


def _fake_process(proc, pid, age_s, argv):
    folder = proc / str(pid)
    folder.mkdir(parents=True)
    ticks = os.sysconf("SC_CLK_TCK")
    start = int((time.clock_gettime(time.CLOCK_BOOTTIME) - age_s) * ticks)
    fields = ["S"] + ["0"] * 18 + [str(start)] + ["0"] * 10      # field 22 is starttime
    (folder / "stat").write_text(f"{pid} (odd name) x) " + " ".join(fields) + "\n")
    (folder / "cmdline").write_bytes(b"\0".join(word.encode() for word in argv) + b"\0")


def test_the_age_of_a_process_comes_from_its_start_ticks(tmp_path):
    _fake_process(tmp_path, 7, 12.5, ["python3", "x"])
    assert process_age_s(7, str(tmp_path)) == pytest.approx(12.5, abs=0.05)
    assert process_age_s(8, str(tmp_path)) is None


def test_the_launch_is_the_parent_roslaunch_or_rostest_else_this_node(tmp_path):
    _fake_process(tmp_path, 10, 30.0, ["/usr/bin/python3", "/opt/ros/bin/roslaunch", "-p", "1234", "agile_cell"])
    _fake_process(tmp_path, 11, 3.0, ["python3", "demo_supervisor"])
    _fake_process(tmp_path, 12, 40.0, ["bash"])
    age_s, what = launch_age_s(pid=11, parent=10, proc=str(tmp_path))
    assert what == "roslaunch" and age_s == pytest.approx(30.0, abs=0.05)
    age_s, what = launch_age_s(pid=11, parent=12, proc=str(tmp_path))
    assert what == "this node" and age_s == pytest.approx(3.0, abs=0.05)
    assert launch_age_s(pid=99, parent=98, proc=str(tmp_path)) == (0.0, "this node")


def test_the_end_of_a_trial_stops_only_a_parent_roslaunch(tmp_path, monkeypatch):
    from agile_cell.actions.demo import startup
    killed = []
    monkeypatch.setattr(startup.os, "kill", lambda pid, sig: killed.append((pid, sig)))
    _fake_process(tmp_path, 20, 5.0, ["/usr/bin/python3", "/opt/ros/bin/roslaunch", "agile_cell", "demo.launch"])
    _fake_process(tmp_path, 21, 5.0, ["/usr/bin/python3", "/opt/ros/bin/rostest", "agile_cell", "x.test"])
    assert startup.end_parent_launch(21, str(tmp_path)) is startup.LaunchEnd.NOT_ROSLAUNCH
    assert startup.end_parent_launch(22, str(tmp_path)) is startup.LaunchEnd.UNKNOWN
    assert killed == []
    assert startup.end_parent_launch(20, str(tmp_path)) is startup.LaunchEnd.ENDED
    assert killed == [(20, startup.signal.SIGINT)]
