"""ARIAC 2018's delivery drone, collecting boxes at ``right_nomansland`` (the +y end).

States cycle ``ready_to_collect`` -> ``collecting`` (5 s) -> ``collected`` (0.5 s) ->
``returning`` (5 s) -> ``ready_to_collect``. :meth:`Drone.ship` succeeds only in
``ready_to_collect`` with a box waiting in the collection zone (box centre within
``PICKUP_TOLERANCE_M`` of the position, belt stopped). The box's contents are snapshotted
and handed to ``submit`` at that sim time (ARIAC scores at the drone call), then the box
and the parts inside it leave the simulation at once. A shipment type ``submit`` does not
know still removes the box, unscored (ARIAC).
"""
from __future__ import annotations

from enum import Enum
from typing import Callable, List, Optional, Tuple

from agile_cell.cell import layout
from agile_cell.sim.conveyor import Conveyor
from agile_cell.sim.world import ContentItem, World

PICKUP_TOLERANCE_M = 0.1
COLLECTING_S = 5.0
COLLECTED_S = 0.5
RETURNING_S = 5.0


class DroneState(str, Enum):
    """Values published on ``/ariac/drone/state``."""

    READY_TO_COLLECT = "ready_to_collect"
    COLLECTING = "collecting"
    COLLECTED = "collected"
    RETURNING = "returning"


_NEXT = {DroneState.COLLECTING: (DroneState.COLLECTED, COLLECTED_S),
         DroneState.COLLECTED: (DroneState.RETURNING, RETURNING_S),
         DroneState.RETURNING: (DroneState.READY_TO_COLLECT, 0.0)}

# submit(shipment_type, contents, time_s) -> True if the shipment type was known and scored
SubmitFn = Callable[[str, List[ContentItem], float], bool]


class Drone:
    """The drone's state machine and the ship service; :meth:`update` after each step."""

    def __init__(self, world: World, conveyor: Conveyor, submit: SubmitFn,
                 keep_bodies: Callable[[], List[int]] = lambda: [],
                 position: str = layout.DRONE_POSITION,
                 pickup_tolerance_m: float = PICKUP_TOLERANCE_M) -> None:
        self.world = world
        self.conveyor = conveyor
        self.submit = submit
        self.keep_bodies = keep_bodies
        self.pickup_y_m = layout.BELT_POSITION_Y_M[position]
        self.pickup_tolerance_m = pickup_tolerance_m
        self.state = DroneState.READY_TO_COLLECT
        self._state_ends_s = 0.0
        self.shipped: List[Tuple[str, str, float]] = []   # (box, shipment_type, time_s)

    @property
    def state_name(self) -> str:
        """The state as ARIAC's string."""
        return self.state.value

    def waiting_box(self) -> Optional[str]:
        """The box in the collection zone, if any."""
        for name, (xyz, _) in self.world.box_poses().items():
            if (abs(xyz[1] - self.pickup_y_m) <= self.pickup_tolerance_m
                    and abs(xyz[0] - layout.BELT_X_M) <= self.pickup_tolerance_m):
                return name
        return None

    def ship(self, shipment_type: str, now_s: float) -> Tuple[bool, str]:
        """Collect the waiting box as ``shipment_type``; returns (success, message)."""
        if self.state != DroneState.READY_TO_COLLECT:
            return False, f"drone is not ready to collect (state '{self.state.value}')"
        box = self.waiting_box()
        if box is None:
            return False, "no shipping box is waiting at the drone collection zone"
        if not self.conveyor.is_stopped:
            return False, "the conveyor belt must be stopped for the drone to collect"
        contents = self.world.box_contents(box)
        scored = self.submit(shipment_type, contents, now_s)
        self.world.remove_box(box, keep_bodies=self.keep_bodies())
        self.shipped.append((box, shipment_type, now_s))
        self.state = DroneState.COLLECTING
        self._state_ends_s = now_s + COLLECTING_S
        if not scored:
            return True, (f"shipment type '{shipment_type}' is not expected: "
                          f"{box} removed unscored")
        return True, f"{box} collected as '{shipment_type}' with {len(contents)} products"

    def update(self, now_s: float) -> None:
        """Advance the animation states."""
        while self.state != DroneState.READY_TO_COLLECT and now_s + 1e-9 >= self._state_ends_s:
            self.state, duration_s = _NEXT[self.state]
            self._state_ends_s += duration_s
