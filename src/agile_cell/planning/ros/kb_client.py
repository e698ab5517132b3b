"""A small client of the knowledge base's services for the dispatcher, action interfaces and loop."""
from __future__ import annotations

from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import rospy

from rosplan_knowledge_msgs.msg import DomainOperator, KnowledgeItem
from agile_cell.planning.errors import KnowledgeError, PlanningError
from agile_cell.planning.knowledge import Knowledge, Update
from agile_cell.planning.knowledge.items import Fact
from agile_cell.planning.pddl.model import FluentRef
from agile_cell.planning.ros import convert
from agile_cell.planning.ros.operator_grounding import describe_knowledge
from agile_cell.planning.ros.rosplan_names import DEFAULT_KNOWLEDGE_BASE
from rosplan_knowledge_msgs.srv import (
    GetAttributeService, GetDomainOperatorDetailsService, GetDomainOperatorService, GetDomainPredicateDetailsService, KnowledgeQueryService, KnowledgeUpdateServiceArray)


class KnowledgeBaseCallError(PlanningError):
    """A knowledge-base service call failed (service gone, or it answered an error)."""


class KbClient:
    """Calls ``/<knowledge_base>/...`` services (ROSPlan names); thread-safe (one connection per call).

    A relative ``knowledge_base`` name is resolved in the caller's namespace, so in the root
    namespace ``rosplan_knowledge_base`` is ``/rosplan_knowledge_base``. Operator details are
    cached by lowercase name (``clear_cache`` forgets them). Every call raises
    KnowledgeBaseCallError when the service fails.
    """

    SERVICES = {
        "domain/operators": GetDomainOperatorService,
        "domain/operator_details": GetDomainOperatorDetailsService,
        "domain/predicate_details": GetDomainPredicateDetailsService,
        "state/functions": GetAttributeService,
        "state/goals": GetAttributeService,
        "state/propositions": GetAttributeService,
        "state/timed_knowledge": GetAttributeService,
        "query_state": KnowledgeQueryService,
        "update_array": KnowledgeUpdateServiceArray,
    }

    def __init__(self, knowledge_base: str = DEFAULT_KNOWLEDGE_BASE) -> None:
        name = knowledge_base.strip() or DEFAULT_KNOWLEDGE_BASE
        self.prefix = rospy.resolve_name(name).rstrip("/") + "/"
        self._proxies = {service: rospy.ServiceProxy(self.prefix + service, srv_type)
                         for service, srv_type in self.SERVICES.items()}
        self._operators: Dict[str, DomainOperator] = {}

    # ---- plumbing ------------------------------------------------------------------------

    def wait(self, timeout_s: float, services: Optional[Iterable[str]] = None) -> Tuple[bool, str]:
        """Wait for the services (default: all); ``(True, "")`` or ``(False, <missing service>)``."""
        deadline = rospy.get_rostime().to_sec() + timeout_s
        for service in (services or self.SERVICES):
            try:
                rospy.wait_for_service(self.prefix + service,
                                       max(deadline - rospy.get_rostime().to_sec(), 0.1))
            except rospy.ROSException:
                return False, self.prefix + service
        return True, ""

    def _call(self, service: str, *args, **kwargs):
        try:
            return self._proxies[service](*args, **kwargs)
        except (rospy.ServiceException, rospy.ROSException) as error:
            raise KnowledgeBaseCallError(f"{self.prefix}{service}: {error}") from error

    # ---- domain --------------------------------------------------------------------------

    def operator_names(self) -> List[str]:
        """The domain's operator names (domain/operators)."""
        return [op.name.lower() for op in self._call("domain/operators").operators]

    def operator(self, name: str) -> Optional[DomainOperator]:
        """The operator's details (case-insensitive), None if the domain has no such operator."""
        key = name.strip().lower()
        if key not in self._operators:
            op = self._call("domain/operator_details", name=key).op
            if not op.formula.name:
                return None
            self._operators[key] = op
        return self._operators[key]

    def clear_cache(self) -> None:
        self._operators.clear()

    def is_sensed(self, predicate: str) -> bool:
        """True if ``predicate`` is marked sensed (update_sensed_predicates)."""
        return bool(self._call("domain/predicate_details", name=predicate).is_sensed)

    # ---- state ---------------------------------------------------------------------------

    def goals(self) -> List[KnowledgeItem]:
        return list(self._call("state/goals", predicate_name="").attributes)

    def goal_items(self) -> List[Knowledge]:
        """The goals as knowledge items (for comparing goal sets)."""
        try:
            return [convert.knowledge_from_msg(g, as_goal=True) for g in self.goals()]
        except KnowledgeError as error:
            raise KnowledgeBaseCallError(f"{self.prefix}state/goals: {error}") from error

    def facts(self, predicate: str) -> List[Fact]:
        """The KB's facts of one ``predicate`` (ROSPlan's ``state/propositions`` with its name)."""
        items = self._call("state/propositions", predicate_name=predicate).attributes
        try:
            knowledge = [convert.knowledge_from_msg(item) for item in items]
        except KnowledgeError as error:
            raise KnowledgeBaseCallError(f"{self.prefix}state/propositions: {error}") from error
        return [k for k in knowledge if isinstance(k, Fact)]

    def timed_knowledge(self) -> List[KnowledgeItem]:
        return list(self._call("state/timed_knowledge", predicate_name="").attributes)

    def function_values(self) -> Dict[FluentRef, float]:
        """Every fluent value held by the KB."""
        values: Dict[FluentRef, float] = {}
        for item in self._call("state/functions", predicate_name="").attributes:
            values[FluentRef(item.attribute_name.lower(), tuple(v.value.lower() for v in item.values))] = \
                float(item.function_value)
        return values

    def query(self, items: Sequence[KnowledgeItem]) -> Tuple[bool, List[bool], List[KnowledgeItem]]:
        """query_state: ``(all_true, results, false_knowledge)``; an empty query is all true."""
        if not items:
            return True, [], []
        response = self._call("query_state", knowledge=list(items))
        return bool(response.all_true), list(response.results), list(response.false_knowledge)

    def query_items(self, items: Sequence[Knowledge]) -> Tuple[bool, List[bool]]:
        """query_state of knowledge items: ``(all_true, results)``."""
        all_true, results, _ = self.query([convert.knowledge_to_msg(i) for i in items])
        return all_true, results

    def goals_achieved(self) -> Tuple[bool, List[KnowledgeItem]]:
        """ROSPlan's goalAchieved: ``(True, [])`` for no goals, else query_state of the goals."""
        goals = self.goals()
        all_true, _, false_items = self.query(goals)
        return all_true, false_items

    def update(self, updates: Sequence[Update]) -> bool:
        """update_array (atomic in our KB); True if accepted, False if the KB rejected it."""
        if not updates:
            return True
        try:
            request = convert.updates_to_array_request(updates)
        except KnowledgeError as error:
            raise KnowledgeBaseCallError(f"cannot convert updates: {error}") from error
        return bool(self._call("update_array", update_type=request.update_type,
                               knowledge=request.knowledge).success)


def describe_items(items: Sequence[KnowledgeItem], limit: int = 6) -> str:
    """A short text of KnowledgeItems (e.g. false_knowledge) for logs and messages."""
    texts = []
    for item in items[:limit]:
        try:
            knowledge = convert.knowledge_from_msg(item, as_goal=item.knowledge_type == KnowledgeItem.EXPRESSION)
        except KnowledgeError:
            texts.append(item.attribute_name or "?")
            continue
        texts.append(describe_knowledge(knowledge))
    more = f" (+{len(items) - limit} more)" if len(items) > limit else ""
    return ", ".join(texts) + more
