"""Orders as the planning model sees them: slots (ordered products) and box assignment (pure).

Each product of each shipment is a *slot* ``<shipment_type>_p<i>``: a type and a pose in
the box frame. Each shipment gets one box: shipments are assigned in announcement order to
the free box nearest the drone (the rightmost), because the drone takes boxes right to left.
An order update (``<order>_update_<n>``) keeps its base order's shipment types and replaces
the products of every shipment whose box has not been shipped.

A product wanted upside down (ARIAC 2018's flipped products: its up axis below the horizontal,
such as a pulley at roll pi) cannot be turned over by the vacuum gripper, which holds a part by
its top face from above: its slot takes the same yaw right side up (:func:`upright`), so the
product is placed and scores its presence and the all-products bonus; ARIAC's pose check fails
on the flip (before, the cell tried every station and gave up, with the part stuck in the gripper).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from agile_cell.cell.naming import slot_name
from agile_cell.cell.poses import Quat, Vec3, quat_to_rpy, rotate_vector, rpy_to_quat, yaw_of_quat


@dataclass(frozen=True)
class ProductSpec:
    """An ordered product: type and pose in the box frame."""

    type: str
    xyz: Vec3
    quat: Quat


@dataclass(frozen=True)
class ShipmentSpec:
    """A shipment: its type and products."""

    shipment_type: str
    products: Tuple[ProductSpec, ...]


@dataclass(frozen=True)
class OrderSpec:
    """An announced order (the content of an ARIAC Order message)."""

    order_id: str
    shipments: Tuple[ShipmentSpec, ...]


@dataclass(frozen=True)
class Slot:
    """One ordered product to be put in one box."""

    name: str
    box: str
    shipment_type: str
    type: str
    xyz: Vec3
    quat: Quat

    @property
    def rpy(self) -> Vec3:
        """Roll, pitch, yaw of the slot pose in the box frame."""
        return quat_to_rpy(self.quat)


def upright(quat: Quat) -> Optional[Quat]:
    """The orientation, right side up with the same yaw, of a product wanted upside down (its up
    axis below the horizontal); None for one wanted right side up (or on its side)."""
    if rotate_vector(quat, (0.0, 0.0, 1.0))[2] >= 0.0:
        return None
    return rpy_to_quat(0.0, 0.0, yaw_of_quat(quat))


def upright_note(slot: Slot) -> str:
    """The warning for a slot :func:`upright` turned over."""
    return (f"{slot.name} wants its {slot.type} upside down; no grasp turns a part over: it is placed right side "
            f"up (its presence scores, not its pose)")


class OrderBook:
    """Shipments, their boxes and their slots, as orders arrive.

    Args:
        boxes_right_to_left: every box in the order the drone can take them.
    """

    def __init__(self, boxes_right_to_left: Sequence[str]) -> None:
        self._boxes = list(boxes_right_to_left)
        self._box_of: Dict[str, str] = {}          # shipment type -> box
        self._slots: Dict[str, List[Slot]] = {}    # shipment type -> slots
        self.unassigned: List[str] = []            # shipment types without a free box
        self.turned_upright: List[Slot] = []       # slots of products wanted upside down (upright)

    @property
    def box_of_shipment(self) -> Dict[str, str]:
        """shipment type -> box."""
        return dict(self._box_of)

    def shipment_of_box(self, box: str) -> Optional[str]:
        """The shipment type assigned to ``box`` (None if free)."""
        for shipment_type, assigned in self._box_of.items():
            if assigned == box:
                return shipment_type
        return None

    def free_boxes(self, shipped: Iterable[str] = ()) -> List[str]:
        """Boxes without a shipment, right to left (shipped boxes excluded)."""
        gone = set(shipped)
        taken = set(self._box_of.values())
        return [box for box in self._boxes if box not in taken and box not in gone]

    def slots(self) -> List[Slot]:
        """Every slot of every assigned shipment."""
        return [slot for slots in self._slots.values() for slot in slots]

    def slots_of_box(self, box: str) -> List[Slot]:
        """The slots of the shipment assigned to ``box``."""
        shipment = self.shipment_of_box(box)
        return list(self._slots.get(shipment, [])) if shipment else []

    def add_order(self, order: OrderSpec,
                  shipped: Iterable[str] = ()) -> Tuple[List[Slot], List[Slot]]:
        """Take an order (or an update); returns (slots added, slots removed).

        An update removes every old slot of a shipment and adds the new ones (names may repeat).

        A new shipment type takes the rightmost free box; a known one (an update) keeps its
        box and gets the new products, unless that box has been shipped (then it is left
        alone, as ARIAC ignores updates of submitted shipments).
        """
        shipped = set(shipped)
        added: List[Slot] = []
        removed: List[Slot] = []
        for shipment in order.shipments:
            box = self._box_of.get(shipment.shipment_type)
            if box is None:
                free = self.free_boxes(shipped)
                if not free:
                    if shipment.shipment_type not in self.unassigned:
                        self.unassigned.append(shipment.shipment_type)
                    continue
                box = free[0]
                self._box_of[shipment.shipment_type] = box
            elif box in shipped:
                continue
            removed += self._slots.pop(shipment.shipment_type, [])
            slots = []
            for index, product in enumerate(shipment.products):
                turned = upright(tuple(product.quat))
                slots.append(Slot(slot_name(shipment.shipment_type, index), box, shipment.shipment_type,
                                  product.type, tuple(product.xyz), turned or tuple(product.quat)))
                if turned is not None:
                    self.turned_upright.append(slots[-1])
            self._slots[shipment.shipment_type] = slots
            added += slots
        return added, removed
