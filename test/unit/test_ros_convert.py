"""ROSPlan knowledge messages <-> knowledge items / PDDL AST (no ROS master needed)."""
from __future__ import annotations

from pathlib import Path

import genpy
import pytest
from diagnostic_msgs.msg import KeyValue

from rosplan_knowledge_msgs.msg import (
    DomainAssignment, DomainInequality, ExprBase, ExprComposite, KnowledgeItem)
from agile_cell.planning.errors import KnowledgeError
from agile_cell.planning.knowledge import (
    Fact, FormulaGoal, FunctionValue, Inequality, Instance, Metric, TimedKnowledge, Update,
    UpdateType)
from agile_cell.planning.pddl.model import (
    Action, Assign, Atom, BinOp, Comparison, FluentRef, Neg, Not, Num, Or, Special, TimedCondition,
    TimedEffect)
from agile_cell.planning.pddl.parser import load_domain
from agile_cell.planning.ros import convert
from rosplan_knowledge_msgs.srv import KnowledgeUpdateServiceArrayRequest

DATA = Path(__file__).resolve().parents[1] / "data" / "kb_test"


@pytest.fixture(scope="module")
def domain():
    return load_domain(DATA / "domain.pddl")


def pairs(formula):
    return [(p.key, p.value) for p in formula.typed_parameters]


# ---- expressions ---------------------------------------------------------------------------


def test_expr_to_msg_writes_prefix_tokens(domain):
    expr = BinOp("-", BinOp("*", FluentRef("parts_in", ("box1",)), Num(2)), Neg(Special("#t")))
    tokens = convert.expr_to_msg(expr, domain).tokens
    assert [(t.expr_type, t.op) for t in tokens[:2]] == [(ExprBase.OPERATOR, ExprBase.SUB),
                                                         (ExprBase.OPERATOR, ExprBase.MUL)]
    assert tokens[2].expr_type == ExprBase.FUNCTION and tokens[2].function.name == "parts_in"
    assert pairs(tokens[2].function) == [("b", "box1")]  # ground: key = declared label
    assert (tokens[3].expr_type, tokens[3].constant) == (ExprBase.CONSTANT, 2.0)
    assert (tokens[4].expr_type, tokens[4].op) == (ExprBase.OPERATOR, ExprBase.UMINUS)
    assert (tokens[5].expr_type, tokens[5].special_type) == (ExprBase.SPECIAL, ExprBase.HASHT)


@pytest.mark.parametrize("expr", [
    Num(3.5),
    FluentRef("total_moves", ()),
    BinOp("/", BinOp("+", Num(1), FluentRef("distance", ("home", "bin1"))), Neg(Num(2))),
    BinOp("+", Special("total-time"), BinOp("*", Special("?duration"), Num(0.5))),
])
def test_expr_round_trip(expr, domain):
    assert convert.expr_from_msg(convert.expr_to_msg(expr, domain)) == expr


def test_lifted_expr_round_trip_keeps_variables_and_constants(domain):
    expr = BinOp("+", FluentRef("distance", ("?from", "home")), Num(1))
    msg = convert.expr_to_msg(expr, domain, var_types={"?from": "location"})
    assert pairs(msg.tokens[1].function) == [("from", "location"), ("home", "location")]
    assert convert.expr_from_msg(msg, grounded=False, variables={"from"}) == expr


@pytest.mark.parametrize("tokens, message", [
    ([], "empty"),
    ([ExprBase(expr_type=ExprBase.OPERATOR, op=ExprBase.ADD),
      ExprBase(expr_type=ExprBase.CONSTANT, constant=1.0)], "truncated"),
    ([ExprBase(expr_type=ExprBase.CONSTANT, constant=1.0),
      ExprBase(expr_type=ExprBase.CONSTANT, constant=2.0)], "1 tokens left"),
    ([ExprBase(expr_type=9)], "unknown expr_type 9"),
    ([ExprBase(expr_type=ExprBase.OPERATOR, op=7)], "unknown operator 7"),
])
def test_malformed_prefix_expression_raises(tokens, message):
    with pytest.raises(KnowledgeError, match=message):
        convert.expr_from_msg(ExprComposite(tokens=tokens))


