"""The import rules of the package layout (README "Layout"), checked on the source text.

Every ``import``/``from ... import`` anywhere in a module counts, also inside functions.
"""
from __future__ import annotations

import ast
import os
import re
from typing import Dict, FrozenSet, Iterator, List, Set, Tuple

import pytest

SRC = os.path.join(os.path.dirname(__file__), "..", "..", "src")
PACKAGE = "agile_cell"

# (subpackage prefix, forbidden module prefixes, why)
RULES: Tuple[Tuple[str, Tuple[str, ...], str], ...] = (
    ("agile_cell.cell", ("agile_cell.sim", "agile_cell.kinematics", "agile_cell.actions", "agile_cell.gear",
                         "agile_cell.planning", "agile_cell.viz", "agile_cell.msg", "agile_cell.srv",
                         "osrf_gear", "rosplan_knowledge_msgs", "rosplan_dispatch_msgs", "agile_cell.dependencies", "rospy", "pybullet", "numpy"),
     "the cell description is at the bottom: plain python only"),
    ("agile_cell.kinematics", ("agile_cell.sim", "agile_cell.actions", "agile_cell.gear", "agile_cell.planning",
                               "agile_cell.viz", "agile_cell.msg", "agile_cell.srv", "osrf_gear",
                               "rosplan_knowledge_msgs", "rosplan_dispatch_msgs", "rospy", "pybullet"),
     "kinematics depends only on the cell description (and numpy)"),
    ("agile_cell.sim", ("rospy", "agile_cell.gear", "agile_cell.planning", "agile_cell.actions",
                        "agile_cell.kinematics", "agile_cell.viz", "agile_cell.msg", "agile_cell.srv",
                        "osrf_gear", "rosplan_knowledge_msgs", "rosplan_dispatch_msgs"),
     "the simulator is plain python over PyBullet"),
    ("agile_cell.planning", ("agile_cell.sim", "agile_cell.gear", "agile_cell.actions", "agile_cell.kinematics",
                             "agile_cell.viz", "agile_cell.cell", "agile_cell.domains"),
     "the planning system knows nothing of this cell"),
    ("agile_cell.domains", ("rospy", "agile_cell.sim", "agile_cell.gear", "agile_cell.actions", "agile_cell.kinematics",
                            "agile_cell.viz", "agile_cell.cell", "agile_cell.msg", "agile_cell.srv", "osrf_gear",
                            "rosplan_knowledge_msgs", "rosplan_dispatch_msgs", "agile_cell.planning.ros"),
     "the cell's planning models build on the planning core alone, as plain python"),
    ("agile_cell.actions.interfaces", ("agile_cell.sim", "agile_cell.gear"),
     "action interfaces drive the cell through its ROS interface only"),
    ("agile_cell.actions.population", ("agile_cell.sim", "agile_cell.gear"),
     "population senses the cell through its ROS interface only"),
    ("agile_cell.actions.demo", ("agile_cell.sim", "agile_cell.gear", "agile_cell.kinematics"),
     "the demo supervisor watches topics, it drives nothing"),
    ("agile_cell.viz", ("agile_cell.sim", "agile_cell.gear", "agile_cell.actions", "agile_cell.kinematics"),
     "pictures are drawn from plans and the cell description"),
)
# Pure cores that plain pytest runs without a ROS master.
ROS_FREE: Tuple[str, ...] = ("agile_cell.cell", "agile_cell.kinematics", "agile_cell.sim", "agile_cell.domains")
NODE_MODULE_SUFFIX = "_node"
#: the generic planning core, and the domains whose operators it must not name
GENERIC_PLANNING = "agile_cell.planning"
CELL_DOMAINS = (os.path.join(SRC, "..", "pddl", "domain.pddl"), os.path.join(SRC, "..", "pddl", "paper", "domain.pddl"))


def _modules() -> Iterator[Tuple[str, str]]:
    root = os.path.join(SRC, PACKAGE)
    for folder, _dirs, files in os.walk(root):
        for name in sorted(files):
            if not name.endswith(".py"):
                continue
            path = os.path.join(folder, name)
            relative = os.path.relpath(path, SRC)[:-3].replace(os.sep, ".")
            module = relative[:-len(".__init__")] if relative.endswith(".__init__") else relative
            yield module, path


def imports_of(source: str, module: str) -> Set[str]:
    """Every module ``source`` (the text of ``module``) imports, resolved to absolute names."""
    found: Set[str] = set()
    package_parts = module.split(".")
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(package_parts[:len(package_parts) - node.level])
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module or ""
            found.add(target)
            found.update(f"{target}.{alias.name}" for alias in node.names)
    return found


