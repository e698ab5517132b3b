"""Command-line entry points of agile_cell.viz (plain python; no ROS master needed).

``plot_plan PLAN_FILE OUT.png [--domain D --problem P] [--title T] [--active ID] [--box-start BOX=POS]
[--last-block] [--dpi N]`` draws a plan file, LPG-td's ``.SOL`` or ROSPlan's/the dispatcher's
``0.000: (name args)  [d]`` format, as the seed paper's figure 5.2. The problem (with its domain)
gives the initial arm and box positions; ``--box-start shipping_box_0=4`` sets a box's start
position (index 0..6 from left_nomansland) instead. Errors are one line on stderr, exit status 1.
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import Dict, List, Optional, Sequence

from agile_cell.planning.errors import PlanningError
from agile_cell.planning.plan import parse_plan_blocks
from agile_cell.viz.errors import VizError


def ros_free_argv(argv: Sequence[str]) -> List[str]:
    """``argv`` without ROS remapping arguments (``name:=value``, as rosrun/roslaunch may add)."""
    return [arg for arg in argv if ":=" not in arg]


def _box_starts(items: Sequence[str]) -> Dict[str, float]:
    starts: Dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            if not sep or not name:
                raise ValueError
            starts[name.strip().lower()] = float(value)
        except ValueError:
            raise VizError(f"--box-start expects BOX=POSITION (e.g. shipping_box_0=4), got {item!r}") from None
    return starts


def _read(path: str, what: str) -> str:
    try:
        with open(path, encoding="utf-8", errors="replace") as handle:
            return handle.read()
    except OSError as error:
        raise VizError(f"cannot read {what} {path}: {error.strerror or error}") from None


def plot_plan_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="plot_plan", description="Draw a plan file as places over time "
                                     "(seed paper, figure 5.2).")
    parser.add_argument("plan_file", help="plan in LPG-td (.SOL) or ROSPlan/POPF format")
    parser.add_argument("out_png", help="the PNG file to write")
    parser.add_argument("--domain", help="PDDL domain (with --problem)")
    parser.add_argument("--problem", help="PDDL problem: initial arm and box positions")
    parser.add_argument("--title", default=None, help="title (default: the plan file name)")
    parser.add_argument("--active", type=int, default=None, metavar="ACTION_ID", help="highlight this action")
    parser.add_argument("--box-start", action="append", default=[], metavar="BOX=POS",
                        help="start position of a box (0 = left_nomansland .. 6 = right_nomansland)")
    parser.add_argument("--last-block", action="store_true",
                        help="draw the last plan of a log with several (POPF style) instead of the first")
    parser.add_argument("--dpi", type=float, default=100.0, help="resolution (the figure is 15 in wide)")
    return parser


def plot_plan(args: argparse.Namespace) -> str:
    """Do what ``plot_plan`` does; raises VizError/PlanningError with a one-line message."""
    from agile_cell.planning.pddl.parser import parse_domain, parse_problem
    from agile_cell.viz.plan_picture import draw_plan
    from agile_cell.viz.timeline import build_timeline

    try:
        blocks = parse_plan_blocks(_read(args.plan_file, "plan file"), source=os.path.basename(args.plan_file))
    except PlanningError as error:
        raise VizError(f"plan file {args.plan_file}: {error}") from None
    if not blocks:
        raise VizError(f"plan file {args.plan_file}: no plan action lines "
                       "(expected e.g. '0.000: (ur_move ur a b)  [2.000]')")
    plan = blocks[-1] if args.last_block else blocks[0]
    domain = problem = None
    try:
        if args.domain:
            domain = parse_domain(_read(args.domain, "domain"))
        if args.problem:
            problem = parse_problem(_read(args.problem, "problem"), domain)
    except PlanningError as error:
        which = f"problem {args.problem}" if domain is not None or not args.domain else f"domain {args.domain}"
        raise VizError(f"{which}: {error}") from None
    out_dir = os.path.dirname(os.path.abspath(args.out_png))
    if not os.path.isdir(out_dir):
        raise VizError(f"output folder {out_dir} does not exist")
    timeline = build_timeline(plan, domain, problem, places=_box_starts(args.box_start))
    title = args.title if args.title is not None else os.path.basename(args.plan_file)
    return draw_plan(timeline, args.out_png, title=title, active_action_id=args.active, dpi=args.dpi)


def plot_plan_main(argv: Optional[Sequence[str]] = None) -> int:
    args = plot_plan_parser().parse_args(ros_free_argv(sys.argv[1:] if argv is None else argv))
    try:
        path = plot_plan(args)
    except (VizError, PlanningError) as error:
        print(f"plot_plan: error: {error}", file=sys.stderr)
        return 1
    print(path)
    return 0
