"""The static and loose bodies of the cell: ground, five tilted bins, belt, shipping boxes, parts.

Frames (world, metres):
* bin frame ``binN``: centre of the bin floor's top surface at (BIN_X_M, BIN_Y_M[binN], BIN_Z_M),
  orientation BIN_FRAME_RPY: x toward the rail, z along the tilted floor normal; bin parts
  (trial ``xyz_in_bin``, z = height above the floor) are placed in this frame.
* box frame ``shipping_box_K``: centre of the base's top surface, x across the belt, y along
  the belt, z up. The box body's PyBullet base pose *is* this frame (its inertial frame sits
  there too), so ``getBasePositionAndOrientation(box)`` returns the box frame directly.
* part frame: centre of the part's bottom face (see :mod:`agile_cell.sim.part_bodies`).

Nothing is spawned after construction but GEAR's demo shipment (at the start of the competition);
:meth:`World.remove_box` (the drone), :meth:`World.remove_parts` (a box cleared in development
mode) and :meth:`World.teleport_part` (the drop challenge) are the only other non-physical moves.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Sequence, Set, Tuple

import pybullet as p

from agile_cell.cell import layout
from agile_cell.cell.poses import Pose, Quat, Vec3
from agile_cell.sim import part_bodies
from agile_cell.sim.errors import SimError


GRAVITY_MPS2 = 9.81
BIN_FLOOR_THICKNESS_M = layout.BIN_FLOOR_THICKNESS_M
BIN_WALL_THICKNESS_M = layout.BIN_WALL_THICKNESS_M
BIN_LATERAL_FRICTION = 0.5
BIN_RGBA = (0.95, 0.8, 0.1, 1.0)

BELT_SLAB_THICKNESS_M = layout.BELT_SLAB_THICKNESS_M
BELT_LATERAL_FRICTION = 0.0          # the belt drives its loads kinematically (conveyor.py)
BELT_STOP_HEIGHT_M = 0.15
BELT_STOP_THICKNESS_M = 0.05
BELT_RGBA = (0.2, 0.2, 0.22, 1.0)
BELT_POPULATION_INSET_M = 0.2        # GEAR's belt frame: 0.2 m in from the upstream end

SHIPPING_BOX_MASS_KG = 1.5
SHIPPING_BOX_WALL_THICKNESS_M = layout.SHIPPING_BOX_WALL_THICKNESS_M
SHIPPING_BOX_LATERAL_FRICTION = 1.0
SHIPPING_BOX_RGBA = (0.75, 0.6, 0.4, 1.0)
SHIPPING_BOX_TYPE = layout.SHIPPING_BOX_TYPE

# A part counts as box content when it touches the base's top surface (ARIAC: contact sensor
# on the box base; parts stacked on parts do not count).
BASE_CONTACT_TOLERANCE_M = 0.004


@dataclass(frozen=True)
class ContentItem:
    """A product touching a box base; pose is its part frame in the box frame."""

    name: str
    type: str
    xyz: Vec3
    quat_xyzw: Quat
    is_faulty: bool


@dataclass(frozen=True)
class SceneObject:
    """A model a logical camera can report: its name, type and frame pose in world."""

    name: str
    type: str
    xyz: Vec3
    quat_xyzw: Quat


@dataclass
class PartBody:
    """A product in the simulation."""

    name: str
    type: str
    body_id: int
    shape: part_bodies.PartShape


def connect(gui: bool = False, physics_dt_s: float = 0.001) -> int:
    """Open a PyBullet client (DIRECT unless ``gui``) with gravity and a fixed time step."""
    if physics_dt_s <= 0.0:
        raise SimError(f"physics_dt_s must be > 0, got {physics_dt_s}")
    client = p.connect(p.GUI if gui else p.DIRECT)
    if client < 0:
        raise SimError("could not connect to a PyBullet physics server")
    p.setGravity(0.0, 0.0, -GRAVITY_MPS2, physicsClientId=client)
    p.setTimeStep(physics_dt_s, physicsClientId=client)
    if gui:
        p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=client)
        p.resetDebugVisualizerCamera(4.5, 60.0, -35.0, (0.3, 1.2, 0.6), physicsClientId=client)
    return client


def bin_pose(bin_name: str) -> Pose:
    """World pose of a bin frame."""
    if bin_name not in layout.BIN_Y_M:
        raise SimError(f"unknown bin '{bin_name}' (known: {', '.join(layout.BIN_NAMES)})")
    xyz = (layout.BIN_X_M, layout.BIN_Y_M[bin_name], layout.BIN_Z_M)
    return xyz, tuple(p.getQuaternionFromEuler(layout.BIN_FRAME_RPY))


def belt_pose() -> Pose:
    """World pose of ``belt_frame``: belt centre line at its top surface, axes as world."""
    y_mid = (layout.BELT_Y_MIN_M + layout.BELT_Y_MAX_M) / 2.0
    return (layout.BELT_X_M, y_mid, layout.BELT_TOP_Z_M), (0.0, 0.0, 0.0, 1.0)


def box_start_pose(position: str) -> Pose:
    """Box frame pose of a box resting on the belt, centred at a logical belt position."""
    if position not in layout.BELT_POSITION_Y_M:
        raise SimError(f"unknown belt position '{position}' "
                       f"(known: {', '.join(layout.BELT_POSITIONS)})")
    z = layout.BELT_TOP_Z_M + layout.SHIPPING_BOX_BASE_THICKNESS_M
    return (layout.BELT_X_M, layout.BELT_POSITION_Y_M[position], z), (0.0, 0.0, 0.0, 1.0)


def belt_population_frame() -> Pose:
    """GEAR's ``conveyor_belt::conveyor_belt_fixed`` as this cell has it: on the belt's centre line
    and top surface, 0.2 m in from its left_nomansland end, x along the belt toward the drone
    (right_nomansland), z up. ``belt_models`` poses are in this frame, as in GEAR, whose frame sits
    at the belt's upstream end with x pointing down the belt."""
    xyz = (layout.BELT_X_M, layout.BELT_Y_MIN_M + BELT_POPULATION_INSET_M, layout.BELT_TOP_Z_M)
    return xyz, tuple(p.getQuaternionFromEuler((0.0, 0.0, math.pi / 2.0)))


