"""ROSPlan knowledge messages <-> pure knowledge items and PDDL AST. Importable without a master.

Conventions (as ROSPlan's VAL visitors):

* ``DomainFormula.typed_parameters``: for a domain predicate/function/operator header, key = the
  parameter label without ``?`` and value = its type (untyped: ``object``). In an operator
  condition/effect the key is the operator's parameter label (or the constant's name, when the
  argument is a constant) and the value its type. In ground knowledge (KnowledgeItem values,
  grounded expressions) the key is the declared parameter label (``""`` without a domain) and the
  value the object. Readers use values for ground items and keys for lifted ones; ROSPlan ignores
  keys of KnowledgeItems, and so does this module.
* ``ExprComposite.tokens`` is a prefix expression: an OPERATOR token is followed by its operands
  (two; one for UMINUS), CONSTANT, FUNCTION and SPECIAL tokens are leaves.
* A plain (non-durative) ``:action`` has all its conditions and effects in the ``at_start_*``
  lists, as in ROSPlan. ``when``/``forall`` effects and or/imply/quantified/equality conditions
  cannot be expressed in a DomainOperator and are left out (logged at debug level).
* Goals that are not literals or comparisons (FormulaGoal) travel as an EXPRESSION KnowledgeItem
  whose ``attribute_name`` is the PDDL text; a metric is an EXPRESSION item with ``optimization``
  and ``expr``.
"""
from __future__ import annotations

import logging
from typing import List, Mapping, Optional, Sequence, Set, Tuple

import genpy
from diagnostic_msgs.msg import KeyValue

from rosplan_knowledge_msgs.msg import (
    DomainAssignment, DomainFormula, DomainInequality, DomainOperator, ExprBase, ExprComposite, KnowledgeItem)
from agile_cell.planning.errors import KnowledgeError
from agile_cell.planning.knowledge.items import (
    ASSIGN_OPS, Fact, FormulaGoal, FunctionValue, Inequality, Instance, Knowledge, Metric,
    TimedKnowledge, Update, UpdateType)
from agile_cell.planning.pddl.model import (
    Action, And, Assign, Atom, BinOp, Comparison, Domain, Expr, FluentRef, Formula, Function, Neg,
    Not, Num, Predicate, Special, TimedCondition, TimedEffect, TypedList)
from agile_cell.planning.pddl.operators import NEGATED_COMPARISONS
from rosplan_knowledge_msgs.srv import KnowledgeUpdateServiceArrayRequest, KnowledgeUpdateServiceRequest

_log = logging.getLogger(__name__)

_OPERATORS = {"+": ExprBase.ADD, "-": ExprBase.SUB, "*": ExprBase.MUL, "/": ExprBase.DIV}
_OPERATOR_NAMES = {v: k for k, v in _OPERATORS.items()}
_SPECIALS = {"#t": ExprBase.HASHT, "total-time": ExprBase.TOTAL_TIME, "?duration": ExprBase.DURATION}
_SPECIAL_NAMES = {v: k for k, v in _SPECIALS.items()}
_COMPARISONS = {">": DomainInequality.GREATER, ">=": DomainInequality.GREATEREQ,
                "<": DomainInequality.LESS, "<=": DomainInequality.LESSEQ,
                "=": DomainInequality.EQUALS}
_COMPARISON_NAMES = {v: k for k, v in _COMPARISONS.items()}
_TIMES = {"start": "at_start", "all": "over_all", "end": "at_end"}

VarTypes = Mapping[str, str]  # "?x" -> type, for lifted (operator) formulas


# ---- DomainFormula -------------------------------------------------------------------------


def label(name: str) -> str:
    """A parameter label as ROSPlan writes it: without the leading ``?``."""
    return name[1:] if name.startswith("?") else name


def typed_formula(name: str, params: TypedList) -> DomainFormula:
    """A DomainFormula of a declaration: keys are labels, values types."""
    return DomainFormula(name=name, typed_parameters=[
        KeyValue(key=label(p), value=t or "object") for p, t in params])


