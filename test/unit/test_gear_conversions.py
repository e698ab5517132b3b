"""agile_cell.gear without a ROS master: parameters, message conversions, schedules, sim queue."""
import math
import threading

import genpy
import pytest
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from agile_cell.gear import conversions
from agile_cell.gear.config import CellNodeConfig
from agile_cell.params import ParamError
from agile_cell.gear.errors import SimLoopUnavailable
from agile_cell.gear.sim_queue import SimCommandQueue
from agile_cell.gear.timing import (LoopPacing, PeriodicSchedule, RealTimePacer, factor_while_planning,
                                    loop_thinking, planner_busy)
from agile_cell.sim.sensors import CameraImage, CameraModel
from agile_cell.sim.trial import load_trial_text
from agile_cell.sim.world import ContentItem

DEFAULT_TRIAL = "/pkg/config/trials/default.yaml"


def params(**values):
    """A get_param over ``~name`` keys."""
    table = {"~" + name: value for name, value in values.items()}
    return lambda name, default: table.get(name, default)


# ---- config --------------------------------------------------------------------------------------
def test_config_defaults_match_the_documented_ones():
    config = CellNodeConfig.from_params(params(), DEFAULT_TRIAL)
    assert config.trial_path == DEFAULT_TRIAL
    assert (config.gui, config.real_time_factor, config.physics_dt_s) == (False, 1.0, 0.001)
    assert (config.exit_on_done, config.development_mode, config.score_log_path) == (False, False, "")
    assert config.clock_period_s == pytest.approx(0.002)
    assert config.coarse_clock_period_s == pytest.approx(0.01)      # gazebo_ros's 100 Hz
    assert config.gripper_state_period_s == pytest.approx(0.002)
    assert config.paced and config.print_score


def test_config_reads_launch_style_values():
    config = CellNodeConfig.from_params(
        params(trial=" /tmp/t.yaml ", gui="true", real_time_factor=0, seed=3.0, exit_on_done=True,
               score_log_path="/tmp/score.log", development_mode=True, print_score="false"),
        DEFAULT_TRIAL)
    assert config.trial_path == "/tmp/t.yaml"
    assert config.gui and config.exit_on_done and config.development_mode
    assert config.real_time_factor == 0.0 and not config.paced
    assert config.seed == 3 and config.score_log_path == "/tmp/score.log"
    assert not config.print_score


def test_empty_trial_parameter_falls_back_to_the_default():
    assert CellNodeConfig.from_params(params(trial=""), DEFAULT_TRIAL).trial_path == DEFAULT_TRIAL


@pytest.mark.parametrize("name, value, fragment", [
    ("real_time_factor", -1.0, "~real_time_factor"),
    ("real_time_factor", "fast", "~real_time_factor"),
    ("physics_dt_s", 0.0, "~physics_dt_s"),
    ("physics_dt_s", 0.05, "~physics_dt_s"),
    ("gui", "yes", "~gui"),
    ("seed", 1.5, "~seed"),
    ("clock_period_s", 0.0001, "~clock_period_s"),
    ("coarse_clock_period_s", 0.0001, "~coarse_clock_period_s"),
    ("coarse_clock_period_s", 0.0, "~coarse_clock_period_s"),
    ("service_timeout_s", 0.0, "~service_timeout_s"),
    ("trial", 7, "~trial"),
])
def test_bad_parameters_are_refused_by_name(name, value, fragment):
    with pytest.raises(ParamError, match=fragment):
        CellNodeConfig.from_params(params(**{name: value}), DEFAULT_TRIAL)


# ---- conversions -----------------------------------------------------------------------------------
TRIAL = """
orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0
    shipment_count: 2
    products:
      p1: {type: disk_part, pose: {xyz: [0.1, -0.2, 0], rpy: [0, 0, 'pi/2']}}
"""


def test_order_message_has_one_shipment_per_shipment_type_with_box_frame_poses():
    order = load_trial_text(TRIAL).orders[0]
    message = conversions.order_msg(order)
    assert message.order_id == "order_0"
    assert [s.shipment_type for s in message.shipments] == ["order_0_shipment_0", "order_0_shipment_1"]
    product = message.shipments[1].products[0]
    assert product.type == "disk_part"
    assert (product.pose.position.x, product.pose.position.y) == pytest.approx((0.1, -0.2))
    half = math.sqrt(0.5)
    quat = product.pose.orientation
    assert (quat.x, quat.y, quat.z, quat.w) == pytest.approx((0, 0, half, half))


def test_pose_round_trip():
    pose = conversions.pose_msg((1, 2, 3), (0, 0, 0, 1))
    assert conversions.pose_tuple(pose) == ((1, 2, 3), (0, 0, 0, 1))


