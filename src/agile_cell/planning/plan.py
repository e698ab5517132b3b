"""Temporal plans: the data type every planning module shares, and its text format.

The internal text format is ROSPlan's (POPF style), one action per line::

    0.000: (goto_waypoint kenny wp0 wp1)  [3.000]

``parse_plan_text`` also accepts what planners really print: LPG-td's ``.SOL`` files
(``0.0003:   (GOTO_WAYPOINT KENNY WP0 WP1) [2.0000])`` with upper case, a stray ``)`` and lines in LPG's
internal order), LPG's stdout block (``0.0000: (drive t a b) [D:1.00; C:0.10]``), ``;`` header
lines and FF-style lines without a duration. It lowercases names, sorts the actions by start
time (file order breaks ties) and numbers them chronologically from 0.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Iterable, List, Optional, Sequence, Tuple

from agile_cell.planning.errors import PlanParseError

#: Duration given to an action line without ``[d]`` (ROSPlan's FF interface writes 0.001).
DEFAULT_INSTANT_DURATION_S = 0.001

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_ACTION_LINE = re.compile(
    r"^\s*(?P<start>" + _NUMBER + r")\s*:\s*"
    r"\(\s*(?P<body>[^()]*?)\s*\)\s*"
    r"(?:\[\s*(?:D\s*:\s*)?(?P<duration>" + _NUMBER + r")\s*(?:;[^\]]*)?\]\s*)?"
    r"\)?\s*(?:;.*)?$"
)
# A line that starts like an action line ("<number>:") but does not match the grammar is an error.
_LOOKS_LIKE_ACTION = re.compile(r"^\s*" + _NUMBER + r"\s*:\s*\(")
_HEADER_SEED = re.compile(r"^\s*;+\s*seed\s+(-?\d+)", re.IGNORECASE)
_HEADER_MAKESPAN = re.compile(r"^\s*;+\s*makespan\s+(" + _NUMBER + ")", re.IGNORECASE)
_HEADER_TIME = re.compile(r"^\s*;+\s*time\s+(" + _NUMBER + ")", re.IGNORECASE)
_HEADER_METRIC = re.compile(r"^\s*;+\s*(?:plan found with metric|cost:?)\s*(" + _NUMBER + ")", re.IGNORECASE)


@dataclass(frozen=True)
class PlannedAction:
    """One ground action of a plan: ``action_id`` is its chronological index (0-based)."""
    action_id: int
    name: str
    args: Tuple[str, ...]
    start_s: float
    duration_s: float

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    def signature(self) -> str:
        """``(name a1 a2)``, the PDDL spelling of the ground action."""
        return "(" + " ".join((self.name,) + tuple(self.args)) + ")"


@dataclass(frozen=True)
class Plan:
    """A temporal plan.

    ``makespan`` is max(start + duration) over the actions (0 for an empty plan), never a
    planner's own "Duration" line. ``metric`` is the value of the problem's metric when known
    (set by a validator), ``planner_*`` are what the planner printed about this plan.
    """
    actions: Tuple[PlannedAction, ...] = ()
    makespan: float = 0.0
    metric: Optional[float] = None
    planner_seed: Optional[int] = None
    planner_makespan: Optional[float] = None
    planner_cpu_time_s: Optional[float] = None
    source: str = ""


def make_plan(actions: Iterable[Tuple[str, Sequence[str], float, float]], **info) -> Plan:
    """Build a normalised Plan from ``(name, args, start_s, duration_s)`` tuples (any order).

    Names are lowercased, actions are sorted by start time (input order breaks ties) and
    numbered chronologically. ``info`` sets the other Plan fields (metric, planner_seed...).
    """
    rows = [(float(start), index, name.lower(), tuple(a.lower() for a in args), float(duration))
            for index, (name, args, start, duration) in enumerate(actions)]
    for start, _, name, _, duration in rows:
        if not (math.isfinite(start) and math.isfinite(duration)) or start < 0 or duration < 0:
            raise PlanParseError(f"action {name}: start {start} / duration {duration} must be finite and >= 0")
    rows.sort(key=lambda row: (row[0], row[1]))
    planned = tuple(PlannedAction(i, name, args, start, duration)
                    for i, (start, _, name, args, duration) in enumerate(rows))
    makespan = max((a.end_s for a in planned), default=0.0)
    return Plan(actions=planned, makespan=makespan, **info)


def plan_defect(actions: Sequence[PlannedAction]) -> Optional[str]:
    """Why these actions cannot be dispatched (a start or duration not finite and >= 0, or two
    actions with one id), or None."""
    seen: set = set()
    for action in actions:
        start, duration = action.start_s, action.duration_s
        if not (math.isfinite(start) and math.isfinite(duration)) or start < 0 or duration < 0:
            return f"action {action.action_id} {action.signature()}: start {start} / duration {duration} must be " \
                   f"finite and >= 0"
        if action.action_id in seen:
            return f"two actions with id {action.action_id}"
        seen.add(action.action_id)
    return None


def retimed_plan(plan: Plan, timing: Sequence[Tuple[float, float]], **info) -> Plan:
    """A copy of ``plan`` whose i-th action gets ``timing[i] = (start_s, duration_s)``, re-sorted."""
    if len(timing) != len(plan.actions):
        raise ValueError("one (start, duration) per action is needed")
    fields = dict(planner_seed=plan.planner_seed, source=plan.source)
    fields.update(info)
    return make_plan(((a.name, a.args, s, d) for a, (s, d) in zip(plan.actions, timing)), **fields)


def _parse_line(line: str, line_number: int) -> Optional[Tuple[str, Tuple[str, ...], float, float]]:
    match = _ACTION_LINE.match(line)
    if match is None:
        if _LOOKS_LIKE_ACTION.match(line):
            raise PlanParseError(f"line {line_number}: malformed action line: {line.strip()!r}")
        return None
    words = match.group("body").split()
    if not words:
        raise PlanParseError(f"line {line_number}: action without a name: {line.strip()!r}")
    duration = match.group("duration")
    return (words[0], tuple(words[1:]), float(match.group("start")),
            float(duration) if duration is not None else DEFAULT_INSTANT_DURATION_S)


def is_action_line(line: str) -> bool:
    """True if ``line`` is a well-formed plan line (``T: (name args) [D]``, see module doc)."""
    return _ACTION_LINE.match(line) is not None


@dataclass
class _Block:
    rows: List[Tuple[str, Tuple[str, ...], float, float]] = field(default_factory=list)
    seed: Optional[int] = None
    makespan: Optional[float] = None
    cpu_time_s: Optional[float] = None
    metric: Optional[float] = None


def parse_plan_blocks(text: str, source: str = "") -> List[Plan]:
    """Every plan in ``text``: blocks of action lines separated by blank or other non-action lines.

    Header comments (``; Seed 3``, ``; MakeSpan 44.62``, ``; Time 0.02``, ``; Plan found with
    metric 10``) seen before a block are attached to it. Planners that print improving plans
    (POPF) give several blocks; the last one is the best. Raises PlanParseError on a line that
    starts like an action (``<number>: (``) but is malformed.
    """
    blocks: List[_Block] = []
    pending = _Block()
    in_block = False
    for number, line in enumerate(text.splitlines(), start=1):
        row = _parse_line(line, number)
        if row is not None:
            if not in_block:
                blocks.append(pending)
                in_block = True
            blocks[-1].rows.append(row)
            continue
        if in_block:  # the block ends at the first line that is not an action
            in_block = False
            pending = _Block()
        for pattern, attribute, convert in ((_HEADER_SEED, "seed", int), (_HEADER_MAKESPAN, "makespan", float),
                                            (_HEADER_TIME, "cpu_time_s", float), (_HEADER_METRIC, "metric", float)):
            header = pattern.match(line)
            if header:
                setattr(pending, attribute, convert(header.group(1)))
    return [make_plan(block.rows, planner_seed=block.seed, planner_makespan=block.makespan,
                      planner_cpu_time_s=block.cpu_time_s, metric=block.metric, source=source)
            for block in blocks]


def parse_plan_text(text: str, source: str = "") -> Plan:
    """The first plan in ``text`` (see module doc); an empty Plan if there is no action line.

    Like ROSPlan's parsers it reads only the first block of action lines. Use
    ``parse_plan_blocks(text)[-1]`` for the last (best) plan of a POPF-style log.
    """
    blocks = parse_plan_blocks(text, source)
    return blocks[0] if blocks else make_plan((), source=source)


def parse_plan_text_strict(text: str, source: str = "") -> Plan:
    """``parse_plan_text`` for text that must be a plan (the parsing interface).

    The text may be empty, or hold only blank and ``;`` comment lines: an empty plan (the goal
    already holds; the planner interface then publishes ""). Text with other lines but no action
    line is not a plan: garbage must not read as an empty plan (``plan_parsed: true`` with 0 actions).

    Raises:
        PlanParseError: no action line among other text, or a malformed action line.
    """
    plan = parse_plan_text(text, source)
    if plan.actions:
        return plan
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if stripped and not stripped.startswith(";"):
            shown = stripped if len(stripped) <= 60 else stripped[:60] + "..."
            raise PlanParseError(f"no plan: no action line ('<start>: (<action> <args>) [<duration>]'); "
                                 f"line {number} is {shown!r}")
    return plan


TIME_DECIMALS_MAX = 9  # the problem writer's precision (pddl.writer.format_number): durations read back exactly


def _format_time(value: float) -> str:
    """3 decimals like ROSPlan, more (up to 9) when needed, so that re-reading the text gives the
    value the model computed (a strict validator compares durations exactly)."""
    for decimals in range(3, TIME_DECIMALS_MAX):
        if abs(round(value, decimals) - value) < 1e-12:
            return f"{value:.{decimals}f}"
    return f"{value:.{TIME_DECIMALS_MAX}f}"


def format_plan_text(plan: Plan) -> str:
    """ROSPlan's internal plan text: ``0.000: (name a b)  [1.000]`` per line, chronological, '\\n' ended."""
    return "".join(f"{_format_time(a.start_s)}: {a.signature()}  [{_format_time(a.duration_s)}]\n"
                   for a in plan.actions)
