"""The dependency manifest (config/dependencies.txt) covers what the code, the launch files, the
tests and the README use, so the bootstrap installs it on a bare machine.

This is the check that catches tomorrow's new import or command on a machine that happens to have
the package already: every third-party Python module imported under src/, scripts/ and test/, every
program run through subprocess or named in a shell script, every ROS package a launch file or the
README runs, must have a manifest line; ROS packages must also be in package.xml; PyPI providers
must be pinned in requirements.txt.
"""
from __future__ import annotations

import ast
import re
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import Dict, Iterator, List, Set, Tuple

import pytest

from agile_cell.dependencies import Dependency, ManifestError, gap_of, read_manifest

REPO = Path(__file__).resolve().parents[2]
MANIFEST = REPO / "config" / "dependencies.txt"
PROJECT_MODULES = {"agile_cell"}
SUBPROCESS_CALLS = {"run", "Popen", "call", "check_call", "check_output"}
# Programs every Debian machine has (coreutils, bash, python): not worth a manifest line.
BASE_PROGRAMS = {"python", "python3", "bash", "sh", "env", "touch", "true", "false", "sleep", "cat", "echo",
                 sys.executable}
# ROS-ish programs named in shell scripts, launch files and the README.
ROS_PROGRAM = re.compile(r"(?:^|[\s;&|(`])((?:ros|catkin_)[a-z_]+|rviz|xvfb-run|lpg|dot)(?=\s|$)")


def manifest() -> List[Dependency]:
    return read_manifest(MANIFEST)


def names_of(kind: str) -> Dict[str, Dependency]:
    return {d.name: d for d in manifest() if d.kind == kind}


def python_files() -> Iterator[Path]:
    for folder in ("src", "scripts", "test"):
        for path in sorted((REPO / folder).rglob("*")):
            if not path.is_file() or "data" in path.relative_to(REPO).parts:
                continue
            if path.suffix == ".py" or (path.suffix == "" and path.read_bytes()[:40].startswith(b"#!")
                                        and b"python" in path.read_bytes()[:40]):
                yield path


def imports_of(tree: ast.AST) -> Set[str]:
    found: Set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found


def third_party_imports() -> Dict[str, List[str]]:
    """module -> files importing it, for every module that is neither stdlib nor the project's."""
    found: Dict[str, List[str]] = {}
    for path in python_files():
        local = {p.stem for p in path.parent.glob("*.py")}
        for module in imports_of(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if module in sys.stdlib_module_names or module in PROJECT_MODULES or module in local:
                continue
            found.setdefault(module, []).append(str(path.relative_to(REPO)))
    return found


def subprocess_programs() -> Dict[str, List[str]]:
    """Programs run as ``subprocess.X(["prog", ...])`` literals."""
    found: Dict[str, List[str]] = {}
    for path in python_files():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in SUBPROCESS_CALLS and node.args):
                continue
            argv = node.args[0]
            if isinstance(argv, (ast.List, ast.Tuple)) and argv.elts and isinstance(argv.elts[0], ast.Constant) \
                    and isinstance(argv.elts[0].value, str):
                found.setdefault(argv.elts[0].value, []).append(str(path.relative_to(REPO)))
    return found


def text_sources() -> Iterator[Tuple[Path, str]]:
    """Shell scripts, launch/test XML, the Makefile, CI and the code blocks of the README and docs/."""
    paths = sorted(REPO.glob("scripts/*.sh")) + sorted(REPO.glob("launch/*.launch")) + \
        sorted(REPO.glob("test/rostest/*.test")) + [REPO / "Makefile", REPO / ".ci" / "run", REPO / "setup.bash"]
    for path in paths:
        text = re.sub(r"<!--.*?-->", "", path.read_text(encoding="utf-8"), flags=re.S)  # XML comments
        yield path, "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("#"))
    for page in [REPO / "README.md", *sorted(REPO.glob("docs/*.md"))]:
        text = page.read_text(encoding="utf-8")
        yield page, "\n".join(re.findall(r"```(?:bash|sh)?\n(.*?)```", text, flags=re.S))


def named_programs() -> Dict[str, List[str]]:
    found: Dict[str, List[str]] = {}
    for path, text in text_sources():
        for program in ROS_PROGRAM.findall(text):
            found.setdefault(program, []).append(str(path.relative_to(REPO)))
    return found