def predicate_to_msg(predicate: Predicate) -> DomainFormula:
    return typed_formula(predicate.name, predicate.params)


def function_to_msg(function: Function) -> DomainFormula:
    return typed_formula(function.name, function.params)


def action_header_to_msg(action: Action) -> DomainFormula:
    """The operator name and typed parameters (domain/operators)."""
    return typed_formula(action.name, action.params)


def _lifted_pairs(args: Sequence[str], var_types: VarTypes,
                  domain: Optional[Domain]) -> List[KeyValue]:
    constants = dict(domain.constants) if domain is not None else {}
    pairs = []
    for arg in args:
        if arg.startswith("?"):
            pairs.append(KeyValue(key=label(arg), value=var_types.get(arg, "object")))
        else:
            pairs.append(KeyValue(key=arg, value=constants.get(arg, "object")))
    return pairs


def _ground_pairs(args: Sequence[str], params: Optional[TypedList]) -> List[KeyValue]:
    labels = [label(p) for p, _ in params] if params and len(params) == len(args) else []
    return [KeyValue(key=labels[i] if labels else "", value=a) for i, a in enumerate(args)]


def _lifted_args(pairs: Sequence[KeyValue], variables: Optional[Set[str]]) -> Tuple[str, ...]:
    return tuple("?" + p.key if variables is None or p.key in variables else p.key for p in pairs)


def lifted_atom_to_msg(atom: Atom, var_types: VarTypes,
                       domain: Optional[Domain] = None) -> DomainFormula:
    """An operator condition/effect atom (keys: labels or constant names, values: types)."""
    return DomainFormula(name=atom.predicate,
                         typed_parameters=_lifted_pairs(atom.args, var_types, domain))


def lifted_atom_from_msg(msg: DomainFormula, variables: Optional[Set[str]] = None) -> Atom:
    """Inverse of lifted_atom_to_msg; keys in ``variables`` (labels) become ``?label``, other keys
    are constants (``variables=None``: every key is a variable)."""
    return Atom(msg.name.lower(), _lifted_args(msg.typed_parameters, variables))


def ground_formula(msg: DomainFormula, bindings: Mapping[str, str]) -> Tuple[str, Tuple[str, ...]]:
    """Ground an operator formula with ``bindings`` (label -> object, e.g. an ActionDispatch's
    parameters). A key that is not bound is taken as a constant.

    Returns: ``(name, args)``.
    """
    bound = {label(k).lower(): v for k, v in bindings.items()}
    return msg.name.lower(), tuple(bound.get(p.key.lower(), p.key).lower()
                                   for p in msg.typed_parameters)


# ---- expressions ---------------------------------------------------------------------------


def _function_params(domain: Optional[Domain], name: str) -> Optional[TypedList]:
    function = domain.function(name) if domain is not None else None
    return function.params if function is not None else None


def expr_to_msg(expr: Expr, domain: Optional[Domain] = None,
                var_types: Optional[VarTypes] = None) -> ExprComposite:
    """A prefix ExprComposite. ``var_types`` given: a lifted (operator) expression; otherwise
    ground (function keys are the declared labels when ``domain`` is given)."""
    tokens: List[ExprBase] = []

    def visit(e: Expr) -> None:
        if isinstance(e, Num):
            tokens.append(ExprBase(expr_type=ExprBase.CONSTANT, constant=float(e.value)))
        elif isinstance(e, FluentRef):
            if var_types is not None:
                pairs = _lifted_pairs(e.args, var_types, domain)
            else:
                pairs = _ground_pairs(e.args, _function_params(domain, e.name))
            tokens.append(ExprBase(expr_type=ExprBase.FUNCTION,
                                   function=DomainFormula(name=e.name, typed_parameters=pairs)))
        elif isinstance(e, BinOp):
            if e.op not in _OPERATORS:
                raise KnowledgeError(f"unknown operator '{e.op}'")
            tokens.append(ExprBase(expr_type=ExprBase.OPERATOR, op=_OPERATORS[e.op]))
            visit(e.lhs)
            visit(e.rhs)
        elif isinstance(e, Neg):
            tokens.append(ExprBase(expr_type=ExprBase.OPERATOR, op=ExprBase.UMINUS))
            visit(e.operand)
        elif isinstance(e, Special):
            if e.name not in _SPECIALS:
                raise KnowledgeError(f"unknown special term '{e.name}'")
            tokens.append(ExprBase(expr_type=ExprBase.SPECIAL, special_type=_SPECIALS[e.name]))
        else:
            raise KnowledgeError(f"not an expression: {e!r}")

    visit(expr)
    return ExprComposite(tokens=tokens)


