"""Esterel and simple dispatch logic with a fake clock: ordering, concurrency, failures, timeouts, preconditions."""
import os

import pytest

from agile_cell.planning.dispatch import (ACTION_ENABLED, ACTION_FAILED, ACTION_SUCCEEDED_TO_GOAL_STATE,
                                          EsterelDispatcher, SimpleDispatcher, dispatch_deadline_s,
                                          parse_extra_margins)
from agile_cell.planning.esterel import NODE_ACTIVE, NODE_COMPLETED, NODE_FAILED, build_esterel_graph, to_dot
from agile_cell.planning.pddl.parser import load_domain
from agile_cell.planning.plan import make_plan, parse_plan_text
from agile_cell.planning.outcomes import DispatchStatus

PLANNER_DATA = os.path.join(os.path.dirname(__file__), "..", "data", "planner")
# action ids: 0 pick (0-1.5), 1 belt_move (0-2), 2 arm_move (1.501-2.501), 3 place (2.502-4.002)
PLAN_TEXT = """0.000: (pick ur part1 bin1)  [1.500]
0.000: (belt_move box1 bin1 bin3)  [2.000]
1.501: (arm_move ur bin1 box1)  [1.000]
2.502: (place ur part1 box1)  [1.500]
"""


class FakeClock:
    def __init__(self):
        self.now_s = 0.0

    def __call__(self):
        return self.now_s


class Recorder:
    """Collects dispatched and cancelled actions; conditions are true unless listed in ``false``."""

    def __init__(self):
        self.dispatched = []
        self.cancelled = []
        self.false = {}

    def dispatch(self, action):
        self.dispatched.append(action.action_id)

    def cancel(self, action):
        self.cancelled.append(action.action_id)

    def check(self, action):
        if action.action_id in self.false:
            return False, self.false[action.action_id]
        return True


@pytest.fixture(scope="module")
def graph():
    domain = load_domain(os.path.join(PLANNER_DATA, "minicell_domain.pddl"))
    return build_esterel_graph(parse_plan_text(PLAN_TEXT), domain)


def esterel(graph, clock, recorder, **options):
    return EsterelDispatcher(graph, clock, recorder.dispatch, recorder.check, cancel_fn=recorder.cancel, **options)


def succeed(dispatcher, clock, action_id, at_s):
    clock.now_s = at_s
    assert dispatcher.on_feedback(action_id, ACTION_ENABLED)
    assert dispatcher.on_feedback(action_id, ACTION_SUCCEEDED_TO_GOAL_STATE)
    return dispatcher.tick()


def test_independent_actions_start_in_the_same_tick(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder)
    assert dispatcher.tick() is None
    assert recorder.dispatched == [0, 1]


def test_action_waits_for_its_edges_and_its_planned_start(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder)
    dispatcher.tick()
    succeed(dispatcher, clock, 0, 1.0)
    assert recorder.dispatched == [0, 1]  # arm_move is planned at 1.501
    clock.now_s = 1.6
    dispatcher.tick()
    assert recorder.dispatched == [0, 1, 2]
    succeed(dispatcher, clock, 2, 2.7)
    assert recorder.dispatched == [0, 1, 2, 3]  # place: arm_move ended and 2.502 passed


def test_action_waits_for_a_predecessor_that_runs_late(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder)
    dispatcher.tick()
    clock.now_s = 3.0
    dispatcher.tick()
    assert recorder.dispatched == [0, 1]  # pick still running: arm_move may not take the arm away
    succeed(dispatcher, clock, 0, 3.2)
    assert recorder.dispatched == [0, 1, 2]


def test_planned_start_can_be_ignored(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder, wait_for_planned_start=False)
    dispatcher.tick()
    succeed(dispatcher, clock, 0, 1.0)
    assert recorder.dispatched == [0, 1, 2]


