"""Orders into the order book and the knowledge base's slots and goals: pure (no rospy, no KB calls).

The population node collects the orders announced together (:class:`OrderBatch`), books them
(:func:`take_orders`) and sends :func:`slot_updates`, then :func:`goal_updates`; it logs the events.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, List, Sequence, Tuple

from agile_cell.actions.orders import OrderBook, OrderSpec, Slot, upright_note
from agile_cell.actions.population.knowledge import KnowledgeSet, add_updates, order_knowledge, removal_updates
from agile_cell.actions.population.policy import Event
from agile_cell.planning.knowledge.items import FunctionValue, Instance, Update, UpdateType


@dataclass(frozen=True)
class NoFreeBox(Event):
    """Shipments no box is left for."""
    shipment_types: Tuple[str, ...]

    def message(self) -> str:
        return f"no free box for {', '.join(self.shipment_types)}"


@dataclass(frozen=True)
class TurnedUpright(Event):
    """A product wanted upside down goes in upright (see ``orders.upright_note``)."""
    slot: Slot

    def message(self) -> str:
        return upright_note(self.slot)


class OrderBatch:
    """The orders announced together, each once (an order is sent again to a connection made as it was
    announced; order ids are unique). Not thread-safe: the node holds its lock."""

    def __init__(self) -> None:
        self.seen: List[OrderSpec] = []
        self.pending: List[OrderSpec] = []

    def add(self, spec: OrderSpec) -> bool:
        """Keep ``spec`` for the next batch; False if it was seen already."""
        if any(seen.order_id == spec.order_id for seen in self.seen):
            return False
        self.pending.append(spec)
        self.seen.append(spec)
        return True

    def take(self) -> List[OrderSpec]:
        """The pending orders, in the order they came; the batch is empty after."""
        orders, self.pending = self.pending, []
        return orders


@dataclass(frozen=True)
class OrdersTaken:
    """What booking orders changed: the slots ``added`` and ``removed`` (an order update re-makes its
    boxes' slots), the goals and the events to report."""
    added: Tuple[Slot, ...]
    removed: Tuple[Slot, ...]
    knowledge: KnowledgeSet
    events: Tuple[Event, ...]

    @property
    def boxes(self) -> frozenset:
        """The boxes whose slots changed."""
        return frozenset(s.box for s in self.added) | frozenset(s.box for s in self.removed)


def take_orders(book: OrderBook, orders: Sequence[OrderSpec], shipped: Sequence[str]) -> OrdersTaken:
    """Book ``orders`` (in order) into ``book``; ``shipped``: the boxes gone already."""
    added: List[Slot] = []
    removed: List[Slot] = []
    for order in orders:
        new, old = book.add_order(order, shipped)
        added = [s for s in added if s.name not in {o.name for o in old}] + new
        removed += old
    events: List[Event] = [NoFreeBox(tuple(book.unassigned))] if book.unassigned else []
    events += [TurnedUpright(s) for s in book.turned_upright if s in added]
    return OrdersTaken(tuple(added), tuple(removed), order_knowledge(added), tuple(events))


def slot_updates(taken: OrdersTaken) -> List[Update]:
    """Remove the slots re-made, add the new slots' objects and facts (the goals come after)."""
    updates = removal_updates(Instance("slot", s.name) for s in taken.removed)
    return updates + add_updates(KnowledgeSet(taken.knowledge.instances, taken.knowledge.facts))


def goal_updates(taken: OrdersTaken, sensed: Iterable[Update]) -> List[Update]:
    """The ``sensed`` updates of the new slots (the functions of the boxes whose slots changed only),
    then the orders' goals."""
    boxes = taken.boxes
    updates = [u for u in sensed if not isinstance(u.item, FunctionValue) or (u.item.args and u.item.args[0] in boxes)]
    return updates + [Update(UpdateType.ADD_GOAL, goal) for goal in taken.knowledge.goals]


def order_line(spec: OrderSpec) -> str:
    """One line on an order announced."""
    return f"order {spec.order_id}: " + "; ".join(f"{s.shipment_type}: {len(s.products)} products"
                                                  for s in spec.shipments)


def taken_line(taken: OrdersTaken, orders: Sequence[OrderSpec], book: OrderBook) -> str:
    """One line on the orders booked."""
    return (f"{len(taken.added)} slot(s) and {len(taken.knowledge.goals)} goal(s) added for "
            f"{', '.join(o.order_id for o in orders)} (boxes: "
            f"{', '.join(f'{b} <- {s}' for s, b in book.box_of_shipment.items())})")