def expr_from_msg(msg: ExprComposite, grounded: bool = True,
                  variables: Optional[Set[str]] = None) -> Expr:
    """Parse prefix tokens into an Expr.

    Args:
        msg: the ExprComposite.
        grounded: True: function arguments are the values; False: the keys (lifted).
        variables: for a lifted expression, the operator's labels (other keys are constants);
            None means every key is a variable.

    Raises:
        KnowledgeError: on an empty, truncated or over-long token list or an unknown token.
    """
    tokens = list(msg.tokens)
    if not tokens:
        raise KnowledgeError("empty expression")
    position = 0

    def parse() -> Expr:
        nonlocal position
        if position >= len(tokens):
            raise KnowledgeError("truncated prefix expression: an operator lacks an operand")
        token = tokens[position]
        position += 1
        if token.expr_type == ExprBase.CONSTANT:
            return Num(float(token.constant))
        if token.expr_type == ExprBase.FUNCTION:
            f = token.function
            if grounded:
                args = tuple(p.value.lower() for p in f.typed_parameters)
            else:
                args = _lifted_args(f.typed_parameters, variables)
            return FluentRef(f.name.lower(), args)
        if token.expr_type == ExprBase.SPECIAL:
            if token.special_type not in _SPECIAL_NAMES:
                raise KnowledgeError(f"unknown special_type {token.special_type}")
            return Special(_SPECIAL_NAMES[token.special_type])
        if token.expr_type == ExprBase.OPERATOR:
            if token.op == ExprBase.UMINUS:
                return Neg(parse())
            if token.op not in _OPERATOR_NAMES:
                raise KnowledgeError(f"unknown operator {token.op}")
            lhs = parse()
            return BinOp(_OPERATOR_NAMES[token.op], lhs, parse())
        raise KnowledgeError(f"unknown expr_type {token.expr_type}")

    expr = parse()
    if position != len(tokens):
        raise KnowledgeError(f"{len(tokens) - position} tokens left after a complete expression")
    return expr


def comparison_to_msg(comparison: Comparison, domain: Optional[Domain] = None,
                      var_types: Optional[VarTypes] = None) -> DomainInequality:
    """``grounded`` is True unless ``var_types`` (a lifted comparison) is given."""
    if comparison.op not in _COMPARISONS:
        raise KnowledgeError(f"unknown comparison '{comparison.op}'")
    return DomainInequality(comparison_type=_COMPARISONS[comparison.op],
                            LHS=expr_to_msg(comparison.lhs, domain, var_types),
                            RHS=expr_to_msg(comparison.rhs, domain, var_types),
                            grounded=var_types is None)


def comparison_from_msg(msg: DomainInequality, grounded: Optional[bool] = None,
                        variables: Optional[Set[str]] = None) -> Comparison:
    """``grounded`` defaults to ``msg.grounded``."""
    if msg.comparison_type not in _COMPARISON_NAMES:
        raise KnowledgeError(f"unknown comparison_type {msg.comparison_type}")
    ground = msg.grounded if grounded is None else grounded
    return Comparison(_COMPARISON_NAMES[msg.comparison_type],
                      expr_from_msg(msg.LHS, ground, variables),
                      expr_from_msg(msg.RHS, ground, variables))


