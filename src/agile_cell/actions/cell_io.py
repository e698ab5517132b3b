"""The cell's GEAR-like ROS interface as the action layer uses it: sensor caches and commands.

Everything here talks to the cell only through ARIAC 2018's topics, services and TF (never
the simulator). Waits use ROS time (sim time on /clock) and a wall-clock guard, so a stopped
clock cannot hang an action forever.

ROS Subscribers: /ariac/joint_states, /ariac/gripper/state, /ariac/conveyor/state,
/ariac/drone/state, /ariac/competition_state, /ariac/break_beam_<position>_change,
/ariac/logical_camera_<name> (the cameras asked for), /ariac/quality_control_sensor_<n> (the
quality-control sensors asked for; same message type, faulty products only), /tf and /tf_static.

ROS Publishers: /ariac/arm/command (trajectory_msgs/JointTrajectory).

Services used: /ariac/gripper/control, /ariac/conveyor/control, /ariac/drone.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Tuple

import rospy
import tf2_ros
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from agile_cell.actions.messages import view_of_msg
from agile_cell.actions.sensing import CameraView
from agile_cell.cell.poses import Pose
from osrf_gear.msg import ConveyorBeltState, LogicalCameraImage, Proximity, VacuumGripperState
from osrf_gear.srv import ConveyorBeltControl, DroneControl, VacuumGripperControl

JOINT_NAMES: Tuple[str, ...] = (
    "linear_arm_actuator_joint", "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
    "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
WORLD_FRAME = "world"
POLL_S = 0.005
WALL_GUARD_FACTOR = 20.0          # a wait of t sim-s gives up after 20 t wall-s (+ 5 s)


def now_s() -> float:
    """ROS time in seconds (sim time)."""
    return rospy.get_rostime().to_sec()


def wait_until(condition: Callable[[], bool], timeout_s: float,
               should_stop: Callable[[], bool] = lambda: False, poll_s: float = POLL_S) -> bool:
    """Poll ``condition`` until true (True), ``timeout_s`` sim-s passed or ``should_stop`` (False)."""
    deadline = now_s() + timeout_s
    wall_deadline = time.monotonic() + WALL_GUARD_FACTOR * timeout_s + 5.0
    while not rospy.is_shutdown():
        if condition():
            return True
        if should_stop() or now_s() >= deadline or time.monotonic() >= wall_deadline:
            return condition()
        try:
            rospy.sleep(poll_s)
        except rospy.ROSInterruptException:
            return False
    return False


@dataclass(frozen=True)
class Stamped:
    """A cached message with the ROS time it arrived and a running count."""

    msg: object
    received_s: float
    count: int


class _Latest:
    """The latest message of one topic."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._value: Optional[Stamped] = None

    def set(self, msg: object) -> None:
        with self._lock:
            count = self._value.count + 1 if self._value else 1
            self._value = Stamped(msg, now_s(), count)

    def get(self) -> Optional[Stamped]:
        with self._lock:
            return self._value


