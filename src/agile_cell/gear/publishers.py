"""Every topic the cell node publishes, fed from the cell by the simulation thread.

:meth:`CellPublishers.publish_due` runs after each physics step and publishes what is due in
sim time (rates below), plus some topics at once when their value changes:

=====================================  ===============================================
``/clock``                             every ``clock_period_s`` (default 2 ms)
``/ariac/cell/clock_coarse``           every ``coarse_clock_period_s`` (10 ms): the same sim time,
                                       for nodes that need no finer clock (remap ``/clock``)
``/ariac/gripper/state``               every ``gripper_state_period_s`` (2 ms) and on change
``/ariac/cell/gripper_state_changes``  on change only (latched): the same state, for nodes that
                                       need only its value (remap ``/ariac/gripper/state``)
``/ariac/joint_states``                50 Hz
``/ariac/<break beam>``                each 20 Hz sample; ``..._change`` (latched) on change
``/ariac/<logical camera>``,           10 Hz (one image per camera per tick: the TF frames of
``/ariac/quality_control_sensor_N``    its models come from the same, equally noisy, image)
``/ariac/<team ray sensor>``           each sample at GEAR's rate (proximity 10 Hz, laser
                                       profiler 30 Hz, depth camera 5 Hz; ``ray_messages``)
``/ariac/competition_state``,          10 Hz and on change
``/ariac/drone/state``,
``/ariac/conveyor/state``
``/ariac/orders``                      when an order or update is announced; a new subscriber
                                       gets every one announced before (see ``order_topic``)
``/ariac/population/state``           10 Hz: the belt population runs (GEAR's plugin rate)
``/ariac/shipping_boxes``              10 Hz in development mode; advertised but silent in
                                       competition mode (GEAR stops it for a team's subscriber)
``/ariac/current_score``               10 Hz (GEAR's status timer), development mode only
``/ariac/cell/markers`` (latched)      5 Hz while subscribed: bins, belt, boxes, parts for RViz
=====================================  ===============================================

The break beams and logical cameras are the default layout's (``break_beam_<position>``,
``logical_camera_bin1``..) or the team's (a trial's ``sensors``).

During a sensor blackout the break beams, logical cameras, ray sensors and QC sensors publish nothing
(ARIAC); gripper, joint, belt and drone states go on. Images nobody listens to (neither the
topic nor /tf) are not computed.

Every rospy node with ``/use_sim_time`` takes every ``/clock`` message (deserialized in a thread
of its own), and the simulation thread writes each one to every subscriber's socket: with a
dozen nodes, ``/clock`` was most of the messages the cell sent. ``demo.launch`` remaps ``/clock``
to ``~clock_coarse`` (100 Hz in sim time, gazebo_ros's default rate) for the planning system,
the knowledge population, the live plan picture and the supervisor, whose waits and stamps need
no finer time; the cell's ARIAC client (``cell_actions``, and any other) keeps ``/clock`` at
500 Hz. Likewise the population, which reads only the gripper's current state when it senses,
takes ``~gripper_state_changes`` instead of the 500 Hz ``/ariac/gripper/state``.

Publishing is synchronous (:func:`sync_publisher`, all topics but the RViz markers): the
simulation thread writes each message to every subscriber's socket itself. rospy's queued
publishers hand each message to one thread per subscriber connection and yield the GIL to it
(``time.sleep(0)`` per publish): with /clock at 500 Hz to a dozen nodes those thread switches
cost more than the physics (measured with ``scripts/bench_sim``). Same messages, same order,
same sim-time rates; a message is never dropped, and a subscriber that stops reading for long
enough to fill its socket buffers (megabytes) would hold the loop up instead.
"""
from __future__ import annotations

from typing import Callable, Dict, Optional, Tuple

import warnings

import rospy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32, String
from visualization_msgs.msg import MarkerArray

from agile_cell.gear import conversions, markers
from agile_cell.gear.config import CellNodeConfig
from agile_cell.gear.order_topic import OrderTopic
from agile_cell.gear.ray_messages import MESSAGE_TYPES, ray_message
from agile_cell.gear.timing import PeriodicSchedule
from osrf_gear.msg import (
    ConveyorBeltState, LogicalCameraImage, Order, PopulationState, Proximity, ShippingBoxContents,
    VacuumGripperState)
from agile_cell.sim.cell import Cell
from agile_cell.sim.sensors import CameraImage

