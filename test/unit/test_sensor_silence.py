"""What the action handlers do when the sensors are silent (ARIAC's sensor blackout), as pure decisions."""
import math

import pytest

from agile_cell.actions.interfaces.cell_actions_config import dispatcher_timeouts
from agile_cell.actions.sensor_silence import (SILENT_AFTER_S, DispatchTimeouts, Located, PoseSource, locate,
                                               qc_wait_until_s, silent_since_s)

REGISTERED = ((1.0, 2.0, 0.7), (0.0, 0.0, 0.0, 1.0))
SEEN = ((1.004, 2.001, 0.7), (0.0, 0.0, 0.01, 1.0))


def test_a_silent_camera_means_the_part_is_where_it_was_last_sensed():
    assert locate(False, None, REGISTERED) == Located(REGISTERED, PoseSource.REGISTERED)


def test_a_camera_that_reports_the_part_gives_the_sensed_pose():
    assert locate(True, SEEN, REGISTERED) == Located(SEEN, PoseSource.SENSED)


def test_a_camera_that_reports_without_the_part_means_it_is_gone():
    assert locate(True, None, REGISTERED) is None


def test_the_sensors_are_silent_when_none_spoke_for_a_while():
    assert silent_since_s([10.0, 10.05, None], now_s=10.05 + SILENT_AFTER_S + 0.01) == 10.05


def test_one_recent_image_means_no_blackout():
    assert silent_since_s([3.0, 10.0], now_s=10.1) is None


def test_no_image_ever_is_not_a_blackout():
    assert silent_since_s([None, None], now_s=100.0) is None
    assert silent_since_s([], now_s=100.0) is None


def test_outside_a_blackout_a_check_waits_the_usual_image_timeout():
    assert qc_wait_until_s(50.0, 1.0, DispatchTimeouts(), None, 60.0, 3.0) == pytest.approx(53.0)


def test_during_a_blackout_a_check_waits_until_its_own_deadline_at_most():
    # dispatcher: 1 s x 2 + 5 s = 7 s; fail 1 s before it
    assert qc_wait_until_s(50.0, 1.0, DispatchTimeouts(2.0, 5.0), 48.0, 60.0, 3.0) == pytest.approx(56.0)


def test_during_a_blackout_a_check_waits_for_the_sensors_at_most_the_longest_blackout():
    no_timeouts = DispatchTimeouts(enabled=False)
    assert qc_wait_until_s(50.0, 1.0, no_timeouts, 40.0, 30.0, 3.0) == pytest.approx(70.0)
    long_deadline = DispatchTimeouts(2.0, 100.0)
    assert qc_wait_until_s(50.0, 1.0, long_deadline, 40.0, 30.0, 3.0) == pytest.approx(70.0)


def test_a_blackout_nearly_over_still_gets_the_usual_wait():
    assert qc_wait_until_s(50.0, 1.0, DispatchTimeouts(enabled=False), 0.0, 30.0, 3.0) == pytest.approx(53.0)


def test_a_deadline_already_passed_waits_no_more():
    assert qc_wait_until_s(50.0, 0.0, DispatchTimeouts(1.0, 0.5), 49.0, 60.0, 3.0) == 50.0


def test_the_dispatcher_timeout_is_off_or_planned_times_factor_plus_margin():
    assert DispatchTimeouts(2.0, 5.0).timeout_s(3.0) == 11.0
    assert DispatchTimeouts(enabled=False).timeout_s(3.0) == math.inf


def test_the_dispatchers_own_timeout_parameters_are_read():
    params = {"/d/action_timeout_factor": 1.5, "/d/action_timeout_margin_s": 2.0, "/d/timeout_actions": False}
    assert dispatcher_timeouts("/d", lambda name, default: params.get(name, default)) == DispatchTimeouts(1.5, 2.0,
                                                                                                          False)
    assert dispatcher_timeouts("/d", lambda name, default: default) == DispatchTimeouts()


def test_a_belt_move_in_a_blackout_stops_where_tf_shows_the_leading_box():
    from agile_cell.actions.sensor_silence import positions_reached
    ys = {"bin2": 0.32, "bin3": 1.13, "bin4": 1.94}
    ahead = ["bin3", "bin4"]
    assert positions_reached(0.9, +1, ahead, ys) == []
    assert positions_reached(1.115, +1, ahead, ys) == ["bin3"]            # 1.5 cm short: reached
    assert positions_reached(1.95, +1, ahead, ys) == ["bin3", "bin4"]     # past both
    assert positions_reached(1.96, -1, ["bin3", "bin2"], ys) == []        # moving back, not there yet
    assert positions_reached(1.14, -1, ["bin3", "bin2"], ys) == ["bin3"]


def test_a_check_given_extra_margin_waits_out_a_long_blackout():
    """The demo gives qc_check the blackout's length as extra dispatcher margin (action_timeout_extra_s)."""
    plain = DispatchTimeouts(2.0, 5.0)
    extended = DispatchTimeouts(2.0, 5.0, extra_s=(("qc_check", 60.0),))
    # 0.3 s x 2 + 5 s, less the 1 s guard
    assert qc_wait_until_s(50.0, 0.3, plain, 48.0, 60.0, 3.0) == pytest.approx(54.6)
    assert qc_wait_until_s(50.0, 0.3, extended, 48.0, 60.0, 3.0) == pytest.approx(108.0)
    assert extended.timeout_s(0.3, "ur_pick") == pytest.approx(5.6)

