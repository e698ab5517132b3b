"""Which ``can_place`` facts the population withdraws after the action layer found a motion impossible (pure).

Two sources (latched topics of the action interfaces, see :mod:`agile_cell.actions.world_model`):

* place exclusions ``(station, box, offset)``: no place of the part held now from that station into
  that box at that offset; they hold until the gripper holds another part (the topic is cleared);
* take-out exclusions ``(stray, station, box, offset)``: no take-out of that stray from there; since
  the domain ties a take-out to ``can_place``, that place is withdrawn while the stray is in a box.

:meth:`PlaceExclusions.changes` says which facts to remove and which to give back so that the
knowledge base withdraws exactly the ones excluded now.
"""
from __future__ import annotations

from typing import Iterable, List, Set, Tuple

Place = Tuple[str, str, str]
TakeOut = Tuple[str, str, str, str]


def parse_lines(text: str, words: int) -> Set[Tuple[str, ...]]:
    """The lines of ``text`` with exactly ``words`` words, as tuples (others are ignored)."""
    lines = (tuple(line.split()) for line in text.splitlines())
    return {line for line in lines if len(line) == words}


class PlaceExclusions:
    """The excluded places and take-outs, and the ``can_place`` facts withdrawn for them."""

    def __init__(self) -> None:
        self.places: Set[Place] = set()
        self.take_outs: Set[TakeOut] = set()
        self.withdrawn: Set[Place] = set()

    def set_places(self, places: Iterable[Place]) -> List[Place]:
        """Replace the place exclusions (the topic holds all of them); returns the new ones."""
        places = set(places)
        new = sorted(places - self.places)
        self.places = places
        return new

    def add_take_outs(self, take_outs: Iterable[TakeOut]) -> List[TakeOut]:
        """Add take-out exclusions (they are never lifted); returns the new ones."""
        new = sorted(set(take_outs) - self.take_outs)
        self.take_outs |= set(new)
        return new

    def changes(self, strays_present: Iterable[str]) -> Tuple[List[Place], List[Place]]:
        """(``can_place`` facts to withdraw, to give back) given the strays in boxes now."""
        present = set(strays_present)
        wanted = set(self.places) | {(s, x, o) for r, s, x, o in self.take_outs if r in present}
        withdraw = sorted(wanted - self.withdrawn)
        give_back = sorted(self.withdrawn - wanted)
        self.withdrawn = wanted
        return withdraw, give_back
