"""``Cell``: the whole simulated ARIAC-2018-style cell behind one object, no ROS.

The GEAR-like ROS node wraps this facade; everything it publishes or serves comes from here.
One :meth:`Cell.step` advances the sim clock by one physics step and, in this order: sets the
arm's motor targets (``arm.update``), drives the belt's loads (``conveyor.apply``), steps
PyBullet, updates the vacuum gripper, applies the drop challenge, samples the break beams
(20 Hz), advances the drone, refreshes box contents (10 Hz: sensor blackout, order
conditions) and runs the competition state machine.

Competition states (ARIAC): ``init`` -> ``ready`` (:meth:`start_competition`) -> ``go`` (on
the next step) -> ``end_game`` (time limit, :meth:`end_competition`, or every announced order
shipped and none left to announce) -> ``done`` (next step). Deviation: the start is allowed at
any sim time >= 0; ARIAC only advertises its start service after 5 sim-s to avoid a Gazebo
crash, which PyBullet does not have. The belt is enabled, at power 0, when ``go`` begins and
disabled again at ``end_game``. Scoring times are sim seconds since ``go`` began.

Nothing is ever teleported into a box: the only non-physical moves are ARIAC's drop challenge
(``trial.drop_regions``), the drone taking a collected box (and what is inside) away, a box
cleared in development mode (:meth:`Cell.clear_box`) and what GEAR spawns once the competition
runs (:mod:`.cell_spawns`: the demo shipment, belt models). Parts a trial spawns in a box
(``Trial.box_parts``) are there, settled, before the start.
"""
from __future__ import annotations

import math
from collections import Counter
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import pybullet as p

from agile_cell.cell import layout
from agile_cell.sim.arm import TrajectoryPoint, Ur10OnRail
from agile_cell.sim.cell_spawns import CellSpawns
from agile_cell.sim.conveyor import Conveyor
from agile_cell.sim.drone import Drone
from agile_cell.sim.errors import CommandError, SimError
from agile_cell.sim.gripper import VacuumGripper
from agile_cell.sim.part_mover import PartMover
from agile_cell.sim.scorer import BoxProduct, GameScore, Scorer, SubmitStatus
from agile_cell.sim.sensors import (BreakBeams, CameraImage, LogicalCamera, QC_MODEL_TYPE,
                                    SensorBlackoutTimer, default_camera_specs, quality_control_specs)
from agile_cell.sim.team_sensors import (RayReading, RaySensor, TeamBreakBeams, team_camera_specs,
                                         team_ray_sensors)
from agile_cell.sim.trial_model import DropRegion, OrderSpec, Trial
from agile_cell.sim.world import (ContentItem, Pose, World, belt_pose, bin_pose, connect,
                                  from_frame, to_frame)

INIT, READY, GO, END_GAME, DONE = "init", "ready", "go", "end_game", "done"
COMPETITION_STATES: Tuple[str, ...] = (INIT, READY, GO, END_GAME, DONE)
DEFAULT_SETTLE_S = 0.5
CONTENTS_PERIOD_S = 0.1


def to_box_product(item: ContentItem) -> BoxProduct:
    """The scorer's view of a box content item."""
    return BoxProduct(item.type, item.xyz, item.quat_xyzw, item.is_faulty)


def product_counts(order: OrderSpec, items: Sequence[ContentItem]) -> Tuple[int, int]:
    """(wanted, unwanted): non-faulty items of one box that are / are not in ``order``.

    As ARIAC's task manager: the order's products over all its ``shipment_count`` shipments, each
    matched by at most one item of the box."""
    remaining = Counter(product.type for product in order.products for _ in range(order.shipment_count))
    wanted = unwanted = 0
    for item in items:
        if item.is_faulty:
            continue
        if remaining[item.type] > 0:
            remaining[item.type] -= 1
            wanted += 1
        else:
            unwanted += 1
    return wanted, unwanted


