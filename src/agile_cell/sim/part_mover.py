"""Carries out the trial's ``part_moves`` (see :mod:`agile_cell.sim.part_moves`) in the world."""
from __future__ import annotations

from typing import Callable, List, Sequence

import pybullet as p

from agile_cell.sim.part_moves import AWAY_XYZ, PartMove, PartMoveSchedule
from agile_cell.sim.world import World, bin_pose, from_frame


class PartMover:
    """Carries out the trial's part moves in ``world`` (a part held by the gripper, lying in a box or
    gone is left alone). ``update(now_s)`` returns one line per move due, for the cell's log."""

    def __init__(self, moves: Sequence[PartMove], world: World, held_bodies: Callable[[], Sequence[int]]) -> None:
        self.schedule = PartMoveSchedule(moves)
        self.world = world
        self.held_bodies = held_bodies
        self.done: List[PartMove] = []

    def update(self, now_s: float) -> List[str]:
        if not self.schedule.pending:
            return []
        lines = []
        for move in self.schedule.due(now_s):
            lines.append(self._apply(move))
        return lines

    def _apply(self, move: PartMove) -> str:
        part = self.world.parts.get(move.part)
        if part is None:
            return f"part move at {move.time_s:g} s: {move.part} is gone; nothing moved"
        if part.body_id in set(self.held_bodies()) or any(
                move.part in self.world.parts_inside_box(box) for box in self.world.box_ids):
            return f"part move at {move.time_s:g} s: {move.part} is held or in a box; left where it is"
        if move.bin is None:
            self.world.teleport_part(move.part, AWAY_XYZ, (0.0, 0.0, 0.0, 1.0))
            where = "away (off the cell)"
        else:
            quat = p.getQuaternionFromEuler(tuple(move.rpy))
            self.world.teleport_part(move.part, *from_frame(bin_pose(move.bin), move.xyz_in_bin, quat))
            where = f"to {move.bin}"
        self.done.append(move)
        return f"part move at {move.time_s:g} s: {move.part} moved {where}"
