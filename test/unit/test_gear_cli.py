"""gear.py's command line (agile_cell.gear.gear_cli): GEAR 2.1.7's flags, its concatenation of
``-f`` files, the configurations it refuses, and the cell node's arguments it builds."""
from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Dict, List

import pytest
import yaml

from agile_cell.gear import gear_cli
from agile_cell.gear.gear_cli import ConfigError, plan

ORDER = """orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
    products:
      part_0: {type: gear_part, pose: {xyz: [0.1, -0.2, 0], rpy: [0, 0, 0]}}
"""
SPAWN_A = """options: {spawn_extra_models: true}
models_to_spawn:
  bin2::link:
    models:
      part_0: {type: gear_part, pose: {xyz: [0.1, -0.2, 0.05], rpy: [0, 0, 0]}}
"""
SPAWN_B = """models_to_spawn:
  bin2::link:
    models:
      part_9: {type: disk_part, pose: {xyz: [0.0, 0.1, 0.05], rpy: [0, 0, 0]}}
"""
SENSORS = """sensors:
  logical_camera_1:
    type: logical_camera
    pose: {xyz: [-0.54, 1.14, 1.2], rpy: [0, 1.16, 'pi']}
"""


def files(tmp_path: Path, **texts: str) -> Dict[str, str]:
    paths = {}
    for name, text in texts.items():
        path = tmp_path / f"{name}.yaml"
        path.write_text(text, encoding="utf-8")
        paths[name] = str(path)
    return paths


def read(path: str) -> str:
    return Path(path).read_text(encoding="utf-8")


def run(argv: List[str], display: str = "") -> gear_cli.Plan:
    return plan(argv, read, display)


def test_a_repeated_top_level_key_takes_the_later_files_value_at_its_first_place(tmp_path):
    paths = files(tmp_path, a=SPAWN_A, order=ORDER, b=SPAWN_B)
    chosen = run(["-f", paths["a"], paths["order"], paths["b"], "--no-gui"])
    document = yaml.safe_load(chosen.trial_text)
    assert list(document) == ["options", "models_to_spawn", "orders"]
    assert list(document["models_to_spawn"]["bin2::link"]["models"]) == ["part_9"]


def test_a_file_without_a_final_newline_does_not_run_into_the_next(tmp_path):
    paths = files(tmp_path, order=ORDER.rstrip("\n"), b=SPAWN_B)
    document = yaml.safe_load(run(["-f", paths["order"], paths["b"], "--no-gui"]).trial_text)
    assert set(document) == {"orders", "models_to_spawn"}


def test_a_key_repeated_inside_a_section_is_still_refused(tmp_path):
    twice = ORDER.replace("    products:", "    shipment_count: 1\n    shipment_count: 2\n    products:")
    paths = files(tmp_path, a=twice)
    with pytest.raises(ConfigError) as error:
        run(["-f", paths["a"], "--no-gui"])
    assert error.value.key == "shipment_count"


def test_the_positional_configuration_string_is_the_configuration():
    chosen = run([ORDER, "--no-gui"])
    assert "order_0" in yaml.safe_load(chosen.trial_text)["orders"]


def test_no_configuration_at_all_is_an_empty_trial():
    assert run(["--no-gui"]).trial_text == "{}\n"


def test_the_string_and_files_are_mutually_exclusive(tmp_path):
    paths = files(tmp_path, order=ORDER)
    with pytest.raises(SystemExit) as error:
        run([ORDER, "-f", paths["order"]])
    assert error.value.code == 2


def test_flags_become_the_nodes_parameters_and_options():
    chosen = run([ORDER, "--development-mode", "--no-gui", "--fill-demo-shipment"])
    assert chosen.params == {"gui": False, "development_mode": True}
    assert yaml.safe_load(chosen.trial_text)["options"] == {"fill_demo_shipment": True}
    assert chosen.warnings == ()
    assert run([ORDER, "--no-gui"]).params["development_mode"] is False      # GEAR: competition mode


def test_flags_override_the_files_options_as_gear_does():
    text = ORDER + "options: {fill_demo_shipment: false, insert_models_over_bins: true}\n"
    options = yaml.safe_load(run([text, "--no-gui", "--fill-demo-shipment"]).trial_text)["options"]
    assert options == {"insert_models_over_bins": True, "fill_demo_shipment": True}


def test_the_gui_opens_only_with_a_display():
    assert run([ORDER], display=":0").params["gui"] is True
    headless = run([ORDER], display="")
    assert headless.params["gui"] is False
    assert len(headless.warnings) == 1 and "--no-gui" in headless.warnings[0]