def to_frame(frame: Pose, xyz: Sequence[float], quat: Sequence[float]) -> Pose:
    """Express a world pose in ``frame``."""
    inv_xyz, inv_quat = p.invertTransform(frame[0], frame[1])
    out_xyz, out_quat = p.multiplyTransforms(inv_xyz, inv_quat, xyz, quat)
    return tuple(out_xyz), tuple(out_quat)


def from_frame(frame: Pose, xyz: Sequence[float], quat: Sequence[float]) -> Pose:
    """Express a pose given in ``frame`` in world."""
    out_xyz, out_quat = p.multiplyTransforms(frame[0], frame[1], xyz, quat)
    return tuple(out_xyz), tuple(out_quat)


def _static_compound(client: int, boxes: Iterable[Tuple[Vec3, Vec3]], xyz: Sequence[float],
                     quat: Sequence[float], rgba: Sequence[float], mass_kg: float = 0.0) -> int:
    """One body of several boxes, each given as (half_extents, centre in the body frame)."""
    boxes = list(boxes)
    halves = [half for half, _ in boxes]
    centres = [centre for _, centre in boxes]
    collision = p.createCollisionShapeArray([p.GEOM_BOX] * len(boxes), halfExtents=halves,
                                            collisionFramePositions=centres,
                                            physicsClientId=client)
    visual = p.createVisualShapeArray([p.GEOM_BOX] * len(boxes), halfExtents=halves,
                                      visualFramePositions=centres,
                                      rgbaColors=[rgba] * len(boxes), physicsClientId=client)
    body = p.createMultiBody(baseMass=mass_kg, baseCollisionShapeIndex=collision,
                             baseVisualShapeIndex=visual, basePosition=xyz,
                             baseOrientation=quat, baseInertialFramePosition=(0.0, 0.0, 0.0),
                             physicsClientId=client)
    if mass_kg == 0.0:
        _let_static_body_sleep(client, body)
    return body