def assign_to_msg(assign: Assign, domain: Optional[Domain] = None,
                  var_types: Optional[VarTypes] = None) -> DomainAssignment:
    """A numeric effect; ``grounded`` is True unless ``var_types`` is given."""
    if assign.op not in ASSIGN_OPS:
        raise KnowledgeError(f"unknown assign operator '{assign.op}'")
    if var_types is not None:
        lhs = DomainFormula(name=assign.fluent.name,
                            typed_parameters=_lifted_pairs(assign.fluent.args, var_types, domain))
    else:
        lhs = DomainFormula(name=assign.fluent.name, typed_parameters=_ground_pairs(
            assign.fluent.args, _function_params(domain, assign.fluent.name)))
    return DomainAssignment(assign_type=ASSIGN_OPS.index(assign.op), LHS=lhs,
                            RHS=expr_to_msg(assign.expr, domain, var_types),
                            grounded=var_types is None)


def assign_from_msg(msg: DomainAssignment, variables: Optional[Set[str]] = None) -> Assign:
    if msg.assign_type >= len(ASSIGN_OPS):
        raise KnowledgeError(f"unsupported assign_type {msg.assign_type} (continuous effects are "
                             f"not supported)")
    if msg.grounded:
        args = tuple(p.value.lower() for p in msg.LHS.typed_parameters)
    else:
        args = _lifted_args(msg.LHS.typed_parameters, variables)
    return Assign(ASSIGN_OPS[msg.assign_type], FluentRef(msg.LHS.name.lower(), args),
                  expr_from_msg(msg.RHS, msg.grounded, variables))


# ---- DomainOperator ------------------------------------------------------------------------


def _conjuncts(formula: Formula) -> List[Formula]:
    if isinstance(formula, And):
        return [f for operand in formula.operands for f in _conjuncts(operand)]
    return [formula]


def operator_to_msg(action: Action, domain: Optional[Domain] = None) -> DomainOperator:
    """The DomainOperator of an action (domain/operator_details).

    Durative: conditions go to at_start/over_all/at_end lists by their time, effects to at_start
    or at_end. Plain action: everything in the at_start lists (ROSPlan's convention).
    """
    var_types = dict(action.params)
    op = DomainOperator(formula=action_header_to_msg(action))
    for condition in action.conditions:
        prefix = _TIMES.get(condition.time if action.durative else "start", "at_start")
        for formula in _conjuncts(condition.formula):
            if isinstance(formula, Atom):
                getattr(op, prefix + "_simple_condition").append(
                    lifted_atom_to_msg(formula, var_types, domain))
            elif isinstance(formula, Not) and isinstance(formula.operand, Atom):
                getattr(op, prefix + "_neg_condition").append(
                    lifted_atom_to_msg(formula.operand, var_types, domain))
            elif isinstance(formula, Comparison):
                getattr(op, prefix + "_comparison").append(
                    comparison_to_msg(formula, domain, var_types))
            elif isinstance(formula, Not) and isinstance(formula.operand, Comparison) \
                    and formula.operand.op in NEGATED_COMPARISONS:
                c = formula.operand
                getattr(op, prefix + "_comparison").append(
                    comparison_to_msg(Comparison(NEGATED_COMPARISONS[c.op], c.lhs, c.rhs), domain, var_types))
            else:
                _log.debug("%s: condition %r has no DomainOperator form; left out", action.name,
                           formula)
    for timed in action.effects:
        prefix = "at_end" if action.durative and timed.time == "end" else "at_start"
        effect = timed.effect
        if isinstance(effect, Atom):
            getattr(op, prefix + "_add_effects").append(lifted_atom_to_msg(effect, var_types, domain))
        elif isinstance(effect, Not) and isinstance(effect.operand, Atom):
            getattr(op, prefix + "_del_effects").append(
                lifted_atom_to_msg(effect.operand, var_types, domain))
        elif isinstance(effect, Assign):
            getattr(op, prefix + "_assign_effects").append(assign_to_msg(effect, domain, var_types))
        else:
            _log.debug("%s: effect %r has no DomainOperator form; left out", action.name, effect)
    return op


