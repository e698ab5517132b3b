"""Break beams, logical cameras, quality-control sensors and the sensor blackout.

Break beams (design choice, documented deviation from ARIAC's single ray)
-------------------------------------------------------------------------
``break_beam_<position>`` exists for each of the seven logical belt positions. A single ray
across the belt cannot say "a box is centred here": a shipping box (0.7 m long along y, side
walls along its whole length) interrupts any ray across the belt over 0.7 m of travel. So
each sensor is a small light curtain of four rays across the belt (along world x, from
``BELT_X_M + 0.45`` to ``BELT_X_M - 0.45``, at ``BREAK_BEAM_Z_M``, through the box walls),
at ``y_pos +- (L/2 - w)`` (inner) and ``y_pos +- (L/2 + w)`` (outer), with L = 0.7 m the box
length and w = :data:`CENTRE_TOLERANCE_M` (0.02 m). ``object_detected`` is true when both
inner rays are broken and both outer rays are clear, i.e. exactly when one box's ends lie
within w of where a centred box's ends would be: the box centre is within +-w of the
position. This holds for both belt directions and whether or not the neighbouring
positions hold boxes (the 0.11 m gap between boxes at adjacent positions keeps the outer
rays clear). The rays are sampled at 20 Hz (ARIAC's ``time_delay`` 0.05 s).

For the action layer: stop the belt (power 0) on the rising edge of the target position's
beam. The edge comes when the box centre is w short of the position; the 20 Hz sampling adds
0..1 cm at 0.2 m/s and the belt's 2 m/s^2 deceleration 1 cm (0.25 cm at power 50), so the
box comes to rest 0-1 cm short of the position at full power and about 1.5 cm short at
power 50 (measured), plus speed x the action layer's own latency, and the beam stays
detected. A box that is not stopped leaves the window after w more travel.

Logical cameras
---------------
Gazebo's logical camera looks along its +x axis: a point (x, y, z) in the camera frame is
seen when ``near <= x <= far``, ``|y| <= x tan(hfov/2)`` and ``|z| <= x tan(hfov/2)/aspect``.
A model is seen when its frame origin is inside (part frame = bottom centre, box frame =
base top centre). Readings carry Gaussian noise (sigma 0.001 m per axis, 0.01 rad per
axis), from a seeded generator.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np
import pybullet as p

from agile_cell.cell import layout
from agile_cell.cell.poses import Quat, Vec3
from agile_cell.sim.world import SHIPPING_BOX_TYPE, SceneObject, bin_pose, to_frame


BREAK_BEAM_RATE_HZ = 20.0
CENTRE_TOLERANCE_M = 0.02
BEAM_HALF_LENGTH_M = 0.45            # rays span the belt (0.75 m) and stay < 1.0 m long

LOGICAL_CAMERA_NEAR_M = 0.2
LOGICAL_CAMERA_FAR_M = 1.0           # ARIAC 0.55; longer so a camera 0.75 m above sees the bin
LOGICAL_CAMERA_HFOV_RAD = 1.0
LOGICAL_CAMERA_ASPECT = 1.3
CAMERA_HEIGHT_ABOVE_BIN_M = 0.75     # along the bin floor's normal
CAMERA_HEIGHT_ABOVE_BOX_BASE_M = 0.75
NOISE_SIGMA_POS_M = 0.001
NOISE_SIGMA_ROT_RAD = 0.01

QC_NEAR_M = 0.73                     # ARIAC's quality-control frustum
QC_FAR_M = 0.78
QC_HFOV_RAD = 0.7
#: Deviation from ARIAC's aspect 0.35: that view is ~1.6 m long along the belt, which in ARIAC
#: (boxes ~2.4 m apart) holds one box, but here belt positions are 0.81 m apart and it would see
#: into the boxes at the neighbouring positions too. The view is shortened so that at the far
#: plane it spans one box's outer length along the belt (a product in a neighbouring box lies at
#: least 0.49 m from the sensor's axis): a sensor reads the box resting under it, as in ARIAC.
QC_VIEW_HALF_LENGTH_M = layout.SHIPPING_BOX_OUTER_M[1] / 2.0
QC_ASPECT = QC_FAR_M * math.tan(QC_HFOV_RAD / 2.0) / QC_VIEW_HALF_LENGTH_M
QC_HEIGHT_ABOVE_BOX_BASE_M = 0.755   # box base top in the middle of [near, far]
QC_POSITIONS: Tuple[str, ...] = layout.QUALITY_CONTROL_POSITIONS
QC_MODEL_TYPE = "model"

PART_TYPES_SEEN: Tuple[str, ...] = ("disk_part", "gear_part", "pulley_part", "piston_rod_part",
                                    "gasket_part", SHIPPING_BOX_TYPE)


def break_beam_name(position: str) -> str:
    """``break_beam_<position>``."""
    return f"break_beam_{position}"


# ---- sampling at a rate -------------------------------------------------------------------
class PeriodicSensor:
    """A sensor that samples at its own rate, called after every physics step: subclasses set
    ``period_s`` and implement :meth:`sample`; ``_next_sample_s`` starts at 0 (sample at once)."""

    period_s: float
    _next_sample_s: float = 0.0

    def update(self, now_s: float) -> bool:
        """Sample if a period has elapsed; True when a sample was taken."""
        if now_s + 1e-9 < self._next_sample_s:
            return False
        self.sample(now_s)
        self._next_sample_s = now_s + self.period_s
        return True

    def sample(self, now_s: float) -> object:
        raise NotImplementedError


# ---- break beams ------------------------------------------------------------------------
class BreakBeams(PeriodicSensor):
    """The seven belt-position light curtains; :meth:`update` after each physics step."""

    def __init__(self, client: int, positions: Sequence[str] = layout.BELT_POSITIONS,
                 rate_hz: float = BREAK_BEAM_RATE_HZ,
                 tolerance_m: float = CENTRE_TOLERANCE_M) -> None:
        self.client = client
        self.period_s = 1.0 / rate_hz
        self.positions = tuple(positions)
        self.names = tuple(break_beam_name(position) for position in self.positions)
        half_box = layout.SHIPPING_BOX_OUTER_M[1] / 2.0
        offsets = (-(half_box + tolerance_m), -(half_box - tolerance_m),
                   half_box - tolerance_m, half_box + tolerance_m)
        self._ray_from: List[Vec3] = []
        self._ray_to: List[Vec3] = []
        for position in self.positions:
            y0 = layout.BELT_POSITION_Y_M[position]
            for offset in offsets:
                y = y0 + offset
                self._ray_from.append((layout.BELT_X_M + BEAM_HALF_LENGTH_M, y, layout.BREAK_BEAM_Z_M))
                self._ray_to.append((layout.BELT_X_M - BEAM_HALF_LENGTH_M, y, layout.BREAK_BEAM_Z_M))
        self._states: Dict[str, bool] = {name: False for name in self.names}
        self._next_sample_s = 0.0
        self.stamp_s = -1.0

    @property
    def states(self) -> Dict[str, bool]:
        """Latest sampled ``object_detected`` of each beam."""
        return dict(self._states)

    def sensor_pose(self, name: str) -> Tuple[Vec3, Quat]:
        """Pose of ``<name>_frame``: at the belt's far edge, centred on the position, its +x
        pointing across the belt (the rays' direction)."""
        position = self.positions[self.names.index(name)]
        xyz = (layout.BELT_X_M + BEAM_HALF_LENGTH_M, layout.BELT_POSITION_Y_M[position],
               layout.BREAK_BEAM_Z_M)
        return xyz, (0.0, 0.0, 1.0, 0.0)            # yaw pi

    def ray_segments(self) -> List[Tuple[Vec3, Vec3]]:
        """All rays (from, to) in world, for drawing."""
        return list(zip(self._ray_from, self._ray_to))

    def sample(self, now_s: float) -> None:
        """Cast every ray now."""
        hits = p.rayTestBatch(self._ray_from, self._ray_to, physicsClientId=self.client)
        broken = [hit[0] >= 0 for hit in hits]
        for index, name in enumerate(self.names):
            outer_a, inner_a, inner_b, outer_b = broken[4 * index:4 * index + 4]
            self._states[name] = inner_a and inner_b and not outer_a and not outer_b
        self.stamp_s = now_s


# ---- logical cameras --------------------------------------------------------------------
class CameraModel(NamedTuple):
    """One reported model: type, pose in the camera frame, and the model name (for TF)."""

    type: str
    xyz: Vec3
    quat_xyzw: Quat
    name: str


@dataclass(frozen=True)
class CameraImage:
    """A LogicalCameraImage: models in the camera frame plus the camera pose in world."""

    models: List[CameraModel]
    camera_xyz: Vec3
    camera_quat_xyzw: Quat

    @property
    def camera_pose(self) -> Tuple[Vec3, Quat]:
        """(xyz, quat) of the camera in world."""
        return self.camera_xyz, self.camera_quat_xyzw


@dataclass(frozen=True)
class CameraSpec:
    """Mounting and frustum of a logical camera."""

    name: str
    xyz: Vec3
    quat_xyzw: Quat
    near_m: float = LOGICAL_CAMERA_NEAR_M
    far_m: float = LOGICAL_CAMERA_FAR_M
    hfov_rad: float = LOGICAL_CAMERA_HFOV_RAD
    aspect: float = LOGICAL_CAMERA_ASPECT


def quat_from_axes(x_axis: Sequence[float], y_axis: Sequence[float]) -> Quat:
    """Quaternion of the frame whose x and y axes are given in world (z = x cross y)."""
    x = np.asarray(x_axis, dtype=float)
    x = x / np.linalg.norm(x)
    y = np.asarray(y_axis, dtype=float)
    y = y - x * float(np.dot(x, y))
    y = y / np.linalg.norm(y)
    z = np.cross(x, y)
    m = np.column_stack((x, y, z))
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        quat = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    else:
        i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0, 0.0, 0.0, 0.0]
        q[i] = 0.25 * s
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
        quat = tuple(q)
    return tuple(float(c) for c in quat)


