"""Continuous sensing for the knowledge population: ROS glue over :mod:`.divergence`.

The population node calls :meth:`WorldWatch.compare` every ``~watch_period_s`` with what it knows
(the KB's dynamic facts, its stray objects) and fresh sensor readings; the watch confirms
differences (:class:`~.divergence.DivergenceConfirmer`), decides whether the running plan relies on
them (the plan's objects, from the planner's output) and publishes each confirmed one once on
``~world_changed`` (agile_cell/WorldChange). The node brings the KB up to date for bin parts itself;
a change that matters makes the planning loop stop the dispatch, and the actions' re-sensing after
the cancel then updates everything else.
"""
from __future__ import annotations

import copy
from collections import Counter
from typing import AbstractSet, Dict, FrozenSet, List, Mapping, Optional, Sequence, Tuple

import rospy
from std_msgs.msg import String

from agile_cell.actions.part_registry import PartRegistry, PartSighting
from agile_cell.actions.population.box_reader import BoxesRead
from agile_cell.actions.population.running_actions import RunningActions
from agile_cell.actions.population.divergence import (BIN_KINDS, Divergence, DivergenceConfirmer,
                                                      bin_divergences, box_divergences, matters, plan_objects)
from agile_cell.msg import WorldChange
from agile_cell.planning.knowledge.items import Fact

__all__ = ["BIN_KINDS", "WORLD_CHANGED_TOPIC", "WorldWatch"]

WORLD_CHANGED_TOPIC = "~world_changed"
MIN_WALL_PERIOD_S = 0.2        # wall s between looks at most (the sim may run many times real time)


class WorldWatch:
    """Compares, confirms and reports (see the module docstring); ``plan_topic``: the planner's
    output (std_msgs/String, ROSPlan's plan text); ``running``: the dispatched actions (a box one
    works in is not compared)."""

    def __init__(self, confirm_s: float, plan_topic: str, min_wall_period_s: float = MIN_WALL_PERIOD_S,
                 running: Optional[RunningActions] = None) -> None:
        self.confirmer = DivergenceConfirmer(confirm_s)
        self.min_wall_period_s = min_wall_period_s
        self._next_wall_s = 0.0
        self.running = running if running is not None else RunningActions()
        self._plan_names: FrozenSet[str] = frozenset()
        self._pub = rospy.Publisher(WORLD_CHANGED_TOPIC, WorldChange, queue_size=20)
        self._plan_sub = rospy.Subscriber(plan_topic, String, self._on_plan, queue_size=2)
        self.reports: List[Tuple[Divergence, bool]] = []

    def due(self, wall_now_s: float) -> bool:
        """Whether to look now: at most once per ``min_wall_period_s`` of wall time, however fast the
        simulation runs (a look costs two KB queries and a copy of the part registry)."""
        if wall_now_s < self._next_wall_s:
            return False
        self._next_wall_s = wall_now_s + self.min_wall_period_s
        return True

    def busy(self) -> FrozenSet[str]:
        """The objects running actions work on (a box being placed into: its contents change before the
        action's effects reach the KB, so it is not compared)."""
        return self.running.busy()

    def _on_plan(self, msg: String) -> None:
        self._plan_names = frozenset(plan_objects(msg.data))

    def look(self, now_s: float, sightings: Optional[Sequence[PartSighting]], registry: PartRegistry,
             bins: Sequence[str], facts: Sequence[Fact], excluded: AbstractSet[str],
             strays: Sequence[Tuple[str, str]], boxes: Optional[BoxesRead],
             box_slots: Mapping[str, Sequence[str]]) -> List[Divergence]:
        """The differences confirmed now, from fresh ``sightings`` of every bin (None: the cameras had
        none, e.g. a blackout: no evidence) matched against a copy of ``registry``, the KB's dynamic
        ``facts``, its strays (box, the slot each blocks or ''), and the boxes read (None: not read,
        the belt moves)."""
        kb_in_bin = {f.args[0]: f.args[1] for f in facts if f.predicate == "in_bin"}
        sensed_in_bin: Optional[Dict[str, str]] = None
        new_parts: Dict[str, str] = {}
        if sightings is not None:
            probe = copy.deepcopy(registry)
            new_parts = {name: probe.get(name).bin for name in probe.update(sightings, bins_seen=bins)}
            sensed_in_bin = {part: b for part, b in probe.in_bin().items() if part not in excluded}
        kb_filled = {f.args[0] for f in facts if f.predicate == "filled"}
        kb_strays = Counter(box for box, _ in strays)
        kb_blocked = {slot for _, slot in strays if slot}
        return self.compare(now_s, kb_in_bin, sensed_in_bin, new_parts, kb_filled, kb_strays, boxes, box_slots,
                            kb_blocked)

    def compare(self, now_s: float, kb_in_bin: Mapping[str, str], sensed_in_bin: Optional[Mapping[str, str]],
                new_parts: Mapping[str, str], kb_filled: AbstractSet[str], kb_strays: Mapping[str, int],
                boxes: Optional[BoxesRead], box_slots: Mapping[str, Sequence[str]],
                kb_blocked: AbstractSet[str] = frozenset()) -> List[Divergence]:
        """The differences confirmed now. ``sensed_in_bin`` None: the bin cameras had no fresh image
        (blackout: no evidence); ``boxes`` None: the boxes were not read (belt moving, silent)."""
        found: List[Divergence] = []
        if sensed_in_bin is not None:
            found += bin_divergences(kb_in_bin, sensed_in_bin, new_parts)
        if boxes is not None:
            busy = self.busy()
            for box, slots in box_slots.items():
                if box not in boxes.strays or box in busy:
                    continue
                sensed_filled = {slot for slot in slots if boxes.filled.get(slot)}
                sensed_blocked = {slot for slot in slots if slot in boxes.blocked}
                found += box_divergences(box, kb_filled & set(slots), kb_strays.get(box, 0), sensed_filled,
                                         sensed_blocked, len(boxes.strays[box]), kb_blocked & set(slots),
                                         boxes.lost & set(slots))
        return self.confirmer.observe(now_s, found)

    def report(self, confirmed: Sequence[Divergence], unshipped_boxes: AbstractSet[str]) -> bool:
        """Publish and log each confirmed difference; True when one matters to the running plan."""
        any_matters = False
        for divergence in confirmed:
            replan = matters(divergence, self._plan_names, unshipped_boxes)
            any_matters |= replan
            self.reports.append((divergence, replan))
            self._pub.publish(WorldChange(stamp=rospy.Time.now(), kind=divergence.kind.value,
                                          subject=divergence.subject, box=divergence.box,
                                          detail=divergence.detail, replan=replan))
            log = rospy.logwarn if replan else rospy.loginfo
            log("%s: continuous sensing: %s%s", rospy.get_name(), divergence.detail,
                ": the plan relies on it, replanning" if replan else " (the plan does not rely on it)")
        return any_matters
