"""What each plan action means for the plan picture, for the cell model and the paper model.

Both domains use the same action names, so the adapters are keyed on ``(name, arity)``:

==================================  ======  ==========================================================
action                              model   meaning
==================================  ======  ==========================================================
``ur_move(a from to)``              both    arm ``a`` travels from ``from`` to ``to`` (stations, yellow
                                            boxes, or a shipping box in the paper model)
``ur_pick(a s p k b)``              cell    arm at station ``s`` picks part ``p`` (type ``k``) from bin ``b``
``ur_place(a s k l x o)``           cell    arm at ``s`` places type ``k`` into slot ``l`` of box ``x``
``shippingbox_move(from to)``       cell    the belt moves every box from offset ``from`` to ``to``
``ship_box(x o)``                   cell    the drone collects box ``x`` (belt at offset ``o``)
``ur_pick(ur locA locB piece)``     paper   arm at ``locA`` picks ``piece`` from ``locB``
``ur_place(ur locA locB piece)``    paper   arm at ``locA`` places ``piece`` into box ``locB``
``shippingbox_move(sb1 sb2 f t f2 t2)`` paper  box ``sb1`` goes ``f``->``t``, ``sb2`` goes ``f2``->``t2``
``ur_pick(ur loc piece)``           printed the paper's section 4.1.3 output (pick at ``loc``)
``ur_place_fast(ur piece locA box)`` printed the paper's section 4.1.3 output
``shippingbox_move(box from to)``   printed one box moves
==================================  ======  ==========================================================

Anything else is "unknown": still counted in the parallel band and listed, never drawn as a path.
Pick labels are the part type (cell) or the piece (paper); place labels the slot (cell) or the piece.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable, Dict, Optional, Tuple, Union

from agile_cell.cell import naming
from agile_cell.cell.layout import BELT_POSITIONS
from agile_cell.planning.plan import PlannedAction

#: The logical positions of the belt and the bins, bottom to top of the picture (index = position).
PLACE_NAMES: Tuple[str, ...] = BELT_POSITIONS
#: The same rows as the paper names them.
PAPER_PLACE_NAMES: Tuple[str, ...] = ("left_nomansland", "yellowbox1", "yellowbox2", "yellowbox3", "yellowbox4",
                                      "yellowbox5", "right_nomansland")
RIGHT_NOMANSLAND_INDEX = len(PLACE_NAMES) - 1

_NUMBERED_PLACE = re.compile(r"(?:bin|yellowbox)(\d+)")
_BOX_NAME = re.compile(r"shipping_?box")

CELL_MODEL = "cell"
PAPER_MODEL = "paper"


def place_index(name: str) -> Optional[int]:
    """The position index of a fixed place: ``left_nomansland`` 0, ``bin3``/``yellowbox3``/``station_bin3`` 3,
    ``right_nomansland`` 6; None for anything else (shipping boxes move, see the timeline)."""
    key = name.lower()
    if key.startswith(naming.STATION_PREFIX):
        key = key[len(naming.STATION_PREFIX):]
    if key == PLACE_NAMES[0]:
        return 0
    if key == PLACE_NAMES[-1]:
        return RIGHT_NOMANSLAND_INDEX
    match = _NUMBERED_PLACE.fullmatch(key)
    return int(match.group(1)) if match else None


def belt_offset(name: str) -> Optional[int]:
    """``belt_offset_m2`` -> -2, ``belt_offset_1`` -> 1; None if ``name`` is no belt offset."""
    try:
        return naming.offset_value(name)
    except ValueError:
        return None


def looks_like_box(name: str) -> bool:
    """True for ``shipping_box_0``, ``shippingbox1``... (used when no problem says what a box is)."""
    return _BOX_NAME.search(name.lower()) is not None


@dataclass(frozen=True)
class ArmMove:
    arm: str
    from_loc: str
    to_loc: str


@dataclass(frozen=True)
class ArmPick:
    arm: str
    at_loc: str
    source_loc: str
    label: str


@dataclass(frozen=True)
class ArmPlace:
    arm: str
    at_loc: str
    box: str
    label: str
    offset: Optional[int] = None  # cell model: the belt offset the place needs


@dataclass(frozen=True)
class BoxesMove:
    """Named boxes move between named places (paper model): ``(box, from_loc, to_loc)`` each."""
    moves: Tuple[Tuple[str, str, str], ...]


@dataclass(frozen=True)
class BeltMove:
    """Every box on the belt moves from belt offset ``from_offset`` to ``to_offset`` (cell model)."""
    from_offset: int
    to_offset: int


@dataclass(frozen=True)
class BoxShip:
    box: str
    offset: Optional[int]


Meaning = Union[ArmMove, ArmPick, ArmPlace, BoxesMove, BeltMove, BoxShip]
_Adapter = Callable[[Tuple[str, ...]], Optional[Meaning]]


def _belt_move(args: Tuple[str, ...]) -> Optional[Meaning]:
    start, end = belt_offset(args[0]), belt_offset(args[1])
    return None if start is None or end is None else BeltMove(start, end)


#: (name, arity) -> (model, adapter)
ADAPTERS: Dict[Tuple[str, int], Tuple[str, _Adapter]] = {
    ("ur_move", 3): ("both", lambda a: ArmMove(a[0], a[1], a[2])),
    ("ur_pick", 5): (CELL_MODEL, lambda a: ArmPick(a[0], a[1], a[4], a[3])),
    ("ur_place", 6): (CELL_MODEL, lambda a: ArmPlace(a[0], a[1], a[4], a[3], belt_offset(a[5]))),
    ("shippingbox_move", 2): (CELL_MODEL, _belt_move),
    ("ship_box", 2): (CELL_MODEL, lambda a: BoxShip(a[0], belt_offset(a[1]))),
    ("ur_pick", 4): (PAPER_MODEL, lambda a: ArmPick(a[0], a[1], a[2], a[3])),
    ("ur_place", 4): (PAPER_MODEL, lambda a: ArmPlace(a[0], a[1], a[2], a[3])),
    ("shippingbox_move", 6): (PAPER_MODEL, lambda a: BoxesMove(((a[0], a[2], a[3]), (a[1], a[4], a[5])))),
    ("ur_pick", 3): (PAPER_MODEL, lambda a: ArmPick(a[0], a[1], a[1], a[2])),
    ("ur_place_fast", 4): (PAPER_MODEL, lambda a: ArmPlace(a[0], a[2], a[3], a[1])),
    ("shippingbox_move", 3): (PAPER_MODEL, lambda a: BoxesMove(((a[0], a[1], a[2]),))),
}


def interpret(action: PlannedAction) -> Tuple[Optional[str], Optional[Meaning]]:
    """``(model, meaning)`` of one action; ``(None, None)`` for an action no adapter knows."""
    entry = ADAPTERS.get((action.name.lower(), len(action.args)))
    if entry is None:
        return None, None
    model, adapter = entry
    meaning = adapter(tuple(arg.lower() for arg in action.args))
    return (model, meaning) if meaning is not None else (None, None)


def kind_of(meaning: Optional[Meaning]) -> str:
    """``move``, ``pick``, ``place``, ``belt``, ``ship`` or ``unknown``."""
    kinds = ((ArmMove, "move"), (ArmPick, "pick"), (ArmPlace, "place"), (BoxesMove, "belt"), (BeltMove, "belt"),
             (BoxShip, "ship"))
    return next((kind for cls, kind in kinds if isinstance(meaning, cls)), "unknown")


def lane_of(meaning: Optional[Meaning]) -> str:
    """The row of the action chart: ``arm <name>``, ``belt``, ``drone`` or ``other``."""
    if isinstance(meaning, (ArmMove, ArmPick, ArmPlace)):
        return f"arm {meaning.arm}"
    if isinstance(meaning, (BoxesMove, BeltMove)):
        return "belt"
    if isinstance(meaning, BoxShip):
        return "drone"
    return "other"
