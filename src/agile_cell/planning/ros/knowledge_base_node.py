"""The ``/rosplan_knowledge_base`` node: a KnowledgeStore behind ROSPlan's knowledge-base API."""
from __future__ import annotations

import logging
import sys
import threading
from typing import Any, List

import rospy
from std_srvs.srv import Empty, EmptyResponse

from rosplan_knowledge_msgs.msg import DomainOperator, StatusUpdate
from agile_cell.params import ParamError
from agile_cell.planning.errors import KnowledgeError, PlanningError
from agile_cell.planning.knowledge import KnowledgeStore, Update
from agile_cell.planning.pddl.parser import load_domain, load_problem
from agile_cell.planning.ros import convert
from agile_cell.planning.ros.knowledge_base_config import KnowledgeBaseConfig
from agile_cell.node_init import init_rospy
from rosplan_knowledge_msgs.srv import (
    GetAttributeService, GetAttributeServiceResponse, GetDomainAttributeService, GetDomainAttributeServiceResponse, GetDomainNameService, GetDomainNameServiceResponse, GetDomainOperatorDetailsService, GetDomainOperatorDetailsServiceResponse, GetDomainOperatorService, GetDomainOperatorServiceResponse, GetDomainPredicateDetailsService, GetDomainPredicateDetailsServiceResponse, GetDomainTypeService, GetDomainTypeServiceResponse, GetInstanceService, GetInstanceServiceResponse, GetMetricService, GetMetricServiceResponse, KnowledgeQueryService, KnowledgeQueryServiceResponse, KnowledgeUpdateService, KnowledgeUpdateServiceArray, KnowledgeUpdateServiceArrayResponse, KnowledgeUpdateServiceResponse, SetNamedBool, SetNamedBoolResponse)


class _RospyLogHandler(logging.Handler):
    """Forwards warnings of the pure knowledge modules to rosout."""

    def emit(self, record: logging.LogRecord) -> None:
        log = rospy.logerr if record.levelno >= logging.ERROR else rospy.logwarn
        log("%s", self.format(record))


def _caller(request: Any) -> str:
    header = getattr(request, "_connection_header", None) or {}
    return str(header.get("callerid", ""))