def _let_static_body_sleep(client: int, body: int) -> None:
    """Mark a fixed body (ground, bin, belt) as one that may sleep.

    Bullet skips a contact pair only when neither body is active, and a fixed body that may not
    sleep counts as active: every sleeping part on a bin floor would then cost collision detection
    at every step, which at rest is most of a bare physics step. A fixed body never moves either
    way; whatever moves still collides with it."""
    p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=client)


def _tray_boxes(size_x_m: float, size_y_m: float, wall_height_m: float, floor_m: float,
                wall_m: float) -> List[Tuple[Vec3, Vec3]]:
    """Floor (top at z = 0) and four walls rising ``wall_height_m`` above it.

    The walls stand on the floor (z from 0 up) rather than reaching down beside it: the same
    solid, but only the floor touches what the tray rests on (4 contact points instead of 20:
    cheaper to solve and to read, see Conveyor)."""
    hx, hy = size_x_m / 2.0, size_y_m / 2.0
    wall_half_z = wall_z = wall_height_m / 2.0
    return [
        ((hx, hy, floor_m / 2.0), (0.0, 0.0, -floor_m / 2.0)),
        ((wall_m / 2.0, hy, wall_half_z), (hx - wall_m / 2.0, 0.0, wall_z)),
        ((wall_m / 2.0, hy, wall_half_z), (-hx + wall_m / 2.0, 0.0, wall_z)),
        ((hx, wall_m / 2.0, wall_half_z), (0.0, hy - wall_m / 2.0, wall_z)),
        ((hx, wall_m / 2.0, wall_half_z), (0.0, -hy + wall_m / 2.0, wall_z)),
    ]