def _matches(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def violations(module: str, imported: Set[str]) -> List[str]:
    """``module imports X (why)`` for every import a rule forbids."""
    found = []
    for owner, forbidden, why in RULES:
        if not _matches(module, owner):
            continue
        for name in sorted(imported):
            if any(_matches(name, prefix) for prefix in forbidden) and not _matches(name, owner):
                found.append(f"{module} imports {name} ({why})")
    return found


def _all_imports() -> Dict[str, Set[str]]:
    result = {}
    for module, path in _modules():
        with open(path, encoding="utf-8") as handle:
            result[module] = imports_of(handle.read(), module)
    return result


def test_every_module_keeps_the_import_rules():
    problems = [line for module, imported in _all_imports().items() for line in violations(module, imported)]
    assert problems == []


def test_the_rules_catch_a_forbidden_import():
    assert violations("agile_cell.sim.cell", {"agile_cell.actions.naming"})
    assert violations("agile_cell.cell.layout", {"agile_cell.sim.world"})
    assert violations("agile_cell.planning.dispatch", {"agile_cell.kinematics.motion"})
    assert violations("agile_cell.planning.planner.anytime", {"agile_cell.domains.order_search"})
    assert violations("agile_cell.domains.order_search", {"rospy"})
    assert not violations("agile_cell.domains.order_search", {"agile_cell.planning.planner.repair"})
    assert not violations("agile_cell.kinematics.motion", {"agile_cell.cell.layout", "numpy"})


def test_pure_cores_import_no_rospy_even_indirectly():
    imports = _all_imports()
    for module, imported in imports.items():
        if any(_matches(module, core) for core in ROS_FREE):
            assert not any(_matches(name, "rospy") for name in imported), module


def _is_package(module: str) -> bool:
    return os.path.isdir(os.path.join(SRC, *module.split(".")))


def test_no_import_loop_between_subpackages():
    graph: Dict[str, Set[str]] = {}
    for module, imported in _all_imports().items():
        if module.count(".") < 1:
            continue
        owner = ".".join(module.split(".")[:2])
        for name in imported:
            if not name.startswith(PACKAGE + ".") or name.count(".") < 1:
                continue
            target = ".".join(name.split(".")[:2])
            if target != owner and _is_package(target):
                graph.setdefault(owner, set()).add(target)
    order: List[str] = []
    state: Dict[str, int] = {}

    def visit(node: str, path: Tuple[str, ...]) -> None:
        if state.get(node) == 2:
            return
        if state.get(node) == 1:
            pytest.fail("import loop: " + " -> ".join(path[path.index(node):] + (node,)))
        state[node] = 1
        for target in sorted(graph.get(node, ())):
            visit(target, path + (node,))
        state[node] = 2
        order.append(node)

    for node in sorted(graph):
        visit(node, ())
    assert "agile_cell.cell" not in graph


def _node_module_of(name: str) -> str:
    """The ``*_node`` module ``name`` is or lies in ('' if none)."""
    parts = name.split(".")
    if parts[0] != PACKAGE:
        return ""
    for index, part in enumerate(parts):
        if part.endswith(NODE_MODULE_SUFFIX):
            return ".".join(parts[:index + 1])
    return ""


def test_no_node_module_imports_another_node_module():
    for module, imported in _all_imports().items():
        others = sorted({node for node in map(_node_module_of, imported) if node and node != module})
        assert others == [], f"{module} imports node modules {others}"


def cell_operators() -> FrozenSet[str]:
    """The operator names of the cell's and the seed paper's domains, read from their PDDL files."""
    names: Set[str] = set()
    for path in CELL_DOMAINS:
        with open(path, encoding="utf-8") as handle:
            names.update(re.findall(r"\(:durative-action\s+([^\s()]+)", handle.read().lower()))
    return frozenset(names)


def operator_literals(source: str, operators: FrozenSet[str]) -> List[Tuple[int, str]]:
    """(line, operator) for every string literal of ``source`` (docstrings too) that names one of
    ``operators`` as a whole word (``rosplan_interface_ur_pick`` does not name ``ur_pick``)."""
    word = re.compile(r"(?<![A-Za-z0-9_])(" + "|".join(sorted(map(re.escape, operators))) + r")(?![A-Za-z0-9_])",
                      re.IGNORECASE)
    return sorted({(node.lineno, match.lower()) for node in ast.walk(ast.parse(source))
                   if isinstance(node, ast.Constant) and isinstance(node.value, str)
                   for match in word.findall(node.value)})


def test_the_cells_operators_are_read_from_its_domains():
    operators = cell_operators()
    assert {"ur_pick", "ur_place", "ur_move", "shippingbox_move", "ship_box", "qc_check"} <= operators


def test_the_planning_core_names_no_cell_operator():
    """The generic core knows no domain by its operators: a string naming one (a docstring example
    too) is coupling the import rules above cannot see. This cell's models live in agile_cell.domains."""
    operators = cell_operators()
    found = []
    for module, path in _modules():
        if _matches(module, GENERIC_PLANNING):
            with open(path, encoding="utf-8") as handle:
                found += [f"{module}:{line} names {name}" for line, name in operator_literals(handle.read(), operators)]
    assert found == []


def test_the_operator_rule_catches_a_literal_and_a_docstring():
    operators = frozenset({"ur_pick", "ship_box"})
    assert operator_literals('"""Picks (``UR_Pick``)."""\nx = {"ship_box"}', operators) == [(1, "ur_pick"), (2, "ship_box")]
    assert operator_literals('x = "rosplan_interface_ur_pick"  # ur_pick', operators) == []

