"""The cell node: the simulated cell behind ARIAC 2018's GEAR interface (names, types, rules)."""
from __future__ import annotations

import os
import signal
import sys
from typing import Optional

import rospkg
import rospy

from agile_cell.gear.config import CellNodeConfig
from agile_cell.params import ParamError
from agile_cell.gear.errors import GearError
from agile_cell.gear.cell_loop import CellLoop
from agile_cell.gear.planning_watch import PlanningWatch
from agile_cell.gear.timing import LoopPacing, RealTimePacer
from agile_cell.sim.cell import DONE, INIT, Cell
from agile_cell.sim.errors import SimError
from agile_cell.sim.trial import load_trial
from agile_cell.sim.trial_model import Trial
from agile_cell.node_init import init_rospy

NODE_NAME = "cell"                   # cell.launch runs it in namespace /ariac: /ariac/cell
MIN_SLEEP_S = 0.002                  # pacing sleeps shorter than this are saved up


class StopSignal:
    """SIGINT / SIGTERM only raise a flag that the simulation loop polls.

    rospy's own handler runs its shutdown hooks inside the interrupted main thread, which is
    the simulation loop and may be in the middle of a publish holding a publisher lock that
    the hooks take again (seen: a hang at Ctrl-C under load). So the node initialises rospy
    with ``disable_signals`` and shuts it down from the loop itself, between two steps.
    """

    def __init__(self) -> None:
        self.reason: Optional[str] = None

    def install(self) -> None:
        """Handle SIGINT and SIGTERM from now on."""
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, self._on_signal)

    def _on_signal(self, signum: int, _frame) -> None:
        self.reason = signal.Signals(signum).name      # no locks, no logging in a handler


