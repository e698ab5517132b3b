"""The README's and docs/'s commands are real and their links lead somewhere.

Every ``roslaunch agile_cell X.launch a:=v`` names a launch file that declares those args, every
``rosrun agile_cell X`` is a script that answers ``--help``, every ``make X`` is a Makefile target,
every ``python -m agile_cell.X`` is a module of src/;
every relative link resolves (to a file, and to a heading when it has an anchor); the README stays
short and no page points at an issue number. (The programs themselves are proven by the
bootstrap's final check and test_dependencies; the ROSPlan tutorial's service calls run in
test/rostest/planning_cli.test.)
"""
from __future__ import annotations

import re
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import List, Set, Tuple

import pytest

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
MAX_README_WORDS = 1500
#: the pages whose commands and links are checked
PAGES: Tuple[Path, ...] = (README, REPO / "CHANGELOG.md", *sorted((REPO / "docs").glob("*.md")))
#: other READMEs of the tree: their links are checked too
OTHER_READMES: Tuple[Path, ...] = (REPO / "config" / "trials" / "README.md", REPO / "pddl" / "paper" / "README.md")


def _name(page: Path) -> str:
    return str(page.relative_to(REPO))


def _commands(text: str) -> List[str]:
    """Command lines of a page (code blocks and inline code), continuation lines joined."""
    blocks = "\n".join(re.findall(r"```(?:bash|sh)?\n(.*?)```", text, flags=re.S)).replace("\\\n", " ")
    lines = [line.split("#")[0].strip() for line in blocks.splitlines()]
    inline = re.findall(r"`((?:make|rosrun|roslaunch|python -m) [^`]+)`", text)
    return [line for line in lines + inline if line]


def _all_commands() -> List[Tuple[str, str]]:
    """(page, command line) of every page."""
    return [(_name(page), line) for page in PAGES for line in _commands(page.read_text(encoding="utf-8"))]


def _launches() -> List[Tuple[str, str, List[str]]]:
    found = []
    for page, line in _all_commands():
        match = re.match(r"roslaunch agile_cell (\S+\.launch)(.*)", line)
        if match:
            found.append((page, match.group(1), re.findall(r"([A-Za-z_]+):=", match.group(2))))
    return found


def _rosruns() -> List[str]:
    return sorted({m for _, line in _all_commands() for m in re.findall(r"rosrun agile_cell (\w+)", line)})


def test_the_readme_has_commands():
    readme = _commands(README.read_text(encoding="utf-8"))
    assert any(c.startswith("make demo") for c in readme) and any(c.startswith("make test") for c in readme)
    assert _launches() and _rosruns()


@pytest.mark.parametrize("page, launch, args", _launches(),
                         ids=[f"{p}:{n}:{'+'.join(a)}" for p, n, a in _launches()])
def test_launch_commands_name_declared_args(page, launch, args):
    path = REPO / "launch" / launch
    assert path.is_file(), f"{page} runs {launch}, which is not in launch/"
    declared = {arg.get("name") for arg in ElementTree.parse(path).getroot().iter("arg")}
    assert set(args) <= declared, f"{page}: {launch} does not declare {set(args) - declared}"


@pytest.mark.parametrize("script", _rosruns())
def test_rosrun_scripts_answer_help(script):
    path = REPO / "scripts" / script
    assert path.is_file(), f"a page rosruns {script}, which is not in scripts/"
    done = subprocess.run([sys.executable, str(path), "--help"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "usage" in done.stdout.lower(), done.stderr[-2000:]


def _python_modules() -> List[str]:
    return sorted({m for _, line in _all_commands() for m in re.findall(r"python -m (agile_cell[\w.]*)", line)})


@pytest.mark.parametrize("module", _python_modules())
def test_python_m_commands_name_modules_that_exist(module):
    path = REPO / "src" / Path(*module.split("."))
    assert path.with_suffix(".py").is_file() or (path / "__main__.py").is_file(), \
        f"a page runs python -m {module}, which is not in src/"


def test_make_targets_exist():
    makefile = (REPO / "Makefile").read_text()
    targets = set(re.findall(r"^([a-z]+):", makefile, flags=re.M))
    used = {(page, m) for page, line in _all_commands() for m in re.findall(r"^make (\w+)", line)}
    assert used and {m for _, m in used} <= targets, \
        f"make targets the Makefile lacks: {sorted(u for u in used if u[1] not in targets)}"


def words(markdown: str) -> int:
    """Words a reader reads: code blocks, link targets and table rules do not count."""
    text = re.sub(r"```.*?```", " ", markdown, flags=re.S)
    text = re.sub(r"\]\([^)]*\)", "]", text)
    return len(re.findall(r"[A-Za-z0-9][\w./'-]*", text))


def test_the_readme_is_short():
    count = words(README.read_text(encoding="utf-8"))
    assert count <= MAX_README_WORDS, f"README.md has {count} words (at most {MAX_README_WORDS}): move detail to docs/"


def test_the_word_count_skips_code_and_link_targets():
    assert words("two words\n```bash\nmake demo a b c\n```\n[a link](docs/x.md)") == 4


def _anchors_of_text(markdown: str) -> Set[str]:
    """GitHub's anchors of the headings (lowercase, punctuation dropped, spaces to '-')."""
    headings = re.findall(r"^#+\s+(.*?)\s*$", re.sub(r"```.*?```", "", markdown, flags=re.S), flags=re.M)
    return {re.sub(r"[^\w\- ]", "", h.lower()).replace(" ", "-") for h in headings}


def _anchors(page: Path) -> Set[str]:
    return _anchors_of_text(page.read_text(encoding="utf-8"))


def _links(page: Path) -> List[str]:
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    return [target for target in re.findall(r"\]\(([^)\s]+)\)", text)
            if not re.match(r"[a-z]+:", target)]


def _link_cases() -> List[Tuple[str, str]]:
    return [(_name(page), target) for page in PAGES + OTHER_READMES for target in _links(page)]


def test_the_pages_have_links():
    assert len(_link_cases()) > 20


@pytest.mark.parametrize("page, target", _link_cases(), ids=[f"{p}->{t}" for p, t in _link_cases()])
def test_relative_links_resolve(page, target):
    path_part, _, anchor = target.partition("#")
    resolved = (REPO / page).parent / path_part if path_part else REPO / page
    assert resolved.exists(), f"{page} links to {target}, which does not exist"
    if anchor and resolved.suffix == ".md":
        assert anchor in _anchors(resolved), f"{page} links to {target}: no such heading"


def test_the_anchor_rule_is_githubs():
    assert _anchors_of_text("# Plans and bounds\n## `bench_planner --suite`\n") == {"plans-and-bounds",
                                                                                  "bench_planner---suite"}


@pytest.mark.parametrize("page", PAGES, ids=_name)
def test_no_page_points_at_an_issue_number(page):
    found = re.findall(r"issues? #?[0-9]+", page.read_text(encoding="utf-8"), flags=re.I)
    assert not found, f"{_name(page)} names {found}: say what the change is, not where it was asked for"


def test_the_readme_carries_no_dates():
    found = re.findall(r"\b20[0-9]{2}-[01][0-9]-[0-3][0-9]\b", README.read_text(encoding="utf-8"))
    assert not found, f"README.md has dated entries {found}: they belong in CHANGELOG.md"
