"""What the population publishes and logs, built from its state: pure (no rospy)."""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Mapping, Optional, Sequence

from agile_cell.actions.box_contents import Stray
from agile_cell.actions.cell_model import BeltModel, CellLayout, Durations
from agile_cell.actions.duration_model import load_duration_model
from agile_cell.actions.kinematics_cache import CacheOutcome, kinematic_facts
from agile_cell.actions.model_source import NOMINAL_PART, build_cell_model
from agile_cell.actions.orders import OrderBook
from agile_cell.actions.part_registry import PartRegistry
from agile_cell.actions.population.config import KnowledgePopulationConfig
from agile_cell.actions.world_model import BoxInfo, WorldModel
from agile_cell.cell import naming
from agile_cell.planning.knowledge.items import Fact, Update, UpdateType


def world_model(registry: PartRegistry, layout: CellLayout, book: Optional[OrderBook], belt: Optional[BeltModel],
                strays: Mapping[str, Stray]) -> WorldModel:
    """The parts, slots, boxes and strays as they are now (before the first fill: no slots, no boxes)."""
    shipments = {box: shipment for shipment, box in book.box_of_shipment.items()} if book else {}
    boxes = {box: BoxInfo(box, shipments.get(box, ""), layout.belt_positions[index])
             for box, index in belt.box_start_index.items()} if belt else {}
    return WorldModel(parts=registry.records, slots={s.name: s for s in book.slots()} if book else {}, boxes=boxes,
                      belt_offsets=tuple(naming.offset_name(k) for k in belt.offsets) if belt else (),
                      strays=dict(strays))


def fill_line(layout: CellLayout, belt: BeltModel, boxes: Sequence[str], registry: PartRegistry) -> str:
    """One line on the knowledge base filled at the start."""
    records = registry.records.values()
    return (f"ready, every kind of fact sensed; knowledge base filled: {len(layout.stations)} stations, "
            f"{len(layout.bins)} bins, {len(boxes)} boxes ("
            + ", ".join(f"{b} at {layout.belt_positions[i]}" for b, i in sorted(belt.box_start_index.items()))
            + f"), {len(belt.offsets)} belt offsets, {len(registry.records)} parts ("
            + ", ".join(f"{sum(1 for r in records if r.type == t)} {t}" for t in registry.types()) + ")")


def sensed_line(updates: Sequence[Update]) -> str:
    """The facts a sensing round removed and added ('' for none)."""
    removed = [str(u.item) for u in updates if u.update_type == UpdateType.REMOVE_KNOWLEDGE]
    added = [str(u.item) for u in updates if u.update_type == UpdateType.ADD_KNOWLEDGE and isinstance(u.item, Fact)]
    if not removed and not added:
        return ""
    return "sensed: " + ("removed " + " ".join(removed) + "; " if removed else "") + (
        "added " + " ".join(added) if added else "")


@dataclass(frozen=True)
class CellModelLoaded:
    """The cell's layout and durations from the kinematics, how long that took (wall s) and how the
    kinematics' cache served it."""
    layout: CellLayout
    durations: Durations
    elapsed_s: float
    cached: CacheOutcome

    def line(self) -> str:
        cached = self.cached
        how = (f"read from {cached.path}" if cached.hit else f"computed, kept in {cached.path}"
               if cached.path and not cached.write_error else "computed")
        return f"cell model from the kinematics in {self.elapsed_s:.1f} s ({how})"


def load_cell_model(config: KnowledgePopulationConfig) -> CellModelLoaded:
    """The cell model with the calibrated durations of ``~duration_model_path`` (ActionsError, OSError)."""
    started = time.monotonic()
    facts, cached = kinematic_facts(NOMINAL_PART, config.cache_dir())
    layout, durations = build_cell_model(load_duration_model(config.duration_model_path), facts)
    return CellModelLoaded(layout, durations, time.monotonic() - started, cached)
