"""What lies in a shipping box, against what should (pure).

The products a box camera sees in a box are matched to the box's slots: a product of a slot's
type at the slot's pose by ARIAC's checks (``agile_cell.cell.pose_rules``: 3 cm, no flip, yaw
within 0.1 rad) and not reported faulty by quality control fills it, one product per slot,
nearest first. Every other product is a :class:`Stray`: misplaced (its type is
ordered but it fills no slot), unwanted (no slot of its type), or faulty. A stray *blocks* the
slot whose place it occupies (the nearest slot within :data:`BLOCKING_DISTANCE_M` that it does
not fill): that slot is neither filled nor free until the stray is taken out.

A product lying too far over to be picked (its axis tilted past the pick's limit,
``cell.pose_rules.liftable``: upside down after a drop, say) is *stuck*, not a stray:
no action can take it out, so it ships with its box, and the slot whose place it occupies is
*lost* (nothing can be put there). Counted as a stray it held its box back for ever: every
station's take-out failed and the loop gave up (GEAR's qual2b, a dropped disk landing upside down).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, FrozenSet, List, Optional, Sequence, Set, Tuple

from agile_cell.actions.orders import Slot
from agile_cell.cell.naming import FAULTY_KIND, stray_name
from agile_cell.cell.pose_rules import liftable, orientation_ok, position_ok
from agile_cell.cell.poses import Quat, Vec3, planar_distance

#: A stray this close (xy, box frame) to a slot's position occupies its place (a part's footprint
#: radius is 0.04-0.07 m; two parts closer than this would touch).
BLOCKING_DISTANCE_M = 0.10
#: A quality-control report within this of a product (xy, box frame) is about that product.
FAULTY_MATCH_M = 0.03
#: A product this close (xy, box frame) to a known stray of its type is that stray (still there).
SAME_STRAY_M = 0.02


@dataclass(frozen=True)
class Stray:
    """A product in a box that fills no slot.

    Attributes:
        name: the PDDL object (``stray_<i>``), stable while the product stays put.
        box: the box it lies in.
        type: its ARIAC type.
        faulty: quality control reported it (its PDDL kind is then ``faulty``).
        blocks: the slot whose place it occupies ('' for none).
        xyz, quat: its pose in the box frame, as last sensed.
    """

    name: str
    box: str
    type: str
    faulty: bool
    blocks: str
    xyz: Vec3
    quat: Quat

    @property
    def kind(self) -> str:
        """Its PDDL ptype: ``faulty`` for a faulty product, else its type."""
        return FAULTY_KIND if self.faulty else self.type


@dataclass(frozen=True)
class Product:
    """A product the box camera sees: type and pose in the box frame."""

    type: str
    xyz: Vec3
    quat: Quat


@dataclass(frozen=True)
class BoxReading:
    """What lies in one box against its slots.

    Attributes:
        filled: the slots a good product fills at its pose.
        blocked: the slots a stray occupies (neither filled nor free).
        strays: every other product the arm can take out, named (known ones keep their names).
        stuck: the products it cannot (see the module docstring), named as strays are.
        lost: the slots a stuck product occupies.
    """

    filled: FrozenSet[str]
    blocked: FrozenSet[str]
    strays: Tuple[Stray, ...]
    stuck: Tuple[Stray, ...] = ()
    lost: FrozenSet[str] = frozenset()


def is_faulty(product: Product, faulty_xy: Sequence[Sequence[float]]) -> bool:
    """A quality-control report lies within FAULTY_MATCH_M of the product."""
    return any(planar_distance(product.xyz, xy) <= FAULTY_MATCH_M for xy in faulty_xy)


def read_box(box: str, slots: Sequence[Slot], products: Sequence[Product],
             faulty_xy: Sequence[Sequence[float]] = (), known: Sequence[Stray] = (),
             next_index: int = 1) -> Tuple[BoxReading, int]:
    """Match ``products`` (box frame) to the box's ``slots``; the rest are strays.

    ``faulty_xy``: where quality control reported faulty products (box frame). ``known``: the
    strays of the previous reading (a product within SAME_STRAY_M of one of its type keeps its
    name). New strays are named from ``next_index`` on; returns the reading and the next free
    index.
    """
    slots = [slot for slot in slots if slot.box == box]
    pairs = []
    for slot in slots:
        for index, product in enumerate(products):
            if (product.type == slot.type and not is_faulty(product, faulty_xy)
                    and position_ok(product.xyz, slot.xyz) and orientation_ok(product.quat, slot.quat)):
                pairs.append((planar_distance(product.xyz, slot.xyz), slot.name, index))
    filled: Set[str] = set()
    used: Set[int] = set()
    for _, name, index in sorted(pairs):
        if name not in filled and index not in used:
            filled.add(name)
            used.add(index)
    blocked: Dict[str, int] = {}
    rest = [index for index in range(len(products)) if index not in used]
    candidates = []
    for index in rest:
        for slot in slots:
            if slot.name in filled:
                continue
            gap = planar_distance(products[index].xyz, slot.xyz)
            if gap <= BLOCKING_DISTANCE_M:
                candidates.append((gap, slot.name, index))
    for _, name, index in sorted(candidates):
        if name not in blocked and index not in blocked.values():
            blocked[name] = index
    blocks_of = {index: name for name, index in blocked.items()}
    strays: List[Stray] = []
    stuck: List[Stray] = []
    taken: Set[str] = set()
    for index in rest:
        product = products[index]
        name = _known_name(box, product, known, taken)
        if name is None:
            name = stray_name(next_index)
            next_index += 1
        taken.add(name)
        (strays if liftable(product.quat) else stuck).append(
            Stray(name, box, product.type, is_faulty(product, faulty_xy), blocks_of.get(index, ""),
                  tuple(product.xyz), tuple(product.quat)))
    lost = frozenset(stray.blocks for stray in stuck if stray.blocks)
    return BoxReading(frozenset(filled), frozenset(blocked) - lost, tuple(strays), tuple(stuck), lost), next_index


def _known_name(box: str, product: Product, known: Sequence[Stray], taken: Set[str]) -> Optional[str]:
    best: Optional[Tuple[float, str]] = None
    for stray in known:
        if stray.box != box or stray.type != product.type or stray.name in taken:
            continue
        gap = planar_distance(stray.xyz, product.xyz)
        if gap <= SAME_STRAY_M and (best is None or gap < best[0]):
            best = (gap, stray.name)
    return best[1] if best else None


class BoxWatch:
    """What the population knows of every box's contents between readings (pure).

    Quality control reports faulty products only while a box rests under a sensor; the reports
    are remembered (box frame) until the product they are about leaves the box, so a faulty
    product stays a stray after the box moved on. Strays keep their names while they stay put.
    """

    def __init__(self) -> None:
        self.faulty_xy: Dict[str, List[Vec3]] = {}
        self.strays: Dict[str, Stray] = {}
        self.stuck: Dict[str, Tuple[Stray, ...]] = {}      # box -> its stuck products, as last read
        self._next_index = 1

    def quality_control(self, box: str, faulty_xy: Sequence[Sequence[float]]) -> List[Vec3]:
        """A complete quality-control reading of ``box`` (every faulty product in it); returns the
        reports that are new."""
        old = self.faulty_xy.get(box, [])
        new = [tuple(xy) for xy in faulty_xy if not any(planar_distance(xy, o) <= FAULTY_MATCH_M for o in old)]
        self.faulty_xy[box] = [tuple(xy) for xy in faulty_xy]
        return new

    def taken_out(self, name: str) -> None:
        """The stray ``name`` left its box (an action took it out): forget it and the quality-control
        reports about it, so that a product placed where it lay is judged by its own reports."""
        stray = self.strays.pop(name, None)
        if stray is not None:
            self.faulty_xy[stray.box] = [xy for xy in self.faulty_xy.get(stray.box, [])
                                         if planar_distance(xy, stray.xyz) > FAULTY_MATCH_M]

    def read(self, box: str, slots: Sequence[Slot], products: Sequence[Product]) -> BoxReading:
        """Read ``box``'s ``products`` (box frame); forgets reports and strays no longer there."""
        faulty = [xy for xy in self.faulty_xy.get(box, [])
                  if any(planar_distance(xy, p.xyz) <= FAULTY_MATCH_M for p in products)]
        self.faulty_xy[box] = faulty
        known = [s for s in self.strays.values() if s.box == box] + list(self.stuck.get(box, ()))
        reading, self._next_index = read_box(box, slots, products, faulty, known, self._next_index)
        for stray in known:
            self.strays.pop(stray.name, None)
        self.strays.update({s.name: s for s in reading.strays})
        self.stuck[box] = reading.stuck
        return reading

    def lost_slots(self) -> Set[str]:
        """The slots a stuck product occupies, in every box as last read."""
        return {stray.blocks for stuck in self.stuck.values() for stray in stuck if stray.blocks}
