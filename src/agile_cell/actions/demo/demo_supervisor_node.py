"""The demo supervisor: starts the trial once everything is up, reports it, writes the outputs."""
from __future__ import annotations

import json
import math
import os
import sys
import threading
import time
from typing import Optional

import rosgraph
import rospy
from std_msgs.msg import Float32, String
from std_srvs.srv import Trigger

from agile_cell.actions.duration_model import load_duration_model
from agile_cell.actions.errors import ActionsError
from agile_cell.actions.demo.demo_supervisor_config import DemoSupervisorConfig
from agile_cell.actions.demo.kpi import KpiReport, parse_score_report
from agile_cell.actions.demo.progress import TrialProgress, summary_lines
from agile_cell.actions.demo.startup import LaunchEnd, end_parent_launch, launch_age_s
from agile_cell.actions.messages import order_spec_of
from agile_cell.msg import PlanningCycle
from osrf_gear.msg import Order
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback
from agile_cell.params import ParamError
from agile_cell.node_init import init_rospy

POLL_S = 0.05
END_LAUNCH_WAIT_S = 30.0
END_WAIT_S = 10.0


class DemoSupervisorNode:
    """Runs one trial: setup with timeouts, start, progress on the console, outputs at the end.

    Setup waits (``~setup_timeout_s`` wall s in all) for ``/ariac/start_competition`` and the state
    ``init``, the knowledge population's ``~resense`` (the KB is filled), the planning loop's
    ``~start`` and the action interfaces' subscription to the dispatch topic. Then it calls
    ``/ariac/start_competition`` and prints every planning phase, every dispatched action, its end
    (executed vs planned) and failures. The trial ends when the cell reaches ``end_game``/``done``
    (all orders shipped, or ARIAC's time limit); ``~max_wall_time_s`` ends the competition if it
    never does. Then it prints ARIAC's score block and writes to ``~output_dir``: ``kpi.json`` (see
    :mod:`agile_cell.actions.demo.kpi`), and ``score.log`` is the cell's printout (the loop writes
    ``problem.pddl`` and ``plan.pddl`` there). Exit code 0 when the trial ended, 1 otherwise. When
    the planning loop gives up (its ``~cycle`` says ``gave_up``), the competition is ended at once
    and kpi.json's ``planning_gave_up`` holds the loop's message. With ``~end_launch`` the node then
    stops the roslaunch that started it (SIGINT, as Ctrl-C would), so a finished demo ends without
    roslaunch's "REQUIRED process has died" banner, which stays for real crashes.

    ROS Parameters: **~output_dir**, **~trial**, **~real_time_factor** (reported),
    **~duration_model_path** (reported factors), **~setup_timeout_s** (240), **~max_wall_time_s**
    (1800), **~score_log_wait_s** (10), **~population_node**, **~interface_node**,
    **~planning_loop**, **~plan_dispatcher** (node names), **~end_launch** (false).

    ROS Subscribers: /ariac/competition_state, /ariac/orders, /ariac/current_score,
    <planning_loop>/cycle, <plan_dispatcher>/action_dispatch, <plan_dispatcher>/action_feedback.

    Services used: /ariac/start_competition, /ariac/end_competition.
    """

    def __init__(self, config: DemoSupervisorConfig) -> None:
        self.config = config
        factor = math.nan if config.real_time_factor is None else config.real_time_factor
        self.report = KpiReport(real_time_factor=factor, trial=config.trial)
        try:
            self.report.duration_factors = dict(load_duration_model(config.duration_model_path).factors)
        except ActionsError as error:
            rospy.logwarn("%s: %s", rospy.get_name(), error)
        self.progress = TrialProgress(self.report)
        self._console_lock = threading.Lock()
        self._go_wall_s: float = math.nan
        self._start_srv = rospy.ServiceProxy("/ariac/start_competition", Trigger)
        self._end_srv = rospy.ServiceProxy("/ariac/end_competition", Trigger)
        dispatcher = config.plan_dispatcher
        self._subs = [
            rospy.Subscriber("/ariac/competition_state", String, self._on_state, queue_size=10),
            rospy.Subscriber("/ariac/orders", Order, self._on_order, queue_size=100),
            rospy.Subscriber("/ariac/current_score", Float32, self._on_score, queue_size=5),
            rospy.Subscriber(config.planning_loop + "/cycle", PlanningCycle, self._on_cycle, queue_size=50),
            rospy.Subscriber(dispatcher + "/action_dispatch", ActionDispatch, self._on_dispatch, queue_size=100),
            rospy.Subscriber(dispatcher + "/action_feedback", ActionFeedback, self._on_feedback, queue_size=100),
        ]
        self._wall_start_s = time.monotonic()
        age_s, self.report.launched_by = launch_age_s()
        self._launch_wall_s = self._wall_start_s - age_s

    # ---- console -------------------------------------------------------------------------

    @staticmethod
    def _now_s() -> float:
        return rospy.get_rostime().to_sec()

    def _t(self) -> float:
        go_s = self.progress.go_time_s
        return self._now_s() - go_s if go_s is not None else 0.0

    def say(self, text: Optional[str]) -> None:
        """One console line (None: nothing); whole lines under a lock (callbacks run in several threads)."""
        if text is None:
            return
        line = f"[{self._t():7.2f} s] {text}\n"
        with self._console_lock:
            sys.stdout.write(line)
            sys.stdout.flush()

    # ---- callbacks -----------------------------------------------------------------------

    def _on_state(self, msg: String) -> None:
        line, went = self.progress.on_state(msg.data, self._now_s())
        if went:
            self._go_wall_s = time.monotonic()
        self.say(line)

    def _on_order(self, msg: Order) -> None:
        self.say(self.progress.on_order(order_spec_of(msg), self._now_s()))

    def _on_score(self, msg: Float32) -> None:
        self.report.current_score = float(msg.data)

    def _on_cycle(self, msg: PlanningCycle) -> None:
        self.say(self.progress.on_cycle(msg, self._now_s()))

    def _on_dispatch(self, msg: ActionDispatch) -> None:
        self.say(self.progress.on_dispatch(msg.name, [kv.value for kv in msg.parameters], msg.plan_id,
                                           msg.action_id, msg.duration, self._now_s(),
                                           time.monotonic() - self._launch_wall_s))

    def _on_feedback(self, msg: ActionFeedback) -> None:
        self.say(self.progress.on_feedback(msg.plan_id, msg.action_id, msg.status,
                                           "; ".join(kv.value for kv in msg.information), self._now_s()))

    # ---- setup and run ---------------------------------------------------------------------

    def setup(self, timeout_s: float) -> bool:
        """Wait for the cell, the KB filling, the loop and the action interfaces."""
        deadline = time.monotonic() + timeout_s
        for service in ("/ariac/start_competition", self.config.population_node + "/resense",
                        self.config.planning_loop + "/start"):
            try:
                rospy.wait_for_service(service, max(0.1, deadline - time.monotonic()))
            except rospy.ROSException:
                rospy.logerr("%s: %s not available after %.0f s", rospy.get_name(), service, timeout_s)
                return False
        topic = self.config.plan_dispatcher + "/action_dispatch"
        while not self._subscribed(topic, self.config.interface_node):
            if time.monotonic() > deadline or rospy.is_shutdown():
                rospy.logerr("%s: %s does not listen to %s", rospy.get_name(), self.config.interface_node, topic)
                return False
            time.sleep(0.2)
        while self.progress.state != "init":
            if time.monotonic() > deadline or rospy.is_shutdown():
                rospy.logerr("%s: the competition is '%s', not 'init'", rospy.get_name(),
                             self.progress.state or "unknown")
                return False
            time.sleep(0.05)
        return True

    @staticmethod
    def _subscribed(topic: str, node: str) -> bool:
        try:
            _, subscribers, _ = rosgraph.Master(rospy.get_name()).getSystemState()
        except (rosgraph.MasterException, OSError):
            return False
        return any(name == topic and node in nodes for name, nodes in subscribers)

    def _end_competition(self) -> None:
        try:
            self._end_srv()
        except (rospy.ServiceException, rospy.ROSException) as error:
            rospy.logerr("%s: /ariac/end_competition failed: %s", rospy.get_name(), error)

    def run(self) -> int:
        """Start the trial and supervise it; the exit code."""
        setup_wall_s = time.monotonic() - self._wall_start_s
        self.report.setup_s = round(time.monotonic() - self._launch_wall_s, 3)
        self.say(f"everything is up after {setup_wall_s:.1f} wall s ({self.report.setup_s:.1f} s after "
                 f"the {self.report.launched_by} start); starting the competition")
        try:
            response = self._start_srv()
        except (rospy.ServiceException, rospy.ROSException) as error:
            rospy.logerr("%s: /ariac/start_competition failed: %s", rospy.get_name(), error)
            return 1
        if not response.success:
            rospy.logerr("%s: /ariac/start_competition refused: %s", rospy.get_name(), response.message)
            return 1
        trial_wall_start = time.monotonic()
        ended = False
        while not rospy.is_shutdown():
            if self.progress.ended:
                ended = True
                break
            if self.progress.gave_up.is_set():
                self.say(f"the planning loop gave up ({self.report.planning_gave_up}): ending the competition")
                self._end_competition()
                deadline = time.monotonic() + END_WAIT_S
                while not self.progress.ended and time.monotonic() < deadline and not rospy.is_shutdown():
                    time.sleep(POLL_S)
                break
            if time.monotonic() - trial_wall_start > self.config.max_wall_time_s:
                self.say(f"no end after {self.config.max_wall_time_s:.0f} wall s: ending the competition")
                self._end_competition()
                break
            time.sleep(POLL_S)
        sim_end_s = self._t()
        go_wall_s = trial_wall_start if math.isnan(self._go_wall_s) else self._go_wall_s
        trial_wall_s = time.monotonic() - go_wall_s
        self.report.wall_time_s = round(time.monotonic() - self._wall_start_s, 3)
        self.report.achieved_real_time_factor = round(sim_end_s / trial_wall_s, 3) if trial_wall_s > 0 else math.nan
        self.progress.finish()
        self._finish()
        return 0 if ended and not self.progress.gave_up.is_set() else 1

    def _finish(self) -> None:
        text = self._score_text()
        self.report.score = parse_score_report(text) if text else None
        print("\n" + (text or f"(no ARIAC score block; current score {self.report.current_score})\n"), flush=True)
        data = self.report.as_dict()
        if self.config.output_dir:
            os.makedirs(self.config.output_dir, exist_ok=True)
            path = os.path.join(self.config.output_dir, "kpi.json")
            with open(path, "w", encoding="utf-8") as stream:
                json.dump(data, stream, indent=2)
            self.say(f"wrote {path}")
        for line in summary_lines(data):
            self.say(line)

    def _score_text(self) -> str:
        """The cell's score.log (it writes it at ``done``), waiting a little for it."""
        if not self.config.output_dir:
            return ""
        path = os.path.join(self.config.output_dir, "score.log")
        started_epoch_s = time.time() - (time.monotonic() - self._wall_start_s)
        deadline = time.monotonic() + self.config.score_log_wait_s
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if os.path.isfile(path) and os.path.getmtime(path) >= started_epoch_s:
                with open(path, encoding="utf-8") as stream:
                    text = stream.read()
                if "</game_score>" in text:
                    return text
            time.sleep(0.1)
        return ""


def main() -> None:
    """Entry point (scripts/demo_supervisor)."""
    init_rospy("demo_supervisor")
    try:
        config = DemoSupervisorConfig.from_params(rospy.get_param)
    except (ParamError, ActionsError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    supervisor = DemoSupervisorNode(config)
    if not supervisor.setup(config.setup_timeout_s):
        rospy.logfatal("%s: setup failed", rospy.get_name())
        sys.exit(1)
    code = supervisor.run()
    ended = end_parent_launch() if config.end_launch else None
    if ended is LaunchEnd.NOT_ROSLAUNCH:
        rospy.logwarn("%s: ~end_launch: the parent process %d is not roslaunch; not stopping it",
                      rospy.get_name(), os.getppid())
    if ended is LaunchEnd.ENDED:
        # roslaunch now shuts every node down, this one too; exiting first would be a "crash"
        deadline = time.monotonic() + END_LAUNCH_WAIT_S
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            time.sleep(POLL_S)
    rospy.signal_shutdown("trial over")
    sys.exit(code)