def test_camera_image_message_and_model_frames():
    image = CameraImage([CameraModel("disk_part", (0.5, 0.0, 0.1), (0, 0, 0, 1), "disk_part_3")],
                        (1.0, 2.0, 3.0), (0, 0, 0, 1))
    message = conversions.camera_image_msg(image)
    assert [m.type for m in message.models] == ["disk_part"]
    assert message.models[0].pose.position.x == pytest.approx(0.5)
    assert message.pose.position.z == pytest.approx(3.0)
    named = conversions.camera_model_transforms("logical_camera_bin1", image, 1.5)
    assert named[0].header.frame_id == "logical_camera_bin1_frame"
    assert named[0].child_frame_id == "logical_camera_bin1_disk_part_3_frame"
    assert named[0].header.stamp == genpy.Time(1, 500000000)
    anonymous = conversions.camera_model_transforms("quality_control_sensor_1", image, 0.0, True)
    assert anonymous[0].child_frame_id == "quality_control_sensor_1_model_1_frame"


def test_box_contents_and_box_ids():
    item = ContentItem("disk_part_1", "disk_part", (0.1, 0.0, 0.0), (0, 0, 0, 1), True)
    message = conversions.box_contents_msg("shipping_box_0", [item])
    assert message.shipping_box == "shipping_box_0::box_base"
    assert (message.products[0].type, message.products[0].is_faulty) == ("disk_part", True)
    assert conversions.box_name_from_id("shipping_box_1::box_base") == "shipping_box_1"
    assert conversions.box_name_from_id(" shipping_box_1 ") == "shipping_box_1"
    assert conversions.frame_name("shipping_box_1") == "shipping_box_1_frame"


def test_proximity_and_joint_state_messages():
    beam = conversions.proximity_msg("break_beam_bin1", True, 2.25)
    assert beam.header.frame_id == "break_beam_bin1_frame" and beam.object_detected
    assert beam.header.stamp.to_sec() == pytest.approx(2.25)
    joints = conversions.joint_state_msg(0.5, ["a", "b"], [1, 2], [0, 0], [3, 4])
    assert joints.name == ["a", "b", "vacuum_gripper_joint"]
    assert joints.position == [1.0, 2.0, 0.0]


def test_trajectory_points_keep_order_and_optional_velocities():
    trajectory = JointTrajectory(joint_names=["elbow_joint", "linear_arm_actuator_joint"], points=[
        JointTrajectoryPoint(positions=[1.0, 0.5], time_from_start=genpy.Duration(1.0)),
        JointTrajectoryPoint(positions=[1.2, 0.6], velocities=[0.0, 0.0],
                             time_from_start=genpy.Duration(2.5))])
    points = conversions.trajectory_points(trajectory, delay_s=0.5)
    assert [p.time_from_start_s for p in points] == pytest.approx([1.5, 3.0])
    assert points[0].positions == (1.0, 0.5) and points[0].velocities == ()
    assert points[1].velocities == (0.0, 0.0)


@pytest.mark.parametrize("stamp_s, now_s, delay_s", [(0.0, 5.0, 0.0), (4.0, 5.0, 0.0), (6.5, 5.0, 1.5)])
def test_trajectory_stamp_zero_or_past_starts_now_and_future_waits(stamp_s, now_s, delay_s):
    assert conversions.trajectory_delay_s(stamp_s, now_s) == pytest.approx(delay_s)


def test_header_stamp_of_a_trajectory_reads_as_seconds():
    trajectory = JointTrajectory(header=Header(stamp=conversions.time_msg(3.25)))
    assert trajectory.header.stamp.to_sec() == pytest.approx(3.25)


# ---- timing --------------------------------------------------------------------------------------------
def test_periodic_schedule_fires_once_per_slot_and_skips_missed_slots():
    schedule = PeriodicSchedule(0.1)
    fired = [t for t in (0.0, 0.05, 0.1, 0.1, 0.35, 0.39, 0.4) if schedule.due(t)]
    assert fired == [0.0, 0.1, 0.35, 0.4]


class FakeWallClock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_pacer_waits_for_wall_time_at_the_factor_and_never_waits_when_unpaced():
    wall = FakeWallClock()
    pacer = RealTimePacer(2.0, wall)
    pacer.start(0.0)
    assert pacer.delay_s(1.0) == pytest.approx(0.5)
    wall.now += 0.5
    assert pacer.delay_s(1.0) == pytest.approx(0.0)
    assert pacer.achieved_factor(1.0) == pytest.approx(2.0)
    unpaced = RealTimePacer(0.0, wall)
    unpaced.start(0.0)
    assert unpaced.delay_s(10.0) == 0.0


def test_pacer_does_not_rush_to_catch_up_after_falling_behind():
    wall = FakeWallClock()
    pacer = RealTimePacer(1.0, wall, max_lag_s=0.1)
    pacer.start(0.0)
    wall.now += 5.0                           # the loop stalled for 5 s at sim 0.01
    assert pacer.delay_s(0.01) == 0.0         # behind: go on at once, and re-anchor
    assert pacer.delay_s(0.5) == pytest.approx(0.49)