@pytest.mark.parametrize("argv, flag", [
    (["--state-logging=true"], "--state-logging"),
    (["-l", "yes"], "--state-logging"),
    (["--log-to-file"], "--log-to-file"),
    (["--visualize-sensor-views"], "--visualize-sensor-views"),
])
def test_unhonoured_flags_are_accepted_with_one_warning_line(argv, flag):
    chosen = run([ORDER, "--no-gui", *argv])
    assert len(chosen.warnings) == 1
    assert flag in chosen.warnings[0] and "\n" not in chosen.warnings[0]


def test_state_logging_off_or_bare_warns_nothing():
    assert run([ORDER, "--no-gui", "--state-logging=false"]).warnings == ()
    assert run([ORDER, "--no-gui", "-l"]).warnings == ()       # GEAR: -l alone changes nothing


def test_unthrottled_physics_runs_the_cell_as_fast_as_it_can():
    chosen = run([ORDER + "options: {unthrottled_physics_update: true}\n", "--no-gui"])
    assert chosen.params["real_time_factor"] == 0.0


def test_rospy_remapping_arguments_go_to_the_node_not_to_argparse():
    chosen = run(["__name:=ariac_sim", "__log:=/tmp/x.log", ORDER, "--no-gui"])
    assert chosen.ros_args == ("__name:=ariac_sim", "__log:=/tmp/x.log")
    argv = gear_cli.node_argv("gear.py", chosen.ros_args, dict(chosen.params, trial="/tmp/a b.yaml"))
    assert argv[:3] == ["gear.py", "__name:=ariac_sim", "__log:=/tmp/x.log"]
    private = dict(arg[1:].split(":=", 1) for arg in argv[3:])
    assert {name: yaml.safe_load(value) for name, value in private.items()} == {
        "gui": False, "development_mode": False, "trial": "/tmp/a b.yaml"}


@pytest.mark.parametrize("text, key", [
    ("no_such_entry: 1\n", "no_such_entry"),
    ("orders:\n  order_0: {announcement_condition: time, products: {}}\n",
     "orders.order_0.announcement_condition_value"),
    (SENSORS.replace("    type: logical_camera\n", ""), "sensors.logical_camera_1.type"),
    (SENSORS.replace("    pose:", "    where:"), "sensors.logical_camera_1.pose"),
    (SENSORS.replace("logical_camera\n", "sonar\n"), "sensors.logical_camera_1.type"),
    ("orders: [1, 2\n", "<file>"),
    ("- a\n- b\n", "<root>"),
])
def test_configurations_gear_refuses_are_refused_naming_the_key(text, key):
    with pytest.raises(ConfigError) as error:
        run([text, "--no-gui"])
    assert error.value.key == key


def test_a_team_sensor_layout_passes_gears_checks():
    assert "sensors" in yaml.safe_load(run([SENSORS + ORDER, "--no-gui"]).trial_text)


def test_main_refuses_a_bad_configuration_with_one_line_and_exit_1(tmp_path):
    ran: List[List[str]] = []
    err = io.StringIO()
    code = gear_cli.main(["no_such_entry: 1", "--no-gui", "-o", str(tmp_path)], ran.append,
                         out=io.StringIO(), err=err)
    assert code == 1 and not ran
    lines = err.getvalue().splitlines()
    assert len(lines) == 1 and "no_such_entry" in lines[0]


def test_main_refuses_an_output_path_that_is_a_file(tmp_path):
    output = tmp_path / "taken"
    output.write_text("", encoding="utf-8")
    err = io.StringIO()
    assert gear_cli.main([ORDER, "--no-gui", "-o", str(output)], lambda argv: None,
                         out=io.StringIO(), err=err) == 1
    assert "not a directory" in err.getvalue()


def test_main_runs_the_node_on_the_written_trial_and_removes_it_after(tmp_path):
    seen: Dict[str, str] = {}

    def run_node(argv: List[str]) -> None:
        trial = yaml.safe_load(next(arg for arg in argv if arg.startswith("_trial:=")).split(":=", 1)[1])
        seen["trial"], seen["text"] = trial, read(trial)

    output = tmp_path / "ariac"
    code = gear_cli.main(["__name:=ariac_sim", ORDER, "-d", "--no-gui", "-o", str(output)], run_node,
                         out=io.StringIO(), err=io.StringIO())
    assert code == 0
    assert os.path.dirname(seen["trial"]) == str(output)
    assert "order_0" in yaml.safe_load(seen["text"])["orders"]
    assert not os.path.exists(seen["trial"])


def test_dry_run_prints_the_configuration_and_runs_nothing(tmp_path):
    out = io.StringIO()
    code = gear_cli.main([ORDER, "-n", "--no-gui", "-o", str(tmp_path / "never")],
                         lambda argv: pytest.fail("ran the node"), out=out, err=io.StringIO())
    assert code == 0 and "order_0" in out.getvalue()
    assert not (tmp_path / "never").exists()
