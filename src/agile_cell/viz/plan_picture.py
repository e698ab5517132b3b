"""Drawing a PlanTimeline (seed paper, figure 5.2) with matplotlib's Agg backend (no display, no pyplot).

Three panels share the time axis (seconds):

* places over time: the belt positions left_nomansland..right_nomansland; each shipping box is a
  thick grey/black line, the arm a red line (slanted while it moves), picks are blue arrows (bin ->
  arm), places green arrows (arm -> box), labelled with the part where there is room;
* actions: one bar per action on its lane (arm, belt, drone, other): the planned schedule hollow,
  the executed one (``executed``: action_id -> (start_s, end_s or None while running)) filled, so
  the model-vs-reality gap shows;
* parallel: the yellow step band, how many actions run at once.

The active action (``active_action_id``) is shaded on every panel and drawn thick. Usage::

    from agile_cell.viz.timeline import build_timeline
    from agile_cell.viz.plan_picture import draw_plan
    draw_plan(build_timeline(plan, domain, problem), "plan.png", title="paper problem, LPG-td seed 1")
"""
from __future__ import annotations

import os
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch, Patch, Rectangle

from agile_cell.viz.errors import RenderError
from agile_cell.viz.timeline import ARM, BOX, PICK, ParallelStep, PlanTimeline, Track, Transfer

Executed = Mapping[int, Tuple[float, Optional[float]]]

ARM_COLOURS = ("red", "darkred", "orangered")
BOX_COLOURS = ("0.1", "0.55", "0.3", "0.7")
PICK_COLOUR = "tab:blue"
PLACE_COLOUR = "tab:green"
ACTIVE_COLOUR = "darkorange"
BAND_COLOUR = "gold"
LANE_COLOURS = {"belt": "0.35", "drone": "tab:purple", "other": "0.6"}
KIND_COLOURS = {"move": "red", "pick": PICK_COLOUR, "place": PLACE_COLOUR, "belt": "0.35", "ship": "tab:purple",
                "unknown": "0.6"}
LABEL_FONT_PT = 7.0
MAX_NOTE_LINES = 4


def choose_labels(items: Sequence[Tuple[float, float, str]], px_per_s: float, char_px: float,
                  gap_px: float = 4.0) -> List[int]:
    """Which labels fit: ``items`` are (time_s, row, text); a label is kept unless it overlaps a kept
    label of the same row (width = len(text) * char_px, centred on its time). Returns kept indices."""
    kept: List[int] = []
    taken: Dict[float, List[Tuple[float, float]]] = {}
    for index in sorted(range(len(items)), key=lambda i: items[i][0]):
        time_s, row, text = items[index]
        centre = time_s * px_per_s
        half = len(text) * char_px / 2.0 + gap_px / 2.0
        spans = taken.setdefault(row, [])
        if any(centre - half < right and left < centre + half for left, right in spans):
            continue
        spans.append((centre - half, centre + half))
        kept.append(index)
    return kept


def merge_short_steps(steps: Sequence[ParallelStep], min_s: float) -> List[ParallelStep]:
    """``steps`` with every step shorter than ``min_s`` merged into the one before (or after, for the
    first): the LPG plans' 0.0005 s gaps between actions would draw as hairline dips in the band."""
    merged: List[ParallelStep] = []
    for step in steps:
        if merged and (step.end_s - step.start_s < min_s or merged[-1].count == step.count):
            merged[-1] = ParallelStep(merged[-1].start_s, step.end_s, merged[-1].count)
        elif merged and merged[-1].end_s - merged[-1].start_s < min_s:
            merged[-1] = ParallelStep(merged[-1].start_s, step.end_s, step.count)
        else:
            merged.append(step)
    return merged


def _polyline(track: Track) -> Tuple[List[float], List[float]]:
    """The track as one line; a gap or a jump between segments breaks it (NaN)."""
    xs: List[float] = []
    ys: List[float] = []
    for segment in track.segments:
        if xs and (abs(xs[-1] - segment.start_s) > 1e-9 or abs(ys[-1] - segment.start_place) > 1e-9):
            xs.append(float("nan"))
            ys.append(float("nan"))
        if not xs or np.isnan(xs[-1]):
            xs.append(segment.start_s)
            ys.append(segment.start_place)
        xs.append(segment.end_s)
        ys.append(segment.end_place)
    return xs, ys