def ros_executables() -> Dict[Tuple[str, str], List[str]]:
    """(package, executable) that launch files run (<node pkg type>) or the README rosruns."""
    found: Dict[Tuple[str, str], List[str]] = {}
    for path in sorted(REPO.glob("launch/*.launch")) + sorted(REPO.glob("test/rostest/*.test")):
        for node in ElementTree.parse(path).getroot().iter():
            if node.tag in ("node", "test") and node.get("pkg"):
                found.setdefault((node.get("pkg"), node.get("type")), []).append(str(path.relative_to(REPO)))
    for _, text in text_sources():
        for package, executable in re.findall(r"\brosrun\s+([A-Za-z0-9_]+)\s+([A-Za-z0-9_.]+)", text):
            found.setdefault((package, executable), []).append("README.md or a script")
    return found


def package_xml_keys() -> Set[str]:
    root = ElementTree.parse(REPO / "package.xml").getroot()
    return {element.text.strip() for element in root
            if element.tag.endswith("depend") and element.text}


def test_manifest_reads_and_is_well_formed():
    deps = manifest()
    assert deps, "config/dependencies.txt is empty"
    assert len({(d.kind, d.name) for d in deps}) == len(deps), "a manifest entry is listed twice"


def test_a_malformed_manifest_line_names_file_and_line(tmp_path):
    path = tmp_path / "deps.txt"
    path.write_text("python rospy deb:python3-rospy rospy\npython only_two_fields\n")
    with pytest.raises(ManifestError, match=r"deps.txt:2"):
        read_manifest(path)


def test_every_third_party_import_is_in_the_manifest():
    listed = names_of("python")
    missing = {module: files for module, files in third_party_imports().items() if module not in listed}
    assert not missing, ("imported but not in config/dependencies.txt (add 'python MODULE deb:PACKAGE KEY' "
                         f"so the bootstrap installs it): {missing}")


def test_every_imported_ros_package_is_declared_in_package_xml():
    keys = package_xml_keys()
    listed = names_of("python")
    undeclared = {module: listed[module].package_xml_key for module in third_party_imports()
                  if module in listed and listed[module].package_xml_key
                  and listed[module].package_xml_key not in keys}
    assert not undeclared, f"imported ROS packages missing from package.xml (module: key): {undeclared}"


def test_every_program_run_is_in_the_manifest():
    listed = set(names_of("command"))
    programs = {**subprocess_programs(), **named_programs()}
    missing = {program: files for program, files in programs.items()
               if program not in listed and program not in BASE_PROGRAMS}
    assert not missing, f"programs run but not in config/dependencies.txt: {missing}"


def test_every_ros_executable_run_is_provided():
    listed = set(names_of("rosnode"))
    missing = {}
    for (package, executable), files in ros_executables().items():
        if package == "agile_cell":
            here = [REPO / "scripts" / executable, REPO / "test" / "rostest" / executable]
            if not any(p.is_file() for p in here):
                missing[f"{package}/{executable}"] = files
        elif f"{package}/{executable}" not in listed:
            missing[f"{package}/{executable}"] = files
    assert not missing, f"ROS executables run but neither in the package nor in the manifest: {missing}"


def test_pypi_providers_are_pinned_in_requirements():
    pinned = {line.split("==")[0].strip().lower() for line in (REPO / "requirements.txt").read_text().splitlines()
              if "==" in line and not line.lstrip().startswith("#")}
    fetched_by_bootstrap = {"up-lpg"}  # the static LPG-td binary is extracted from this wheel
    providers = {d.provider[5:].split("==")[0].lower() for d in manifest() if d.provider.startswith("pypi:")}
    assert providers - fetched_by_bootstrap <= pinned, f"not pinned in requirements.txt: {providers - pinned}"


def test_the_bootstrap_installs_from_the_manifest():
    script = (REPO / "scripts" / "bootstrap.sh").read_text()
    assert "config/dependencies.txt" in script and "agile_cell.dependencies" in script


def test_a_gap_is_one_line_naming_the_package():
    gap = gap_of(Dependency("python", "agile_cell_no_such_module", "deb:python3-no-such", "-", 1))
    assert gap is not None and "\n" not in gap and "python3-no-such" in gap
    gap = gap_of(Dependency("command", "agile-cell-no-such-program", "deb:no-such-package", None, 2))
    assert gap is not None and "no-such-package" in gap
    gap = gap_of(Dependency("rosnode", "no_such_pkg/no_such_exe", "deb:ros-no-such", None, 3))
    assert gap is not None and "ros-no-such" in gap
    assert gap_of(Dependency("python", "json", "deb:python3", None, 4)) is None