class CellNode:
    """ARIAC 2018's GEAR interface over :class:`agile_cell.sim.cell.Cell` (a PyBullet cell).

    Every name is absolute, as in ARIAC; message types are this package's copies of
    ``osrf_gear``'s (``agile_cell/...``, same fields).

    ROS Parameters (read once, see :class:`~agile_cell.gear.config.CellNodeConfig`):
        * **~trial** (str, ``$(find agile_cell)/config/trials/default.yaml``): trial YAML; a
          malformed one is fatal (one log line naming file and key, exit code 1).
        * **~gui** (bool, false): PyBullet GUI.
        * **~real_time_factor** (float, 1.0): sim s per wall s to hold; 0 = as fast as it can.
        * **~physics_dt_s** (float, 0.001): physics step.
        * **~seed** (int, 0): seed of the sensor noise.
        * **~score_log_path** (str, ""): also write the end-of-trial score block there.
        * **~print_score** (bool, true): print the score block on stdout at the end (the demo's
          supervisor prints it itself).
        * **~exit_on_done** (bool, false): shut down once the competition is ``done``.
        * **~development_mode** (bool, false; cell.launch: true): GEAR's ``--development-mode``,
          its extras (below) for development; false is its competition mode.
        * **~clock_period_s** (float, 0.002): /clock period in sim s (2 physics steps: sim-time
          sleeps of clients resolve to 2 ms at a fraction of the cost of every step; gazebo_ros
          publishes at 100 Hz).
        * **~coarse_clock_period_s** (float, 0.01): ``~clock_coarse`` period in sim s (below).
        * **~gripper_state_period_s** (float, 0.002): /ariac/gripper/state period in sim s
          (it is also published at once on every change, so ``attached`` is never late).
        * **~service_timeout_s** (float, 5.0): wall s a service waits for the sim loop.
        * **~planning_status_topic** (str, ``/rosplan_planner_interface/planning_status``; "" =
          none): the planner interface's status (agile_cell/PlanningCycle); the planner runs
          from a ``planning`` phase to the next other phase.
        * **~planning_cycle_topic** (str, ``/rosplan_planning_loop/cycle``; "" = none): the
          planning loop's cycles (agile_cell/PlanningCycle); between plans (generating,
          planning, parsing, and a failed cycle that replans) the planning system works too.
        * **~motion_search_topic** (str, ``/cell_actions/motion_search``; "" = none): on
          (std_msgs/Bool) while an arm action waits for its motion to be computed: wall time too.
        * **~planning_real_time_factor** (float, 1.0; 0 = no limit): while the planning system
          works (any of the three topics) the loop goes no faster than this, so an unpaced run
          (``~real_time_factor`` 0: rostests, ``run_trials --rtf 0``) spends its wall time (the
          planner's budget, the problem, the parse, the re-sensing, the arm's motion searches) in
          sim time as ``make demo`` does at real time, instead of many times it.
        * **~init_real_time_factor** (float, 0 = no limit): the loop goes no faster than this
          until the competition starts (demo.launch: 1, so an unpaced cell does not take the
          CPU, and flood every node with /clock, while the other nodes start up).

    ROS Publishers (rates in sim time, see :mod:`agile_cell.gear.publishers`):
        * **/clock** (rosgraph_msgs/Clock): sim time; the launch sets ``/use_sim_time``.
        * **~clock_coarse** (rosgraph_msgs/Clock, 100 Hz): the same sim time for nodes that
          remap ``/clock`` to it (fewer messages: see :mod:`agile_cell.gear.publishers`).
        * **/ariac/competition_state** (std_msgs/String, 10 Hz + on change): init, ready, go,
          end_game, done.
        * **/ariac/orders** (osrf_gear/Order): each announced order or update; a subscriber
          that connects later is sent every one announced before, in order (GEAR's latch keeps
          only the last: see :mod:`agile_cell.gear.order_topic`).
        * **/ariac/joint_states** (sensor_msgs/JointState, 50 Hz): rail + UR10 joints and
          ARIAC's dummy ``vacuum_gripper_joint``.
        * **/ariac/gripper/state** (osrf_gear/VacuumGripperState, 500 Hz + on change);
          **~gripper_state_changes** (same type, latched): on change only, for nodes that need
          only the current value (remap ``/ariac/gripper/state``).
        * **/ariac/conveyor/state** (osrf_gear/ConveyorBeltState, 10 Hz + on change).
        * **/ariac/break_beam_<position>** (osrf_gear/Proximity, 20 Hz) and
          **/ariac/break_beam_<position>_change** (latched, on change) for left_nomansland,
          bin1..bin5, right_nomansland.
        * **/ariac/logical_camera_<name>** (osrf_gear/LogicalCameraImage, 10 Hz) for bin1..5
          and belt_<position>; **/ariac/quality_control_sensor_1**, **_2** (same type, faulty
          products only, type ``model``).
        * A trial with ``sensors`` (a team's layout) replaces the break beams and logical
          cameras above by its own, **/ariac/<name>** each, and adds its proximity sensors
          (sensor_msgs/Range), laser profilers (sensor_msgs/LaserScan) and depth cameras
          (sensor_msgs/PointCloud): :mod:`agile_cell.sim.team_sensors`.
        * **/ariac/drone/state** (std_msgs/String, 10 Hz + on change).
        * **/tf_static**, **/tf** (tf2_msgs/TFMessage): see :mod:`agile_cell.gear.tf_frames`.
        * **/ariac/population/state** (osrf_gear/PopulationState, 10 Hz): the belt population
          (``belt_models``) runs, from the start on.
        * **/ariac/shipping_boxes** (osrf_gear/ShippingBoxContents, 10 Hz, one message per box):
          development mode only (competition mode advertises it silent, as GEAR stops it for a team).
        * Development mode: **/ariac/current_score** (std_msgs/Float32, 10 Hz, not latched): the
          game score so far, as GEAR's status timer publishes it.

    ROS Subscribers:
        * **/ariac/arm/command** (trajectory_msgs/JointTrajectory): joint_names in any order
          (others hold), time_from_start, velocities optional; ``header.stamp`` 0 or past =
          start now, future = start then. Refusals are logged (rospy.logwarn) with the reason.
        * **<~planning_status_topic>**, **<~planning_cycle_topic>** (agile_cell/PlanningCycle),
          **<~motion_search_topic>** (std_msgs/Bool): pace the loop while the planning system
          works (see ``~planning_real_time_factor``).

    ROS Services:
        * **/ariac/start_competition**, **/ariac/end_competition** (std_srvs/Trigger; ARIAC's
          messages).
        * **/ariac/gripper/control** (osrf_gear/VacuumGripperControl): always succeeds.
        * **/ariac/conveyor/control** (osrf_gear/ConveyorBeltControl): 0 or |power| in
          [50, 100], negative toward +y (the drone); refused before ``go``.
        * **/ariac/drone** (osrf_gear/DroneControl): collects the box waiting (belt stopped)
          at right_nomansland as ``shipment_type``.
        * **/ariac/submit_shipment** (osrf_gear/SubmitShipment, ``shipping_box_0::box_base`` or
          ``shipping_box_0``): development-mode cheat, scores a box wherever it is. As GEAR:
          ``success`` for a box in the cell (``inspection_result`` the shipment's score; 0 for an
          unknown shipment type; the earlier score for one already submitted), false for an
          unknown box and always in competition mode (GEAR advertises it in both); outside
          ``go`` the call itself fails.
        * Development mode: **/ariac/material_locations** (osrf_gear/GetMaterialLocations),
          **/ariac/<box>/clear_shipping_box** (std_srvs/Trigger, each box at the start: its
          products leave the cell), **/ariac/population/control** (osrf_gear/PopulationControl:
          pause, resume, restart the belt population).

    Threading: one thread (:meth:`run`, the main thread) owns the cell; callbacks queue jobs
    to it (see :mod:`agile_cell.gear.services`). SIGINT/SIGTERM stop the loop between two
    steps (:class:`StopSignal`). At ``done`` the ARIAC score block is printed to stdout
    and written to ``~score_log_path``.
    """

    def __init__(self, config: CellNodeConfig, trial: Trial) -> None:
        """Build the cell and every interface.

        Raises:
            SimError: the cell cannot be built from the trial.
        """
        self.config = config
        self.cell = Cell(trial, gui=config.gui, physics_dt_s=config.physics_dt_s, seed=config.seed)
        self.loop = CellLoop(self.cell, config, on_job_error=self._on_job_error)
        self.planning = PlanningWatch(config.planning_status_topic, config.planning_cycle_topic,
                                      config.motion_search_topic)
        self.pacing = LoopPacing(config.real_time_factor, config.planning_real_time_factor,
                                 config.init_real_time_factor)
        self.pacer = RealTimePacer(self.pacing.current)
        self._score_reported = False
        for region in self.cell.drop_challenge.inactive_regions:
            rospy.logwarn("%s: drop region '%s' names a frame this cell never has: it will not fire",
                          rospy.get_name(), region)
        rospy.loginfo("%s: trial %s, real-time factor %s, %s mode", rospy.get_name(),
                      config.trial_path, config.real_time_factor or "unlimited",
                      "development" if config.development_mode else "competition")

    def setup(self, timeout_s: float = 0.0) -> None:
        """Nothing to wait for: the cell has no peers (kept for the house-style node API)."""
        del timeout_s

    def run(self, stop: Optional[StopSignal] = None) -> None:
        """The simulation loop: jobs, one physics step, publishing, pacing; until rospy shuts
        down, ``stop`` is signalled, or ``done`` with ``~exit_on_done``. Then it closes the
        node and shuts rospy down."""
        cell = self.cell
        stop = stop or StopSignal()
        reason = "cell node stopped"
        self.loop.publishers.publish_due(cell.sim_time_s)
        self.pacer.start(cell.sim_time_s)
        try:
            while not rospy.is_shutdown():
                if stop.reason is not None:
                    reason = stop.reason
                    break
                now_s = self.loop.spin_once()
                if cell.events:
                    for line in cell.events:
                        rospy.logwarn("%s: %s", rospy.get_name(), line)
                    cell.events.clear()
                if cell.competition_state == DONE and not self._score_reported:
                    self._report_score()
                    if self.config.exit_on_done:
                        reason = "competition done"
                        break
                self._pace(now_s)
                delay_s = self.pacer.delay_s(now_s)
                if delay_s >= MIN_SLEEP_S:
                    self.loop.queue.wait_for_work(delay_s)
        finally:
            rospy.loginfo("%s: stopping at sim time %.3f s, achieved real-time factor %.2f",
                          rospy.get_name(), cell.sim_time_s, self.pacer.achieved_factor(cell.sim_time_s))
            self.close()
            rospy.signal_shutdown(reason)

    def _pace(self, now_s: float) -> None:
        planning, waiting = self.planning.active, self.cell.competition_state == INIT
        factor = self.pacing.update(planning, waiting)
        if factor is not None:
            self.pacer.set_factor(factor, now_s)
            rospy.logdebug("%s: planner %s, competition %s: real-time factor %s", rospy.get_name(),
                           "running" if planning else "idle", self.cell.competition_state,
                           factor or "unlimited")

    def close(self) -> None:
        """Stop the interfaces and the simulation."""
        self.planning.close()
        self.loop.close()
        self.cell.close()

    def _report_score(self) -> None:
        self._score_reported = True
        report = self.cell.score_report()
        if self.config.print_score:
            print(report, flush=True)
        rospy.loginfo("%s: end of trial, final score %g", rospy.get_name(), self.cell.game_score().total)
        if self.config.score_log_path:
            try:
                directory = os.path.dirname(os.path.abspath(self.config.score_log_path))
                os.makedirs(directory, exist_ok=True)
                with open(self.config.score_log_path, "w", encoding="utf-8") as stream:
                    stream.write(report + "\n")
            except OSError as error:
                rospy.logerr("%s: cannot write the score to %s: %s", rospy.get_name(),
                             self.config.score_log_path, error)

    @staticmethod
    def _on_job_error(error: Exception) -> None:
        rospy.logerr("cell: a queued command failed: %s", error)


def default_trial_path() -> str:
    """``$(find agile_cell)/config/trials/default.yaml`` ('' if the package is not found)."""
    try:
        return os.path.join(rospkg.RosPack().get_path("agile_cell"), "config", "trials", "default.yaml")
    except rospkg.ResourceNotFound:
        return ""


def main(argv: Optional[list] = None) -> None:
    """Entry point (scripts/cell). A bad parameter, trial or cell is one fatal line, exit 1."""
    stop = StopSignal()
    init_rospy(NODE_NAME, argv=argv, disable_signals=True)
    stop.install()
    try:
        config = CellNodeConfig.from_params(rospy.get_param, default_trial_path())
        trial = load_trial(config.trial_path)
        for warning in trial.warnings:
            rospy.logwarn("%s: trial %s: %s", rospy.get_name(), config.trial_path, warning)
        node = CellNode(config, trial)
    except (ParamError, GearError, SimError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    node.setup()
    node.run(stop)