def operator_from_msg(msg: DomainOperator, durative: bool = True) -> Action:
    """An Action (no duration: DomainOperator has none) from a DomainOperator.

    ``durative=False`` reads a plain action (everything in the at_start lists, time "start").
    """
    params = [("?" + p.key.lower(), p.value.lower()) for p in msg.formula.typed_parameters]
    variables = {p.key.lower() for p in msg.formula.typed_parameters}
    conditions: List[TimedCondition] = []
    effects: List[TimedEffect] = []
    for prefix, time in (("at_start", "start"), ("over_all", "all"), ("at_end", "end")):
        for f in getattr(msg, prefix + "_simple_condition"):
            conditions.append(TimedCondition(time, lifted_atom_from_msg(f, variables)))
        for f in getattr(msg, prefix + "_neg_condition"):
            conditions.append(TimedCondition(time, Not(lifted_atom_from_msg(f, variables))))
        for c in getattr(msg, prefix + "_comparison"):
            conditions.append(TimedCondition(time, comparison_from_msg(c, False, variables)))
    for prefix, time in (("at_start", "start"), ("at_end", "end")):
        for f in getattr(msg, prefix + "_add_effects"):
            effects.append(TimedEffect(time, lifted_atom_from_msg(f, variables)))
        for f in getattr(msg, prefix + "_del_effects"):
            effects.append(TimedEffect(time, Not(lifted_atom_from_msg(f, variables))))
        for a in getattr(msg, prefix + "_assign_effects"):
            effects.append(TimedEffect(time, assign_from_msg(a, variables)))
    return Action(name=msg.formula.name.lower(), params=params, conditions=conditions,
                  effects=effects, durative=durative)


# ---- KnowledgeItem -------------------------------------------------------------------------


def _stamp(time_s: float) -> genpy.Time:
    return genpy.Time.from_sec(time_s) if time_s > 0 else genpy.Time()


def knowledge_to_msg(item: Knowledge, domain: Optional[Domain] = None,
                     initial_time_s: float = 0.0) -> KnowledgeItem:
    """A KnowledgeItem; ``domain`` fills the value keys with the declared parameter labels."""
    msg = KnowledgeItem(initial_time=_stamp(initial_time_s))
    if isinstance(item, Instance):
        msg.knowledge_type = KnowledgeItem.INSTANCE
        msg.instance_type, msg.instance_name = item.type, item.name
    elif isinstance(item, Fact):
        predicate = domain.predicate(item.predicate) if domain is not None else None
        msg.knowledge_type = KnowledgeItem.FACT
        msg.attribute_name, msg.is_negative = item.predicate, bool(item.is_negative)
        msg.values = _ground_pairs(item.args, predicate.params if predicate else None)
    elif isinstance(item, FunctionValue):
        if item.assign_op not in ASSIGN_OPS:
            raise KnowledgeError(f"unknown assign_op '{item.assign_op}'")
        msg.knowledge_type = KnowledgeItem.FUNCTION
        msg.attribute_name, msg.function_value = item.function, float(item.value)
        msg.values = _ground_pairs(item.args, _function_params(domain, item.function))
        msg.assign_op = ASSIGN_OPS.index(item.assign_op)
    elif isinstance(item, Inequality):
        msg.knowledge_type = KnowledgeItem.INEQUALITY
        msg.ineq = comparison_to_msg(item.comparison, domain)
    elif isinstance(item, Metric):
        msg.knowledge_type = KnowledgeItem.EXPRESSION
        msg.optimization, msg.expr = item.optimization, expr_to_msg(item.expr, domain)
    elif isinstance(item, FormulaGoal):
        msg.knowledge_type = KnowledgeItem.EXPRESSION
        msg.attribute_name = item.text
    else:
        raise KnowledgeError(f"not a knowledge item: {item!r}")
    return msg