class LogicalCamera:
    """A frustum test plus noisy relative poses; ``report_names`` limits what it reports."""

    def __init__(self, spec: CameraSpec, rng: np.random.Generator,
                 sigma_pos_m: float = NOISE_SIGMA_POS_M,
                 sigma_rot_rad: float = NOISE_SIGMA_ROT_RAD,
                 types_seen: Iterable[str] = PART_TYPES_SEEN,
                 report_names: Optional[Iterable[str]] = None,
                 reported_type: Optional[str] = None) -> None:
        self.spec = spec
        self.rng = rng
        self.sigma_pos_m = sigma_pos_m
        self.sigma_rot_rad = sigma_rot_rad
        self.types_seen = frozenset(types_seen)
        self.report_names = None if report_names is None else frozenset(report_names)
        self.reported_type = reported_type
        self._tan_h = math.tan(spec.hfov_rad / 2.0)
        self._tan_v = self._tan_h / spec.aspect

    @property
    def name(self) -> str:
        """Sensor name, e.g. ``logical_camera_bin1``."""
        return self.spec.name

    def contains(self, xyz_in_camera: Sequence[float]) -> bool:
        """Frustum test of a point in the camera frame."""
        x, y, z = xyz_in_camera
        return (self.spec.near_m <= x <= self.spec.far_m and abs(y) <= x * self._tan_h
                and abs(z) <= x * self._tan_v)

    def image(self, objects: Iterable[SceneObject]) -> CameraImage:
        """What the camera reports about ``objects`` (world poses) right now."""
        frame = (self.spec.xyz, self.spec.quat_xyzw)
        models = []
        for obj in objects:
            if obj.type not in self.types_seen:
                continue
            if self.report_names is not None and obj.name not in self.report_names:
                continue
            xyz, quat = to_frame(frame, obj.xyz, obj.quat_xyzw)
            if not self.contains(xyz):
                continue
            models.append(CameraModel(self.reported_type or obj.type, *self._noisy(xyz, quat),
                                      obj.name))
        return CameraImage(models, self.spec.xyz, self.spec.quat_xyzw)

    def _noisy(self, xyz: Vec3, quat: Quat) -> Tuple[Vec3, Quat]:
        dxyz = self.rng.normal(0.0, self.sigma_pos_m, 3) if self.sigma_pos_m > 0 else np.zeros(3)
        drpy = self.rng.normal(0.0, self.sigma_rot_rad, 3) if self.sigma_rot_rad > 0 else np.zeros(3)
        noisy_xyz = tuple(float(a + b) for a, b in zip(xyz, dxyz))
        _, noisy_quat = p.multiplyTransforms((0, 0, 0), quat, (0, 0, 0),
                                             p.getQuaternionFromEuler([float(a) for a in drpy]))
        return noisy_xyz, tuple(noisy_quat)