def test_whole_plan_succeeds_with_execution_times(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder)
    dispatcher.tick()
    succeed(dispatcher, clock, 0, 1.5)
    succeed(dispatcher, clock, 1, 2.0)
    clock.now_s = 2.0
    dispatcher.tick()
    succeed(dispatcher, clock, 2, 3.0)
    result = succeed(dispatcher, clock, 3, 4.5)
    assert result.success and result.reason == "plan executed" and result.goal_achieved is None
    assert result.status is DispatchStatus.SUCCEEDED
    assert [tuple(e) for e in result.executed] == [(0, 0.0, 1.5), (1, 0.0, 2.0), (2, 1.5, 3.0), (3, 3.0, 4.5)]
    assert recorder.cancelled == []


def test_failed_action_ends_the_dispatch(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder)
    dispatcher.tick()
    clock.now_s = 0.5
    assert dispatcher.on_feedback(0, ACTION_FAILED, "vacuum gripper lost the part")
    result = dispatcher.tick()
    assert result is not None and not result.success
    assert result.failed_action_id == 0
    assert "failed" in result.reason and "vacuum gripper lost the part" in result.reason
    assert result.status is DispatchStatus.ACTION_FAILED
    assert recorder.cancelled == [1]  # the belt move still running is cancelled
    assert dispatcher.node_states()[2] == NODE_FAILED


def test_action_running_too_long_times_out(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder, per_action_timeout_factor=2.0, per_action_timeout_margin_s=1.0)
    dispatcher.tick()
    succeed(dispatcher, clock, 1, 2.0)
    clock.now_s = 3.9  # pick: 1.5 s x 2 + 1 s = 4 s allowed
    assert dispatcher.tick() is None
    clock.now_s = 4.1
    result = dispatcher.tick()
    assert not result.success and result.failed_action_id == 0 and "timed out" in result.reason
    assert result.status is DispatchStatus.TIMED_OUT


def test_an_operator_that_waits_on_the_world_gets_its_extra_margin(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder, per_action_timeout_factor=2.0, per_action_timeout_margin_s=1.0,
                         extra_margin_s={"pick": 10.0})
    dispatcher.tick()
    succeed(dispatcher, clock, 1, 2.0)
    clock.now_s = 13.9  # pick: 1.5 s x 2 + 1 s + 10 s = 14 s allowed
    assert dispatcher.tick() is None
    clock.now_s = 14.1
    result = dispatcher.tick()
    assert result.status is DispatchStatus.TIMED_OUT and result.failed_action_id == 0


def test_the_dispatch_deadline_counts_the_extra_margins(graph):
    actions = graph.plan.actions
    plain = dispatch_deadline_s(actions, 2.0, 1.0, 0.0)
    assert dispatch_deadline_s(actions, 2.0, 1.0, 0.0, extra_margin_s={"pick": 10.0}) == pytest.approx(plain + 10.0)


def test_extra_margins_are_operator_seconds_pairs():
    assert parse_extra_margins(["qc_check:60", " Pick : 1.5"]) == {"qc_check": 60.0, "pick": 1.5}
    assert parse_extra_margins([]) == {}
    for bad in (["qc_check"], ["qc_check:-1"], ["qc_check:nan"], [":3"], ["qc_check:x"], ["a:1", "a:2"]):
        with pytest.raises(ValueError):
            parse_extra_margins(bad)


def test_timeouts_can_be_disabled(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder, timeouts_enabled=False)
    dispatcher.tick()
    clock.now_s = 1000.0
    assert dispatcher.tick() is None


def test_false_precondition_fails_instead_of_waiting(graph):
    clock, recorder = FakeClock(), Recorder()
    recorder.false[1] = "(belt_free) is false"
    dispatcher = esterel(graph, clock, recorder)
    result = dispatcher.tick()
    assert not result.success and result.failed_action_id == 1
    assert result.reason.startswith("precondition false: action 1 (belt_move box1 bin1 bin3)")
    assert result.status is DispatchStatus.PRECONDITION_FALSE
    assert "(belt_free) is false" in result.reason
    assert recorder.cancelled == [0]


def test_false_precondition_may_be_waited_for(graph):
    clock, recorder = FakeClock(), Recorder()
    recorder.false[1] = "(belt_free) is false"
    dispatcher = esterel(graph, clock, recorder, precondition_wait_s=2.0)
    assert dispatcher.tick() is None
    clock.now_s = 1.0
    del recorder.false[1]
    assert dispatcher.tick() is None
    assert recorder.dispatched == [0, 1]


