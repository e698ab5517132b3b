"""A team's sensor layout (``sensors`` in a trial): the loader, and each sensor type in the cell."""
from __future__ import annotations

import math
from typing import List

import pytest

from agile_cell.cell import layout
from agile_cell.sim.cell import Cell
from agile_cell.sim.errors import TrialError
from agile_cell.sim.trial import load_trial_text

EMPTY_Y_M = layout.BELT_POSITION_Y_M["bin4"]          # no box starts there
BOX_Y_M = layout.BELT_POSITION_Y_M["bin1"]            # shipping_box_0 starts there
LASER_HEIGHT_M = 0.5


def trial_text(sensors: str) -> str:
    return ("options: {insert_models_over_bins: true}\n"
            "models_over_bins:\n"
            "  bin1:\n"
            "    models:\n"
            "      disk_part: {xyz_start: [0.125, 0.175, 0.0], xyz_end: [0.125, 0.175, 0.0],\n"
            "                  rpy: [0, 0, 0], num_models_x: 1, num_models_y: 1}\n"
            "sensors:\n" + sensors)


def sensor(name: str, kind: str, xyz, rpy) -> str:
    return f"  {name}: {{type: {kind}, pose: {{xyz: {list(xyz)}, rpy: {list(rpy)}}}}}\n"


@pytest.fixture
def make_cell():
    cells: List[Cell] = []

    def factory(text: str) -> Cell:
        cells.append(Cell(load_trial_text(text), settle_s=0.1))
        return cells[-1]

    yield factory
    for cell in cells:
        cell.close()


def test_no_sensors_entry_keeps_the_default_layout():
    trial = load_trial_text("time_limit: 10\n")
    assert trial.sensors is None


def test_loader_reads_sensors_and_evaluates_pose_expressions():
    trial = load_trial_text("sensors:\n  cam: {type: logical_camera, pose: {xyz: [0.5, 0.77, 1.12], "
                            "rpy: ['-pi', 'pi/2', 'pi']}}\n")
    (spec,) = trial.sensors
    assert (spec.name, spec.type, spec.xyz) == ("cam", "logical_camera", (0.5, 0.77, 1.12))
    assert spec.rpy == pytest.approx((-math.pi, math.pi / 2, math.pi))


def test_loader_refuses_an_unknown_type_and_a_missing_pose():
    with pytest.raises(TrialError, match="sensors.a.type"):
        load_trial_text("sensors:\n  a: {type: sonar, pose: {xyz: [0, 0, 0]}}\n")
    with pytest.raises(TrialError, match="sensors.a.pose"):
        load_trial_text("sensors:\n  a: {type: break_beam}\n")


def test_loader_keeps_the_quality_control_sensors_ariacs():
    trial = load_trial_text("sensors:\n  quality_control_sensor_1: {type: quality_control, "
                            "pose: {xyz: [0, 0, 2]}}\n")
    assert trial.sensors == ()
    assert any("quality-control" in warning for warning in trial.warnings)


def test_team_layout_replaces_the_default_sensors_but_not_qc(make_cell):
    cell = make_cell(trial_text(sensor("beam_a", "break_beam", (1.5, EMPTY_Y_M, 0.62), (0, 0, math.pi)))
                     )
    assert cell.camera_names == []
    assert cell.break_beam_names == ["beam_a"]
    assert cell.quality_control_names == ["quality_control_sensor_1", "quality_control_sensor_2"]
    assert set(cell.sensor_poses()) >= {"beam_a", "quality_control_sensor_1"}


def test_a_logical_camera_sees_the_part_below_it_and_not_beyond_its_range(make_cell):
    cell = make_cell(trial_text(sensor("near", "logical_camera", (0.0, 0.0, 0.0), (0, 0, 0))))
    part = next(obj for obj in cell.world.scene_objects() if obj.name.startswith("disk_part"))
    above = (part.xyz[0], part.xyz[1], part.xyz[2] + 0.4)
    far_above = (part.xyz[0], part.xyz[1], part.xyz[2] + 0.7)
    text = trial_text(sensor("cam", "logical_camera", above, (0, math.pi / 2, 0))
                      + sensor("too_high", "logical_camera", far_above, (0, math.pi / 2, 0)))
    cell = make_cell(text)
    seen = [model.type for model in cell.logical_camera("cam").models]
    assert seen == ["disk_part"]
    assert cell.logical_camera("too_high").models == []      # GEAR's far plane: 0.55 m


def test_break_beams_see_a_box_and_not_an_empty_belt(make_cell):
    z = layout.BREAK_BEAM_Z_M
    text = trial_text(sensor("beam_box", "break_beam", (layout.BELT_X_M + 0.45, BOX_Y_M, z), (0, 0, math.pi))
                      + sensor("beam_empty", "break_beam", (layout.BELT_X_M + 0.45, EMPTY_Y_M, z),
                               (0, 0, math.pi)))
    cell = make_cell(text)
    cell.beams.sample(0.0)
    assert cell.break_beams() == {"beam_box": True, "beam_empty": False}


@pytest.mark.parametrize("kind", ["proximity_sensor", "laser_profiler", "depth_camera"])
def test_a_ray_sensor_measures_the_range_to_the_belt(make_cell, kind):
    height_m = {"proximity_sensor": 0.1, "laser_profiler": LASER_HEIGHT_M, "depth_camera": 0.6}[kind]
    xyz = (layout.BELT_X_M, EMPTY_Y_M, layout.BELT_TOP_Z_M + height_m)
    cell = make_cell(trial_text(sensor("ray", kind, xyz, (0, math.pi / 2, 0))))
    reading = cell.ray_sensors["ray"].sample(0.0)
    assert cell.ray_sensor_types == {"ray": kind}
    assert reading.nearest_m == pytest.approx(height_m, abs=0.005)
    if kind != "proximity_sensor":
        assert all(point[0] == pytest.approx(height_m, abs=0.05) for point in reading.points)


def test_ray_messages_carry_the_reading_in_the_sensor_frame():
    from sensor_msgs.msg import LaserScan, PointCloud, Range

    from agile_cell.gear.ray_messages import ray_message
    from agile_cell.sim.team_sensors import LASER_SAMPLES, RayReading

    reading = RayReading(1.5, (0.3,) + (math.inf,) * (LASER_SAMPLES - 1), ((0.3, 0.0, 0.0),))
    scan = ray_message("laser", "laser_profiler", reading)
    assert isinstance(scan, LaserScan) and scan.header.frame_id == "laser_frame"
    assert len(scan.ranges) == LASER_SAMPLES and scan.ranges[0] == 0.3
    proximity = ray_message("near", "proximity_sensor", RayReading(1.5, (0.05, 0.1), ()))
    assert isinstance(proximity, Range) and proximity.range == 0.05
    cloud = ray_message("depth", "depth_camera", reading)
    assert isinstance(cloud, PointCloud) and [p.x for p in cloud.points] == [pytest.approx(0.3)]
    assert cloud.header.stamp.to_sec() == 1.5