class CellIO:
    """Caches of the cell's sensors and the command interfaces (one per process).

    Args:
        cameras: logical camera names to subscribe to (e.g. ``logical_camera_bin1``).
        beam_positions: belt positions whose break beams to follow.
        quality_control: quality-control sensor names (e.g. ``quality_control_sensor_1``).
    """

    def __init__(self, cameras: Iterable[str] = (), beam_positions: Iterable[str] = (),
                 quality_control: Iterable[str] = ()) -> None:
        self.joints = _Latest()
        self.gripper = _Latest()
        self.conveyor = _Latest()
        self.drone = _Latest()
        self.competition = _Latest()
        self.cameras: Dict[str, _Latest] = {name: _Latest() for name in cameras}
        self.quality_control: Dict[str, _Latest] = {name: _Latest() for name in quality_control}
        self.beams: Dict[str, _Latest] = {position: _Latest() for position in beam_positions}
        self._gripper_listeners: List[Callable[[VacuumGripperState], None]] = []
        self._beam_listeners: List[Callable[[str, bool], None]] = []
        self._listener_lock = threading.Lock()
        self.tf_buffer = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.arm_pub = rospy.Publisher("/ariac/arm/command", JointTrajectory, queue_size=10)
        self.gripper_srv = rospy.ServiceProxy("/ariac/gripper/control", VacuumGripperControl)
        self.conveyor_srv = rospy.ServiceProxy("/ariac/conveyor/control", ConveyorBeltControl)
        self.drone_srv = rospy.ServiceProxy("/ariac/drone", DroneControl)
        self._subs = [
            rospy.Subscriber("/ariac/joint_states", JointState, self.joints.set, queue_size=5),
            rospy.Subscriber("/ariac/gripper/state", VacuumGripperState, self._on_gripper, queue_size=50),
            rospy.Subscriber("/ariac/conveyor/state", ConveyorBeltState, self.conveyor.set, queue_size=5),
            rospy.Subscriber("/ariac/drone/state", String, self.drone.set, queue_size=5),
            rospy.Subscriber("/ariac/competition_state", String, self.competition.set, queue_size=5),
        ]
        for name, cache in list(self.cameras.items()) + list(self.quality_control.items()):
            self._subs.append(rospy.Subscriber(f"/ariac/{name}", LogicalCameraImage, cache.set, queue_size=2))
        for position in self.beams:
            self._subs.append(rospy.Subscriber(f"/ariac/break_beam_{position}_change", Proximity,
                                               self._beam_callback(position), queue_size=20))

    # ---- callbacks -----------------------------------------------------------------------

    def _on_gripper(self, msg: VacuumGripperState) -> None:
        self.gripper.set(msg)
        with self._listener_lock:
            listeners = list(self._gripper_listeners)
        for listener in listeners:
            listener(msg)

    def _beam_callback(self, position: str) -> Callable[[Proximity], None]:
        def on_change(msg: Proximity) -> None:
            self.beams[position].set(msg)
            with self._listener_lock:
                listeners = list(self._beam_listeners)
            for listener in listeners:
                listener(position, bool(msg.object_detected))
        return on_change

    def add_beam_listener(self, listener: Callable[[str, bool], None]) -> None:
        with self._listener_lock:
            self._beam_listeners.append(listener)

    def remove_beam_listener(self, listener: Callable[[str, bool], None]) -> None:
        with self._listener_lock:
            if listener in self._beam_listeners:
                self._beam_listeners.remove(listener)

    # ---- readings ------------------------------------------------------------------------

    def joint_positions(self) -> Optional[Tuple[float, ...]]:
        """Rail + six arm joints (JOINT_NAMES order), None before the first joint state."""
        latest = self.joints.get()
        if latest is None:
            return None
        msg = latest.msg
        index = {name: i for i, name in enumerate(msg.name)}
        try:
            return tuple(float(msg.position[index[name]]) for name in JOINT_NAMES)
        except (KeyError, IndexError):
            return None

    def gripper_state(self) -> Optional[Tuple[bool, bool]]:
        """(enabled, attached), None before the first message."""
        latest = self.gripper.get()
        return None if latest is None else (bool(latest.msg.enabled), bool(latest.msg.attached))

    def attached(self) -> bool:
        state = self.gripper_state()
        return bool(state and state[1])

    def conveyor_power(self) -> Optional[float]:
        latest = self.conveyor.get()
        return None if latest is None else float(latest.msg.power)

    def drone_state(self) -> str:
        latest = self.drone.get()
        return "" if latest is None else str(latest.msg.data)

    def competition_state(self) -> str:
        latest = self.competition.get()
        return "" if latest is None else str(latest.msg.data)

    def beam_detected(self, position: str) -> Optional[bool]:
        latest = self.beams[position].get() if position in self.beams else None
        return None if latest is None else bool(latest.msg.object_detected)

    def camera_view(self, camera: str, newer_than_s: Optional[float] = None,
                    timeout_s: float = 1.0) -> Optional[CameraView]:
        """The camera's latest image (waiting for one received after ``newer_than_s``), or None."""
        return self._view(self.cameras[camera], newer_than_s, timeout_s)

    def quality_control_view(self, sensor: str, newer_than_s: Optional[float] = None,
                             timeout_s: float = 1.0) -> Optional[CameraView]:
        """A quality-control sensor's latest image (one received after ``newer_than_s``), or None
        (none within ``timeout_s`` sim s: the sensors are silent, e.g. a blackout)."""
        return self._view(self.quality_control[sensor], newer_than_s, timeout_s)

    @staticmethod
    def _view(cache: _Latest, newer_than_s: Optional[float], timeout_s: float) -> Optional[CameraView]:
        def fresh() -> bool:
            latest = cache.get()
            return latest is not None and (newer_than_s is None or latest.received_s > newer_than_s)

        if not wait_until(fresh, timeout_s):
            return None
        return view_of_msg(cache.get().msg)

    def last_image_times_s(self) -> List[Optional[float]]:
        """ROS time the latest image of each camera and quality-control sensor came (None: none yet)."""
        caches = list(self.cameras.values()) + list(self.quality_control.values())
        latest = [cache.get() for cache in caches]
        return [None if stamped is None else stamped.received_s for stamped in latest]

    def frame_pose(self, frame: str, max_age_s: Optional[float] = None) -> Optional[Pose]:
        """World pose of a TF frame (latest), None if unknown or older than ``max_age_s``."""
        try:
            transform = self.tf_buffer.lookup_transform(WORLD_FRAME, frame, rospy.Time(0))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
            return None
        if max_age_s is not None and now_s() - transform.header.stamp.to_sec() > max_age_s:
            return None
        t, r = transform.transform.translation, transform.transform.rotation
        return (t.x, t.y, t.z), (r.x, r.y, r.z, r.w)

    def box_frames(self, candidates: Iterable[str], max_age_s: float = 0.5) -> Dict[str, Pose]:
        """World pose of every box in ``candidates`` whose frame is still being published."""
        poses = {}
        for box in candidates:
            pose = self.frame_pose(f"{box}_frame", max_age_s)
            if pose is not None:
                poses[box] = pose
        return poses

    def known_box_names(self) -> List[str]:
        """``shipping_box_<n>`` frames TF knows (any age), sorted by n."""
        names = []
        for frame in self.tf_buffer.all_frames_as_string().splitlines():
            word = frame.split()[1] if frame.startswith("Frame ") else ""
            if word.startswith("shipping_box_") and word.endswith("_frame") and word.count("_") == 3:
                names.append(word[:-len("_frame")])
        return sorted(set(names), key=lambda n: int(n.rsplit("_", 1)[1]) if n.rsplit("_", 1)[1].isdigit() else 0)

    # ---- commands ------------------------------------------------------------------------

    def send_trajectory(self, points: Sequence[Tuple[float, Sequence[float], Sequence[float]]]) -> None:
        """Publish a trajectory (time_from_start_s, positions, velocities) starting now."""
        msg = JointTrajectory()
        msg.joint_names = list(JOINT_NAMES)
        for t, q, v in points:
            point = JointTrajectoryPoint()
            point.positions = list(q)
            point.velocities = list(v)
            point.time_from_start = rospy.Duration.from_sec(float(t))
            msg.points.append(point)
        self.arm_pub.publish(msg)

    def set_suction(self, enable: bool) -> bool:
        try:
            return bool(self.gripper_srv(enable=enable).success)
        except (rospy.ServiceException, rospy.ROSException) as error:
            rospy.logwarn("%s: /ariac/gripper/control failed: %s", rospy.get_name(), error)
            return False

    def set_belt_power(self, power: float) -> bool:
        try:
            return bool(self.conveyor_srv(power=float(power)).success)
        except (rospy.ServiceException, rospy.ROSException) as error:
            rospy.logwarn("%s: /ariac/conveyor/control failed: %s", rospy.get_name(), error)
            return False

    def call_drone(self, shipment_type: str) -> bool:
        try:
            return bool(self.drone_srv(shipment_type=shipment_type).success)
        except (rospy.ServiceException, rospy.ROSException) as error:
            rospy.logwarn("%s: /ariac/drone failed: %s", rospy.get_name(), error)
            return False

    def wait_for_cell(self, timeout_s: float) -> Tuple[bool, str]:
        """Wait (wall s) for joint states, gripper state and the cell's services; (ok, missing)."""
        deadline = time.monotonic() + timeout_s
        for name, cache in (("/ariac/joint_states", self.joints), ("/ariac/gripper/state", self.gripper)):
            while cache.get() is None:
                if time.monotonic() > deadline or rospy.is_shutdown():
                    return False, name
                time.sleep(0.05)
        for proxy in (self.gripper_srv, self.conveyor_srv, self.drone_srv):
            try:
                proxy.wait_for_service(max(0.1, deadline - time.monotonic()))
            except rospy.ROSException:
                return False, proxy.resolved_name
        return True, ""
