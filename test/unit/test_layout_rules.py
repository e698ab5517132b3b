"""The layout rules, checked on the source text: one name per node, one rostest wait, small files,
no project history in the code."""
from __future__ import annotations

import ast
import re
from pathlib import Path
from typing import Dict, List, Tuple

import pytest

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src"
MAX_LINES = 600
#: a node module only wires ROS to pure code, so it stays short
MAX_NODE_MODULE_LINES = 300
#: history belongs in CHANGELOG.md and commit messages; a comment says why the code is as it is
HISTORY = re.compile(r"\bissue [0-9]+|\bas before\b", re.I)
ROSPLAN_PREFIX = "rosplan_"   # ROSPlan's nodes keep ROSPlan's names: script X runs node rosplan_X
#: rostest nodes written as outside clients would be (no project code, not even the test helpers), and why
STANDALONE_CLIENTS = {"test_ariac_client.py": "an ARIAC 2018 team's client: rospy and ARIAC's messages only"}
#: nodes whose name is computed, and why
COMPUTED_NODE_NAMES = {"simulated_action": "rosplan_interface_<action> per operator, ROSPlan's name"}


def _node_scripts() -> List[Tuple[str, str]]:
    """(script name, module) of every script that runs a ``*_node`` module's main."""
    found = []
    for script in sorted((ROOT / "scripts").iterdir()):
        if script.suffix == ".sh":
            continue
        match = re.search(r"^from (agile_cell\.[\w.]+_node) import main$", script.read_text(), re.M)
        if match:
            found.append((script.name, match.group(1)))
    return found


def _camel(name: str) -> str:
    return "".join(part.capitalize() for part in name.split("_"))


def _init_node_name(tree: ast.Module) -> object:
    """The first argument of ``init_rospy`` (agile_cell.node_init: ``rospy.init_node``) in ``main``: a
    string, or None when it is computed."""
    constants: Dict[str, str] = {t.id: n.value.value for n in tree.body if isinstance(n, ast.Assign)
                                 and isinstance(n.value, ast.Constant) for t in n.targets if isinstance(t, ast.Name)}
    for node in ast.walk(tree):
        called = getattr(node, "func", None)
        if isinstance(node, ast.Call) and getattr(called, "id", getattr(called, "attr", "")) == "init_rospy" \
                and node.args:
            argument = node.args[0]
            if isinstance(argument, ast.Constant):
                return argument.value
            if isinstance(argument, ast.Name):
                return constants.get(argument.id)
            return None
    raise AssertionError("no init_rospy call")


def test_every_node_module_has_its_script():
    modules = {module for _, module in _node_scripts()}
    on_disk = {".".join(path.relative_to(SRC).with_suffix("").parts) for path in SRC.rglob("*_node.py")}
    assert on_disk == modules


@pytest.mark.parametrize("script, module", _node_scripts())
def test_script_node_module_and_class_share_one_name(script, module):
    name = module.rsplit(".", 1)[1][:-len("_node")]
    assert script == name, f"scripts/{script} runs {module}: the script should be named {name}"
    tree = ast.parse((SRC / Path(*module.split("."))).with_suffix(".py").read_text())
    classes = {node.name for node in tree.body if isinstance(node, ast.ClassDef)}
    assert _camel(name) + "Node" in classes, f"{module} has no class {_camel(name)}Node"
    node_name = _init_node_name(tree)
    if node_name is None:
        assert name in COMPUTED_NODE_NAMES, f"{module}: computed node name"
    else:
        assert node_name in (name, ROSPLAN_PREFIX + name), f"{module} runs node {node_name!r}, not {name!r}"


def test_launch_files_name_nodes_after_their_script():
    for path in sorted(ROOT.glob("launch/**/*.launch")) + sorted(ROOT.glob("test/rostest/*.test")):
        for name, node_type in re.findall(r'<node\b[^>]*?\bname="([^"]+)"[^>]*?\btype="([^"]+)"', path.read_text()):
            if "$(" in name or not (ROOT / "scripts" / node_type).exists():
                continue
            assert name in (node_type, ROSPLAN_PREFIX + node_type), f"{path.name}: node {name} runs {node_type}"


def test_rostests_share_one_wait_for():
    own = {"rostest_support.py", *STANDALONE_CLIENTS}
    copies = [path.name for path in sorted((ROOT / "test" / "rostest").glob("*.py"))
              if path.name not in own and re.search(r"^\s*def wait_for\(", path.read_text(), re.M)]
    assert copies == []


def test_no_source_file_is_over_600_lines():
    long_files = [f"{path.relative_to(ROOT)}: {count} lines" for path in sorted(SRC.rglob("*.py"))
                  if (count := len(path.read_text().splitlines())) > MAX_LINES]
    assert long_files == []


def test_node_modules_only_wire():
    long_nodes = [f"{path.relative_to(ROOT)}: {count} lines" for path in sorted(SRC.rglob("*_node.py"))
                  if (count := len(path.read_text().splitlines())) > MAX_NODE_MODULE_LINES]
    assert long_nodes == []


def test_code_carries_no_project_history():
    folders = [SRC, ROOT / "scripts", ROOT / "test", ROOT / "launch"]
    found = [f"{path.relative_to(ROOT)}:{number}: {line.strip()}"
             for folder in folders for path in sorted(folder.rglob("*")) if path.is_file()
             and path.suffix in ("", ".py", ".sh", ".launch", ".test")
             for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1)
             if HISTORY.search(line)]
    assert found == []
