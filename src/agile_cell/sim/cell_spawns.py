"""What GEAR adds to the cell once the competition runs: the demo shipment and belt models.

* ``fill_demo_shipment``: when the competition starts, the products of the trial's first order
  (``Trial.demo_shipment``) drop into ``shipping_box_0``, 0.1 m above its base at their ordered
  x, y and rpy, named ``populate_box_0|<type>_<k>`` (k from 0 per type) as GEAR names them.
* ``belt_models``: :class:`~agile_cell.sim.belt_population.BeltPopulation` says what is due; a
  product appears at its pose in the belt frame (:func:`~agile_cell.sim.world.belt_population_frame`),
  a ``shipping_box`` entry puts a new box there.

Both are the only things spawned after the cell is built (:class:`~agile_cell.sim.world.World`).
"""
from __future__ import annotations

from collections import Counter
from typing import List

import pybullet as p

from agile_cell.cell.layout import SHIPPING_BOX_TYPE
from agile_cell.sim.belt_population import BeltPopulation
from agile_cell.sim.trial_model import Trial
from agile_cell.sim.world import World, belt_population_frame, from_frame

DEMO_BOX = "shipping_box_0"
DEMO_PREFIX = "populate_box_0|"       # GEAR's population plugin prefixes its handle
DEMO_DROP_Z_M = 0.1                   # GEAR drops the demo products from this height in the box


class CellSpawns:
    """GEAR's spawns during a run, into ``world`` (see the module docstring)."""

    def __init__(self, trial: Trial, world: World) -> None:
        self.trial = trial
        self.world = world
        self.population = BeltPopulation(trial.belt_models, start_index=len(trial.shipping_boxes),
                                         cycles=trial.options.belt_population_cycles)

    def start(self) -> List[str]:
        """The competition starts: drop the demo shipment, activate the belt. Lines for the log."""
        self.population.activate()
        products = self.trial.demo_shipment()
        if not products or DEMO_BOX not in self.world.box_ids:
            return []
        counts: Counter = Counter()
        for product in products:
            name = f"{DEMO_PREFIX}{product.type}_{counts[product.type]}"
            counts[product.type] += 1
            xyz = (product.xyz[0], product.xyz[1], DEMO_DROP_Z_M)
            self.world.add_part_in_box(name, product.type, DEMO_BOX, xyz, product.rpy)
        return [f"fill_demo_shipment: {len(products)} products of {self.trial.first_order_id} "
                f"dropped into {DEMO_BOX}"]

    def update(self, dt_s: float, belt_power: float) -> List[str]:
        """Advance the belt population ``dt_s`` sim seconds; put what is due on the belt."""
        lines = []
        for spawn in self.population.update(dt_s, abs(belt_power) / 100.0):
            quat = p.getQuaternionFromEuler(tuple(spawn.rpy))
            xyz, world_quat = from_frame(belt_population_frame(), tuple(spawn.xyz), quat)
            if spawn.type == SHIPPING_BOX_TYPE:
                if spawn.name in self.world.box_ids or spawn.name in self.world.removed_boxes:
                    continue
                self.world.add_box(spawn.name, xyz, world_quat)
            elif spawn.name in self.world.parts or spawn.name in self.world.removed_parts:
                continue
            else:
                self.world.add_part(spawn.name, spawn.type, xyz, world_quat)
            lines.append(f"belt_models: {spawn.name} put on the belt")
        return lines