JOINT_STATES_PERIOD_S = 0.02          # 50 Hz (ARIAC's joint_state_controller)
STATE_PERIOD_S = 0.1                  # 10 Hz: competition, drone and belt states, score, boxes
CAMERA_PERIOD_S = 0.1                 # 10 Hz (ARIAC's logical camera update rate)
MARKERS_PERIOD_S = 0.2                # 5 Hz sim time (RViz markers)

Images = Dict[str, Tuple[CameraImage, bool]]     # sensor name -> (image, anonymous models)


def sync_publisher(name: str, data_class: type, latch: bool = False,
                   listener: Optional[rospy.SubscribeListener] = None) -> rospy.Publisher:
    """A rospy publisher without a queue: :meth:`publish` writes to the subscribers' sockets in
    the calling thread (rospy's ``queue_size=None``; its warning about it is not printed)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SyntaxWarning)
        return rospy.Publisher(name, data_class, queue_size=None, latch=latch, subscriber_listener=listener)


class CellPublishers:
    """The node's publishers; call :meth:`publish_due` after every physics step."""

    def __init__(self, cell: Cell, config: CellNodeConfig,
                 on_clock: Optional[Callable[[float], None]] = None) -> None:
        """``on_clock(sim_s)`` is called with every /clock value published."""
        self.cell = cell
        self.on_clock = on_clock
        self.development_mode = config.development_mode
        self.clock = sync_publisher("/clock", Clock)
        self.coarse_clock = sync_publisher("~clock_coarse", Clock)
        self.competition_state = sync_publisher("/ariac/competition_state", String)
        self.orders = OrderTopic(lambda listener: sync_publisher("/ariac/orders", Order, listener=listener))
        self.joint_states = sync_publisher("/ariac/joint_states", JointState)
        self.gripper_state = sync_publisher("/ariac/gripper/state", VacuumGripperState)
        self.gripper_changes = sync_publisher("~gripper_state_changes", VacuumGripperState, latch=True)
        self.conveyor_state = sync_publisher("/ariac/conveyor/state", ConveyorBeltState)
        self.drone_state = sync_publisher("/ariac/drone/state", String)
        topic = conversions.topic_of
        self.beams = {name: sync_publisher(topic(name), Proximity)
                      for name in cell.break_beam_names}
        self.beam_changes = {name: sync_publisher(topic(name) + "_change", Proximity, latch=True)
                             for name in cell.break_beam_names}
        self.cameras = {name: sync_publisher(topic(name), LogicalCameraImage)
                        for name in cell.camera_names}
        self.ray_sensors = {name: sync_publisher(topic(name), MESSAGE_TYPES[kind])
                            for name, kind in cell.ray_sensor_types.items()}
        self._last_ray_stamps_s: Dict[str, float] = {}
        self.quality_control = {
            index: sync_publisher(topic(name), LogicalCameraImage)
            for index, name in enumerate(cell.quality_control_names, start=1)}
        self.population_state = sync_publisher("/ariac/population/state", PopulationState)
        self.shipping_boxes = sync_publisher("/ariac/shipping_boxes", ShippingBoxContents)
        self.current_score: Optional[rospy.Publisher] = None
        if config.development_mode:
            self.current_score = sync_publisher("/ariac/current_score", Float32)
        # RViz: the scene as markers (~markers), built only while someone subscribes
        self.markers = rospy.Publisher("~markers", MarkerArray, queue_size=2, latch=True)
        self._markers_due = PeriodicSchedule(MARKERS_PERIOD_S)
        self._clock_due = PeriodicSchedule(config.clock_period_s)
        self._coarse_clock_due = PeriodicSchedule(config.coarse_clock_period_s)
        self._gripper_due = PeriodicSchedule(config.gripper_state_period_s)
        self._joints_due = PeriodicSchedule(JOINT_STATES_PERIOD_S)
        self._states_due = PeriodicSchedule(STATE_PERIOD_S)
        self._cameras_due = PeriodicSchedule(CAMERA_PERIOD_S)
        self._last_gripper: Optional[Tuple[bool, bool]] = None
        self._last_competition: Optional[str] = None
        self._last_drone: Optional[str] = None
        self._last_conveyor: Optional[Tuple[float, bool]] = None
        self._last_beam_stamp_s: Optional[float] = None
        self._last_beams: Dict[str, bool] = {}

    def publish_due(self, now_s: float, want_images: bool = False) -> Images:
        """Publish what is due at sim time ``now_s``; returns the camera images taken (for TF).

        ``want_images``: take the images on a camera tick even if no topic subscriber wants
        them (someone listens to their TF frames).
        """
        cell = self.cell
        if self._clock_due.due(now_s):
            self.clock.publish(conversions.clock_msg(now_s))
            if self.on_clock is not None:
                self.on_clock(now_s)
        if self._coarse_clock_due.due(now_s):
            self.coarse_clock.publish(conversions.clock_msg(now_s))
        self._publish_gripper(now_s)
        if self._joints_due.due(now_s):
            self.joint_states.publish(conversions.joint_state_msg(now_s, *cell.joint_state()))
        for order in cell.pop_announced_orders():
            self.orders.publish(conversions.order_msg(order))
        if cell.break_beams_stamp_s != self._last_beam_stamp_s:
            self._publish_beams()
        if self.ray_sensors:
            self._publish_ray_sensors()
        self._publish_states(force=self._states_due.due(now_s))
        if self._markers_due.due(now_s) and self.markers.get_num_connections() > 0:
            self._publish_markers(now_s)
        if self._cameras_due.due(now_s):
            return self._publish_images(want_images)
        return {}

    def publish_changed_states(self) -> None:
        """Competition, drone and belt states now if they changed (call after running commands:
        ``end_game`` entered by /ariac/end_competition lasts a single step)."""
        self._publish_states(force=False)

    # ---- pieces -----------------------------------------------------------------------------
    def _publish_markers(self, now_s: float) -> None:
        cell = self.cell
        types = cell.part_types()
        parts = {name: (types[name], pose) for name, pose in cell.part_poses().items() if name in types}
        specs = markers.cell_markers(cell.bin_poses(), cell.belt_pose(), cell.box_poses(), parts)
        self.markers.publish(markers.marker_array_msg(specs, now_s, lifetime_s=4 * MARKERS_PERIOD_S))

    def _publish_gripper(self, now_s: float) -> None:
        state = self.cell.gripper_state()
        changed = state != self._last_gripper
        if self._gripper_due.due(now_s) or changed:
            self._last_gripper = state
            message = VacuumGripperState(enabled=state[0], attached=state[1])
            self.gripper_state.publish(message)
            if changed:
                self.gripper_changes.publish(message)

    def _publish_beams(self) -> None:
        stamp_s = self.cell.break_beams_stamp_s
        self._last_beam_stamp_s = stamp_s
        for name, detected in self.cell.break_beams().items():     # {} during a blackout
            message = conversions.proximity_msg(name, detected, stamp_s)
            self.beams[name].publish(message)
            if self._last_beams.get(name) != detected:
                self._last_beams[name] = detected
                self.beam_changes[name].publish(message)

    def _publish_ray_sensors(self) -> None:
        kinds = self.cell.ray_sensor_types
        for name, publisher in self.ray_sensors.items():
            reading = self.cell.ray_reading(name)          # None during a blackout
            if reading is None or self._last_ray_stamps_s.get(name) == reading.stamp_s:
                continue
            self._last_ray_stamps_s[name] = reading.stamp_s
            publisher.publish(ray_message(name, kinds[name], reading))

    def _publish_states(self, force: bool) -> None:
        cell = self.cell
        competition, drone, conveyor = cell.competition_state, cell.drone_state, cell.conveyor_state()
        if force or competition != self._last_competition:
            self._last_competition = competition
            self.competition_state.publish(String(data=competition))
        if force or drone != self._last_drone:
            self._last_drone = drone
            self.drone_state.publish(String(data=drone))
        if force or conveyor != self._last_conveyor:
            self._last_conveyor = conveyor
            self.conveyor_state.publish(ConveyorBeltState(power=conveyor[0], enabled=conveyor[1]))
        if force:
            self.population_state.publish(PopulationState(enabled=cell.population_enabled))
        if force and self.development_mode:
            self.current_score.publish(Float32(data=cell.current_score()))
            if self.shipping_boxes.get_num_connections() > 0:
                for box_name in cell.box_poses():
                    self.shipping_boxes.publish(
                        conversions.box_contents_msg(box_name, cell.box_contents(box_name)))

    def _publish_images(self, want_images: bool) -> Images:
        cell = self.cell
        images: Images = {}
        for name, publisher in self.cameras.items():
            if want_images or publisher.get_num_connections() > 0:
                image = cell.logical_camera(name)
                if image is None:                       # sensor blackout
                    return images
                images[name] = (image, False)
                publisher.publish(conversions.camera_image_msg(image))
        for index, publisher in self.quality_control.items():
            if want_images or publisher.get_num_connections() > 0:
                image = cell.quality_control(index)
                if image is None:
                    return images
                images[cell.quality_control_names[index - 1]] = (image, True)
                publisher.publish(conversions.camera_image_msg(image))
        return images