def test_comparison_and_assign_round_trip(domain):
    comparison = Comparison(">=", FluentRef("parts_in", ("box1",)), Num(2))
    msg = convert.comparison_to_msg(comparison, domain)
    assert msg.comparison_type == DomainInequality.GREATEREQ and msg.grounded
    assert convert.comparison_from_msg(msg) == comparison
    assign = Assign("scale-up", FluentRef("parts_in", ("box1",)), Num(3))
    assign_msg = convert.assign_to_msg(assign, domain)
    assert assign_msg.assign_type == DomainAssignment.SCALE_UP
    assert convert.assign_from_msg(assign_msg) == assign


# ---- knowledge items -----------------------------------------------------------------------


@pytest.mark.parametrize("item", [
    Instance("robot", "ur10"),
    Fact("part_at", ("p1", "bin1")),
    Fact("free", ("ur10",), True),
    FunctionValue("distance", ("home", "bin1"), 2.5),
    FunctionValue("parts_in", ("box1",), 2.0, "scale-down"),
    Inequality(Comparison("<", FluentRef("parts_in", ("box1",)), BinOp("+", Num(1), Num(2)))),
    Metric("minimize", BinOp("+", Special("total-time"), FluentRef("total_moves", ()))),
])
def test_knowledge_item_round_trip(item, domain):
    assert convert.knowledge_from_msg(convert.knowledge_to_msg(item, domain)) == item


def test_knowledge_item_values_carry_declared_labels_as_keys(domain):
    msg = convert.knowledge_to_msg(Fact("part_at", ("p1", "bin1")), domain)
    assert msg.knowledge_type == KnowledgeItem.FACT and msg.attribute_name == "part_at"
    assert [(v.key, v.value) for v in msg.values] == [("p", "p1"), ("l", "bin1")]


def test_knowledge_from_msg_ignores_keys_and_lowercases():
    msg = KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="Part_At",
                        values=[KeyValue("whatever", "P1"), KeyValue("", "Bin1")])
    assert convert.knowledge_from_msg(msg) == Fact("part_at", ("p1", "bin1"))


def test_assign_op_mapping_and_continuous_assign_rejected():
    msg = KnowledgeItem(knowledge_type=KnowledgeItem.FUNCTION, attribute_name="f",
                        function_value=2.0, assign_op=KnowledgeItem.AP_SCALE_UP)
    assert convert.knowledge_from_msg(msg).assign_op == "scale-up"
    msg.assign_op = KnowledgeItem.AP_ASSIGN_CTS
    with pytest.raises(KnowledgeError, match="AP_ASSIGN_CTS"):
        convert.knowledge_from_msg(msg)


def test_expression_item_is_a_metric_or_a_formula_goal():
    goal = FormulaGoal("(or (free ur10) (open box1))")
    msg = convert.knowledge_to_msg(goal)
    assert msg.knowledge_type == KnowledgeItem.EXPRESSION and msg.attribute_name == goal.text
    assert convert.knowledge_from_msg(msg, as_goal=True) == goal
    assert convert.metric_from_msg(convert.metric_to_msg(None)) is None
    metric = Metric("maximize", FluentRef("total_moves", ()))
    assert convert.metric_from_msg(convert.metric_to_msg(metric)) == metric


def test_unknown_knowledge_type_raises():
    with pytest.raises(KnowledgeError, match="knowledge_type 9"):
        convert.knowledge_from_msg(KnowledgeItem(knowledge_type=9))


def test_timed_knowledge_carries_initial_time(domain):
    msg = convert.timed_to_msg(TimedKnowledge(1234.5, Fact("open", ("box1",))), domain)
    assert msg.initial_time == genpy.Time.from_sec(1234.5)
    assert convert.timed_from_msg(msg) == TimedKnowledge(1234.5, Fact("open", ("box1",)))


def test_updates_round_trip_through_an_array_request(domain):
    updates = [Update(UpdateType.ADD_KNOWLEDGE, Instance("part", "p3")),
               Update(UpdateType.ADD_KNOWLEDGE, Fact("open", ("box1",)), initial_time_s=50.25),
               Update(UpdateType.ADD_GOAL, FormulaGoal("(or (open box1))")),
               Update(UpdateType.REMOVE_METRIC, None)]
    request = convert.updates_to_array_request(updates, domain)
    assert isinstance(request, KnowledgeUpdateServiceArrayRequest)
    assert list(request.update_type) == [0, 0, 1, 5]
    assert [convert.update_from_msg(t, k) for t, k in zip(request.update_type, request.knowledge)] \
        == updates


