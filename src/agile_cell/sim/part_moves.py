"""Parts moved by hand while the cell works (trial key ``part_moves``; an agile_cell extension).

ARIAC 2018 has no such key; it exists to exercise continuous sensing: the world changes without any
action of the cell (an operator takes a part out of a bin, or puts it in another one), and the cell
must notice from its sensors alone. Each move happens once, at its sim time, to a part lying in a bin
(a part held by the gripper or lying in a box is left alone, and the move is said in the cell's log):

    part_moves:
      - {time: 12.0, part: disk_part_8, to: away}                        # off the cell, seen by no camera
      - {time: 20.0, part: disk_part_14, to: {bin: bin1, xyz: [0.1, 0.1, 0], rpy: [0, 0, 0]}}

``xyz`` is from the bin's grid origin, as in ``models_over_bins`` (the bin's frame). Parsing only (no
pybullet); :mod:`agile_cell.sim.part_mover` carries the moves out.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, List, Optional, Protocol, Sequence, Tuple

Vec3 = Tuple[float, float, float]

#: world pose of a part taken "away": beside the cell, below the floor, out of every camera's view
AWAY_XYZ: Vec3 = (-8.0, 0.0, -2.0)


@dataclass(frozen=True)
class PartMove:
    """``part`` is moved at ``time_s`` to ``bin`` (pose in the bin frame), or away (``bin`` None)."""

    time_s: float
    part: str
    bin: Optional[str] = None
    xyz_in_bin: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)


class _Parser(Protocol):
    def mapping(self, value: Any, key: str, allow_none: bool = False) -> dict: ...
    def check_keys(self, value: Any, key: str, allowed: Sequence[str], required: Sequence[str] = ()) -> None: ...
    def number(self, value: Any, key: str) -> float: ...
    def string(self, value: Any, key: str) -> str: ...
    def pose(self, value: Any, key: str) -> Tuple[Vec3, Vec3]: ...
    def fail(self, key: str, problem: str) -> Exception: ...


def parse_part_moves(parser: _Parser, value: Any, bin_parts: Sequence[str], bins: Sequence[str],
                     to_bin_frame: Callable[[Vec3], Vec3]) -> Tuple[PartMove, ...]:
    """The ``part_moves`` list, checked with the trial parser's helpers (TrialError names the key);
    ``to_bin_frame`` turns grid coordinates into the bin frame's."""
    if value is None:
        return ()
    if not isinstance(value, list):
        raise parser.fail("part_moves", "must be a list of {time, part, to}")
    moves: List[PartMove] = []
    for index, item in enumerate(value):
        key = f"part_moves[{index}]"
        entry = parser.mapping(item, key)
        parser.check_keys(entry, key, ("time", "part", "to"), required=("time", "part", "to"))
        time_s = parser.number(entry["time"], f"{key}.time")
        if time_s < 0:
            raise parser.fail(f"{key}.time", f"must be >= 0 s, got {time_s:g}")
        part = parser.string(entry["part"], f"{key}.part")
        if part not in bin_parts:
            raise parser.fail(f"{key}.part", f"'{part}' is not a part in a bin (models_over_bins)")
        target = entry["to"]
        if target == "away":
            moves.append(PartMove(time_s, part))
            continue
        to = parser.mapping(target, f"{key}.to")
        parser.check_keys(to, f"{key}.to", ("bin", "xyz", "rpy"), required=("bin", "xyz"))
        bin_name = parser.string(to["bin"], f"{key}.to.bin")
        if bin_name not in bins:
            raise parser.fail(f"{key}.to.bin", f"unknown bin '{bin_name}' (known: {', '.join(bins)})")
        xyz, rpy = parser.pose({"xyz": to["xyz"], "rpy": to.get("rpy", [0, 0, 0])}, f"{key}.to")
        moves.append(PartMove(time_s, part, bin_name, to_bin_frame(xyz), rpy))
    return tuple(sorted(moves, key=lambda m: m.time_s))


class PartMoveSchedule:
    """The moves still to happen; ``due(now_s)`` hands out (once) those whose time has come."""

    def __init__(self, moves: Sequence[PartMove]) -> None:
        self._pending = sorted(moves, key=lambda m: m.time_s)

    def due(self, now_s: float) -> List[PartMove]:
        ready = [m for m in self._pending if m.time_s <= now_s + 1e-9]
        self._pending = self._pending[len(ready):]
        return ready

    @property
    def pending(self) -> int:
        return len(self._pending)

