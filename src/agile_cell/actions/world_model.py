"""What the knowledge population knows beside the KB's facts, as plain types (pure).

The population publishes it latched on :data:`CELL_MODEL_TOPIC` (``agile_cell/CellModel``,
whole on every change); the action interfaces read the parts' registered poses, the slots'
poses in their boxes and the boxes' shipments from it. The action interfaces publish what the
gripper holds, latched on :data:`HELD_TYPE_TOPIC` (``std_msgs/String``, '' for nothing); the
population reads it when it re-senses ``holding``.

A typed latched topic rather than the knowledge base: poses are not PDDL facts, and rather
than the parameter server: it is typed, one message is one consistent state, and a reader is
told when it changes.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Optional, Tuple

from agile_cell.actions.box_contents import Stray
from agile_cell.actions.orders import Slot
from agile_cell.actions.part_registry import PartRecord

CELL_MODEL_TOPIC = "/knowledge_population/cell_model"
HELD_TYPE_TOPIC = "/cell_actions/held_type"
#: Parts the action interfaces found unreachable by any means (latched std_msgs/String: the names,
#: space separated, every one so far); the population keeps them out of ``in_bin``.
EXCLUDED_PARTS_TOPIC = "/cell_actions/excluded_parts"
#: Places the action interfaces found impossible with the part the gripper holds now (latched
#: std_msgs/String: one ``station box offset`` per line, or a ``station`` alone for a discard there,
#: '' once the gripper holds another part or none); the population removes those ``can_place`` (and
#: ``can_discard``) facts meanwhile.
EXCLUDED_PLACES_TOPIC = "/cell_actions/excluded_places"
#: Take-outs the action interfaces found impossible (latched std_msgs/String: one
#: ``stray station box offset`` per line, every one so far): no grasp or rail shift takes that
#: stray out of that box from that station at that offset; the population should not plan it again.
EXCLUDED_TAKE_OUTS_TOPIC = "/cell_actions/excluded_take_outs"


@dataclass(frozen=True)
class BoxInfo:
    """A shipping box: the shipment it carries ('' while unassigned) and where it started."""

    name: str
    shipment_type: str = ""
    start_position: str = ""


@dataclass(frozen=True)
class WorldModel:
    """The content of one CellModel message."""

    parts: Mapping[str, PartRecord] = field(default_factory=dict)
    slots: Mapping[str, Slot] = field(default_factory=dict)
    boxes: Mapping[str, BoxInfo] = field(default_factory=dict)
    belt_offsets: Tuple[str, ...] = ()
    strays: Mapping[str, Stray] = field(default_factory=dict)

    def part(self, name: str) -> Optional[PartRecord]:
        """The registered part ``name`` (None if not registered)."""
        return self.parts.get(name)

    def slot(self, name: str) -> Optional[Slot]:
        """The slot ``name`` (None if no order has it)."""
        return self.slots.get(name)

    def stray(self, name: str) -> Optional[Stray]:
        """The stray ``name`` (None if no box holds it now)."""
        return self.strays.get(name)

    def shipment_of(self, box: str) -> str:
        """The shipment assigned to ``box`` ('' if none)."""
        info = self.boxes.get(box)
        return info.shipment_type if info is not None else ""