def default_camera_specs() -> List[CameraSpec]:
    """One camera above each bin (along its tilted normal) and one above each belt position.

    Bin cameras sit 0.75 m above the bin floor centre looking down the floor normal, image
    width along the bin's y; belt cameras 0.75 m above a centred box's base, image width along
    the belt. Names: ``logical_camera_bin1``..5 and ``logical_camera_belt_<position>``.
    """
    specs = []
    for bin_name in layout.BIN_NAMES:
        origin, quat = bin_pose(bin_name)
        xyz, _ = p.multiplyTransforms(origin, quat, (0, 0, CAMERA_HEIGHT_ABOVE_BIN_M), (0, 0, 0, 1))
        matrix = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
        down, along_y = -matrix[:, 2], matrix[:, 1]
        specs.append(CameraSpec(f"logical_camera_{bin_name}", tuple(xyz),
                                quat_from_axes(down, along_y)))
    base_top_z = layout.BELT_TOP_Z_M + layout.SHIPPING_BOX_BASE_THICKNESS_M
    looking_down = quat_from_axes((0, 0, -1), (0, 1, 0))
    for position in layout.BELT_POSITIONS:
        xyz = (layout.BELT_X_M, layout.BELT_POSITION_Y_M[position],
               base_top_z + CAMERA_HEIGHT_ABOVE_BOX_BASE_M)
        specs.append(CameraSpec(f"logical_camera_belt_{position}", xyz, looking_down))
    return specs


