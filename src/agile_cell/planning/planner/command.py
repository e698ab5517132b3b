"""Planner command templates and running them safely (no shell, wall-clock timeout, process group).

A template is ROSPlan's ``~planner_command`` with more placeholders, e.g.
``lpg -o DOMAIN -f PROBLEM -n 10 -cputime TIMEOUT -seed SEED -out OUTPUT``. It is split with
``shlex`` and run as an argv list: no shell ever sees it, so ``>``, ``|``, ``;`` are refused.
"""
from __future__ import annotations

import collections
import os
import re
import shlex
import signal
import subprocess
import threading
import time
from dataclasses import dataclass
from typing import Callable, Deque, List, Optional, Sequence

from agile_cell.planning.errors import PlannerError

PLACEHOLDERS = ("DOMAIN", "PROBLEM", "TIMEOUT", "SEED", "OUTPUT")
_PLACEHOLDER = re.compile(r"\b(" + "|".join(PLACEHOLDERS) + r")\b")
_SHELL_OPERATORS = {">", ">>", "<", "|", "||", "&", "&&", ";", "2>", "2>&1", "&>"}
#: Seconds between SIGTERM and SIGKILL when a run is stopped.
KILL_GRACE_S = 0.5


def template_placeholders(template: str) -> List[str]:
    """The placeholders used by ``template``, in order of first use."""
    found: List[str] = []
    for token in shlex.split(template):
        for name in _PLACEHOLDER.findall(token):
            if name not in found:
                found.append(name)
    return found


def program_name(template: str) -> str:
    """The basename of the program ``template`` runs ("" for an empty or unsplittable template)."""
    try:
        tokens = shlex.split(template)
    except ValueError:
        return ""
    return os.path.basename(tokens[0]) if tokens else ""


def disallowed_reason(template: str, allowed_programs: Sequence[str]) -> Optional[str]:
    """Why ``template`` may not run given the allowed program basenames (empty: any), else None."""
    if not allowed_programs:
        return None
    program = program_name(template)
    if program in allowed_programs:
        return None
    return (f"planner command {template[:200]!r} runs {program or 'no program'!r}, which is not in "
            f"~allowed_planners ({', '.join(allowed_programs)})")


def format_time_budget(time_budget_s: float) -> str:
    """The TIMEOUT text: whole seconds as an integer, otherwise one decimal (never below 0.1)."""
    value = max(0.1, float(time_budget_s))
    return str(int(value)) if abs(value - round(value)) < 1e-9 else f"{value:.1f}"


def build_argv(template: str, domain_path: str, problem_path: str, output_path: Optional[str] = None,
               time_budget_s: float = 10.0, seed: Optional[int] = None) -> List[str]:
    """Substitute the placeholders of ``template`` into an argv list.

    DOMAIN/PROBLEM/OUTPUT become absolute paths, TIMEOUT the time budget in seconds, SEED the
    seed. For LPG (program name starting with ``lpg``) the value after ``-out`` is always the run's
    output path and ``-out`` is moved to the end (ROSPlan's rule); ``-out OUTPUT`` is appended if
    missing. Raises PlannerError for an empty template, a shell operator, a placeholder without a
    value (SEED without seed, OUTPUT without output_path) or a template lacking DOMAIN/PROBLEM.
    """
    try:
        tokens = shlex.split(template)
    except ValueError as error:
        raise PlannerError(f"planner command template {template!r} cannot be split: {error}") from error
    if not tokens:
        raise PlannerError("planner command template is empty")
    for token in tokens:
        if token in _SHELL_OPERATORS:
            raise PlannerError(f"planner command template contains the shell operator {token!r}; "
                               "templates run without a shell (use OUTPUT for the plan file)")
    used = template_placeholders(template)
    for needed in ("DOMAIN", "PROBLEM"):
        if needed not in used:
            raise PlannerError(f"planner command template {template!r} has no {needed} placeholder")
    is_lpg = os.path.basename(tokens[0]).lower().startswith("lpg")
    if is_lpg:
        tokens = _lpg_out_last(tokens)
    values = {"DOMAIN": os.path.abspath(domain_path), "PROBLEM": os.path.abspath(problem_path),
              "TIMEOUT": format_time_budget(time_budget_s)}
    if seed is not None:
        values["SEED"] = str(int(seed))
    if output_path is not None:
        values["OUTPUT"] = os.path.abspath(output_path)
    for name in sorted({found for token in tokens for found in _PLACEHOLDER.findall(token)}):
        if name not in values:
            raise PlannerError(f"planner command template uses {name} but no value was given for it")
    return [_PLACEHOLDER.sub(lambda match: values[match.group(1)], token) for token in tokens]


