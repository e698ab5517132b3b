"""The README's commands are real: every ``roslaunch agile_cell X.launch a:=v`` names a launch file
that declares those args, every ``rosrun agile_cell X`` is a script that answers ``--help``, every
``make X`` is a Makefile target. (The programs themselves are proven by the bootstrap's final check
and test_dependencies; the ROSPlan tutorial's service calls run in test/rostest/planning_cli.test.)
"""
from __future__ import annotations

import re
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import List, Tuple

import pytest

REPO = Path(__file__).resolve().parents[2]
README = (REPO / "README.md").read_text(encoding="utf-8")


def _commands() -> List[str]:
    """Command lines of the README (code blocks and inline code), continuation lines joined."""
    text = "\n".join(re.findall(r"```(?:bash|sh)?\n(.*?)```", README, flags=re.S))
    text = text.replace("\\\n", " ")
    lines = [line.split("#")[0].strip() for line in text.splitlines()]
    inline = re.findall(r"`((?:make|rosrun|roslaunch) [^`]+)`", README)
    return [line for line in lines + inline if line]


def _launches() -> List[Tuple[str, List[str]]]:
    found = []
    for line in _commands():
        match = re.match(r"roslaunch agile_cell (\S+\.launch)(.*)", line)
        if match:
            found.append((match.group(1), re.findall(r"([A-Za-z_]+):=", match.group(2))))
    return found


def _rosruns() -> List[str]:
    return sorted({m for line in _commands() for m in re.findall(r"rosrun agile_cell (\w+)", line)})


def test_the_readme_has_commands():
    assert _launches() and _rosruns() and any(c.startswith("make demo") for c in _commands())


@pytest.mark.parametrize("launch, args", _launches(), ids=[f"{n}:{'+'.join(a)}" for n, a in _launches()])
def test_readme_launch_commands_name_declared_args(launch, args):
    path = REPO / "launch" / launch
    assert path.is_file(), f"README runs {launch}, which is not in launch/"
    declared = {arg.get("name") for arg in ElementTree.parse(path).getroot().iter("arg")}
    assert set(args) <= declared, f"{launch} does not declare {set(args) - declared}"


@pytest.mark.parametrize("script", _rosruns())
def test_readme_rosrun_scripts_answer_help(script):
    path = REPO / "scripts" / script
    assert path.is_file(), f"README rosruns {script}, which is not in scripts/"
    done = subprocess.run([sys.executable, str(path), "--help"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "usage" in done.stdout.lower(), done.stderr[-2000:]


def test_readme_make_targets_exist():
    makefile = (REPO / "Makefile").read_text()
    targets = set(re.findall(r"^([a-z]+):", makefile, flags=re.M))
    used = {m for line in _commands() for m in re.findall(r"^make (\w+)", line)}
    assert used and used <= targets, f"README uses make targets {used - targets} the Makefile lacks"
