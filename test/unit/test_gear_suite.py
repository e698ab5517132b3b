"""scripts/run_gear_suite's logic on a tiny fake GEAR checkout made here: which rostests, the
install-tree layout, the only rewrites allowed, the Debian packages, and the pass/fail table."""
from __future__ import annotations

import os
from pathlib import Path

from agile_cell.gear import gear_suite, gear_suite_layout as layout

CMAKE = """project(test_ariac)
set(rostests
  api.test
  # skipped.test  # needs something
  test_scoring/score.test
)
install(FILES
  ${rostests}
  api.yaml
  test_scoring/base.yaml
  test_scoring/base.yaml
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/test
)
install(PROGRAMS
  checker
  test_score.py
  test_score.py
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/test
)
"""
SCORE_TEST = """<launch>
  <node name="ariac_sim" pkg="osrf_gear" type="gear.py"
        args="-f $(find test_ariac)/test/base.yaml $(find osrf_gear)/config/sample_user_config.yaml"/>
</launch>
"""
CHECKER = """#!/usr/bin/env python
import subprocess
import yaml
import tf

def load(f):
    return yaml.load(open(f))

def topics(cmd):
    po = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, err = po.communicate()
    return out.split('\\n'), isinstance(out, basestring)
"""
TEST_SCORE = "import rospy\n\ndef wait():\n    while True:\n\tprint('x')\n        break\n"


def fake_checkout(root: Path) -> Path:
    files = {
        "test_ariac/CMakeLists.txt": CMAKE,
        "test_ariac/package.xml": "<package/>",
        "test_ariac/api.test": "<launch/>",
        "test_ariac/api.yaml": "a: 1\n",
        "test_ariac/skipped.test": "<launch/>",
        "test_ariac/test_scoring/score.test": SCORE_TEST,
        "test_ariac/test_scoring/base.yaml": "b: 2\n",
        "test_ariac/checker": CHECKER,
        "test_ariac/test_score.py": TEST_SCORE,
        "ariac_example/package.xml": "<package/>",
        "ariac_example/src/ariac_example/ariac_example.py": "import tf2_ros\n",
        "ariac_example/src/ariac_example_node.cpp": "std::count_if(b, e, std::isfinite<float>);\n",
        "osrf_gear/config/sample_user_config.yaml": "{}\n",
    }
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return root


def test_the_rostests_are_the_uncommented_ones_in_order():
    assert layout.rostests(CMAKE) == ["api.test", "test_scoring/score.test"]


def test_the_layout_is_gears_install_tree_with_each_file_once(tmp_path):
    checkout = fake_checkout(tmp_path / "gear")
    src = tmp_path / "ws" / "src"
    tests, _ = gear_suite.lay_out(checkout, src)
    assert tests == ["api.test", "score.test"]
    package = src / "test_ariac"
    found = sorted(str(path.relative_to(package)) for path in package.rglob("*") if path.is_file())
    assert found == ["CMakeLists.txt", "package.xml", "test/api.test", "test/api.yaml", "test/base.yaml",
                     "test/checker", "test/score.test", "test/test_score.py"]
    assert os.access(package / "test" / "checker", os.X_OK)
    assert (src / "ariac_example" / "src" / "ariac_example" / "ariac_example.py").is_file()
    assert not (checkout / "test_ariac" / "test").exists(), "the checkout is left as it was"