def _lpg_out_last(tokens: List[str]) -> List[str]:
    """Drop every ``-out X`` pair and append ``-out OUTPUT``."""
    kept: List[str] = []
    index = 0
    while index < len(tokens):
        if tokens[index] == "-out":
            index += 2
            continue
        kept.append(tokens[index])
        index += 1
    return kept + ["-out", "OUTPUT"]


@dataclass(frozen=True)
class CommandResult:
    """How a planner process ended.

    ``returncode`` is the process' code (negative: killed by that signal; None: never waited
    for). ``timed_out``: we killed it at the wall-clock limit (or a ``timeout`` wrapper did, rc
    124). ``crashed``: it died of a signal we did not send (e.g. SIGSEGV). ``cancelled``: stopped
    by ``cancel_event``. ``stdout_tail``: the last lines of its merged stdout/stderr.
    """
    argv: List[str]
    returncode: Optional[int]
    timed_out: bool
    crashed: bool
    cancelled: bool
    wall_time_s: float
    stdout_tail: str


def run_command(argv: Sequence[str], timeout_s: float, cwd: Optional[str] = None,
                on_line: Optional[Callable[[str, float], None]] = None,
                cancel_event: Optional[threading.Event] = None, tail_lines: int = 60) -> CommandResult:
    """Run ``argv`` (no shell) in its own process group and wait at most ``timeout_s`` wall seconds.

    On timeout or cancel the whole group gets SIGTERM, then SIGKILL after KILL_GRACE_S, so
    children of wrappers die too; children left behind by a planner that exited are killed as well. ``on_line(line, elapsed_s)`` is called from a reader thread
    for each output line as it arrives. Raises PlannerError only if the program cannot be started.
    """
    started = time.monotonic()
    try:
        process = subprocess.Popen(list(argv), cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
    except OSError as error:
        raise PlannerError(f"cannot run planner {argv[0]!r}: {error}") from error
    tail: Deque[str] = collections.deque(maxlen=tail_lines)

    def read_output() -> None:
        assert process.stdout is not None
        for raw in iter(process.stdout.readline, b""):
            line = raw.decode("utf-8", errors="replace").rstrip("\r\n")
            tail.append(line)
            if on_line is not None:
                on_line(line, time.monotonic() - started)
        process.stdout.close()

    reader = threading.Thread(target=read_output, name="planner-output", daemon=True)
    reader.start()
    deadline = started + max(0.0, timeout_s)
    timed_out = cancelled = False
    while True:
        try:
            process.wait(timeout=0.02)
            break
        except subprocess.TimeoutExpired:
            pass
        if cancel_event is not None and cancel_event.is_set():
            cancelled = True
        elif time.monotonic() >= deadline:
            timed_out = True
        if timed_out or cancelled:
            _kill_group(process)
            break
    _kill_leftovers(process)
    reader.join(timeout=2.0)
    returncode = process.returncode
    wrapper_timeout = os.path.basename(argv[0]) == "timeout" and returncode == 124
    timed_out = timed_out or wrapper_timeout
    killed_by_us = timed_out or cancelled
    crashed = not killed_by_us and returncode is not None and (
        returncode < 0 or (os.path.basename(argv[0]) == "timeout" and returncode > 128))
    return CommandResult(argv=list(argv), returncode=returncode, timed_out=timed_out, crashed=crashed,
                         cancelled=cancelled, wall_time_s=time.monotonic() - started,
                         stdout_tail="\n".join(tail))


def _kill_group(process: subprocess.Popen) -> None:
    """SIGTERM the process group, SIGKILL it if it is still alive after KILL_GRACE_S."""
    for sig, wait_s in ((signal.SIGTERM, KILL_GRACE_S), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            pass
        try:
            process.wait(timeout=wait_s)
            return
        except subprocess.TimeoutExpired:
            continue


def _kill_leftovers(process: subprocess.Popen) -> None:
    """SIGKILL what is left of the process group (children of a planner that exited)."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def describe_returncode(returncode: Optional[int]) -> str:
    """``'SIGSEGV'`` for -11 etc., else ``'exit code N'``."""
    if returncode is None:
        return "not finished"
    if returncode < 0:
        try:
            return signal.Signals(-returncode).name
        except ValueError:
            return f"signal {-returncode}"
    return f"exit code {returncode}"
