"""Clearance of the UR10 on its rail (and a held part) from the cell's fixed bodies, in plain numpy.

The arm links are chains of spheres along the URDF's cylinders (:mod:`agile_cell.sim.robot_urdf`):
upper arm, elbow, forearm, wrist 1-3 and the suction cup. A held part is a set of spheres in
its frame (:func:`agile_cell.kinematics.grasp.part_collision_points`). Obstacles are oriented
boxes: the five tilted bins (floor and four walls each), the belt slab, the rail and any shipping
boxes given (base and four walls). Parts lying in the bins are not obstacles: motions reach
them from above along their axis.

:meth:`CellClearance.clearance_m` returns the smallest distance between any body group and any
obstacle minus that group's margin (negative: too close or colliding). Margins: 8 mm for
the arm links (on top of the spheres' up to 4.6 mm overshoot), 2 mm for the cup and wrist 3,
3 mm for a held part (it is put down 5 mm above a box floor). A held part is also kept 10 mm
from the upper arm, forearm and shoulder.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, List, Optional, Sequence, Tuple

import numpy as np

from agile_cell.kinematics import ur10
from agile_cell.kinematics.grasp import GraspOffset, PoseLike, as_matrix, part_collision_points
from agile_cell.cell import layout

ARM_MARGIN_M = 0.008
TOOL_MARGIN_M = 0.002
PART_MARGIN_M = 0.003
PART_TO_ARM_MARGIN_M = 0.008

# Cell bodies (the same numbers as agile_cell.sim.world, which needs PyBullet).
BIN_FLOOR_THICKNESS_M = layout.BIN_FLOOR_THICKNESS_M
BIN_WALL_THICKNESS_M = layout.BIN_WALL_THICKNESS_M
BOX_WALL_THICKNESS_M = layout.SHIPPING_BOX_WALL_THICKNESS_M
BELT_SLAB_THICKNESS_M = layout.BELT_SLAB_THICKNESS_M
RAIL_BOX_HALF_M = (0.1, 2.0, 0.05)
RAIL_BOX_CENTRE_Z_BELOW_BASE_M = 0.1


@dataclass(frozen=True)
class ObstacleBox:
    """An oriented box: centre and rotation (world) and half extents (m)."""

    centre: Tuple[float, float, float]
    rotation: Tuple[Tuple[float, float, float], ...]
    half_extents: Tuple[float, float, float]
    name: str = ""


def _box(frame: np.ndarray, centre_in_frame: Sequence[float], half: Sequence[float], name: str) -> ObstacleBox:
    centre = frame[:3, :3] @ np.asarray(centre_in_frame, dtype=float) + frame[:3, 3]
    return ObstacleBox(tuple(float(v) for v in centre), tuple(tuple(float(v) for v in row) for row in frame[:3, :3]),
                       tuple(float(v) for v in half), name)


def _tray(frame: np.ndarray, size_x: float, size_y: float, wall_height: float, floor: float,
          wall: float, name: str) -> List[ObstacleBox]:
    """Floor (top at frame z = 0) and four walls rising ``wall_height`` above it."""
    hx, hy = size_x / 2.0, size_y / 2.0
    wall_half_z = (wall_height + floor) / 2.0
    wall_z = (wall_height - floor) / 2.0
    return [
        _box(frame, (0.0, 0.0, -floor / 2.0), (hx, hy, floor / 2.0), f"{name}/floor"),
        _box(frame, (hx - wall / 2.0, 0.0, wall_z), (wall / 2.0, hy, wall_half_z), f"{name}/wall+x"),
        _box(frame, (-hx + wall / 2.0, 0.0, wall_z), (wall / 2.0, hy, wall_half_z), f"{name}/wall-x"),
        _box(frame, (0.0, hy - wall / 2.0, wall_z), (hx, wall / 2.0, wall_half_z), f"{name}/wall+y"),
        _box(frame, (0.0, -hy + wall / 2.0, wall_z), (hx, wall / 2.0, wall_half_z), f"{name}/wall-y"),
    ]


def bin_frame(bin_name: str) -> np.ndarray:
    """World 4x4 pose of a bin frame (centre of the tilted floor's top, z along its normal)."""
    pitch = layout.BIN_FRAME_RPY[1]
    c, s = math.cos(pitch), math.sin(pitch)
    frame = np.eye(4)
    frame[:3, :3] = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
    frame[:3, 3] = (layout.BIN_X_M, layout.BIN_Y_M[bin_name], layout.BIN_Z_M)
    return frame


def box_frame_at(belt_position: str) -> np.ndarray:
    """World 4x4 pose of a shipping box frame (base top centre) resting at a logical belt position."""
    frame = np.eye(4)
    frame[:3, 3] = (layout.BELT_X_M, layout.BELT_POSITION_Y_M[belt_position],
                    layout.BELT_TOP_Z_M + layout.SHIPPING_BOX_BASE_THICKNESS_M)
    return frame


def static_obstacles() -> List[ObstacleBox]:
    """Bins, belt slab and rail."""
    obstacles: List[ObstacleBox] = []
    for bin_name in layout.BIN_NAMES:
        obstacles += _tray(bin_frame(bin_name), layout.BIN_DEPTH_M, layout.BIN_WIDTH_M,
                           layout.BIN_WALL_HEIGHT_M, BIN_FLOOR_THICKNESS_M, BIN_WALL_THICKNESS_M, bin_name)
    belt_length = layout.BELT_Y_MAX_M - layout.BELT_Y_MIN_M
    belt = np.eye(4)
    belt[:3, 3] = (layout.BELT_X_M, (layout.BELT_Y_MIN_M + layout.BELT_Y_MAX_M) / 2.0,
                   layout.BELT_TOP_Z_M - BELT_SLAB_THICKNESS_M / 2.0)
    obstacles.append(_box(belt, (0, 0, 0), (layout.BELT_WIDTH_M / 2.0, belt_length / 2.0,
                                            BELT_SLAB_THICKNESS_M / 2.0), "belt"))
    rail = np.eye(4)
    rail[:3, 3] = (layout.RAIL_X_M, layout.RAIL_Y_CENTER_M, layout.RAIL_Z_M - RAIL_BOX_CENTRE_Z_BELOW_BASE_M)
    obstacles.append(_box(rail, (0, 0, 0), RAIL_BOX_HALF_M, "rail"))
    return obstacles


def shipping_box_obstacles(box_pose_world: PoseLike, name: str = "shipping_box") -> List[ObstacleBox]:
    """Base and walls of a shipping box whose frame (base top centre) is at ``box_pose_world``."""
    size_x, size_y, height = layout.SHIPPING_BOX_OUTER_M
    base = layout.SHIPPING_BOX_BASE_THICKNESS_M
    return _tray(as_matrix(box_pose_world), size_x, size_y, height - base, base, BOX_WALL_THICKNESS_M, name)


# ---- the arm as spheres ------------------------------------------------------------------

# Body groups and their margins to obstacles.
ARM_GROUP, TOOL_GROUP = 0, 1
_GROUP_MARGINS_M = np.array([ARM_MARGIN_M, TOOL_MARGIN_M])


def _dh_steps(q6: np.ndarray) -> np.ndarray:
    """DH transforms (K x 6 x 4 x 4) of the six arm joints for K configurations."""
    k = q6.shape[0]
    steps = np.zeros((k, 6, 4, 4))
    ct, st = np.cos(q6), np.sin(q6)
    for i in range(6):
        ca, sa = math.cos(ur10.DH_ALPHA[i]), math.sin(ur10.DH_ALPHA[i])
        steps[:, i, 0, 0], steps[:, i, 0, 1], steps[:, i, 0, 2] = ct[:, i], -st[:, i] * ca, st[:, i] * sa
        steps[:, i, 1, 0], steps[:, i, 1, 1], steps[:, i, 1, 2] = st[:, i], ct[:, i] * ca, -ct[:, i] * sa
        steps[:, i, 2, 1], steps[:, i, 2, 2] = sa, ca
        steps[:, i, 0, 3], steps[:, i, 1, 3] = ur10.DH_A[i] * ct[:, i], ur10.DH_A[i] * st[:, i]
        steps[:, i, 2, 3] = ur10.DH_D[i]
        steps[:, i, 3, 3] = 1.0
    return steps


def dh_frames_batch(q7s: np.ndarray) -> np.ndarray:
    """World DH frames 0..6 (K x 7 x 4 x 4) for K x 7 joint values (rail first)."""
    q7s = np.atleast_2d(np.asarray(q7s, dtype=float))
    k = q7s.shape[0]
    frames = np.zeros((k, 7, 4, 4))
    base = np.tile(np.eye(4), (k, 1, 1))
    base[:, :3, 3] = np.asarray(ur10.RAIL_ORIGIN_XYZ)[None, :] + np.outer(q7s[:, 0], (0.0, 1.0, 0.0))
    base[:, :3, :3] = ur10.rotation_z(ur10.BASE_YAW_RAD)[None, :, :]
    frames[:, 0] = base
    steps = _dh_steps(q7s[:, 1:])
    for i in range(6):
        frames[:, i + 1] = frames[:, i] @ steps[:, i]
    return frames


def dh_frames(q7: Sequence[float]) -> List[np.ndarray]:
    """World 4x4 DH frames 0..6 (base_link .. tool0) of the arm for the seven joints."""
    return list(dh_frames_batch(np.asarray(q7, dtype=float)[None, :])[0])


def _cylinder_spheres(a: Sequence[float], b: Sequence[float], radius: float, flat_ends: bool = False,
                      exact_face: bool = False) -> Tuple[np.ndarray, np.ndarray]:
    """Sphere centres and radii covering the cylinder of ``radius`` from ``a`` to ``b``.

    Long links (``flat_ends`` False) become a capsule chain ending one radius inside each end
    (their ends hide inside the neighbouring joints). Short links whose flat ends can face an
    obstacle (wrists, elbow) become rings of spheres a quarter of the radius in from the mantle
    and the ends, of radius sqrt(2)/4 of it: they cover the rim corners and stick out at most
    4.6 mm (wrists). ``exact_face`` (the suction cup): half-radius rings of 1.15 half radii, whose
    face is within 1.5 mm of the real one and whose rim corner is covered to within 3 mm.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    axis = b - a
    length = float(np.linalg.norm(axis))
    direction = axis / length if length > 1e-12 else np.array([0.0, 0.0, 1.0])
    if not flat_ends:
        inset = min(radius, length / 2.0)
        span = length - 2.0 * inset
        count = max(int(math.ceil(span / (0.5 * radius))), 0) + 1
        t = np.linspace(inset, length - inset, count)[:, None]
        return a[None, :] + t * direction[None, :], np.full(count, radius * 1.03)
    small = radius / 2.0 if exact_face else radius / 4.0
    sphere_radius = small * 1.15 if exact_face else small * math.sqrt(2.0)
    inset = min(small, length / 2.0)
    span = length - 2.0 * inset
    sections = np.linspace(inset, length - inset, max(int(math.ceil(span / small)), 0) + 1)
    helper = np.array([1.0, 0.0, 0.0]) if abs(direction[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(direction, helper)
    u /= np.linalg.norm(u)
    v = np.cross(direction, u)
    ring_radius = radius - small
    count = max(int(math.ceil(2.0 * math.pi * ring_radius / small)), 6)
    angles = 2.0 * math.pi * np.arange(count) / count
    ring = ring_radius * (np.cos(angles)[:, None] * u[None, :] + np.sin(angles)[:, None] * v[None, :])
    ring = np.vstack([np.zeros((1, 3)), ring])
    centres = (a[None, None, :] + sections[:, None, None] * direction[None, None, :] + ring[None, :, :]).reshape(-1, 3)
    return centres, np.full(len(centres), sphere_radius)


def _link_to_dh(i: int) -> np.ndarray:
    """Constant transform DH frame i -> URDF link frame i (link i = DH frame i-1 . Rz(q_i) Tz(d_i))."""
    step = np.eye(4)
    step[0, 3] = ur10.DH_A[i - 1]
    ca, sa = math.cos(ur10.DH_ALPHA[i - 1]), math.sin(ur10.DH_ALPHA[i - 1])
    rotation = np.eye(4)
    rotation[1:3, 1:3] = [[ca, -sa], [sa, ca]]
    return np.linalg.inv(step @ rotation)


@dataclass(frozen=True)
class _LinkSpheres:
    """Spheres of one link in its DH frame ``frame`` (centres N x 3 in that frame), group, self flag.

    ``levels``: coarser sphere sets that cover the link too (each a conservative stand-in for
    the next), coarsest first; ``centres`` / ``radii`` are the finest.
    """

    frame: int
    centres: np.ndarray
    radii: np.ndarray
    group: int
    for_self_check: bool
    levels: Tuple[Tuple[np.ndarray, np.ndarray], ...] = ()


def _covering_chain(a: Sequence[float], b: Sequence[float], radius: float) -> Tuple[np.ndarray, np.ndarray]:
    """Spheres on the axis from end to end, ``radius`` apart, that cover the flat-ended cylinder."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    length = float(np.linalg.norm(b - a))
    count = max(int(math.ceil(length / radius)), 1) + 1
    spacing = length / (count - 1)
    t = np.linspace(0.0, 1.0, count)[:, None]
    return a[None, :] + t * (b - a)[None, :], np.full(count, math.hypot(radius, spacing / 2.0))


def _build_link_spheres() -> List[_LinkSpheres]:
    d4, d5 = ur10.D4, ur10.D5
    # (DH frame, segment in the URDF link frame, radius, group, flat ends, part must stay clear of it)
    specs = [
        (1, (0, 0, -0.08), (0, 0, 0.08), 0.075, None, False, True),          # shoulder
        (2, (0, 0, 0), (ur10.A2, 0, 0), 0.06, ARM_GROUP, False, True),         # upper arm
        (3, (0, 0, -0.06), (0, 0, 0.06), 0.055, ARM_GROUP, True, True),        # elbow
        (3, (0, 0, 0), (ur10.A3, 0, 0), 0.045, ARM_GROUP, False, True),        # forearm
        (4, (0, 0, -d4), (0, 0, 0.04), 0.045, ARM_GROUP, True, False),         # wrist 1
        (5, (0, 0, -d5), (0, 0, 0.045), 0.045, ARM_GROUP, True, False),        # wrist 2
        (6, (0, 0, -0.045), (0, 0, 0), 0.045, TOOL_GROUP, True, False),        # wrist 3
        (6, (0, 0, 0), (0, 0, ur10.TOOL0_TO_SUCTION_FACE_M), ur10.SUCTION_CUP_RADIUS_M, TOOL_GROUP, True, False),
    ]
    links = []
    for index, (frame, a, b, radius, group, flat_ends, for_self) in enumerate(specs):
        to_dh = _link_to_dh(frame)        # link frame expressed in the DH frame
        centres, radii = _cylinder_spheres(a, b, radius, flat_ends, exact_face=index == len(specs) - 1)
        levels = [_covering_chain(a, b, radius)] if flat_ends else []
        levels.append((centres, radii))
        levels = [(points @ to_dh[:3, :3].T + to_dh[:3, 3], sizes) for points, sizes in levels]
        bound_centre = levels[-1][0].mean(axis=0)
        bound_radius = float(np.max(np.linalg.norm(levels[-1][0] - bound_centre, axis=1) + levels[-1][1]))
        levels.insert(0, (bound_centre[None, :], np.array([bound_radius])))
        links.append(_LinkSpheres(frame, levels[-1][0], levels[-1][1], -1 if group is None else group, for_self,
                                  tuple(levels)))
    return links


_LINKS = _build_link_spheres()
# Spheres checked against obstacles (every link but the shoulder, which never comes near one).
_OBSTACLE_LINKS = [link for link in _LINKS if link.group >= 0]
_SELF_LINKS = [link for link in _LINKS if link.for_self_check]


def _transformed(frames: np.ndarray, local: np.ndarray) -> np.ndarray:
    """World points (N x K x 3) of ``local`` points (N x 3) under K transforms (K x 4 x 4).

    One matrix product of the points with the K rotations stacked (3K x 3): numpy's ``einsum``
    is several times slower for shapes this small."""
    count = len(frames)
    stacked = np.ascontiguousarray(frames[:, :3, :3]).reshape(3 * count, 3)
    points = (local @ stacked.T).reshape(len(local), count, 3)
    points += frames[None, :, :3, 3]
    return points


def _world_points(frames: np.ndarray, links: Sequence[_LinkSpheres], level: int = -1) -> np.ndarray:
    """World centres (K x N x 3) of the spheres (of one ``level``) of ``links`` for batched DH frames."""
    pieces = [_transformed(frames[:, link.frame], link.levels[level][0]) for link in links]
    return np.concatenate(pieces, axis=0).transpose(1, 0, 2)


_OBSTACLE_RADII = np.concatenate([link.radii for link in _OBSTACLE_LINKS])
_OBSTACLE_MARGINS = np.concatenate([np.full(len(link.radii), _GROUP_MARGINS_M[link.group]) for link in _OBSTACLE_LINKS])
# a held part is kept clear of the self-check links' axis chains / capsules (level 1: conservative)
_SELF_RADII = np.concatenate([link.levels[1][1] for link in _SELF_LINKS])


@dataclass
class BodySpheres:
    """World spheres of the arm for one configuration (for inspection and tests)."""

    centres: np.ndarray
    radii: np.ndarray
    margins: np.ndarray
    part_centres: np.ndarray
    part_radius: float


def arm_spheres(q7: Sequence[float], grasp: Optional[GraspOffset] = None) -> BodySpheres:
    """The arm's (and a held part's) spheres for the seven joints ``q7``."""
    frames = dh_frames_batch(np.asarray(q7, dtype=float)[None, :])
    centres = _world_points(frames, _OBSTACLE_LINKS)[0]
    part_centres, part_radius = np.zeros((0, 3)), 0.0
    if grasp is not None:
        part_centres, part_radius = _part_points(frames, grasp)
        part_centres = part_centres[0]
    return BodySpheres(centres, _OBSTACLE_RADII, _OBSTACLE_MARGINS, part_centres, part_radius)


def _part_points(frames: np.ndarray, grasp: GraspOffset) -> Tuple[np.ndarray, float]:
    local, radius = part_collision_points(grasp.part_type)
    tool_to_part = ur10.tool0_to_suction_face() @ grasp.face_to_part
    in_tool = local @ tool_to_part[:3, :3].T + tool_to_part[:3, 3]
    return _transformed(frames[:, 6], in_tool).transpose(1, 0, 2), radius


# ---- distances ----------------------------------------------------------------------------

class CellClearance:
    """Distances from the arm (and a held part) to a fixed set of obstacle boxes."""

    def __init__(self, obstacles: Iterable[ObstacleBox]) -> None:
        self.obstacles = list(obstacles)
        self._centres = np.array([o.centre for o in self.obstacles], dtype=float).reshape(-1, 3)
        self._rotations = np.array([o.rotation for o in self.obstacles], dtype=float).reshape(-1, 3, 3)
        self._halves = np.array([o.half_extents for o in self.obstacles], dtype=float).reshape(-1, 3)
        self._bounding = np.linalg.norm(self._halves, axis=1)
        self._bounding_squared = self._bounding ** 2
        # for point_distances: the box axes side by side (3 x 3M) and each centre in its box's axes
        self._axes = self._rotations.transpose(1, 0, 2)
        self._local_centres = np.einsum("mji,mj->mi", self._rotations, self._centres)

    @classmethod
    def for_cell(cls, box_poses_world: Iterable[PoseLike] = ()) -> "CellClearance":
        """Static cell bodies plus shipping boxes at ``box_poses_world``."""
        obstacles = static_obstacles()
        for index, pose in enumerate(box_poses_world):
            obstacles += shipping_box_obstacles(pose, f"shipping_box[{index}]")
        return cls(obstacles)

    def point_distances(self, points: np.ndarray, only: Optional[np.ndarray] = None) -> np.ndarray:
        """Signed distance (N x M) of each point (N x 3) to each obstacle box (negative inside)."""
        return self._distances_by_obstacle(points, only).T

    def _distances_by_obstacle(self, points: np.ndarray, only: Optional[np.ndarray] = None) -> np.ndarray:
        """Signed distances (M x N): a row per obstacle box, a column per point (N x 3).

        The motion searches' batches spend most of their time here, so it is laid out for numpy:
        the points go into every box's axes in one matrix product (M x 3 x N: a point's
        coordinates rotated, less the rotated centre), and every pass, including the minimum
        over the boxes that callers take, runs along rows of N. numpy's reductions over a short
        last axis (a point's three coordinates, a dozen boxes) are several times slower."""
        axes, centres, halves = self._axes, self._local_centres, self._halves
        if only is not None:
            axes, centres, halves = axes[:, only], centres[only], halves[only]
        count = len(centres)
        if count == 0 or len(points) == 0:
            return np.full((count, len(points)), np.inf)
        local = (axes.reshape(3, 3 * count).T @ points.T).reshape(count, 3, len(points))
        local -= centres[:, :, None]
        np.abs(local, out=local)
        local -= halves[:, :, None]
        x, y, z = local[:, 0], local[:, 1], local[:, 2]
        inside = np.maximum(x, y)
        np.maximum(inside, z, out=inside)
        np.minimum(inside, 0.0, out=inside)
        np.maximum(local, 0.0, out=local)
        local *= local
        outside = x + y
        outside += z
        np.sqrt(outside, out=outside)
        outside += inside
        return outside

    def _near(self, points: np.ndarray, reach_m: float) -> np.ndarray:
        """Mask of the obstacles within ``reach_m`` of the points' bounding box."""
        x, y, z = points[:, 0], points[:, 1], points[:, 2]        # per column: numpy is fast there
        low = np.array((x.min(), y.min(), z.min())) - reach_m
        high = np.array((x.max(), y.max(), z.max())) + reach_m
        offset = np.minimum(np.maximum(self._centres, low), high)
        offset -= self._centres
        return np.einsum("mi,mi->m", offset, offset) <= self._bounding_squared

    def _min_distances(self, points: np.ndarray) -> np.ndarray:
        """Smallest signed distance (N) of each point to any nearby obstacle (inf when none is near)."""
        if len(points) == 0:
            return np.zeros(0)
        near = self._near(points, 0.1)
        if not np.any(near):
            return np.full(len(points), np.inf)
        return self._distances_by_obstacle(points, near).min(axis=0)

    def clearances(self, q7s: np.ndarray, grasp: Optional[GraspOffset] = None,
                   check_part: Optional[np.ndarray] = None) -> np.ndarray:
        """Clearance (K) of K configurations (K x 7): the smallest distance minus margin of any body.

        ``check_part`` (K booleans) says where a held part's clearance to obstacles counts; its
        clearance from the upper arm, forearm and shoulder always counts. Each link is tested
        coarse to fine (a bounding sphere, an axis chain, the fine spheres): a coarser set covers
        the link too, so where it is clear the link is, and only the rest is refined.
        """
        q7s = np.atleast_2d(np.asarray(q7s, dtype=float))
        count = q7s.shape[0]
        frames = dh_frames_batch(q7s)
        worst = np.full(count, np.inf)
        for link in _OBSTACLE_LINKS:
            margin = _GROUP_MARGINS_M[link.group]
            pending = np.arange(count)
            for level, (centres, radii) in enumerate(link.levels):
                frame = frames[pending, link.frame]
                # sphere-major (n x K): the minimum over a link's spheres runs along rows of K
                points = _transformed(frame, centres)
                distances = self._min_distances(points.reshape(-1, 3)).reshape(len(centres), len(pending))
                value = np.min(distances - radii[:, None], axis=0) - margin
                final = level == len(link.levels) - 1
                settled = np.ones(len(pending), dtype=bool) if final else value >= 0.0
                worst[pending[settled]] = np.minimum(worst[pending[settled]], value[settled])
                pending = pending[~settled]
                if len(pending) == 0:
                    break
        if grasp is None:
            return worst
        part_points, part_radius = _part_points(frames, grasp)
        mask = np.ones(count, dtype=bool) if check_part is None else np.asarray(check_part, dtype=bool)
        if np.any(mask):
            by_point = part_points[mask].transpose(1, 0, 2)          # point-major (P x K')
            part = self._min_distances(by_point.reshape(-1, 3)).reshape(by_point.shape[0], -1)
            worst[mask] = np.minimum(worst[mask], part.min(axis=0) - part_radius - PART_MARGIN_M)
        self_points = _world_points(frames, _SELF_LINKS, level=1)
        # the gap of each self sphere to its nearest part sphere: the root of the least squared
        # distance (the same values as the least root, at half the cost), summed per coordinate
        squares = None
        for axis in range(3):
            delta = part_points[:, :, None, axis] - self_points[:, None, :, axis]      # K x P x S
            delta *= delta
            squares = delta if squares is None else np.add(squares, delta, out=squares)
        nearest = np.sqrt(squares.min(axis=1))
        gaps = nearest - (part_radius + _SELF_RADII[None, :])
        return np.minimum(worst, gaps.min(axis=1) - PART_TO_ARM_MARGIN_M)

    def clearance_m(self, q7: Sequence[float], grasp: Optional[GraspOffset] = None,
                    ignore_part: bool = False) -> float:
        """Smallest distance minus margin over every body group (negative: too close)."""
        return float(self.clearances(np.asarray(q7, dtype=float)[None, :], grasp,
                                     np.array([not ignore_part]))[0])

    def nearest_obstacle(self, q7: Sequence[float], grasp: Optional[GraspOffset] = None) -> str:
        """Name of the obstacle closest to the arm or held part (for error messages)."""
        if not self.obstacles:
            return ""
        spheres = arm_spheres(q7, grasp)
        centres = np.vstack([spheres.centres, spheres.part_centres])
        radii = np.concatenate([spheres.radii, np.full(len(spheres.part_centres), spheres.part_radius)])
        distances = self.point_distances(centres) - radii[:, None]
        return self.obstacles[int(np.argmin(distances.min(axis=0)))].name