# ---- sim queue -----------------------------------------------------------------------------------------
def test_call_runs_in_the_simulation_thread_and_returns_the_result():
    queue = SimCommandQueue()
    result = {}
    caller = threading.Thread(target=lambda: result.update(value=queue.call(
        lambda: threading.current_thread().name, timeout_s=5.0)))
    caller.start()
    while caller.is_alive():
        queue.wait_for_work(0.01)
        queue.run_pending()
    assert result["value"] == threading.current_thread().name


def test_call_re_raises_the_job_error_in_the_caller():
    queue = SimCommandQueue()
    errors = []

    def call():
        try:
            queue.call(lambda: 1 / 0, timeout_s=5.0)
        except ZeroDivisionError as error:
            errors.append(error)

    caller = threading.Thread(target=call)
    caller.start()
    while caller.is_alive():
        queue.wait_for_work(0.01)
        queue.run_pending()
    assert len(errors) == 1


def test_a_timed_out_call_is_never_run_late():
    queue = SimCommandQueue()
    ran = []
    with pytest.raises(SimLoopUnavailable, match="did not answer"):
        queue.call(lambda: ran.append(1), timeout_s=0.01)
    assert queue.run_pending() == 0 and ran == []


def test_posted_jobs_run_in_order_and_report_errors_to_the_handler():
    reported, ran = [], []
    queue = SimCommandQueue(on_error=reported.append)
    queue.post(lambda: ran.append("a"))
    queue.post(lambda: [][1])
    queue.post(lambda: ran.append("b"))
    assert queue.run_pending() == 3
    assert ran == ["a", "b"] and isinstance(reported[0], IndexError)


def test_closed_queue_refuses_new_jobs():
    queue = SimCommandQueue()
    queue.close()
    with pytest.raises(SimLoopUnavailable):
        queue.post(lambda: None)


def test_pacer_takes_a_new_factor_from_now_on():
    wall = FakeWallClock()
    pacer = RealTimePacer(0.0, wall)
    pacer.start(0.0)
    wall.now += 1.0
    assert pacer.delay_s(10.0) == 0.0                  # unpaced: 10 sim s in 1 wall s
    pacer.set_factor(1.0, 10.0)
    assert pacer.delay_s(10.5) == pytest.approx(0.5)   # real time from sim 10 on
    wall.now += 0.5
    assert pacer.achieved_factor(10.5) == pytest.approx(10.5 / 1.5)


@pytest.mark.parametrize("normal, planning, expected", [
    (0.0, 1.0, 1.0),      # unpaced (rostests): the planner's wall time passes at real time
    (1.0, 1.0, 1.0),      # make demo: unchanged
    (0.5, 1.0, 0.5),      # already slower: unchanged
    (4.0, 1.0, 1.0),
    (0.0, 0.0, 0.0),      # ~planning_real_time_factor 0: no limit
])
def test_the_planner_running_caps_the_factor(normal, planning, expected):
    assert factor_while_planning(normal, planning) == expected


@pytest.mark.parametrize("phase, replanning, thinking", [
    ("generating", False, True), ("planning", False, True), ("parsing", False, True),
    ("dispatching", False, False), ("done", False, False),
    ("failed", True, True),          # stopping and re-sensing before the replan: wall-time work
    ("failed", False, False),        # given up (or a new cycle follows at once): nothing to count
    ("", False, False),
])
def test_the_loop_is_thinking_between_plans_only(phase, replanning, thinking):
    assert loop_thinking(phase, replanning) is thinking


def test_the_planner_is_busy_from_its_planning_status_to_the_next():
    assert planner_busy("planning") and not planner_busy("done") and not planner_busy("failed")


def test_loop_pacing_switches_when_the_planner_starts_and_stops():
    pacing = LoopPacing(0.0, planning_real_time_factor=1.0)
    assert pacing.current == 0.0
    assert pacing.update(planning=False, waiting=False) is None
    assert pacing.update(planning=True, waiting=False) == 1.0
    assert pacing.update(planning=True, waiting=False) is None     # an improvement: still planning
    assert pacing.update(planning=False, waiting=False) == 0.0
    same = LoopPacing(1.0, planning_real_time_factor=1.0)
    assert same.update(True, False) is None and same.update(False, False) is None


def test_loop_pacing_holds_the_init_cap_until_the_competition_starts():
    pacing = LoopPacing(0.0, planning_real_time_factor=1.0, init_real_time_factor=2.0)
    assert pacing.current == 2.0                                   # the cell starts in init
    assert pacing.update(planning=True, waiting=True) == 1.0       # the lower cap wins
    assert pacing.update(planning=False, waiting=False) == 0.0
