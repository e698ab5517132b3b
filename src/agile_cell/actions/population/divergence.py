"""Continuous sensing: where the sensed world differs from the knowledge base, and whether it matters.

Between re-sensings (at the start, after a failure or a cancel) the knowledge base follows the
actions' effects. The watch compares it with the sensors all the time, in the cell's quiet moments
(fresh images only: a silent sensor is no evidence, so a blackout is never a divergence):

* bin parts: a part the KB has in a bin that the bin cameras no longer see (``PART_GONE``), or see in
  another bin (``PART_MOVED``); a part never seen before (``PART_APPEARED``);
* boxes (belt still): a slot the KB has filled whose product is gone (``PRODUCT_GONE``), a product
  the KB does not know of: a filled or blocked slot, a stray, or a product no pick can lift lying
  on a slot (``PRODUCT_APPEARED``).

A difference is *confirmed* once it has been seen on every watch for ``confirm_s`` (an action in
progress changes the world before its effects reach the KB: a part lifted by a pick, a product let
go by a place), and reported once. It *matters* (the plan is stopped and the loop replans) when the
running plan relies on what changed: a part it will pick, a box it will ship. Otherwise the KB is
only brought up to date (a part nobody plans to use, a new part: the next plan may use it).

Pure: no ROS; the population node (``knowledge_population_node``) feeds it sightings and KB facts.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from enum import Enum
from typing import AbstractSet, Dict, Iterable, List, Mapping, Optional, Sequence, Set, Tuple


class DivergenceKind(Enum):
    """What differs between the sensed world and the knowledge base (WorldChange ``kind``)."""

    PART_GONE = "part_gone"                  # a bin part the KB expects is not seen in any bin
    PART_MOVED = "part_moved"                # it is seen in another bin
    PART_APPEARED = "part_appeared"          # a part never seen before lies in a bin
    PRODUCT_GONE = "product_gone"            # a slot the KB has filled is empty
    PRODUCT_APPEARED = "product_appeared"    # a product in a box the KB does not expect


#: the kinds about bin parts (the population updates ``in_bin`` for them at once)
BIN_KINDS = frozenset((DivergenceKind.PART_GONE, DivergenceKind.PART_MOVED, DivergenceKind.PART_APPEARED))


@dataclass(frozen=True)
class Divergence:
    """One difference: its kind, the part or slot/box it concerns, and a line for people."""

    kind: DivergenceKind
    subject: str
    detail: str = ""
    box: str = ""              # the box concerned (box divergences)


def bin_divergences(kb_in_bin: Mapping[str, str], sensed_in_bin: Mapping[str, str],
                    new_parts: Mapping[str, str]) -> List[Divergence]:
    """Bin parts: the KB's ``part -> bin`` against the sensed one (``new_parts``: part -> bin of the
    records first seen now). A part sensed in a bin the KB has not (a pick in progress, a part given
    up) is no divergence: the KB knows why it left."""
    found: List[Divergence] = []
    for part, kb_bin in sorted(kb_in_bin.items()):
        sensed = sensed_in_bin.get(part)
        if sensed is None:
            found.append(Divergence(DivergenceKind.PART_GONE, part, f"{part} is no longer seen in {kb_bin}"))
        elif sensed != kb_bin:
            found.append(Divergence(DivergenceKind.PART_MOVED, part, f"{part} moved from {kb_bin} to {sensed}"))
    for part, bin_name in sorted(new_parts.items()):
        found.append(Divergence(DivergenceKind.PART_APPEARED, part, f"{part} appeared in {bin_name}"))
    return found


def box_divergences(box: str, kb_filled: AbstractSet[str], kb_strays: int, sensed_filled: AbstractSet[str],
                    sensed_blocked: AbstractSet[str], sensed_strays: int,
                    kb_blocked: AbstractSet[str] = frozenset(),
                    sensed_lost: AbstractSet[str] = frozenset()) -> List[Divergence]:
    """One box read by the belt cameras against the KB: its filled slots, the slots its known strays
    block (``kb_blocked``) and its stray count. ``sensed_lost``: the KB's slots a product no pick can
    lift lies on (upside down after a drop: the slot can never be filled; the re-sensing gives it up)."""
    found: List[Divergence] = []
    for slot in sorted(kb_filled - sensed_filled):
        found.append(Divergence(DivergenceKind.PRODUCT_GONE, slot,
                                f"the product in {slot} of {box} is gone", box))
    lost = set(sensed_lost) - kb_filled
    for slot in sorted((sensed_filled - kb_filled) | (sensed_blocked - kb_blocked - kb_filled) | lost):
        what = "a product no pick can lift" if slot in lost else "a product"
        found.append(Divergence(DivergenceKind.PRODUCT_APPEARED, slot,
                                f"{box} holds {what} at {slot} the knowledge base does not know of", box))
    if sensed_strays > kb_strays:
        found.append(Divergence(DivergenceKind.PRODUCT_APPEARED, f"{box}:strays",
                                f"{box} holds {sensed_strays - kb_strays} product(s) on no slot more than known",
                                box))
    return found


class DivergenceConfirmer:
    """Confirms a difference once seen on every watch for ``confirm_s``; reports each one once.

    ``observe(now_s, found)`` returns the newly confirmed divergences. A difference not seen on a
    watch starts over; one reported is not reported again until it has disappeared (then, if the
    same difference comes back, it is a new event).
    """

    def __init__(self, confirm_s: float) -> None:
        if not confirm_s >= 0:
            raise ValueError("confirm_s must be >= 0")
        self.confirm_s = confirm_s
        self._since: Dict[Tuple[DivergenceKind, str], float] = {}
        self._reported: Set[Tuple[DivergenceKind, str]] = set()

    def observe(self, now_s: float, found: Iterable[Divergence]) -> List[Divergence]:
        current = {(d.kind, d.subject): d for d in found}
        self._since = {key: self._since.get(key, now_s) for key in current}
        self._reported &= set(current)
        confirmed = []
        for key, divergence in sorted(current.items(), key=lambda item: (item[0][0].value, item[0][1])):
            if key not in self._reported and now_s - self._since[key] >= self.confirm_s - 1e-9:
                self._reported.add(key)
                confirmed.append(divergence)
        return confirmed

    def forget(self) -> None:
        """Start over (after a full re-sensing: the KB says what the sensors say)."""
        self._since.clear()
        self._reported.clear()


_TOKEN = re.compile(r"[A-Za-z0-9_\-]+")


def plan_objects(plan_text: str) -> Set[str]:
    """Every object named in a plan's text (``t: (op a b c) [d]`` lines), lower case."""
    names: Set[str] = set()
    for line in plan_text.splitlines():
        start, end = line.find("("), line.find(")")
        if 0 <= start < end:
            names.update(token.lower() for token in _TOKEN.findall(line[start + 1:end])[1:])
    return names


def matters(divergence: Divergence, plan_names: AbstractSet[str], unshipped_boxes: AbstractSet[str]) -> bool:
    """Whether the running plan relies on what changed (then the loop replans).

    A part gone or moved matters when the plan names it (its pick has not started: the KB still has
    it in its bin). A new part never does (the next plan may use it). A box's contents matter while
    the box is still to ship.
    """
    if divergence.kind in (DivergenceKind.PART_GONE, DivergenceKind.PART_MOVED):
        return divergence.subject.lower() in plan_names
    if divergence.kind is DivergenceKind.PART_APPEARED:
        return False
    return divergence.box in unshipped_boxes


def summary(divergences: Sequence[Divergence]) -> Optional[str]:
    """One line for the log, or None for none."""
    return "; ".join(d.detail or f"{d.kind.value} {d.subject}" for d in divergences) or None