class OrderAnnouncer:
    """ARIAC's order queue: announce the next order when its condition holds.

    ``time``: after ``value`` sim-s since the start. ``wanted_products`` / ``unwanted_products``:
    when one box holds ``value`` non-faulty products that are / are not in the next order, or at
    once when no announced order is still in progress (ARIAC).
    """

    def __init__(self, orders: Sequence[OrderSpec], scorer: Scorer) -> None:
        self.scorer = scorer
        self.pending: List[OrderSpec] = list(orders)
        self.announced: List[OrderSpec] = []
        self._in_progress: Optional[Tuple[Tuple[int, int], List[str]]] = None

    def in_progress(self) -> List[str]:
        """Announced base orders with shipments still to submit (asked every step: kept until
        an announcement or a submission changes it)."""
        key = (len(self.announced), self.scorer.submission_count)
        if self._in_progress is None or self._in_progress[0] != key:
            bases: List[str] = []
            for order in self.announced:
                base = order.base_order_id
                if base not in bases and not self.scorer.is_order_complete(base):
                    bases.append(base)
            self._in_progress = (key, bases)
        return list(self._in_progress[1])

    def all_done(self) -> bool:
        """Nothing left to announce and nothing in progress."""
        return not self.pending and not self.in_progress()

    def update(self, elapsed_s: float, box_contents: Sequence[Sequence[ContentItem]]) -> List[OrderSpec]:
        """Announce every order now due (in order); returns them."""
        new = []
        while self.pending and self._due(self.pending[0], elapsed_s, box_contents):
            order = self.pending.pop(0)
            self.scorer.announce_order(order, elapsed_s)
            self.announced.append(order)
            new.append(order)
        return new

    def _due(self, order: OrderSpec, elapsed_s: float,
             box_contents: Sequence[Sequence[ContentItem]]) -> bool:
        if order.announcement_condition == "time":
            return elapsed_s + 1e-9 >= order.announcement_condition_value
        if not self.in_progress():
            return True
        index = 0 if order.announcement_condition == "wanted_products" else 1
        best = max((product_counts(order, items)[index] for items in box_contents), default=0)
        return best >= order.announcement_condition_value


class DropChallenge:
    """ARIAC's faulty gripper: a held part of the region's type entering it is dropped at the
    region's destination (same frame), once per product type."""

    def __init__(self, regions: Sequence[DropRegion], world: World, gripper: VacuumGripper) -> None:
        self.regions = list(regions)
        self.world = world
        self.gripper = gripper
        self.dropped_types: List[str] = []
        self.drops: List[Tuple[str, str]] = []      # (part name, region name)
        # ARIAC runs a region whose frame never exists (e.g. a box this trial does not have): it
        # never fires. Named here so the node can say so.
        self.inactive_regions: List[str] = [region.name for region in self.regions
                                             if not self._frame_known(region.frame)]

    def _frame_known(self, frame: str) -> bool:
        name = frame.split("::", 1)[0]
        return name == "world" or name in layout.BIN_NAMES or name in self.world.box_ids

    def _frame_pose(self, frame: str) -> Optional[Pose]:
        name = frame.split("::", 1)[0]
        if name == "world":
            return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)
        if name in layout.BIN_NAMES:
            return bin_pose(name)
        if name in self.world.box_ids:
            return self.world.box_pose(name)
        return None                                 # the box has been shipped

    def update(self) -> None:
        """Check the held part against every region."""
        if not self.regions or not self.gripper.attached:
            return
        part = self.world.part_of_body(self.gripper.attached_body)
        if part is None or part.type in self.dropped_types:
            return
        part_xyz, part_quat = self.world.part_pose(part.name)
        for region in self.regions:
            if region.product_type_to_drop != part.type:
                continue
            frame = self._frame_pose(region.frame)
            if frame is None:
                continue
            local, _ = to_frame(frame, part_xyz, part_quat)
            if all(low <= value <= high
                   for low, value, high in zip(region.min_xyz, local, region.max_xyz)):
                self.gripper.force_detach()
                quat = p.getQuaternionFromEuler(tuple(region.destination_rpy))
                self.world.teleport_part(part.name, *from_frame(frame, region.destination_xyz, quat))
                self.dropped_types.append(part.type)
                self.drops.append((part.name, region.name))
                return