def test_unknown_update_type_raises():
    with pytest.raises(KnowledgeError, match="update_type 6"):
        convert.update_from_msg(6, KnowledgeItem())


# ---- domain formulas and operators ---------------------------------------------------------


def test_predicate_function_and_operator_headers(domain):
    assert pairs(convert.predicate_to_msg(domain.predicate("robot_at"))) == [
        ("r", "robot"), ("l", "location")]
    assert pairs(convert.function_to_msg(domain.function("total_moves"))) == []
    header = convert.action_header_to_msg(domain.action("move"))
    assert header.name == "move" and pairs(header) == [
        ("r", "robot"), ("from", "location"), ("to", "location")]


def test_durative_operator_splits_conditions_and_effects_by_time(domain):
    op = convert.operator_to_msg(domain.action("place"), domain)
    assert [f.name for f in op.over_all_simple_condition] == ["robot_at"]
    assert [f.name for f in op.at_start_simple_condition] == ["holding", "open"]
    assert pairs(op.at_start_simple_condition[0]) == [("r", "robot"), ("p", "part")]
    assert len(op.at_start_comparison) == 1 and not op.at_start_comparison[0].grounded
    assert op.at_start_comparison[0].comparison_type == DomainInequality.LESS
    assert [f.name for f in op.at_end_add_effects] == ["free", "part_at"]
    assert [f.name for f in op.at_end_del_effects] == ["holding"]
    assert [a.LHS.name for a in op.at_end_assign_effects] == ["parts_in"]
    assert op.at_end_assign_effects[0].assign_type == DomainAssignment.INCREASE
    assert not (op.at_start_add_effects or op.at_start_del_effects or op.at_end_simple_condition)


def test_plain_action_puts_everything_in_the_at_start_lists(domain):
    op = convert.operator_to_msg(domain.action("go_home"), domain)
    assert [f.name for f in op.at_start_simple_condition] == ["robot_at", "free"]
    assert [f.name for f in op.at_start_del_effects] == ["robot_at"]
    assert [f.name for f in op.at_start_add_effects] == ["robot_at"]
    assert pairs(op.at_start_add_effects[0]) == [("r", "robot"), ("home", "location")]  # constant
    assert [a.LHS.name for a in op.at_start_assign_effects] == ["total_moves"]
    assert not (op.at_end_add_effects or op.at_end_del_effects or op.over_all_simple_condition)


def test_negative_conditions_and_negated_comparisons_at_each_time():
    a = FluentRef("f", ("?x",))
    action = Action("act", [("?x", "thing")], conditions=[
        TimedCondition("start", Not(Atom("p", ("?x",)))),
        TimedCondition("all", Not(Atom("q", ("?x",)))),
        TimedCondition("end", Not(Comparison("<", a, Num(1)))),
        TimedCondition("start", Or((Atom("p", ("?x",)), Atom("q", ("?x",))))),  # not expressible
    ], effects=[TimedEffect("start", Assign("decrease", a, Num(1)))])
    op = convert.operator_to_msg(action)
    assert [f.name for f in op.at_start_neg_condition] == ["p"]
    assert [f.name for f in op.over_all_neg_condition] == ["q"]
    assert op.at_end_comparison[0].comparison_type == DomainInequality.GREATEREQ
    assert not op.at_start_simple_condition and not op.at_start_comparison


def test_operator_round_trip(domain):
    for action in domain.actions:
        back = convert.operator_from_msg(convert.operator_to_msg(action, domain), action.durative)
        assert back.name == action.name and back.params == action.params
        assert sorted(map(repr, back.conditions)) == sorted(map(repr, action.conditions))
        assert sorted(map(repr, back.effects)) == sorted(map(repr, action.effects))


def test_ground_formula_binds_labels_and_keeps_constants(domain):
    op = convert.operator_to_msg(domain.action("go_home"), domain)
    bindings = {"r": "UR10", "from": "bin1"}
    assert convert.ground_formula(op.at_start_del_effects[0], bindings) == ("robot_at", ("ur10", "bin1"))
    assert convert.ground_formula(op.at_start_add_effects[0], bindings) == ("robot_at", ("ur10", "home"))