class World:
    """Builds the cell's bodies in ``client`` and answers questions about them.

    ``bin_parts`` items need ``name, type, bin, xyz_in_bin, rpy`` (trial.PartPlacement);
    ``shipping_boxes`` items need ``name, position`` (trial.BoxStart); ``box_parts`` items need
    ``name, type, box, xyz_in_box, rpy`` (trial.BoxPart).
    """

    def __init__(self, client: int, bin_parts: Sequence, shipping_boxes: Sequence,
                 faulty_products: Iterable[str] = (), box_parts: Sequence = ()) -> None:
        self.client = client
        self.faulty_products: Set[str] = set(faulty_products)
        self.ground_id = self._build_ground()
        self.bin_ids: Dict[str, int] = {name: self._build_bin(name) for name in layout.BIN_NAMES}
        self.belt_id = self._build_belt()
        self.belt_stop_ids = self._build_belt_stops()
        self.box_ids: Dict[str, int] = {}
        self.removed_boxes: List[str] = []
        for box in shipping_boxes:
            self._add_box(box.name, box.position)
        self.parts: Dict[str, PartBody] = {}
        self._part_by_body: Dict[int, PartBody] = {}
        self.removed_parts: List[str] = []
        for placement in bin_parts:
            self._add_bin_part(placement)
        for placement in box_parts:
            self.add_part_in_box(placement.name, placement.type, placement.box,
                                 placement.xyz_in_box, placement.rpy)

    # ---- construction -------------------------------------------------------------------
    def _build_ground(self) -> int:
        shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=self.client)
        body = p.createMultiBody(0.0, shape, physicsClientId=self.client)
        _let_static_body_sleep(self.client, body)
        return body

    def _build_bin(self, bin_name: str) -> int:
        xyz, quat = bin_pose(bin_name)
        boxes = _tray_boxes(layout.BIN_DEPTH_M, layout.BIN_WIDTH_M, layout.BIN_WALL_HEIGHT_M,
                            BIN_FLOOR_THICKNESS_M, BIN_WALL_THICKNESS_M)
        body = _static_compound(self.client, boxes, xyz, quat, BIN_RGBA)
        p.changeDynamics(body, -1, lateralFriction=BIN_LATERAL_FRICTION,
                         physicsClientId=self.client)
        return body

    def _build_belt(self) -> int:
        length = layout.BELT_Y_MAX_M - layout.BELT_Y_MIN_M
        (x, y, z), quat = belt_pose()
        half = (layout.BELT_WIDTH_M / 2.0, length / 2.0, BELT_SLAB_THICKNESS_M / 2.0)
        body = _static_compound(self.client, [(half, (0.0, 0.0, -half[2]))], (x, y, z), quat,
                                BELT_RGBA)
        p.changeDynamics(body, -1, lateralFriction=BELT_LATERAL_FRICTION,
                         physicsClientId=self.client)
        return body

    def _build_belt_stops(self) -> Tuple[int, int]:
        """Low walls just beyond both belt ends: a last resort behind the conveyor's own stop."""
        half = (layout.BELT_WIDTH_M / 2.0, BELT_STOP_THICKNESS_M / 2.0, BELT_STOP_HEIGHT_M / 2.0)
        z = layout.BELT_TOP_Z_M + half[2]
        ids = []
        for y in (layout.BELT_Y_MIN_M - half[1] - 0.005, layout.BELT_Y_MAX_M + half[1] + 0.005):
            ids.append(_static_compound(self.client, [(half, (0.0, 0.0, 0.0))],
                                        (layout.BELT_X_M, y, z), (0, 0, 0, 1), BELT_RGBA))
        return ids[0], ids[1]

    def _add_box(self, name: str, position: str) -> None:
        self.add_box(name, *box_start_pose(position))

    def add_box(self, name: str, xyz: Sequence[float], quat: Sequence[float]) -> None:
        """Create a shipping box with its box frame at a world pose (GEAR's belt population)."""
        if name in self.box_ids or name in self.removed_boxes:
            raise SimError(f"duplicate shipping box name '{name}'")
        sx, sy, height = layout.SHIPPING_BOX_OUTER_M
        base = layout.SHIPPING_BOX_BASE_THICKNESS_M
        boxes = _tray_boxes(sx, sy, height - base, base, SHIPPING_BOX_WALL_THICKNESS_M)
        body = _static_compound(self.client, boxes, xyz, quat, SHIPPING_BOX_RGBA,
                                mass_kg=SHIPPING_BOX_MASS_KG)
        # A box at rest sleeps like a part (add_part), and so do the products in it: an awake box
        # keeps its contents awake too, and a dozen awake products in the boxes cost several times
        # the physics step of a resting cell. The belt drive wakes the boxes it moves
        # (Conveyor.apply).
        p.changeDynamics(body, -1, lateralFriction=SHIPPING_BOX_LATERAL_FRICTION,
                         activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING,
                         physicsClientId=self.client)
        self.box_ids[name] = body

    def _add_bin_part(self, placement) -> None:
        frame = bin_pose(placement.bin)
        quat_in_bin = p.getQuaternionFromEuler(tuple(placement.rpy))
        xyz, quat = from_frame(frame, tuple(placement.xyz_in_bin), quat_in_bin)
        self.add_part(placement.name, placement.type, xyz, quat)

    def add_part_in_box(self, name: str, part_type: str, box: str, xyz_in_box: Sequence[float],
                        rpy: Sequence[float]) -> None:
        """Create a product with its part frame at a pose in a box frame (it falls onto the base)."""
        quat_in_box = p.getQuaternionFromEuler(tuple(rpy))
        xyz, quat = from_frame(self.box_pose(box), tuple(xyz_in_box), quat_in_box)
        self.add_part(name, part_type, xyz, quat)

    def remove_parts(self, names: Iterable[str]) -> List[str]:
        """Take parts out of the simulation (a box is cleared); returns the names removed."""
        removed = []
        for part_name in names:
            part = self.parts.pop(part_name, None)
            if part is None:
                continue
            del self._part_by_body[part.body_id]
            p.removeBody(part.body_id, physicsClientId=self.client)
            self.removed_parts.append(part_name)
            removed.append(part_name)
        return removed

    def add_part(self, name: str, part_type: str, frame_xyz: Sequence[float],
                 quat: Sequence[float]) -> None:
        """Create a product with its part frame at a world pose.

        For building a scene (construction, test set-up), and GEAR's spawns at the start of the
        competition (``fill_demo_shipment``): nothing else spawns once the cell runs.
        """
        if name in self.parts or name in self.removed_parts:
            raise SimError(f"duplicate part name '{name}'")
        body = part_bodies.create_part_body(self.client, part_type, frame_xyz, quat)
        # A part at rest sleeps (Bullet: under ~0.1 m/s for 2 s): the engine skips it until a
        # moving body touches it (the arm, a box, another part) and wakes it. Most parts rest in
        # the bins most of the time; this halves the cost of a physics step. Whatever moves a
        # part without touching it wakes it first (Conveyor.apply).
        p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING,
                         physicsClientId=self.client)
        part = PartBody(name, part_type, body, part_bodies.part_shape(part_type))
        self.parts[name] = part
        self._part_by_body[body] = part

    def settle(self, duration_s: float, physics_dt_s: float) -> None:
        """Step physics alone (no arm, belt off) so freshly placed parts come to rest."""
        for _ in range(int(round(duration_s / physics_dt_s))):
            p.stepSimulation(physicsClientId=self.client)

    # ---- queries --------------------------------------------------------------------------
    def is_part(self, body_id: int) -> bool:
        """True for a product body (what the vacuum gripper may pick)."""
        return body_id in self._part_by_body

    def part_of_body(self, body_id: int) -> Optional[PartBody]:
        """The product of a body id, or None."""
        return self._part_by_body.get(body_id)

    def is_box(self, body_id: int) -> bool:
        """True for a shipping box body."""
        return body_id in self.box_ids.values()

    def is_loose(self, body_id: int) -> bool:
        """True for a body the belt carries (a box or a product)."""
        return self.is_part(body_id) or self.is_box(body_id)

    def part_pose(self, name: str) -> Pose:
        """World pose of a part frame."""
        part = self._part(name)
        xyz, quat = p.getBasePositionAndOrientation(part.body_id, physicsClientId=self.client)
        return part_bodies.part_frame_pose(xyz, quat, part.shape)

    def box_pose(self, name: str) -> Pose:
        """World pose of a box frame."""
        if name not in self.box_ids:
            raise SimError(f"unknown shipping box '{name}' (present: {', '.join(self.box_ids)})")
        xyz, quat = p.getBasePositionAndOrientation(self.box_ids[name],
                                                    physicsClientId=self.client)
        return tuple(xyz), tuple(quat)

    def box_poses(self) -> Dict[str, Pose]:
        """World poses of every box still in the cell."""
        return {name: self.box_pose(name) for name in self.box_ids}

    def scene_objects(self) -> List[SceneObject]:
        """Every part (type = product type) and box (type = shipping_box) with its world pose."""
        objects = [SceneObject(name, part.type, *self.part_pose(name))
                   for name, part in self.parts.items()]
        objects += [SceneObject(name, SHIPPING_BOX_TYPE, *self.box_pose(name))
                    for name in self.box_ids]
        return objects

    def box_contents(self, name: str) -> List[ContentItem]:
        """Products whose contact with the box touches the base top; poses in the box frame."""
        frame = self.box_pose(name)
        inv_xyz, inv_quat = p.invertTransform(*frame)
        inner_x = layout.SHIPPING_BOX_OUTER_M[0] / 2.0 - SHIPPING_BOX_WALL_THICKNESS_M
        inner_y = layout.SHIPPING_BOX_OUTER_M[1] / 2.0 - SHIPPING_BOX_WALL_THICKNESS_M
        touching: List[PartBody] = []
        for contact in p.getContactPoints(bodyA=self.box_ids[name], physicsClientId=self.client):
            part = self._part_by_body.get(contact[2])
            if part is None or part in touching:
                continue
            point, _ = p.multiplyTransforms(inv_xyz, inv_quat, contact[5], (0, 0, 0, 1))
            if (abs(point[2]) <= BASE_CONTACT_TOLERANCE_M and abs(point[0]) <= inner_x + 1e-3
                    and abs(point[1]) <= inner_y + 1e-3):
                touching.append(part)
        items = []
        for part in sorted(touching, key=lambda part_body: part_body.name):
            xyz, quat = to_frame(frame, *self.part_pose(part.name))
            items.append(ContentItem(part.name, part.type, xyz, quat,
                                     part.name in self.faulty_products))
        return items

    def parts_inside_box(self, name: str) -> List[str]:
        """Names of parts whose frame lies inside the box volume (touching the base or not)."""
        frame = self.box_pose(name)
        size_x, size_y, height = layout.SHIPPING_BOX_OUTER_M
        inside = []
        for part_name in self.parts:
            xyz, _ = to_frame(frame, *self.part_pose(part_name))
            if abs(xyz[0]) < size_x / 2.0 and abs(xyz[1]) < size_y / 2.0 and -0.02 < xyz[2] < height:
                inside.append(part_name)
        return inside

    def bin_of_point(self, xyz: Sequence[float]) -> Optional[str]:
        """The bin whose footprint (in its tilted frame) contains a world point, if any."""
        for bin_name in layout.BIN_NAMES:
            local, _ = to_frame(bin_pose(bin_name), xyz, (0, 0, 0, 1))
            if (abs(local[0]) <= layout.BIN_DEPTH_M / 2.0 and abs(local[1]) <= layout.BIN_WIDTH_M / 2.0
                    and -0.05 <= local[2] <= layout.BIN_WALL_HEIGHT_M + 0.1):
                return bin_name
        return None

    def is_over_belt(self, xyz: Sequence[float]) -> bool:
        """True for a world point above the belt surface (within 0.2 m)."""
        return (abs(xyz[0] - layout.BELT_X_M) <= layout.BELT_WIDTH_M / 2.0
                and layout.BELT_Y_MIN_M <= xyz[1] <= layout.BELT_Y_MAX_M
                and layout.BELT_TOP_Z_M - 0.01 <= xyz[2] <= layout.BELT_TOP_Z_M + 0.2)

    def material_locations(self, part_type: str) -> List[str]:
        """Bins holding parts of ``part_type`` (sorted), then ``belt`` if a loose one lies on it."""
        bins: Set[str] = set()
        on_belt = False
        in_boxes = {item for box in self.box_ids for item in self.parts_inside_box(box)}
        for name, part in self.parts.items():
            if part.type != part_type:
                continue
            xyz, _ = self.part_pose(name)
            found = self.bin_of_point(xyz)
            if found is not None:
                bins.add(found)
            elif name not in in_boxes and self.is_over_belt(xyz):
                on_belt = True
        return sorted(bins) + (["belt"] if on_belt else [])

    # ---- the non-physical moves ---------------------------------------------------------
    def teleport_part(self, name: str, frame_xyz: Sequence[float], quat: Sequence[float]) -> None:
        """Put a part frame at a world pose, at rest (ARIAC's drop challenge)."""
        part = self._part(name)
        com_xyz, com_quat = part_bodies.body_pose_for_part_frame(frame_xyz, quat, part.shape)
        p.resetBasePositionAndOrientation(part.body_id, com_xyz, com_quat,
                                          physicsClientId=self.client)
        p.resetBaseVelocity(part.body_id, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

    def remove_box(self, name: str, keep_bodies: Iterable[int] = ()) -> List[str]:
        """Take a box and the parts inside it out of the simulation (the drone collected it).

        Parts whose body is in ``keep_bodies`` (e.g. held by the gripper) stay. Returns the
        names of the removed parts.
        """
        keep = set(keep_bodies)
        removed = self.remove_parts([part_name for part_name in self.parts_inside_box(name)
                                     if self.parts[part_name].body_id not in keep])
        p.removeBody(self.box_ids.pop(name), physicsClientId=self.client)
        self.removed_boxes.append(name)
        return removed

    def _part(self, name: str) -> PartBody:
        try:
            return self.parts[name]
        except KeyError:
            raise SimError(f"unknown part '{name}'") from None