def test_only_the_allowed_rewrites_are_made(tmp_path):
    checkout = fake_checkout(tmp_path / "gear")
    src = tmp_path / "ws" / "src"
    _, notes = gear_suite.lay_out(checkout, src)
    test_dir = src / "test_ariac" / "test"
    score = (test_dir / "score.test").read_text(encoding="utf-8")
    assert f"{checkout.resolve()}/osrf_gear/config/sample_user_config.yaml" in score
    assert "$(find test_ariac)/test/base.yaml" in score                       # left as GEAR wrote it
    checker = (test_dir / "checker").read_text(encoding="utf-8")
    assert "yaml.load(open(f), Loader=yaml.SafeLoader)" in checker
    assert "stderr=subprocess.PIPE, universal_newlines=True)" in checker
    assert "isinstance(out, str)" in checker
    fixed = (test_dir / "test_score.py").read_text(encoding="utf-8")
    assert "\t" not in fixed and "        print('x')\n        break" in fixed
    compile(fixed, "test_score.py", "exec")
    assert (test_dir / "api.test").read_text(encoding="utf-8") == "<launch/>"
    assert sorted(notes) == ["ariac_example/src/ariac_example_node.cpp: std::isfinite<float> as a lambda",
                             "test_ariac/test/checker: basestring as str",
                             "test_ariac/test/checker: subprocess output read as text",
                             "test_ariac/test/checker: yaml.load given a Loader",
                             "test_ariac/test/score.test: "
                             "$(find osrf_gear)/config/ -> the checkout's osrf_gear/config/",
                             "test_ariac/test/test_score.py: tabs mixed with spaces expanded"]


def test_a_loader_already_given_is_left_alone():
    text = "y = yaml.load(f, Loader=yaml.FullLoader)\n"
    assert layout.python3_fixes(text) == (text, [])


def test_the_debian_packages_are_those_of_gears_imports(tmp_path):
    checkout = fake_checkout(tmp_path / "gear")
    src = tmp_path / "ws" / "src"
    gear_suite.lay_out(checkout, src)
    modules = gear_suite.gear_imports(src)
    assert {"tf", "tf2_ros", "yaml", "rospy"} <= set(modules)
    assert layout.debian_packages(modules) == ["python3-tf", "python3-tf2-ros", "python3-yaml"]


FAILED = """... other output ...
[ROSTEST]-----------------------------------------------------------------------

[test_ariac.rosunit-test_scoring_perfect_shipment/test][FAILURE]---------------
Something went wrong in the scoring. Expected score of 15.0 but received: None
  File "/usr/lib/python3.11/unittest/case.py", line 57, in testPartExecutor
--------------------------------------------------------------------------------

SUMMARY
 * RESULT: FAIL
 * TESTS: 1
"""
PASSED = "SUMMARY\n * RESULT: SUCCESS\n * TESTS: 1\n"


def test_the_first_failure_line_is_the_assertions_message():
    assert gear_suite.first_failure_line(FAILED) == \
        "Something went wrong in the scoring. Expected score of 15.0 but received: None"
    assert gear_suite.first_failure_line("RLException: multiple files named [x.test]\n") == \
        "RLException: multiple files named [x.test]"


def test_a_configuration_gear_py_refused_is_the_first_failure():
    refused = "gear.py: error: configuration key 'models_to_spawn.x': unknown frame\n" + FAILED
    assert gear_suite.first_failure_line(refused) == \
        "gear.py: error: configuration key 'models_to_spawn.x': unknown frame"


def test_notes_of_the_same_change_are_one_line():
    notes = ["a.test: path -> checkout", "b.test: path -> checkout", "c.py: tabs"]
    assert gear_suite.summarize(notes) == ["2 files (a.test, ...): path -> checkout", "c.py: tabs"]


def test_a_pass_needs_exit_0_and_success():
    assert gear_suite.test_passed(0, PASSED)
    assert gear_suite.test_passed(0, "SUMMARY\n\x1b[32m * RESULT: SUCCESS\x1b[0m\n")      # coloured
    assert not gear_suite.test_passed(1, FAILED)
    assert not gear_suite.test_passed(0, "no summary at all")


def test_the_table_has_a_row_per_test_and_a_count():
    table = gear_suite.format_table([
        gear_suite.TestResult("ariac_rosapi.test", True),
        gear_suite.TestResult("sensors.test", False, "x" * 300),
    ]).splitlines()
    assert table[0].split() == ["test", "result", "first", "failure", "line"]
    assert table[2].split() == ["ariac_rosapi.test", "pass"]
    assert table[3].split()[:2] == ["sensors.test", "FAIL"] and table[3].endswith("...")
    assert len(table[3]) < 160
    assert table[-1] == "1 of 2 passed"