class KnowledgeBaseNode:
    """ROSPlan's knowledge base (PDDL), with ROSPlan's bugs fixed (see knowledge/store.py).

    All names below are private (``~``): with the default node name ``rosplan_knowledge_base``
    they are ``/rosplan_knowledge_base/<name>``.

    ROS Parameters:
        * **~domain_path** (str, required): PDDL domain file; missing/unparsable: fatal, exit 1.
        * **~problem_path** (str, ""): optional problem whose state, goals, metric and timed
          literals (at now + t) are loaded at start.
        * **~kb_rate** (float, 10): rate (Hz) at which due timed initial literals are applied.

    ROS Publishers:
        * **~status/update** (rosplan_knowledge_msgs/StatusUpdate): after every change (single ``update``,
          ``update_array``, ``clear`` and applied timed literals), with the caller id.

    ROS Services:
        * **~domain/name** (GetDomainNameService), **~domain/types** (GetDomainTypeService:
          types and parallel super_types), **~domain/predicates**, **~domain/functions**
          (GetDomainAttributeService), **~domain/operators** (GetDomainOperatorService),
          **~domain/operator_details** (GetDomainOperatorDetailsService; case-insensitive; an
          unknown name answers an empty operator and logs a warning),
          **~domain/predicate_details** (GetDomainPredicateDetailsService).
        * **~state/instances** (GetInstanceService), **~state/propositions**,
          **~state/functions**, **~state/timed_knowledge**, **~state/goals**
          (GetAttributeService; name filter, "" = all; goals ignore it), **~state/metric**
          (GetMetricService; empty item when there is none).
        * **~update** (KnowledgeUpdateService), **~update_array** (KnowledgeUpdateServiceArray,
          atomic): ``success=false`` and a logged reason for a bad update, state unchanged.
        * **~query_state** (KnowledgeQueryService), **~clear** (std_srvs/Empty),
          **~update_sensed_predicates** (SetNamedBool).
    """

    def __init__(self, config: KnowledgeBaseConfig) -> None:
        """Load the domain (and problem) and create every interface.

        Raises:
            PlanningError: the domain or problem cannot be read, parsed or loaded.
        """
        self._config = config
        self._lock = threading.RLock()
        domain = load_domain(config.domain_path)
        self._domain = domain
        self._store = KnowledgeStore(domain, clock=rospy.get_time)
        if config.problem_path:
            self._store.load_problem(load_problem(config.problem_path, domain), rospy.get_name())
        self._status_pub = rospy.Publisher("~status/update", StatusUpdate, queue_size=100)
        self._store.add_listener(self._publish_status)
        self._services: List[rospy.Service] = []
        for name, srv_type, handler in [
            ("domain/name", GetDomainNameService, self._domain_name),
            ("domain/types", GetDomainTypeService, self._domain_types),
            ("domain/predicates", GetDomainAttributeService, self._domain_predicates),
            ("domain/functions", GetDomainAttributeService, self._domain_functions),
            ("domain/operators", GetDomainOperatorService, self._domain_operators),
            ("domain/operator_details", GetDomainOperatorDetailsService, self._operator_details),
            ("domain/predicate_details", GetDomainPredicateDetailsService, self._predicate_details),
            ("state/instances", GetInstanceService, self._instances),
            ("state/propositions", GetAttributeService, self._propositions),
            ("state/functions", GetAttributeService, self._functions),
            ("state/timed_knowledge", GetAttributeService, self._timed_knowledge),
            ("state/goals", GetAttributeService, self._goals),
            ("state/metric", GetMetricService, self._metric),
            ("update", KnowledgeUpdateService, self._update),
            ("update_array", KnowledgeUpdateServiceArray, self._update_array),
            ("query_state", KnowledgeQueryService, self._query_state),
            ("clear", Empty, self._clear),
            ("update_sensed_predicates", SetNamedBool, self._update_sensed),
        ]:
            self._services.append(rospy.Service("~" + name, srv_type, handler))
        self._timer = rospy.Timer(rospy.Duration(1.0 / config.kb_rate_hz), self._apply_timed)
        rospy.on_shutdown(self.shutdown)
        rospy.loginfo("%s: ready with domain %s (%d instances, %d facts, %d goals)",
                      rospy.get_name(), domain.name, len(self._store.instances()),
                      len(self._store.facts()), len(self._store.goals()))

    @property
    def store(self) -> KnowledgeStore:
        return self._store

    def shutdown(self) -> None:
        self._timer.shutdown()

    def _publish_status(self, revision: int, client: str) -> None:
        self._status_pub.publish(StatusUpdate(last_update_client=client or rospy.get_name(),
                                              last_update_time=rospy.Time.now()))

    def _apply_timed(self, _event: Any) -> None:
        with self._lock:
            self._store.advance(rospy.get_time())

    # ---- domain ----------------------------------------------------------------------------

    def _domain_name(self, _req: Any) -> GetDomainNameServiceResponse:
        return GetDomainNameServiceResponse(domain_name=self._domain.name)

    def _domain_types(self, _req: Any) -> GetDomainTypeServiceResponse:
        types = [t for t in self._domain.types if t != "object"]
        return GetDomainTypeServiceResponse(types=types,
                                            super_types=[self._domain.types[t] for t in types])

    def _domain_predicates(self, _req: Any) -> GetDomainAttributeServiceResponse:
        return GetDomainAttributeServiceResponse(
            items=[convert.predicate_to_msg(p) for p in self._domain.predicates])

    def _domain_functions(self, _req: Any) -> GetDomainAttributeServiceResponse:
        return GetDomainAttributeServiceResponse(
            items=[convert.function_to_msg(f) for f in self._domain.functions])

    def _domain_operators(self, _req: Any) -> GetDomainOperatorServiceResponse:
        return GetDomainOperatorServiceResponse(
            operators=[convert.action_header_to_msg(a) for a in self._domain.actions])

    def _operator_details(self, req: Any) -> GetDomainOperatorDetailsServiceResponse:
        action = self._domain.action(req.name.strip())
        if action is None:
            rospy.logwarn("%s: domain/operator_details: no operator '%s' (operators: %s)",
                          rospy.get_name(), req.name, ", ".join(a.name for a in self._domain.actions))
            return GetDomainOperatorDetailsServiceResponse(op=DomainOperator())
        return GetDomainOperatorDetailsServiceResponse(
            op=convert.operator_to_msg(action, self._domain))

    def _predicate_details(self, req: Any) -> GetDomainPredicateDetailsServiceResponse:
        predicate = self._domain.predicate(req.name.strip())
        if predicate is None:
            rospy.logwarn("%s: domain/predicate_details: no predicate '%s'", rospy.get_name(),
                          req.name)
            return GetDomainPredicateDetailsServiceResponse()
        with self._lock:
            sensed = self._store.is_sensed(predicate.name)
        return GetDomainPredicateDetailsServiceResponse(
            predicate=convert.predicate_to_msg(predicate), is_sensed=sensed)

    # ---- state -----------------------------------------------------------------------------

    def _instances(self, req: Any) -> GetInstanceServiceResponse:
        with self._lock:
            names = self._store.instances(req.type_name, req.include_constants,
                                          req.include_subtypes)
        return GetInstanceServiceResponse(instances=names)

    def _propositions(self, req: Any) -> GetAttributeServiceResponse:
        with self._lock:
            facts = self._store.facts(req.predicate_name)
        return GetAttributeServiceResponse(
            attributes=[convert.knowledge_to_msg(f, self._domain) for f in facts])

    def _functions(self, req: Any) -> GetAttributeServiceResponse:
        with self._lock:
            values = self._store.functions(req.predicate_name)
        return GetAttributeServiceResponse(
            attributes=[convert.knowledge_to_msg(v, self._domain) for v in values])

    def _timed_knowledge(self, req: Any) -> GetAttributeServiceResponse:
        with self._lock:
            timed = self._store.timed_knowledge(req.predicate_name)
        return GetAttributeServiceResponse(
            attributes=[convert.timed_to_msg(t, self._domain) for t in timed])

    def _goals(self, _req: Any) -> GetAttributeServiceResponse:
        with self._lock:
            goals = self._store.goals()
        return GetAttributeServiceResponse(
            attributes=[convert.knowledge_to_msg(g, self._domain) for g in goals])

    def _metric(self, _req: Any) -> GetMetricServiceResponse:
        with self._lock:
            metric = self._store.metric
        return GetMetricServiceResponse(metric=convert.metric_to_msg(metric, self._domain))

    # ---- updates and queries ---------------------------------------------------------------

    def _apply_updates(self, updates: List[Update], client: str, service: str) -> bool:
        try:
            with self._lock:
                self._store.update_array(updates, client)
        except KnowledgeError as error:
            rospy.logwarn("%s: %s from %s rejected, knowledge unchanged: %s", rospy.get_name(),
                          service, client or "?", error)
            return False
        return True

    def _update(self, req: Any) -> KnowledgeUpdateServiceResponse:
        client = _caller(req)
        try:
            update = convert.update_from_msg(req.update_type, req.knowledge)
        except KnowledgeError as error:
            rospy.logwarn("%s: update from %s rejected: %s", rospy.get_name(), client or "?", error)
            return KnowledgeUpdateServiceResponse(success=False)
        return KnowledgeUpdateServiceResponse(success=self._apply_updates([update], client, "update"))

    def _update_array(self, req: Any) -> KnowledgeUpdateServiceArrayResponse:
        client = _caller(req)
        try:
            if len(req.update_type) != len(req.knowledge):
                raise KnowledgeError(f"{len(req.update_type)} update_type for "
                                     f"{len(req.knowledge)} knowledge items")
            updates = [convert.update_from_msg(t, k) for t, k in zip(req.update_type, req.knowledge)]
        except KnowledgeError as error:
            rospy.logwarn("%s: update_array from %s rejected: %s", rospy.get_name(), client or "?",
                          error)
            return KnowledgeUpdateServiceArrayResponse(success=False)
        return KnowledgeUpdateServiceArrayResponse(
            success=self._apply_updates(updates, client, "update_array"))

    def _query_state(self, req: Any) -> KnowledgeQueryServiceResponse:
        response = KnowledgeQueryServiceResponse(all_true=True)
        for item_msg in req.knowledge:
            try:
                item = convert.knowledge_from_msg(item_msg)
                with self._lock:
                    holds = self._store.holds(item)
            except KnowledgeError as error:
                rospy.logwarn("%s: query_state: %s (answered false)", rospy.get_name(), error)
                holds = False
            response.results.append(holds)
            if not holds:
                response.all_true = False
                response.false_knowledge.append(item_msg)
        return response

    def _clear(self, req: Any) -> EmptyResponse:
        with self._lock:
            self._store.clear(_caller(req))
        rospy.loginfo("%s: cleared instances, facts, fluents, goals, metric and timed literals",
                      rospy.get_name())
        return EmptyResponse()

    def _update_sensed(self, req: Any) -> SetNamedBoolResponse:
        try:
            with self._lock:
                self._store.set_sensed(req.name, req.value)
        except KnowledgeError as error:
            rospy.logwarn("%s: update_sensed_predicates: %s", rospy.get_name(), error)
            return SetNamedBoolResponse(success=False)
        return SetNamedBoolResponse(success=True)


def main() -> None:
    """Entry point (scripts/knowledge_base): exit code 1 with a fatal log on a bad configuration."""
    init_rospy("rosplan_knowledge_base")
    handler = _RospyLogHandler(logging.WARNING)
    logging.getLogger("agile_cell.planning").addHandler(handler)
    try:
        KnowledgeBaseNode(KnowledgeBaseConfig.from_params(rospy.get_param))
    except (ParamError, PlanningError, OSError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    rospy.spin()