def quality_control_specs() -> List[CameraSpec]:
    """``quality_control_sensor_1``/``_2`` above the belt positions in QC_POSITIONS.

    ARIAC's thin frustum (near 0.73, far 0.78, hfov 0.7) looking straight down with the long
    image axis along the belt so a whole box base fits, and no more (``QC_ASPECT``).
    """
    base_top_z = layout.BELT_TOP_Z_M + layout.SHIPPING_BOX_BASE_THICKNESS_M
    quat = quat_from_axes((0, 0, -1), (1, 0, 0))   # image height (camera z) along -y
    return [CameraSpec(f"quality_control_sensor_{index}",
                       (layout.BELT_X_M, layout.BELT_POSITION_Y_M[position],
                        base_top_z + QC_HEIGHT_ABOVE_BOX_BASE_M), quat,
                       near_m=QC_NEAR_M, far_m=QC_FAR_M, hfov_rad=QC_HFOV_RAD, aspect=QC_ASPECT)
            for index, position in enumerate(QC_POSITIONS, start=1)]


# ---- sensor blackout --------------------------------------------------------------------
@dataclass
class SensorBlackoutTimer:
    """ARIAC's blackout: once ``product_count`` products are in boxes, mute for ``duration_s``.

    Triggers once per trial. ``product_count`` counts every product (faulty included) touching
    the base of any box in the cell.
    """

    product_count: Optional[int] = None
    duration_s: float = 0.0
    started_s: Optional[float] = field(default=None)

    def update(self, now_s: float, products_in_boxes: int) -> None:
        """Start the blackout when the count is reached (once)."""
        if (self.product_count is not None and self.started_s is None
                and products_in_boxes >= self.product_count):
            self.started_s = now_s

    def active(self, now_s: float) -> bool:
        """True while the sensors are muted."""
        return self.started_s is not None and now_s < self.started_s + self.duration_s
