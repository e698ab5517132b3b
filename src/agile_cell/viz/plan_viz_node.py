"""ROS glue: the live plan picture (seed paper 5.2), redrawn each time an action becomes active.

Run with ``rosrun agile_cell plan_viz`` (see PlanVizNode for the ROS API); view the image with
``rqt_image_view /plan_viz/plan_image`` or look at ``<output_dir>/plan.png``.
"""
from __future__ import annotations

import os
import sys
import threading
from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np
import rospy
from sensor_msgs.msg import Image
from std_msgs.msg import String

from rosplan_dispatch_msgs.msg import (
    ActionDispatch, ActionFeedback, CompletePlan, EsterelPlan, EsterelPlanNode)
from agile_cell.params import ParamError
from agile_cell.planning.errors import PlanningError
from agile_cell.planning.pddl.model import Domain, Problem
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.plan import Plan
from agile_cell.viz.errors import VizError
from agile_cell.viz.execution import (ExecutionTracker, Executed, as_executed_plan, plan_from_dispatches,
                                      plan_from_esterel)
from agile_cell.viz.frames import LatestFrameWorker
from agile_cell.viz.plan_viz_config import PlanVizConfig
from agile_cell.viz.timeline import PlanTimeline, build_timeline
from agile_cell.node_init import init_rospy

@dataclass(frozen=True)
class _Frame:
    """A snapshot of what to draw, taken under the node's lock."""
    plan: Plan
    plan_serial: int
    executed: Executed
    active_action_id: Optional[int]
    now_s: Optional[float]
    write_file: bool


def rgb_image(pixels: np.ndarray, stamp: Optional[rospy.Time] = None) -> Image:
    """A sensor_msgs/Image (rgb8) of an (height, width, 3) uint8 array."""
    image = Image()
    image.header.stamp = stamp if stamp is not None else rospy.Time.now()
    image.height, image.width = int(pixels.shape[0]), int(pixels.shape[1])
    image.encoding = "rgb8"
    image.is_bigendian = 0
    image.step = image.width * 3
    image.data = np.ascontiguousarray(pixels, dtype=np.uint8).tobytes()
    return image


