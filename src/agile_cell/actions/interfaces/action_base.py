"""What the action handlers share: the cell's I/O, the arm, the held part, parameters.

A handler's :meth:`ActionHandler.run` carries out one dispatched action and returns a short
message on success; it raises :class:`~agile_cell.actions.errors.ActionFailure` when its own
checks fail (the message says what the sensors reported) and
:class:`~agile_cell.actions.errors.ActionCancelled` when ``should_stop()`` asked it to stop (it
stops at a safe point first: an arm motion runs to the end of its segment, the belt stops at a
logical position).
"""
from __future__ import annotations

import contextlib
import threading
from collections import Counter
from dataclasses import dataclass
from typing import Callable, Dict, Iterator, List, Optional, Tuple

import rospy
from std_msgs.msg import Bool, String

from agile_cell.actions.cell_io import CellIO, now_s
from agile_cell.actions.cell_model import CellLayout
from agile_cell.actions.errors import ActionCancelled, ActionFailure
from agile_cell.actions.interfaces.motion_executor import MotionExecutor
from agile_cell.actions.interfaces.prefetch import PlanFollower, Prefetcher
from agile_cell.actions.interfaces.search_signal import MotionSearchSignal
from agile_cell.actions.interfaces.world_listener import WorldModelListener
from agile_cell.actions.sensor_silence import DispatchTimeouts, silent_since_s
from agile_cell.actions.world_model import (EXCLUDED_PARTS_TOPIC, EXCLUDED_PLACES_TOPIC, EXCLUDED_TAKE_OUTS_TOPIC,
                                            HELD_TYPE_TOPIC)
from agile_cell.planning.ros.action_interface import DispatchedAction

#: on while an arm action waits for its motion (search_signal; the cell paces by it)
MOTION_SEARCH_TOPIC = "/cell_actions/motion_search"

StopFn = Callable[[], bool]
#: plans the next arm action after ``action``: (action, joints at its end, the grasp held or None)
Lookahead = Callable[[DispatchedAction, object, Optional[object]], None]


@dataclass(frozen=True)
class HeldPart:
    """What the gripper holds after a confirmed pick or take-out: the part (or stray), its kind (its
    type, or ``faulty``) and how it sits on the cup (``grasp.part_type`` is its real type)."""

    name: str
    type: str
    grasp: object          # agile_cell.kinematics.grasp.GraspOffset


