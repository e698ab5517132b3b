"""GEAR's belt population (``belt_models``): which model to put on the belt, and when (pure).

GEAR 2.1.7 runs one population plugin for the belt, activated when the competition starts:

* Its object sequence is every ``belt_models`` entry sorted by time. An object's time counts from
  the previous spawn (the plugin resets its clock after each one), not from the start.
* That clock runs at the belt's rate: the conveyor sends it power / 100 as a rate modifier (0
  before the belt is first powered), so nothing spawns while the belt stands still. Here the
  belt may run either way, so the rate is |power| / 100.
* When the sequence is used up it starts again (GEAR's ``loop_forever``).
* A spawned object is named ``<type>_<index>``; each type's index starts at the number of boxes
  on the belt at the start and counts up. GEAR inserts a pool of ``belt_population_cycles`` x
  (entries of that type) models per type, indices 0..pool-1, and a spawn only moves an unused
  pool model onto the belt: once the index passes the pool, nothing more of that type appears.

:class:`BeltPopulation` keeps that state; ``update(dt_s, rate)`` returns the spawns due.
GEAR updates the plugin at 10 Hz and spawns at most one object per update; so does ``update``.
``enabled`` is ARIAC's ``/ariac/population/state``; ``pause``/``resume``/``restart`` are its
``/ariac/population/control`` actions.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

from agile_cell.cell.poses import Vec3
from agile_cell.sim.trial_model import BeltModel


@dataclass(frozen=True)
class BeltSpawn:
    """A model to put on the belt: GEAR's name, its type and pose in the belt frame."""
    name: str
    type: str
    xyz: Vec3
    rpy: Vec3


class BeltPopulation:
    """GEAR's belt population over ``models`` (see the module docstring)."""

    def __init__(self, models: Sequence[BeltModel], start_index: int, cycles: int) -> None:
        self._sequence: Tuple[BeltModel, ...] = tuple(sorted(models, key=lambda model: model.spawn_time_s))
        self._start_index = int(start_index)
        self._pool: Dict[str, int] = {}
        for model in self._sequence:
            self._pool[model.type] = self._pool.get(model.type, 0) + int(cycles)
        self._next_index: Dict[str, int] = {}
        self._position = 0
        self._elapsed_s = 0.0
        self.enabled = False

    @property
    def has_models(self) -> bool:
        """True if the trial has belt models at all."""
        return bool(self._sequence)

    def activate(self) -> None:
        """The competition starts: the sequence begins (GEAR's ``populate_belt``)."""
        self.restart()

    def restart(self) -> None:
        """Start the sequence over and run (the control action ``restart``)."""
        self._position = 0
        self._elapsed_s = 0.0
        self.enabled = True

    def pause(self) -> None:
        """Stop counting time (``pause``)."""
        self.enabled = False

    def resume(self) -> None:
        """Count time again from where it stopped (``resume``)."""
        self.enabled = True

    def update(self, dt_s: float, rate: float) -> List[BeltSpawn]:
        """Advance ``dt_s`` sim seconds at ``rate`` (belt |power| / 100); the spawns now due."""
        if not self.enabled or not self._sequence:
            return []
        self._elapsed_s += max(0.0, dt_s) * max(0.0, rate)
        model = self._sequence[self._position]
        if self._elapsed_s + 1e-12 < model.spawn_time_s:
            return []
        # one object per update, as GEAR's plugin (it runs at 10 Hz) does
        self._elapsed_s = 0.0
        self._position = (self._position + 1) % len(self._sequence)
        spawn = self._take(model)
        return [spawn] if spawn is not None else []

    def _take(self, model: BeltModel) -> Optional[BeltSpawn]:
        index = self._next_index.get(model.type, self._start_index)
        self._next_index[model.type] = index + 1
        if index >= self._pool[model.type]:
            return None         # GEAR's pool of this type is used up: the spawn moves nothing
        return BeltSpawn(f"{model.type}_{index}", model.type, model.xyz, model.rpy)
