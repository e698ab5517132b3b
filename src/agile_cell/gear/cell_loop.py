"""One iteration of the cell node's simulation loop and the interfaces it feeds (pacing aside).

:class:`CellLoop` owns the command queue, the publishers, TF, the services and the node's own
sim clock around one :class:`~agile_cell.sim.cell.Cell`; :meth:`CellLoop.spin_once` runs the
queued jobs, one physics step and publishes what is due. The node
(:class:`agile_cell.gear.cell_node.CellNode`) adds pacing, signals and the score report;
``scripts/bench_sim`` (:mod:`agile_cell.gear.bench`) times the same iteration.
"""
from __future__ import annotations

from typing import Callable, Optional

from agile_cell.gear.config import CellNodeConfig
from agile_cell.gear.publishers import CellPublishers
from agile_cell.gear.services import CellServices
from agile_cell.gear.sim_clock import OwnSimClock
from agile_cell.gear.sim_queue import SimCommandQueue
from agile_cell.gear.tf_frames import CellTf
from agile_cell.sim.cell import Cell


class CellLoop:
    """The cell's ROS interfaces and one loop iteration; build it in the simulation thread."""

    def __init__(self, cell: Cell, config: CellNodeConfig,
                 on_job_error: Optional[Callable[[Exception], None]] = None) -> None:
        self.cell = cell
        self.queue = SimCommandQueue(on_error=on_job_error)
        self.sim_clock = OwnSimClock()
        self.publishers = CellPublishers(cell, config, on_clock=self.sim_clock.set)
        self.tf = CellTf(cell)
        self.services = CellServices(cell, self.queue, config)

    def spin_once(self) -> float:
        """Queued jobs, one physics step, what is due on the topics and TF; the sim time reached."""
        cell = self.cell
        if self.queue.run_pending():
            self.publishers.publish_changed_states()
        cell.step()
        now_s = cell.sim_time_s
        images = self.publishers.publish_due(now_s, want_images=self.tf.has_listeners)
        self.tf.publish_due(now_s, images)
        return now_s

    def close(self) -> None:
        """Fail the waiting jobs and stop serving (the cell itself stays open)."""
        self.queue.close()
        self.services.shutdown()