def test_precondition_still_false_after_the_wait_fails(graph):
    clock, recorder = FakeClock(), Recorder()
    recorder.false[1] = "(belt_free) is false"
    dispatcher = esterel(graph, clock, recorder, precondition_wait_s=2.0)
    dispatcher.tick()
    clock.now_s = 2.0
    result = dispatcher.tick()
    assert result is not None and result.failed_action_id == 1


def test_cancel_stops_running_actions(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder)
    dispatcher.tick()
    result = dispatcher.cancel()
    assert not result.success and result.reason == "dispatch cancelled"
    assert result.status is DispatchStatus.CANCELLED
    assert sorted(recorder.cancelled) == [0, 1]
    assert dispatcher.tick() is result


def test_feedback_for_unknown_or_waiting_actions_is_ignored(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder)
    dispatcher.tick()
    assert not dispatcher.on_feedback(42, ACTION_SUCCEEDED_TO_GOAL_STATE)
    assert not dispatcher.on_feedback(3, ACTION_SUCCEEDED_TO_GOAL_STATE)
    assert not dispatcher.on_feedback(0, 99)


def test_node_states_follow_execution(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = esterel(graph, clock, recorder)
    dispatcher.tick()
    succeed(dispatcher, clock, 0, 1.0)
    states = dispatcher.node_states()
    assert states[0] == states[1] == states[2] == NODE_COMPLETED
    assert states[4] == NODE_ACTIVE  # belt_move running
    assert "darkgoldenrod2" in to_dot(graph, states, dispatcher.active_edges())


def test_empty_plan_succeeds_at_once():
    domain = load_domain(os.path.join(PLANNER_DATA, "minicell_domain.pddl"))
    empty = build_esterel_graph(make_plan([]), domain)
    result = EsterelDispatcher(empty, FakeClock(), lambda a: None, lambda a: True).tick()
    assert result.success and result.executed == []


def test_run_loop_with_simulated_action_interface(graph):
    clock = FakeClock()
    due = {}
    dispatcher = None

    def dispatch(action):
        due[action.action_id] = clock.now_s + action.duration_s

    def sleep(period_s):
        clock.now_s += period_s
        for action_id, end_s in list(due.items()):
            if end_s <= clock.now_s:
                del due[action_id]
                dispatcher.on_feedback(action_id, ACTION_SUCCEEDED_TO_GOAL_STATE)

    dispatcher = EsterelDispatcher(graph, clock, dispatch, lambda a: True)
    result = dispatcher.run(sleep, period_s=0.1)
    assert result.success
    assert [e.action_id for e in result.executed] == [0, 1, 2, 3]
    assert result.elapsed_s == pytest.approx(4.1, abs=0.11)


# ---- simple (sequential) dispatcher ---------------------------------------------------------

def test_simple_dispatcher_runs_one_action_at_a_time(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = SimpleDispatcher(graph.plan, clock, recorder.dispatch, recorder.check)
    dispatcher.tick()
    assert recorder.dispatched == [0]
    for action_id, at_s in ((0, 1.5), (1, 3.5), (2, 4.5)):
        succeed(dispatcher, clock, action_id, at_s)
        assert recorder.dispatched == list(range(action_id + 2))
    result = succeed(dispatcher, clock, 3, 6.0)
    assert result.success and [e.action_id for e in result.executed] == [0, 1, 2, 3]


def test_simple_dispatcher_reports_failure_and_false_preconditions(graph):
    clock, recorder = FakeClock(), Recorder()
    dispatcher = SimpleDispatcher(graph.plan, clock, recorder.dispatch, recorder.check)
    dispatcher.tick()
    dispatcher.on_feedback(0, ACTION_FAILED)
    assert not dispatcher.tick().success
    recorder = Recorder()
    recorder.false[0] = "(gripper_free ur) is false"
    result = SimpleDispatcher(graph.plan, FakeClock(), recorder.dispatch, recorder.check).tick()
    assert not result.success and result.reason.startswith("precondition false: action 0")