def knowledge_from_msg(msg: KnowledgeItem, as_goal: bool = False) -> Knowledge:
    """The item of a KnowledgeItem (keys ignored, names lowercased).

    An EXPRESSION is a FormulaGoal when ``as_goal`` (its ``attribute_name`` is the PDDL text),
    otherwise a Metric. An INEQUALITY is always read as ground.

    Raises:
        KnowledgeError: unknown knowledge_type, AP_ASSIGN_CTS, malformed expression.
    """
    kind = msg.knowledge_type
    args = tuple(v.value.strip().lower() for v in msg.values)
    if kind == KnowledgeItem.INSTANCE:
        return Instance(msg.instance_type.strip().lower(), msg.instance_name.strip().lower())
    if kind == KnowledgeItem.FACT:
        return Fact(msg.attribute_name.strip().lower(), args, bool(msg.is_negative))
    if kind == KnowledgeItem.FUNCTION:
        if msg.assign_op >= len(ASSIGN_OPS):
            raise KnowledgeError(f"unsupported assign_op {msg.assign_op} (AP_ASSIGN_CTS: "
                                 f"continuous change is not supported)")
        return FunctionValue(msg.attribute_name.strip().lower(), args, float(msg.function_value),
                             ASSIGN_OPS[msg.assign_op])
    if kind == KnowledgeItem.INEQUALITY:
        return Inequality(comparison_from_msg(msg.ineq, grounded=True))
    if kind == KnowledgeItem.EXPRESSION:
        if as_goal:
            if not msg.attribute_name.strip():
                raise KnowledgeError("an EXPRESSION goal needs its PDDL text in attribute_name")
            return FormulaGoal(msg.attribute_name.strip().lower())
        return Metric(msg.optimization.strip().lower(), expr_from_msg(msg.expr, grounded=True))
    raise KnowledgeError(f"unknown knowledge_type {kind}")


def metric_to_msg(metric: Optional[Metric], domain: Optional[Domain] = None) -> KnowledgeItem:
    """state/metric's item: an empty KnowledgeItem when there is no metric (as ROSPlan)."""
    return KnowledgeItem() if metric is None else knowledge_to_msg(metric, domain)


def metric_from_msg(msg: KnowledgeItem) -> Optional[Metric]:
    """None unless the item is an EXPRESSION with tokens."""
    if msg.knowledge_type != KnowledgeItem.EXPRESSION or not msg.expr.tokens:
        return None
    return Metric(msg.optimization.strip().lower(), expr_from_msg(msg.expr, grounded=True))


def timed_to_msg(timed: TimedKnowledge, domain: Optional[Domain] = None) -> KnowledgeItem:
    """A pending timed literal/fluent with its absolute ``initial_time``."""
    return knowledge_to_msg(timed.item, domain, initial_time_s=timed.time_s)


def timed_from_msg(msg: KnowledgeItem) -> TimedKnowledge:
    item = knowledge_from_msg(msg)
    if not isinstance(item, (Fact, FunctionValue)):
        raise KnowledgeError("a timed item must be a FACT or a FUNCTION")
    return TimedKnowledge(msg.initial_time.to_sec(), item)


def update_from_msg(update_type: int, msg: KnowledgeItem) -> Update:
    """One request of update/update_array as an Update."""
    try:
        kind = UpdateType(update_type)
    except ValueError:
        raise KnowledgeError(f"unknown update_type {update_type}") from None
    if kind == UpdateType.REMOVE_METRIC:
        return Update(kind, None)
    as_goal = kind in (UpdateType.ADD_GOAL, UpdateType.REMOVE_GOAL)
    return Update(kind, knowledge_from_msg(msg, as_goal=as_goal), msg.initial_time.to_sec())


def update_to_request(update: Update,
                      domain: Optional[Domain] = None) -> KnowledgeUpdateServiceRequest:
    """A KnowledgeUpdateService request for one Update."""
    knowledge = KnowledgeItem() if update.item is None else knowledge_to_msg(
        update.item, domain, update.initial_time_s)
    return KnowledgeUpdateServiceRequest(update_type=int(update.update_type), knowledge=knowledge)


def updates_to_array_request(updates: Sequence[Update], domain: Optional[Domain] = None
                             ) -> KnowledgeUpdateServiceArrayRequest:
    """A KnowledgeUpdateServiceArray request (applied atomically by our KB)."""
    requests = [update_to_request(u, domain) for u in updates]
    return KnowledgeUpdateServiceArrayRequest(update_type=[r.update_type for r in requests],
                                              knowledge=[r.knowledge for r in requests])