class PlanVizNode:
    """Draws the plan as places over time and redraws it whenever an action is dispatched.

    The horizontal axis is ROS (simulation) time in seconds since the first dispatch. Executed actions
    are drawn where they really ran, pending ones shifted by the current lag; the action chart shows
    the planned schedule hollow and the executed one filled, and the active action is highlighted.
    Drawing happens in a worker thread: callbacks only record and queue a frame; when frames come
    faster than they are drawn, only the newest waiting one is kept. A new plan message starts over.

    ROS Subscribers:
        ~plan_topic (rosplan_dispatch_msgs/EsterelPlan, or rosplan_dispatch_msgs/CompletePlan with ``~plan_type: complete``):
            the plan; actions are the ACTION_START nodes' ActionDispatch (action_id, name,
            parameters, duration, dispatch_time).
        ~action_dispatch_topic (rosplan_dispatch_msgs/ActionDispatch): an action becomes active -> redraw.
        ~action_feedback_topic (rosplan_dispatch_msgs/ActionFeedback): status 2 (succeeded) or 10 (failed) ends
            an action; when every action has ended the picture is redrawn and written.
        ~plan_graph_topic (std_msgs/String, DOT), only with ``~show_plan_graph``.

    ROS Publishers:
        ~plan_image (sensor_msgs/Image, rgb8, latched): the picture, after the plan arrives and after
            each dispatch.
        ~plan_graph_image (sensor_msgs/Image, rgb8, latched): the rendered plan graph
            (``~show_plan_graph`` only).

    Parameters:
        ~plan_topic (str, /rosplan_parsing_interface/complete_plan)
        ~plan_type (str, esterel): ``esterel`` or ``complete``.
        ~action_dispatch_topic (str, /rosplan_plan_dispatcher/action_dispatch)
        ~action_feedback_topic (str, /rosplan_plan_dispatcher/action_feedback)
        ~plan_graph_topic (str, /rosplan_plan_dispatcher/plan_graph)
        ~show_plan_graph (bool, false): also render the dispatcher's DOT graph (graphviz).
        ~output_dir (str, ""): if set, ``plan.png`` (and ``plan_graph.png``) are written there when
            the plan completes and at shutdown.
        ~domain_path, ~problem_path (str, ""): PDDL files for the initial arm and box positions.
        ~title (str, plan): the picture's title.
        ~dpi (float, 60): resolution of the published image (the figure is 15 inches wide).
    """

    def __init__(self, config: Optional[PlanVizConfig] = None):
        self.config = config or PlanVizConfig.from_params(rospy.get_param)
        self.domain: Optional[Domain] = None
        self.problem: Optional[Problem] = None
        try:
            if self.config.domain_path:
                self.domain = load_domain(self.config.domain_path)
            if self.config.problem_path:
                self.problem = load_problem(self.config.problem_path, self.domain)
        except PlanningError as error:
            raise VizError(f"cannot read the PDDL files: {error}") from error
        if self.config.output_dir:
            os.makedirs(self.config.output_dir, exist_ok=True)
        self._lock = threading.Lock()
        self._tracker: Optional[ExecutionTracker] = None
        self._plan_serial = 0
        self._graph_text: Optional[str] = None
        self._planned_cache: Dict[int, PlanTimeline] = {}
        self._render_lock = threading.Lock()
        self._worker: LatestFrameWorker[_Frame] = LatestFrameWorker(
            self._render, on_error=lambda e: rospy.logerr("plan_viz: drawing failed: %s", e), name="plan_viz_draw")
        self._graph_worker: LatestFrameWorker[str] = LatestFrameWorker(
            self._render_graph, on_error=lambda e: rospy.logwarn("plan_viz: plan graph: %s", e), name="plan_viz_dot")
        self.image_pub = rospy.Publisher("~plan_image", Image, queue_size=1, latch=True)
        self.graph_pub = (rospy.Publisher("~plan_graph_image", Image, queue_size=1, latch=True)
                          if self.config.show_plan_graph else None)
        plan_class = EsterelPlan if self.config.plan_type == "esterel" else CompletePlan
        self._subscribers = [
            rospy.Subscriber(self.config.plan_topic, plan_class, self._on_plan, queue_size=2),
            rospy.Subscriber(self.config.action_dispatch_topic, ActionDispatch, self._on_dispatch, queue_size=50),
            rospy.Subscriber(self.config.action_feedback_topic, ActionFeedback, self._on_feedback, queue_size=50),
        ]
        if self.config.show_plan_graph:
            self._subscribers.append(rospy.Subscriber(self.config.plan_graph_topic, String, self._on_graph,
                                                      queue_size=1))
        rospy.on_shutdown(self.shutdown)

    def setup(self, timeout_s: float = 0.0) -> bool:
        """Start the drawing threads (the peers are optional: nothing to wait for)."""
        del timeout_s
        self._worker.start()
        self._graph_worker.start()
        return True

    # ---- callbacks: record, snapshot, queue ---------------------------------------------
    def _snapshot(self, write_file: bool) -> Optional[_Frame]:
        tracker = self._tracker
        if tracker is None:
            return None
        now = tracker.relative(rospy.get_time()) if tracker.origin_s is not None else None
        return _Frame(tracker.plan, self._plan_serial, tracker.executed, tracker.active_action_id, now, write_file)

    def _on_plan(self, msg) -> None:
        if isinstance(msg, EsterelPlan):
            plan = plan_from_esterel(msg, action_start=EsterelPlanNode.ACTION_START)
        else:
            plan = plan_from_dispatches(msg.plan)
        with self._lock:
            self._tracker = ExecutionTracker(plan)
            self._plan_serial += 1
            frame = self._snapshot(write_file=False)
        rospy.loginfo("plan_viz: plan with %d actions (makespan %.1f s)", len(plan.actions), plan.makespan)
        if frame is not None:
            self._worker.submit(frame)

    def _on_dispatch(self, msg: ActionDispatch) -> None:
        with self._lock:
            if self._tracker is None or not self._tracker.on_dispatch(msg.action_id, rospy.get_time()):
                rospy.logwarn_throttle(10.0, f"plan_viz: dispatch of action {msg.action_id} ({msg.name}) "
                                             "is not in the plan; ignored")
                return
            frame = self._snapshot(write_file=False)
        self._worker.submit(frame)

    def _on_feedback(self, msg: ActionFeedback) -> None:
        with self._lock:
            if self._tracker is None or not self._tracker.on_feedback(msg.action_id, msg.status, rospy.get_time()):
                return
            frame = self._snapshot(write_file=bool(self.config.output_dir))
        rospy.loginfo("plan_viz: plan complete")
        self._worker.submit(frame)
        if self._graph_text is not None and self.config.output_dir:
            self._graph_worker.submit(self._graph_text)

    def _on_graph(self, msg: String) -> None:
        with self._lock:
            self._graph_text = msg.data
        self._graph_worker.submit(msg.data)

    # ---- drawing (worker threads) -------------------------------------------------------
    def _figure(self, frame: _Frame):
        from agile_cell.viz.plan_picture import make_plan_figure

        planned = self._planned_cache.get(frame.plan_serial)
        if planned is None:
            planned = build_timeline(frame.plan, self.domain, self.problem)
            self._planned_cache = {frame.plan_serial: planned}
        if frame.now_s is None:
            return make_plan_figure(planned, self.config.title, dpi=self.config.dpi)
        current = build_timeline(as_executed_plan(frame.plan, frame.executed, frame.now_s), self.domain, self.problem,
                                 horizon_s=frame.now_s)
        return make_plan_figure(current, f"{self.config.title} (time since the first dispatch)", frame.executed,
                                frame.active_action_id, frame.now_s, planned_timeline=planned, dpi=self.config.dpi)

    def _render(self, frame: _Frame) -> None:
        from agile_cell.viz.plan_picture import figure_rgb

        with self._render_lock:
            figure = self._figure(frame)
            pixels = figure_rgb(figure)
            if not rospy.is_shutdown():
                self.image_pub.publish(rgb_image(pixels))
            if frame.write_file:
                self._write_png(figure, "plan.png")

    def _write_png(self, figure, name: str) -> None:
        path = os.path.join(self.config.output_dir, name)
        temporary = f"{path}.tmp.png"
        try:
            figure.savefig(temporary, dpi=100)
            os.replace(temporary, path)
        except OSError as error:
            rospy.logerr("plan_viz: cannot write %s: %s", path, error)
            return
        rospy.loginfo("plan_viz: wrote %s", path)

    def _render_graph(self, dot_text: str) -> None:
        from agile_cell.viz.dot_render import dot_to_rgb, render_dot

        if self.graph_pub is not None and not rospy.is_shutdown():
            self.graph_pub.publish(rgb_image(dot_to_rgb(dot_text)))
        if self.config.output_dir:
            render_dot(dot_text, os.path.join(self.config.output_dir, "plan_graph.png"))

    def shutdown(self) -> None:
        """Stop drawing; write the final picture (and graph) into ~output_dir."""
        self._worker.stop()
        self._graph_worker.stop()
        with self._lock:
            frame = self._snapshot(write_file=True)
            graph = self._graph_text
        if not self.config.output_dir:
            return
        if frame is not None:
            try:
                with self._render_lock:
                    self._write_png(self._figure(frame), "plan.png")
            except (VizError, PlanningError, ValueError) as error:
                rospy.logerr("plan_viz: final picture failed: %s", error)
        if graph is not None:
            try:
                from agile_cell.viz.dot_render import render_dot
                render_dot(graph, os.path.join(self.config.output_dir, "plan_graph.png"))
            except VizError as error:
                rospy.logwarn("plan_viz: plan graph: %s", error)


def main() -> int:
    init_rospy("plan_viz")
    try:
        node = PlanVizNode()
    except (ParamError, VizError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        return 1
    if not node.setup(5.0):
        return 1
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
