"""Which ``can_place`` facts the population withdraws after the action layer found a motion impossible (pure).

Two sources (latched topics of the action interfaces, see :mod:`agile_cell.actions.world_model`):

* place exclusions ``(station, box, offset)``: no place of the part held now from that station into
  that box at that offset; they hold until the gripper holds another part (the topic is cleared);
* discard exclusions ``station`` (lines of one word on the place topic): no discard of the part held
  now at that station; ``can_discard`` is withdrawn until the gripper holds another part;
* take-out exclusions ``(stray, station, box, offset)``: no take-out of that stray from there; since
  the domain ties a take-out to ``can_place``, that place is withdrawn while the stray is in a box.

:meth:`PlaceExclusions.changes` says which facts to remove and which to give back so that the
knowledge base withdraws exactly the ones excluded now (``can_place`` and ``can_discard`` facts).
"""
from __future__ import annotations

from typing import Iterable, List, Sequence, Set, Tuple

from agile_cell.planning.knowledge.items import Fact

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
        self.discards: Set[str] = set()
        self.take_outs: Set[TakeOut] = set()
        self.withdrawn: Set[Fact] = set()

    def set_places(self, places: Iterable[Place], discards: Iterable[str] = ()) -> List[Tuple[str, ...]]:
        """Replace the place and discard exclusions (the topic holds all of them); returns the new ones."""
        places, discards = set(places), set(discards)
        new = sorted(places - self.places) + [(station,) for station in sorted(discards - self.discards)]
        self.places, self.discards = places, discards
        return new

    def add_take_outs(self, take_outs: Iterable[TakeOut]) -> List[TakeOut]:
        """Add take-out exclusions (they are never lifted); returns the new ones."""
        new = sorted(set(take_outs) - self.take_outs)
        self.take_outs |= set(new)
        return new

    def changes(self, strays_present: Iterable[str]) -> Tuple[List[Fact], List[Fact]]:
        """(facts to withdraw, to give back) given the strays in boxes now."""
        present = set(strays_present)
        places = set(self.places) | {(s, x, o) for r, s, x, o in self.take_outs if r in present}
        wanted = {Fact("can_place", place) for place in places} | {Fact("can_discard", (s,)) for s in self.discards}
        withdraw = sorted(wanted - self.withdrawn, key=str)
        give_back = sorted(self.withdrawn - wanted, key=str)
        self.withdrawn = wanted
        return withdraw, give_back


def describe_place_exclusion(words: Sequence[str]) -> str:
    """A line for people: an excluded discard (``station``) or place (``station box offset``)."""
    if len(words) == 1:
        return f"no discard at {words[0]} with the part held now: left out until the gripper holds another part"
    return (f"no place into {words[1]} at {words[2]} from {words[0]} with the part held now: left out until the "
            "gripper holds another part")


def describe_take_out_exclusion(words: Sequence[str]) -> str:
    """A line for people: an excluded take-out (``stray station box offset``)."""
    stray, station, box, offset = words
    return (f"no take-out of {stray} from {box} at {offset} from {station}: that place is left out while "
            f"{stray} lies there")