class SharedCell:
    """One per process: the I/O, the arm executor, the layout, the population's model and the held part.

    ``timeouts``: the plan dispatcher's per-action timeout (an action's own deadline);
    ``max_blackout_s``: the longest sensor blackout a handler waits out (see ``sensor_silence``).
    """

    def __init__(self, io: CellIO, layout: CellLayout, prefetch: bool = True,
                 timeouts: DispatchTimeouts = DispatchTimeouts(), max_blackout_s: float = 90.0) -> None:
        self.io = io
        self.layout = layout
        self.timeouts = timeouts
        self.max_blackout_s = max_blackout_s
        self.arm = MotionExecutor(io)
        self.plan = PlanFollower() if prefetch else None
        self.prefetcher = Prefetcher()
        self.world = WorldModelListener()
        self._held_pub = rospy.Publisher(HELD_TYPE_TOPIC, String, queue_size=1, latch=True)
        search_pub = rospy.Publisher(MOTION_SEARCH_TOPIC, Bool, queue_size=10, latch=True)
        #: ``with cell.motion_search.searching():`` around the wait for an action's motion
        self.motion_search = MotionSearchSignal(lambda on: search_pub.publish(Bool(data=on)))
        self._lookahead: Optional[Lookahead] = None
        self._lock = threading.Lock()
        self._box_changed = threading.Condition()
        self._busy_boxes: Counter = Counter()
        self._held: Optional[HeldPart] = None
        self._excluded_pub = rospy.Publisher(EXCLUDED_PARTS_TOPIC, String, queue_size=1, latch=True)
        self._excluded: List[str] = []
        self._excluded_places_pub = rospy.Publisher(EXCLUDED_PLACES_TOPIC, String, queue_size=1, latch=True)
        self._excluded_places: List[str] = []
        self._excluded_take_outs_pub = rospy.Publisher(EXCLUDED_TAKE_OUTS_TOPIC, String, queue_size=1, latch=True)
        self._excluded_take_outs: List[str] = []

    def set_lookahead(self, lookahead: Optional["Lookahead"]) -> None:
        """What plans the next arm action's motion in the background (see ``lookahead``); None: nothing."""
        self._lookahead = lookahead

    def prefetch_next(self, action: DispatchedAction, q_end: object, grasp: Optional[object] = None) -> None:
        """Start planning the arm action after ``action`` (ending at joints ``q_end``, holding ``grasp``)."""
        if self._lookahead is not None:
            self._lookahead(action, q_end, grasp)

    @property
    def held(self) -> Optional[HeldPart]:
        with self._lock:
            return self._held

    def set_held(self, held: Optional[HeldPart]) -> None:
        """Remember the held part and publish its kind (latched ``/cell_actions/held_type``); when
        it is another part (or none), the excluded places are cleared (they were for the old one)."""
        with self._lock:
            changed = (self._held.name if self._held else None) != (held.name if held else None)
            self._held = held
            if changed:
                self._excluded_places = []
        self._held_pub.publish(String(data=held.type if held else ""))
        if changed:
            self._excluded_places_pub.publish(String(data=""))

    def exclude_place(self, station: str, box: str, offset: str) -> None:
        """No place of the held part from ``station`` into ``box`` at belt ``offset``: publish every
        such place for this part (latched ``/cell_actions/excluded_places``, one
        ``station box offset`` per line), so the population drops those can_place facts meanwhile."""
        self._publish_exclusion(self._excluded_places, self._excluded_places_pub, f"{station} {box} {offset}")

    def exclude_discard(self, station: str) -> None:
        """No discard of the held part at ``station``: published with the excluded places (a line
        with the station alone), cleared with them, so the population drops that can_discard."""
        self._publish_exclusion(self._excluded_places, self._excluded_places_pub, station)

    def exclude_take_out(self, stray: str, station: str, box: str, offset: str) -> None:
        """No take-out of ``stray`` from ``box`` at ``station`` / ``offset``: publish every one so far
        (latched ``/cell_actions/excluded_take_outs``, one ``stray station box offset`` per line)."""
        self._publish_exclusion(self._excluded_take_outs, self._excluded_take_outs_pub,
                                f"{stray} {station} {box} {offset}")

    def _publish_exclusion(self, entries: List[str], publisher: rospy.Publisher, entry: str) -> None:
        with self._lock:
            if entry not in entries:
                entries.append(entry)
            text = "\n".join(entries)
        publisher.publish(String(data=text))

    def exclude_part(self, part: str) -> None:
        """``part`` cannot be picked by any means: publish every excluded part so far (latched
        ``/cell_actions/excluded_parts``), so the population leaves it out of the next problems."""
        with self._lock:
            if part not in self._excluded:
                self._excluded.append(part)
            names = " ".join(self._excluded)
        self._excluded_pub.publish(String(data=names))

    @contextlib.contextmanager
    def box_work(self, box: str) -> Iterator[None]:
        """Mark ``box`` busy (the arm works in it) for the duration of the block."""
        with self._box_changed:
            self._busy_boxes[box] += 1
        try:
            yield
        finally:
            with self._box_changed:
                self._busy_boxes[box] -= 1
                self._box_changed.notify_all()

    def wait_box_idle(self, box: str, timeout_s: float) -> bool:
        """Wait (wall s) until no arm action works in ``box``; False on timeout."""
        with self._box_changed:
            return self._box_changed.wait_for(lambda: self._busy_boxes[box] <= 0, timeout_s)

    def sensors_silent_since(self) -> Optional[float]:
        """When every camera and quality-control sensor went silent (a blackout), None if they speak."""
        return silent_since_s(self.io.last_image_times_s(), now_s())

    def box_poses(self, exclude: str = "") -> Dict[str, tuple]:
        """World poses of the boxes still on the belt (from TF), optionally without one."""
        names = [n for n in self.io.known_box_names() if n != exclude]
        return self.io.box_frames(names)


class ActionHandler:
    """Base of the per-operator handlers (``OPERATORS``: more than one operator served by one handler).

    ``WORKS_IN_BOX``: the operator's second-to-last argument is a box the arm puts something into
    or takes something out of; while it runs the box is busy (:meth:`SharedCell.box_work`).
    """

    OPERATOR = ""
    OPERATORS: Tuple[str, ...] = ()
    WORKS_IN_BOX = False

    @classmethod
    def operators(cls) -> Tuple[str, ...]:
        """The PDDL operators this handler carries out."""
        return cls.OPERATORS or (cls.OPERATOR,)

    def __init__(self, cell: SharedCell) -> None:
        self.cell = cell

    def run(self, action: DispatchedAction, should_stop: StopFn) -> str:
        """Carry out ``action``; the success message. Raises ActionFailure / ActionCancelled."""
        raise NotImplementedError

    def held_part(self, kind: str, any_type: bool = False) -> HeldPart:
        """The part the gripper holds, which must be of ``kind`` unless ``any_type`` (ActionFailure otherwise)."""
        held = self.cell.held
        if held is None or not self.cell.io.attached():
            raise ActionFailure("the gripper holds no part (no confirmed pick, or it was lost)")
        if held.type != kind and not any_type:
            raise ActionFailure(f"the gripper holds a {held.type}, not a {kind}")
        return held

    @staticmethod
    def check_stop(should_stop: StopFn, where: str) -> None:
        """Raise ActionCancelled if a stop was requested (called at safe points)."""
        if should_stop():
            raise ActionCancelled(f"stopped {where}")

    @staticmethod
    def say(action: DispatchedAction, text: str) -> None:
        rospy.loginfo("%s: [%d] %s: %s", rospy.get_name(), action.action_id, action.name, text)
