"""The knowledge store and the PDDL layer: layered without import loops, one operator table.

Every import counts, also those under ``if TYPE_CHECKING:`` and inside functions: a loop hidden
behind one still makes the modules one unit a reader must take in at once.
"""
from __future__ import annotations

import ast
from pathlib import Path
from typing import Dict, List, Set

import pytest

from test_import_rules import imports_of

SRC = Path(__file__).resolve().parents[2] / "src"
PACKAGES = ("agile_cell.planning.knowledge", "agile_cell.planning.pddl")
OPERATORS_MODULE = "agile_cell.planning.pddl.operators"
#: operator spellings: a literal made mostly of three or more of them copies the operator table
OPERATOR_WORDS = {"+", "-", "*", "/", "<", "<=", "=", ">=", ">", "assign", "increase", "decrease",
                  "scale-up", "scale-down"}


def _modules() -> Dict[str, Path]:
    found: Dict[str, Path] = {}
    for package in PACKAGES:
        folder = SRC / Path(*package.split("."))
        for path in sorted(folder.glob("*.py")):
            name = package if path.stem == "__init__" else f"{package}.{path.stem}"
            found[name] = path
    return found


MODULES = _modules()


def _graph() -> Dict[str, Set[str]]:
    """Module -> the modules of PACKAGES it imports (packages' __init__ excluded: they only re-export)."""
    inner = {m for m in MODULES if m not in PACKAGES}
    return {module: {name for name in imports_of(path.read_text(), module) if name in inner and name != module}
            for module, path in MODULES.items() if module in inner}


def _cycle(graph: Dict[str, Set[str]]) -> List[str]:
    """One import loop of ``graph`` (a list of modules, first == last), or [] when there is none."""
    state: Dict[str, int] = {}  # 1: on the current path, 2: done
    path: List[str] = []

    def visit(module: str) -> List[str]:
        state[module] = 1
        path.append(module)
        for target in sorted(graph.get(module, ())):
            if state.get(target) == 1:
                return path[path.index(target):] + [target]
            if target not in state:
                found = visit(target)
                if found:
                    return found
        path.pop()
        state[module] = 2
        return []

    for module in sorted(graph):
        if module not in state:
            found = visit(module)
            if found:
                return found
    return []


def test_the_modules_are_found():
    assert "agile_cell.planning.knowledge.store" in MODULES
    assert OPERATORS_MODULE in MODULES


def test_no_import_loop_in_the_knowledge_store_and_the_pddl_layer():
    loop = _cycle(_graph())
    assert not loop, "import loop: " + " -> ".join(loop)


def test_the_loop_finder_finds_a_loop():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) == []


def test_the_pddl_layer_knows_nothing_of_the_knowledge_store():
    for module, path in MODULES.items():
        if module.startswith("agile_cell.planning.pddl"):
            wrong = sorted(n for n in imports_of(path.read_text(), module)
                           if n.startswith("agile_cell.planning.knowledge"))
            assert not wrong, f"{module} imports {wrong}"


def _operator_literals(path: Path) -> List[int]:
    """Lines of tuple/list/set literals and dict keys made (mostly) of three or more operators."""
    lines = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
            elements = node.elts
        elif isinstance(node, ast.Dict):
            elements = [k for k in node.keys if k is not None]
        else:
            continue
        words = {e.value for e in elements if isinstance(e, ast.Constant) and isinstance(e.value, str)}
        operators = words & OPERATOR_WORDS
        if len(operators) >= 3 and len(operators) * 2 > len(words):
            lines.append(node.lineno)
    return lines


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m != OPERATORS_MODULE))
def test_operator_tables_live_in_pddl_operators_only(module):
    assert not _operator_literals(MODULES[module]), (
        f"{module} spells an operator table at lines {_operator_literals(MODULES[module])}; "
        f"use {OPERATORS_MODULE}")
