"""What ``scripts/run_gear_suite`` takes from a GEAR checkout and how it lays it out (pure python).

GEAR's ``test_ariac`` runs from its install tree: its ``CMakeLists.txt`` installs the rostests,
their trial files and their test programs flat into ``share/test_ariac/test``, which is what
``$(find test_ariac)/test/...`` in the ``.test`` files points at. The scratch package made here
is that install tree in a source space: ``package.xml`` and ``CMakeLists.txt`` as they are, and
``test/`` holding every file of the install rules (each once, so roslaunch finds one program of
a name). ``ariac_example`` is copied as it is.

The only changes to GEAR's files are the ones the suite allows:

* ``$(find osrf_gear)/config/`` in the ``.test`` files points at the checkout's own
  ``osrf_gear/config/`` (GEAR's trial files stay in the user's checkout);
* Python 2 leftovers that stop a script from running under Python 3: indentation that mixes
  tabs and spaces (expanded as Python 2 read it, to the next multiple of 8) and ``yaml.load``
  without a ``Loader`` (PyYAML 6 requires one; ``SafeLoader`` reads what the files hold);
  ``basestring`` (2to3's fixer: ``str``); and a ``subprocess.Popen`` whose piped output the
  script splits as text (``universal_newlines=True``: Python 2's ``str`` was bytes);
* in the C++ example node (not a test), ``std::isfinite<float>`` passed as a predicate becomes a
  lambda: the C++ library of GCC 11 and later overloads ``std::isfinite``, so the explicit
  instantiation names no function and the file does not compile.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Dict, List, Sequence, Tuple

TEST_PACKAGE = "test_ariac"
EXAMPLE_PACKAGE = "ariac_example"
SHARE_DESTINATION = "${CATKIN_PACKAGE_SHARE_DESTINATION}"
OSRF_GEAR_CONFIG = "$(find osrf_gear)/config/"

#: Python module a GEAR script imports -> the Debian package that provides it
MODULE_PACKAGES: Dict[str, str] = {
    "tf": "python3-tf",
    "tf2_geometry_msgs": "python3-tf2-geometry-msgs",
    "tf2_py": "python3-tf2",
    "tf2_ros": "python3-tf2-ros",
    "rostest": "python3-rostest",
    "yaml": "python3-yaml",
}

_COMMENT_RE = re.compile(r"#[^\n]*")
_BLOCK_RE = re.compile(r"\b(set|install)\s*\(([^)]*)\)", re.IGNORECASE)
_YAML_LOAD_RE = re.compile(r"\byaml\.load\(([^()]*(?:\([^()]*\)[^()]*)*)\)")
_BASESTRING_RE = re.compile(r"\bbasestring\b")
_POPEN_PIPE_RE = re.compile(r"\bsubprocess\.Popen\(([^()]*stdout=subprocess\.PIPE[^()]*)\)")
_IMPORT_RE = re.compile(r"^\s*(?:import\s+([\w.]+)|from\s+([\w.]+)\s+import)", re.MULTILINE)


@dataclass(frozen=True)
class Placement:
    """One file of the scratch package: ``source`` (relative to the GEAR package) -> ``target``."""

    source: str
    target: str
    executable: bool = False


def _blocks(cmake_text: str) -> List[Tuple[str, List[str]]]:
    text = _COMMENT_RE.sub("", cmake_text)
    return [(match.group(1).lower(), match.group(2).split()) for match in _BLOCK_RE.finditer(text)]


def rostests(cmake_text: str) -> List[str]:
    """The rostests of ``set(rostests ...)`` in test_ariac's CMakeLists.txt, in order (a
    commented-out line is not one)."""
    for command, words in _blocks(cmake_text):
        if command == "set" and words and words[0] == "rostests":
            return words[1:]
    return []


def install_layout(cmake_text: str) -> List[Placement]:
    """Every file test_ariac's install rules put under its share directory, as placements in
    the scratch package (``${rostests}`` expanded; a file listed twice placed once)."""
    tests = rostests(cmake_text)
    placements: Dict[str, Placement] = {}
    for command, words in _blocks(cmake_text):
        if command != "install" or not words or words[0] not in ("FILES", "PROGRAMS"):
            continue
        if "DESTINATION" not in words:
            continue
        where = words.index("DESTINATION")
        destination = words[where + 1] if where + 1 < len(words) else ""
        if not destination.startswith(SHARE_DESTINATION):
            continue
        folder = destination[len(SHARE_DESTINATION):].strip("/")
        sources: List[str] = []
        for word in words[1:where]:
            sources.extend(tests if word == "${rostests}" else [word])
        for source in sources:
            target = "/".join(part for part in (folder, source.rsplit("/", 1)[-1]) if part)
            placements.setdefault(target, Placement(source, target, words[0] == "PROGRAMS"))
    return list(placements.values())


def test_name(rostest: str) -> str:
    """``test_scoring/ariac_scoring_x.test`` -> ``ariac_scoring_x.test`` (its installed name)."""
    return rostest.rsplit("/", 1)[-1]


def point_config_at_checkout(launch_text: str, config_dir: str) -> Tuple[str, int]:
    """``$(find osrf_gear)/config/`` -> ``config_dir/`` (the checkout's); the text and the count."""
    target = config_dir.rstrip("/") + "/"
    return launch_text.replace(OSRF_GEAR_CONFIG, target), launch_text.count(OSRF_GEAR_CONFIG)


def _expand_indent(line: str) -> str:
    body = line.lstrip(" \t")
    return line[:len(line) - len(body)].expandtabs(8) + body


def python3_fixes(source: str) -> Tuple[str, List[str]]:
    """The mechanical Python 2 -> 3 fixes of one script; the text and what was fixed."""
    fixes: List[str] = []
    lines = source.splitlines(keepends=True)
    indents = [line[:len(line) - len(line.lstrip(" \t"))] for line in lines if line.strip()]
    if any("\t" in indent for indent in indents) and any(" " in indent for indent in indents):
        lines = [_expand_indent(line) for line in lines]
        fixes.append("tabs mixed with spaces expanded")
    text = "".join(lines)

    def add_loader(match: "re.Match[str]") -> str:
        arguments = match.group(1)
        if "Loader" in arguments:
            return match.group(0)
        return f"yaml.load({arguments}, Loader=yaml.SafeLoader)"

    def as_text(match: "re.Match[str]") -> str:
        arguments = match.group(1)
        if "universal_newlines" in arguments or "text=" in arguments:
            return match.group(0)
        return f"subprocess.Popen({arguments}, universal_newlines=True)"

    for pattern, replace, fix in ((_YAML_LOAD_RE, add_loader, "yaml.load given a Loader"),
                                  (_BASESTRING_RE, lambda _match: "str", "basestring as str"),
                                  (_POPEN_PIPE_RE, as_text, "subprocess output read as text")):
        fixed = pattern.sub(replace, text)
        if fixed != text:
            fixes.append(fix)
            text = fixed
    return text, fixes


def cpp_fixes(source: str) -> Tuple[str, List[str]]:
    """The mechanical fixes that let GEAR's C++ example node compile with today's GCC."""
    fixed = source.replace("std::isfinite<float>", "[](float value) { return std::isfinite(value); }")
    return fixed, (["std::isfinite<float> as a lambda"] if fixed != source else [])


def is_python(name: str, text: str) -> bool:
    """A Python script: ``.py``, or a program whose first line names python."""
    first = text.split("\n", 1)[0]
    return name.endswith(".py") or (first.startswith("#!") and "python" in first)


def imported_modules(sources: Sequence[str]) -> List[str]:
    """The top-level modules the sources import, sorted."""
    names = set()
    for text in sources:
        for match in _IMPORT_RE.finditer(text):
            names.add((match.group(1) or match.group(2)).split(".")[0])
    return sorted(names)


def debian_packages(modules: Sequence[str]) -> List[str]:
    """The Debian packages that provide the known modules among ``modules``, sorted."""
    return sorted({MODULE_PACKAGES[name] for name in modules if name in MODULE_PACKAGES})