def _arrow(transfer: Transfer, colour: str, active: bool) -> FancyArrowPatch:
    flat = abs(transfer.to_place - transfer.from_place) < 1e-6
    bend = 0.5 if flat else 0.12
    rad = -bend if transfer.kind == PICK else bend  # picks bulge up, places down (left-to-right arrows)
    return FancyArrowPatch((transfer.start_s, transfer.from_place), (transfer.end_s, transfer.to_place),
                           arrowstyle="-|>", mutation_scale=9 if not active else 13,
                           connectionstyle=f"arc3,rad={rad}", color=ACTIVE_COLOUR if active else colour,
                           linewidth=2.2 if active else 1.0, zorder=6, shrinkA=0, shrinkB=0)


def _x_limit(timeline: PlanTimeline, executed: Optional[Executed], now_s: Optional[float],
             planned: Optional[PlanTimeline]) -> float:
    ends = [timeline.end_s, planned.end_s if planned else 0.0, now_s or 0.0]
    for start, end in (executed or {}).values():
        ends.append(end if end is not None else start)
    return max(max(ends), 1e-3) * 1.02


def _draw_places(ax, timeline: PlanTimeline, active: Optional[int], px_per_s: float, dpi: float) -> None:
    places = [p for t in timeline.tracks for s in t.segments for p in (s.start_place, s.end_place)]
    places += [p for t in timeline.transfers for p in (t.from_place, t.to_place)]
    low = int(np.floor(min(places + [0.0])))
    high = int(np.ceil(max(places + [len(timeline.place_labels) - 1.0])))
    ax.set_ylim(low - 0.7, high + 0.7)
    ticks = list(range(low, high + 1))
    ax.set_yticks(ticks)
    ax.set_yticklabels([timeline.place_labels[i] if 0 <= i < len(timeline.place_labels) else f"position {i}"
                        for i in ticks])
    ax.grid(axis="y", color="0.9", linewidth=0.8)
    ax.set_ylabel("place")
    handles: List = []
    boxes = [t for t in timeline.tracks if t.kind == BOX]
    arms = [t for t in timeline.tracks if t.kind == ARM]
    for index, track in enumerate(boxes):
        colour = BOX_COLOURS[index % len(BOX_COLOURS)]
        xs, ys = _polyline(track)
        ax.plot(xs, ys, color=colour, linewidth=7, alpha=0.55, solid_capstyle="butt", zorder=2)
        handles.append(Line2D([], [], color=colour, linewidth=7, alpha=0.55, label=f"box {track.name}"))
        for segment in track.segments:
            if active is not None and segment.action_id == active:
                ax.plot([segment.start_s, segment.end_s], [segment.start_place, segment.end_place],
                        color=ACTIVE_COLOUR, linewidth=9, alpha=0.6, zorder=3)
    for index, track in enumerate(arms):
        colour = ARM_COLOURS[index % len(ARM_COLOURS)]
        xs, ys = _polyline(track)
        ax.plot(xs, ys, color=colour, linewidth=2.0, zorder=5)
        handles.append(Line2D([], [], color=colour, linewidth=2.0, label=f"arm {track.name}"))
        for segment in track.segments:
            if active is not None and segment.action_id == active:
                ax.plot([segment.start_s, segment.end_s], [segment.start_place, segment.end_place],
                        color=ACTIVE_COLOUR, linewidth=4.5, zorder=5.5)
    char_px = LABEL_FONT_PT * 0.62 * dpi / 72.0
    items = []
    for transfer in timeline.transfers:
        colour = PICK_COLOUR if transfer.kind == PICK else PLACE_COLOUR
        ax.add_patch(_arrow(transfer, colour, transfer.action_id == active))
        row = round(max(transfer.from_place, transfer.to_place) if transfer.kind == PICK
                    else min(transfer.from_place, transfer.to_place), 1)
        items.append(((transfer.start_s + transfer.end_s) / 2.0, (transfer.kind, row), transfer.label))
    for index in choose_labels(items, px_per_s, char_px):
        transfer = timeline.transfers[index]
        up = transfer.kind == PICK
        y = max(transfer.from_place, transfer.to_place) if up else min(transfer.from_place, transfer.to_place)
        ax.annotate(transfer.label, (items[index][0], y), xytext=(0, 9 if up else -9), textcoords="offset points",
                    ha="center", va="bottom" if up else "top", fontsize=LABEL_FONT_PT,
                    color=PICK_COLOUR if up else PLACE_COLOUR, zorder=7)
    for marker in timeline.markers:
        ax.plot([marker.time_s], [marker.place], marker="^", color=LANE_COLOURS["drone"], markersize=9, zorder=7)
        ax.annotate(marker.label, (marker.time_s, marker.place), xytext=(-6, 6), textcoords="offset points",
                    ha="right", fontsize=LABEL_FONT_PT, color=LANE_COLOURS["drone"])
    handles += [Line2D([], [], color=PICK_COLOUR, marker=">", linewidth=1.0, label="pick (bin -> arm)"),
                Line2D([], [], color=PLACE_COLOUR, marker=">", linewidth=1.0, label="place (arm -> box)")]
    if timeline.markers:
        handles.append(Line2D([], [], color=LANE_COLOURS["drone"], marker="^", linestyle="", label="shipped"))
    if active is not None:
        handles.append(Patch(color=ACTIVE_COLOUR, alpha=0.35, label="active action"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=8, frameon=False)


def _draw_actions(ax, timeline: PlanTimeline, planned: PlanTimeline, executed: Optional[Executed],
                  active: Optional[int], now_s: Optional[float]) -> None:
    lanes = list(dict.fromkeys(planned.lanes + timeline.lanes))
    row = {lane: len(lanes) - 1 - i for i, lane in enumerate(lanes)}
    height = 0.38 if executed is not None else 0.7
    for bar in planned.actions:
        y = row[bar.lane] + (0.02 if executed is not None else -0.35)
        is_active = bar.action_id == active
        colour = KIND_COLOURS.get(bar.kind, "0.5")
        ax.add_patch(Rectangle((bar.start_s, y), max(bar.end_s - bar.start_s, 1e-3), height, fill=False,
                               edgecolor=ACTIVE_COLOUR if is_active else colour, linewidth=2.0 if is_active else 0.8,
                               hatch=None if bar.known else "//"))
    kinds = list(dict.fromkeys(bar.kind for bar in planned.actions))
    handles: List = [Patch(facecolor="none", edgecolor=KIND_COLOURS.get(kind, "0.5"), label=kind) for kind in kinds]
    handles.insert(0, Patch(facecolor="none", edgecolor="0.3", label="planned (hollow)"))
    if executed is not None:
        kind_of = {bar.action_id: (bar.lane, bar.kind) for bar in planned.actions}
        kind_of.update({bar.action_id: (bar.lane, bar.kind) for bar in timeline.actions})
        for action_id, (start, end) in executed.items():
            lane, kind = kind_of.get(action_id, ("other", "unknown"))
            if lane not in row:
                continue
            finish = end if end is not None else (now_s if now_s is not None else start)
            is_active = action_id == active
            ax.add_patch(Rectangle((start, row[lane] - 0.40), max(finish - start, 1e-3), 0.38,
                                   facecolor=ACTIVE_COLOUR if is_active else KIND_COLOURS.get(kind, "0.5"),
                                   edgecolor="black" if end is None else "none", linewidth=0.6, alpha=0.85))
        handles.insert(1, Patch(facecolor="0.3", label="executed (filled)"))
        if now_s is not None:
            ax.axvline(now_s, color="black", linewidth=0.8, linestyle="--")
            handles.append(Line2D([], [], color="black", linewidth=0.8, linestyle="--", label="now"))
    ax.set_ylim(-0.6, len(lanes) - 0.4)
    ax.set_yticks(range(len(lanes)))
    ax.set_yticklabels(list(reversed(lanes)))
    ax.set_ylabel("actions")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.005, 1.05), fontsize=7, frameon=False,
              ncol=2 if len(handles) > 5 else 1)


