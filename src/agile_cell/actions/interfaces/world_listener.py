"""The knowledge population's CellModel as the action interfaces see it (latched topic cache)."""
from __future__ import annotations

import threading
import time
from typing import Callable, Optional, TypeVar

import rospy

from agile_cell.actions.messages import world_model_of
from agile_cell.actions.world_model import CELL_MODEL_TOPIC, WorldModel
from agile_cell.msg import CellModel

T = TypeVar("T")
MODEL_WAIT_S = 2.0        # wall s to wait for a part or slot the latest model does not have yet


class WorldModelListener:
    """The latest ``agile_cell/CellModel`` on ``topic``, converted once per message."""

    def __init__(self, topic: str = CELL_MODEL_TOPIC) -> None:
        self._changed = threading.Condition()
        self._model = WorldModel()
        self._sub = rospy.Subscriber(topic, CellModel, self._on_model, queue_size=1)

    def _on_model(self, msg: CellModel) -> None:
        model = world_model_of(msg)
        with self._changed:
            self._model = model
            self._changed.notify_all()

    @property
    def model(self) -> WorldModel:
        """The latest model (empty before the first message)."""
        with self._changed:
            return self._model

    def find(self, lookup: Callable[[WorldModel], Optional[T]], timeout_s: float = MODEL_WAIT_S) -> Optional[T]:
        """``lookup(model)`` once it is not None, waiting up to ``timeout_s`` wall s for new models."""
        deadline = time.monotonic() + timeout_s
        with self._changed:
            while True:
                found = lookup(self._model)
                remaining = deadline - time.monotonic()
                if found is not None or remaining <= 0.0 or rospy.is_shutdown():
                    return found
                self._changed.wait(remaining)