class Cell:
    """The simulated cell: world, arm, gripper, belt, sensors, drone, orders and score."""

    def __init__(self, trial: Trial, gui: bool = False, physics_dt_s: float = 0.001,
                 seed: int = 0, settle_s: float = DEFAULT_SETTLE_S) -> None:
        self.trial = trial
        self.physics_dt_s = float(physics_dt_s)
        self.gui = gui
        self.client = connect(gui, self.physics_dt_s)
        try:
            self._build(seed, settle_s)
        except Exception:
            p.disconnect(physicsClientId=self.client)
            raise

    def _build(self, seed: int, settle_s: float) -> None:
        trial = self.trial
        self.world = World(self.client, trial.bin_parts, trial.shipping_boxes, trial.faulty_products,
                           trial.box_parts)
        self.world.settle(settle_s, self.physics_dt_s)
        self.spawns = CellSpawns(trial, self.world)
        self.arm = Ur10OnRail(self.client)
        self.gripper = VacuumGripper(self.client, self.arm, self.world.is_part)
        self.conveyor = Conveyor(self.client, self.world.belt_id, self._belt_drives,
                                 self.physics_dt_s, is_guided=self.world.is_box)
        self.scorer = Scorer(trial.orders)
        self.orders = OrderAnnouncer(trial.orders, self.scorer)
        self.drone = Drone(self.world, self.conveyor, self._drone_submit, self._held_bodies)
        self.drop_challenge = DropChallenge(trial.drop_regions, self.world, self.gripper)
        self.part_mover = PartMover(trial.part_moves, self.world, self._held_bodies)
        self.events: List[str] = []     # lines for the cell's log (part moves); the node drains them
        rng = np.random.default_rng(seed)
        # a trial's ``sensors`` replaces the default layout; the QC sensors are always ARIAC's
        team = trial.sensors
        self.beams = BreakBeams(self.client) if team is None else TeamBreakBeams(
            self.client, [spec for spec in team if spec.type == "break_beam"])
        self.cameras: Dict[str, LogicalCamera] = {
            spec.name: LogicalCamera(spec, rng)
            for spec in (default_camera_specs() if team is None else team_camera_specs(team))}
        self.ray_sensors: Dict[str, RaySensor] = team_ray_sensors(self.client, team or ())
        self.quality_control_sensors: Dict[int, LogicalCamera] = {
            index: LogicalCamera(spec, rng, report_names=trial.faulty_products,
                                 reported_type=QC_MODEL_TYPE)
            for index, spec in enumerate(quality_control_specs(), start=1)}
        blackout = trial.sensor_blackout
        self.blackout = (SensorBlackoutTimer(blackout.product_count, blackout.duration_s)
                         if blackout is not None else SensorBlackoutTimer())
        self._steps = 0
        self._state = INIT
        self._go_time_s: Optional[float] = None
        self._end_time_s: Optional[float] = None
        self._travel_at_go_s = 0.0
        self._travel_at_end_s: Optional[float] = None
        self._new_orders: List[OrderSpec] = []
        self._contents: Dict[str, List[ContentItem]] = {}
        self._next_contents_s = 0.0
        self.beams.sample(0.0)
        if self.gui:
            for ray_from, ray_to in self.beams.ray_segments():
                p.addUserDebugLine(ray_from, ray_to, (1.0, 0.2, 0.2), 1.0,
                                   physicsClientId=self.client)

    # ---- lifetime ---------------------------------------------------------------------------
    def close(self) -> None:
        """Disconnect from PyBullet."""
        if self.client is not None:
            p.disconnect(physicsClientId=self.client)
            self.client = None

    def __enter__(self) -> "Cell":
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    # ---- clock and stepping -----------------------------------------------------------------
    @property
    def sim_time_s(self) -> float:
        """Sim seconds since the cell was built (after settling)."""
        return self._steps * self.physics_dt_s

    @property
    def competition_time_s(self) -> float:
        """Sim seconds since ``go`` began (0 before; frozen at ``end_game``)."""
        if self._go_time_s is None:
            return 0.0
        end = self._end_time_s if self._end_time_s is not None else self.sim_time_s
        return end - self._go_time_s

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps."""
        for _ in range(n):
            now_s = self.sim_time_s
            if self._state == READY:
                self._enter_go(now_s)
            self.arm.update(now_s)
            self.conveyor.apply()
            self.step_physics()
            self._steps += 1
            now_s = self.sim_time_s
            self.gripper.update(now_s)
            self.drop_challenge.update()
            self.beams.update(now_s)
            for sensor in self.ray_sensors.values():
                sensor.update(now_s)
            self.drone.update(now_s)
            if now_s + 1e-9 >= self._next_contents_s:
                self._refresh_contents(now_s)
            self._update_competition(now_s)

    def step_physics(self) -> None:
        """One bare PyBullet step (no arm, belt or sensors; :meth:`step` calls it)."""
        p.stepSimulation(physicsClientId=self.client)

    def step_until(self, condition: Callable[[], bool], timeout_s: float) -> bool:
        """Step until ``condition()`` holds (checked after each step) or ``timeout_s`` sim-s pass."""
        deadline_steps = self._steps + int(math.ceil(timeout_s / self.physics_dt_s))
        while not condition():
            if self._steps >= deadline_steps:
                return False
            self.step()
        return True

    def _refresh_contents(self, now_s: float) -> None:
        if self._state == GO:
            self.events += self.spawns.update(now_s - (self._next_contents_s - CONTENTS_PERIOD_S),
                                              self.conveyor.power if self.conveyor.enabled else 0.0)
        self._contents = {name: self.world.box_contents(name) for name in self.world.box_ids}
        self._next_contents_s = now_s + CONTENTS_PERIOD_S
        if self._state == GO:
            self.blackout.update(now_s, sum(len(items) for items in self._contents.values()))
            self.events += self.part_mover.update(now_s - (self._go_time_s or 0.0))

    # ---- competition state machine --------------------------------------------------------------
    @property
    def competition_state(self) -> str:
        """``init``, ``ready``, ``go``, ``end_game`` or ``done``."""
        return self._state

    def start_competition(self) -> Tuple[bool, str]:
        """ARIAC's /ariac/start_competition: only from ``init``."""
        if self._state != INIT:
            return False, "cannot start if not in 'init' state"
        self._state = READY
        return True, "competition started successfully!"

    def end_competition(self) -> Tuple[bool, str]:
        """ARIAC's /ariac/end_competition: ``end_game`` at any time."""
        if self._state in (END_GAME, DONE):
            return True, f"competition already in '{self._state}'"
        self._enter_end_game(self.sim_time_s)
        return True, "competition ended successfully!"

    def _enter_go(self, now_s: float) -> None:
        self._state = GO
        self._go_time_s = now_s
        self._travel_at_go_s = self.gripper.attached_time_s
        self.conveyor.set_enabled(True)
        self.events += self.spawns.start()

    def _enter_end_game(self, now_s: float) -> None:
        if self._go_time_s is None:
            self._go_time_s = now_s
            self._travel_at_go_s = self.gripper.attached_time_s
        self._state = END_GAME
        self._end_time_s = now_s
        self._travel_at_end_s = self.gripper.attached_time_s
        self.conveyor.set_enabled(False)

    def _update_competition(self, now_s: float) -> None:
        if self._state == END_GAME:
            self._state = DONE
            return
        if self._state != GO:
            return
        elapsed_s = now_s - self._go_time_s
        self._new_orders += self.orders.update(elapsed_s, list(self._contents.values()))
        if elapsed_s + 1e-9 >= self.trial.time_limit_s or self.orders.all_done():
            self._enter_end_game(now_s)

    # ---- orders and scoring -------------------------------------------------------------------
    def pop_announced_orders(self) -> List[OrderSpec]:
        """Orders (and updates) announced since the last call, in announcement order."""
        new, self._new_orders = self._new_orders, []
        return new

    @property
    def announced_orders(self) -> List[OrderSpec]:
        """Every order announced so far."""
        return list(self.orders.announced)

    @property
    def product_travel_time_s(self) -> float:
        """Sim time the gripper was enabled and attached during the competition."""
        if self._go_time_s is None:
            return 0.0
        end = self._travel_at_end_s if self._travel_at_end_s is not None else self.gripper.attached_time_s
        return end - self._travel_at_go_s

    def game_score(self) -> GameScore:
        """ARIAC's game score now (or as frozen at ``end_game``)."""
        return self.scorer.game_score(self.competition_time_s, self.product_travel_time_s)

    def current_score(self) -> float:
        """Sum of the submitted shipment scores (/ariac/current_score)."""
        return self.scorer.current_total()

    def max_score(self) -> float:
        """Best possible game score of the trial."""
        return self.scorer.max_score()

    def score_report(self) -> str:
        """ARIAC 2018's end-of-trial printout."""
        return self.scorer.format_report(self.game_score())

    def box_contents(self, box_name: str) -> List[ContentItem]:
        """Products touching the box base now, poses in the box frame (/ariac/shipping_boxes)."""
        return self.world.box_contents(box_name)

    def submit_shipment(self, box_name: str, shipment_type: str) -> Tuple[SubmitStatus, float]:
        """Dev cheat /ariac/submit_shipment: score a box wherever it is, without shipping it.

        Returns the status and the shipment's completion score (GEAR's ``inspection_result``:
        0 unless the shipment was scored now or before). Only in ``go``.
        """
        if self._state != GO:
            return SubmitStatus.NOT_RUNNING, 0.0
        if box_name not in self.world.box_ids:
            return SubmitStatus.UNKNOWN_BOX, 0.0
        contents = [to_box_product(item) for item in self.world.box_contents(box_name)]
        known = self.scorer.shipment_score(shipment_type)
        if known is None:
            self.scorer.submit_shipment(shipment_type, contents, self.competition_time_s)  # recorded
            return SubmitStatus.UNKNOWN_SHIPMENT, 0.0
        if known.is_submitted:
            return SubmitStatus.ALREADY_SUBMITTED, float(known.total)
        self.scorer.submit_shipment(shipment_type, contents, self.competition_time_s)
        return SubmitStatus.SCORED, float(self.scorer.shipment_score(shipment_type).total)

    def clear_box(self, box_name: str) -> bool:
        """Dev service /ariac/<box>/clear_shipping_box: take every product in the box out of the
        cell (one the gripper holds stays). False for an unknown box."""
        if box_name not in self.world.box_ids:
            return False
        held = set(self._held_bodies())
        self.world.remove_parts([name for name in self.world.parts_inside_box(box_name)
                                 if self.world.parts[name].body_id not in held])
        self._contents[box_name] = self.world.box_contents(box_name)
        return True

    @property
    def population_enabled(self) -> bool:
        """GEAR's /ariac/population/state: the belt population runs (from the start)."""
        return self.spawns.population.enabled

    def population_control(self, action: str) -> bool:
        """Dev service /ariac/population/control: ``pause``, ``resume`` or ``restart``."""
        population = self.spawns.population
        actions = {"pause": population.pause, "resume": population.resume, "restart": population.restart}
        if action not in actions:
            return False
        actions[action]()
        return True

    def _drone_submit(self, shipment_type: str, contents: List[ContentItem], now_s: float) -> bool:
        del now_s
        return self.scorer.submit_shipment(shipment_type, [to_box_product(i) for i in contents],
                                           self.competition_time_s)

    # ---- drone ------------------------------------------------------------------------------------
    def drone_ship(self, shipment_type: str) -> Tuple[bool, str]:
        """/ariac/drone: collect the box waiting at right_nomansland as ``shipment_type``."""
        if self._state != GO:
            return False, f"competition is not running (state '{self._state}')"
        return self.drone.ship(shipment_type, self.sim_time_s)

    @property
    def drone_state(self) -> str:
        """/ariac/drone/state."""
        return self.drone.state_name

    # ---- arm and gripper ------------------------------------------------------------------------
    def command_arm(self, joint_names: Sequence[str],
                    points: Sequence[TrajectoryPoint]) -> Tuple[bool, str]:
        """/ariac/arm/command: follow ``points`` from now (sim time); (False, why) if refused."""
        try:
            self.arm.command_trajectory(list(joint_names), list(points), self.sim_time_s)
        except CommandError as error:
            return False, str(error)
        return True, ""

    def joint_state(self) -> Tuple[List[str], List[float], List[float], List[float]]:
        """(names, positions, velocities, efforts) of the 7 arm joints, rail first."""
        return self.arm.joint_state()


    def set_gripper(self, enable: bool) -> bool:
        """/ariac/gripper/control; always succeeds (ARIAC)."""
        self.gripper.set_enabled(enable)
        return True

    def gripper_state(self) -> Tuple[bool, bool]:
        """(enabled, attached)."""
        return self.gripper.enabled, self.gripper.attached

    def _held_bodies(self) -> List[int]:
        return [self.gripper.attached_body] if self.gripper.attached else []

    def _belt_drives(self, body_id: int) -> bool:
        return self.world.is_loose(body_id) and body_id != self.gripper.attached_body

    # ---- conveyor -----------------------------------------------------------------------------------
    def set_conveyor_power(self, power: float) -> Tuple[bool, str]:
        """/ariac/conveyor/control: 0 or |power| in [50, 100]; negative moves boxes toward +y."""
        return self.conveyor.set_power(power)

    def conveyor_state(self) -> Tuple[float, bool]:
        """(power, enabled)."""
        return self.conveyor.power, self.conveyor.enabled

    # ---- sensors ------------------------------------------------------------------------------------
    @property
    def sensors_enabled(self) -> bool:
        """False during ARIAC's sensor blackout; readers below then return nothing."""
        return not self.blackout.active(self.sim_time_s)

    @property
    def break_beam_names(self) -> List[str]:
        """``break_beam_<position>`` for the seven belt positions, left to right."""
        return list(self.beams.names)

    def break_beams(self) -> Dict[str, bool]:
        """Latest 20 Hz ``object_detected`` of every beam; {} during a blackout."""
        return self.beams.states if self.sensors_enabled else {}

    @property
    def break_beams_stamp_s(self) -> float:
        """Sim time of the latest break-beam sample (publish on each new one)."""
        return self.beams.stamp_s

    def sensor_poses(self) -> Dict[str, Pose]:
        """World pose of every sensor frame (``<name>_frame`` in TF): beams, cameras, QC."""
        poses = {name: self.beams.sensor_pose(name) for name in self.beams.names}
        poses.update({name: sensor.pose for name, sensor in self.ray_sensors.items()})
        for camera in list(self.cameras.values()) + list(self.quality_control_sensors.values()):
            poses[camera.name] = (camera.spec.xyz, camera.spec.quat_xyzw)
        return poses

    @property
    def camera_names(self) -> List[str]:
        """Logical cameras: ``logical_camera_bin1``..5, ``logical_camera_belt_<position>``."""
        return list(self.cameras)

    def logical_camera(self, name: str) -> Optional[CameraImage]:
        """What a logical camera sees now (fresh noise each call); None during a blackout."""
        if name not in self.cameras:
            raise SimError(f"unknown logical camera '{name}' (known: {', '.join(self.cameras)})")
        if not self.sensors_enabled:
            return None
        return self.cameras[name].image(self.world.scene_objects())

    @property
    def ray_sensor_types(self) -> Dict[str, str]:
        """A team's proximity sensors, laser profilers and depth cameras: name -> type."""
        return {name: sensor.type for name, sensor in self.ray_sensors.items()}

    def ray_reading(self, name: str) -> Optional[RayReading]:
        """A ray sensor's latest sample; None before the first one and during a blackout."""
        sensor = self.ray_sensors[name]
        if not self.sensors_enabled or sensor.reading.stamp_s < 0:
            return None
        return sensor.reading

    @property
    def quality_control_names(self) -> List[str]:
        """``quality_control_sensor_1``, ``quality_control_sensor_2``."""
        return [sensor.name for sensor in self.quality_control_sensors.values()]

    def quality_control(self, index: int) -> Optional[CameraImage]:
        """Faulty products (type ``model``) under QC sensor 1 or 2; None during a blackout."""
        if index not in self.quality_control_sensors:
            raise SimError(f"unknown quality control sensor {index} (known: 1, 2)")
        if not self.sensors_enabled:
            return None
        return self.quality_control_sensors[index].image(self.world.scene_objects())

    # ---- poses and locations ---------------------------------------------------------------------------
    def box_poses(self) -> Dict[str, Pose]:
        """World pose of every box still in the cell (box frame), for TF."""
        return self.world.box_poses()

    def bin_poses(self) -> Dict[str, Pose]:
        """World pose of ``bin1``..``bin5`` frames."""
        return {name: bin_pose(name) for name in layout.BIN_NAMES}

    def belt_pose(self) -> Pose:
        """World pose of ``belt_frame``."""
        return belt_pose()

    def part_types(self) -> Dict[str, str]:
        """Ground truth: the type of every part in the cell (for visualisation)."""
        return {name: part.type for name, part in self.world.parts.items()}

    def part_poses(self) -> Dict[str, Pose]:
        """Ground truth: world pose of every part frame (for tests and visualisation)."""
        return {name: self.world.part_pose(name) for name in self.world.parts}

    def material_locations(self, part_type: str) -> List[str]:
        """/ariac/material_locations: bins holding ``part_type`` and ``belt`` if one lies on it."""
        return self.world.material_locations(part_type)