def _draw_parallel(ax, timeline: PlanTimeline, min_step_s: float) -> None:
    steps = merge_short_steps(timeline.parallel, min_step_s)
    if steps:
        xs = [step.start_s for step in steps] + [steps[-1].end_s]
        ys = [step.count for step in steps] + [steps[-1].count]
        ax.fill_between(xs, ys, step="post", color=BAND_COLOUR, linewidth=0)
    top = max(timeline.max_parallel, 1)
    ax.set_ylim(0, top + 0.4)
    ax.set_yticks(range(0, top + 1))
    ax.set_ylabel("parallel")


def make_plan_figure(timeline: PlanTimeline, title: str = "", executed: Optional[Executed] = None,
                     active_action_id: Optional[int] = None, now_s: Optional[float] = None,
                     planned_timeline: Optional[PlanTimeline] = None, width_in: float = 15.0,
                     dpi: float = 100.0) -> Figure:
    """The picture as a matplotlib Figure (Agg canvas attached). See ``draw_plan`` for the arguments."""
    planned = planned_timeline or timeline
    lanes = len(set(planned.lanes) | set(timeline.lanes)) or 1
    figure = Figure(figsize=(width_in, 8.0 + 0.25 * lanes), dpi=dpi, layout="constrained")
    FigureCanvasAgg(figure)
    grid = figure.add_gridspec(3, 1, height_ratios=[6.0, 0.7 + 0.45 * lanes, 1.1])
    ax_places = figure.add_subplot(grid[0])
    ax_actions = figure.add_subplot(grid[1], sharex=ax_places)
    ax_parallel = figure.add_subplot(grid[2], sharex=ax_places)
    x_max = _x_limit(timeline, executed, now_s, planned_timeline)
    ax_places.set_xlim(0.0, x_max)
    px_per_s = width_in * dpi * 0.8 / x_max
    active = active_action_id if active_action_id is not None else None
    _draw_places(ax_places, timeline, active, px_per_s, dpi)
    _draw_actions(ax_actions, timeline, planned, executed, active, now_s)
    _draw_parallel(ax_parallel, timeline, 1.0 / px_per_s)
    bar = timeline.action(active) if active is not None else None
    if bar is None and active is not None:
        bar = planned.action(active)
    if bar is not None:
        start, end = bar.start_s, bar.end_s
        if executed is not None and active in executed:
            start = executed[active][0]
            end = executed[active][1] if executed[active][1] is not None else max(now_s or start, start)
        for ax in (ax_places, ax_actions, ax_parallel):
            ax.axvspan(start, max(end, start + x_max * 0.002), color=ACTIVE_COLOUR, alpha=0.18, zorder=0)
    for ax in (ax_places, ax_actions):
        ax.tick_params(labelbottom=False)
    ax_parallel.set_xlabel("time [s]")
    heading = [title] if title else []
    summary = (f"{len(timeline.actions)} actions, makespan {timeline.makespan_s:.1f} s, "
               f"at most {timeline.max_parallel} in parallel ({timeline.model} model)")
    if bar is not None:
        summary += f"; active: {bar.signature}"
    heading.append(summary)
    ax_places.set_title("\n".join(heading), fontsize=10, loc="left")
    footer = []
    if timeline.unknown_actions:
        shown = ", ".join(timeline.unknown_actions[:4]) + (" ..." if len(timeline.unknown_actions) > 4 else "")
        footer.append(f"{len(timeline.unknown_actions)} unknown action(s), counted but not drawn: {shown}")
    footer += list(timeline.notes[:MAX_NOTE_LINES])
    if len(timeline.notes) > MAX_NOTE_LINES:
        footer.append(f"... and {len(timeline.notes) - MAX_NOTE_LINES} more notes")
    if footer:
        ax_parallel.set_xlabel("time [s]\n" + "\n".join(footer), fontsize=8)
    return figure


