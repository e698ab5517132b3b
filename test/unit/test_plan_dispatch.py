"""The plan dispatcher node's logic without rospy: the latest plan kept, a plan message read and
checked, the dispatcher made for it, and the feedback it publishes for an action it failed itself."""
from __future__ import annotations

import threading

from diagnostic_msgs.msg import KeyValue
from rosplan_dispatch_msgs.msg import ActionFeedback
from agile_cell.planning.dispatch import DispatchResult, EsterelDispatcher, SimpleDispatcher
from agile_cell.planning.outcomes import DispatchStatus
from agile_cell.planning.plan import make_plan
from agile_cell.planning.ros.plan_dispatch import (ActiveDispatch, PlanMailbox, false_conditions, feedback_text,
                                                   make_dispatcher, own_failure_feedback, read_plan, wait_until)
from agile_cell.planning.ros.plan_dispatcher_config import PlanDispatcherConfig
from agile_cell.planning.ros.plan_msgs import complete_plan_msg

WAIT_S = 5.0


def two_actions(duration_s: float = 2.0):
    return make_plan([("move", ("a", "b"), 0.0, duration_s), ("pick", ("b",), duration_s, 1.0)])


def plan_msg(plan=None, plan_id: int = 4):
    plan = plan if plan is not None else two_actions()
    return complete_plan_msg(plan, lambda name: ["x", "y"][:2 if name == "move" else 1], plan_id=plan_id)


def config(**params) -> PlanDispatcherConfig:
    return PlanDispatcherConfig.from_params(lambda name, default: params.get(name[1:], default))


def test_the_latest_plan_is_taken_and_a_repeat_is_flagged():
    mailbox = PlanMailbox()
    assert mailbox.take(0.0) == (None, False)
    first, second = plan_msg(plan_id=1), plan_msg(plan_id=2)
    mailbox.put(first)
    mailbox.put(second)
    assert mailbox.take(0.0) == (second, False)
    assert mailbox.take(0.0) == (second, True)


def test_a_plan_arriving_while_waiting_is_taken_as_new():
    mailbox = PlanMailbox()
    mailbox.put(plan_msg(plan_id=1))
    mailbox.take(0.0)
    newer = plan_msg(plan_id=2)
    threading.Timer(0.05, mailbox.put, args=(newer,)).start()
    assert mailbox.take(WAIT_S) == (newer, False)


def test_a_plan_message_is_read_with_its_plan_id():
    plan = read_plan(plan_msg(plan_id=4))
    assert plan.defect is None and plan.graph is None and plan.plan_id == 4
    assert [a.name for a in plan.actions] == ["move", "pick"] and sorted(plan.dispatches) == [0, 1]


def test_a_negative_duration_is_a_defect():
    msg = plan_msg()
    msg.plan[0].duration = -1.0
    assert read_plan(msg).defect


def test_a_simple_plan_gets_a_simple_dispatcher_with_the_configs_timeouts():
    dispatched = []
    plan = read_plan(plan_msg())
    dispatcher = make_dispatcher(config(time_scale=2.0), plan, lambda: 0.0, dispatched.append,
                                 lambda action: (True, ""), lambda action: None)
    assert isinstance(dispatcher, SimpleDispatcher) and not isinstance(dispatcher, EsterelDispatcher)
    untimed = make_dispatcher(config(timeout_actions=False), plan, lambda: 0.0, dispatched.append,
                              lambda action: (True, ""), lambda action: None)
    assert isinstance(untimed, SimpleDispatcher)


def test_own_failures_are_reported_once_and_not_for_actions_that_ended():
    plan = read_plan(plan_msg(plan_id=4))
    active = ActiveDispatch(make_dispatcher(config(), plan, lambda: 0.0, lambda a: None, lambda a: (True, ""),
                                            lambda a: None), plan.plan_id, plan.dispatches, None)
    failed = DispatchResult(DispatchStatus.PRECONDITION_FALSE, "false: (at a)", [], failed_action_id=1)
    feedback = own_failure_feedback(failed, active)
    assert feedback.status == ActionFeedback.ACTION_PRECONDITION_FALSE and feedback.plan_id == 4
    assert feedback.action_id == 1 and feedback.information[0].value == "false: (at a)"
    timed_out = DispatchResult(DispatchStatus.TIMED_OUT, "timeout", [], failed_action_id=1)
    assert own_failure_feedback(timed_out, active).status == ActionFeedback.ACTION_FAILED
    active.ended.add(1)
    assert own_failure_feedback(failed, active) is None
    assert own_failure_feedback(DispatchResult(DispatchStatus.SUCCEEDED, "", []), active) is None


def test_a_cancel_is_sent_once():
    plan = read_plan(plan_msg())
    active = ActiveDispatch(make_dispatcher(config(), plan, lambda: 0.0, lambda a: None, lambda a: (True, ""),
                                            lambda a: None), plan.plan_id, plan.dispatches, None)
    assert active.claim_cancel(0) and not active.claim_cancel(0)
    assert active.still_running() == [] and active.new_dot(False) is None


def test_feedback_and_condition_texts():
    assert feedback_text([KeyValue("message", "lost the part"), KeyValue("where", "bin1")]) == \
        "lost the part; where=bin1"
    assert false_conditions(["(a)", "(b)", "(c)"], [True, False, False]) == "false: (b), (c)"


def test_wait_until_answers_whether_it_came_in_time():
    looks = []
    assert wait_until(lambda: len(looks) >= 3, WAIT_S, lambda: looks.append(1))
    assert not wait_until(lambda: False, 0.0, lambda: None)