def draw_plan(timeline: PlanTimeline, out_png: str, title: str = "", executed: Optional[Executed] = None,
              active_action_id: Optional[int] = None, now_s: Optional[float] = None,
              planned_timeline: Optional[PlanTimeline] = None, dpi: float = 100.0) -> str:
    """Draw ``timeline`` into the PNG file ``out_png`` and return its path.

    Args:
        timeline: what to draw (``build_timeline``).
        out_png: the file to write (its folder must exist).
        title: first title line.
        executed: optional executed schedule, action_id -> (start_s, end_s), end None while running.
        active_action_id: the action to highlight.
        now_s: the current time (draws running actions up to it and a "now" line).
        planned_timeline: where the hollow "planned" bars come from when ``timeline`` is the
            as-executed one (default: ``timeline``).
        dpi: resolution (the figure is 15 inches wide).

    Raises:
        RenderError: the file cannot be written.
    """
    figure = make_plan_figure(timeline, title, executed, active_action_id, now_s, planned_timeline, dpi=dpi)
    try:
        figure.savefig(out_png, dpi=dpi)
    except OSError as error:
        raise RenderError(f"cannot write {out_png}: {error.strerror or error}") from error
    return os.path.abspath(out_png)


def figure_rgb(figure: Figure) -> np.ndarray:
    """The rendered figure as an (height, width, 3) uint8 RGB array."""
    canvas = figure.canvas if isinstance(figure.canvas, FigureCanvasAgg) else FigureCanvasAgg(figure)
    canvas.draw()
    return np.array(canvas.buffer_rgba(), dtype=np.uint8)[:, :, :3].copy()
