"""The ``/rosplan_parsing_interface`` node: planner text -> EsterelPlan (default) or CompletePlan."""
from __future__ import annotations

import sys
import threading
from pathlib import Path
from typing import Any, List, Optional, Sequence, Tuple

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from rosplan_dispatch_msgs.msg import CompletePlan, EsterelPlan
from rosplan_knowledge_msgs.msg import KnowledgeItem
from agile_cell.params import ParamError
from agile_cell.planning.errors import KnowledgeError, PlanningError, PlanParseError
from agile_cell.planning.esterel import build_esterel_graph
from agile_cell.planning.knowledge import Fact
from agile_cell.planning.pddl.model import Atom, Domain, Not, TimedLiteral
from agile_cell.planning.pddl.parser import load_domain
from agile_cell.planning.plan import Plan, parse_plan_text_strict
from agile_cell.planning.ros import convert
from agile_cell.planning.ros.parsing_interface_config import ParsingInterfaceConfig
from agile_cell.planning.ros.kb_client import KbClient, KnowledgeBaseCallError
from agile_cell.planning.ros.plan_msgs import complete_plan_msg, esterel_plan_msg
from agile_cell.node_init import init_rospy
from rosplan_dispatch_msgs.srv import ParsingService, ParsingServiceResponse

def check_plan_fits(plan: Plan, domain: Domain) -> None:
    """Raise PlanParseError if an action is not an operator of ``domain`` or has the wrong arity."""
    for action in plan.actions:
        schema = domain.action(action.name)
        if schema is None:
            raise PlanParseError(f"action {action.signature()}: the domain has no operator '{action.name}'")
        if len(schema.params) != len(action.args):
            raise PlanParseError(f"action {action.signature()}: '{action.name}' takes {len(schema.params)} "
                                 f"argument(s)")


def timed_literals_from_items(items: Sequence[KnowledgeItem], now_s: float) -> List[TimedLiteral]:
    """Pending timed facts of the KB as TimedLiterals relative to ``now_s`` (the plan start)."""
    literals: List[TimedLiteral] = []
    for item in items:
        try:
            timed = convert.timed_from_msg(item)
        except KnowledgeError:
            continue
        if isinstance(timed.item, Fact):
            atom = Atom(timed.item.predicate, tuple(timed.item.args))
            literals.append(TimedLiteral(max(timed.time_s - now_s, 0.0), Not(atom) if timed.item.is_negative else atom))
    return literals


class ParsingInterfaceNode:
    """ROSPlan's parsing interface: ``pddl_esterel_plan_parser`` and ``pddl_simple_plan_parser`` in one.

    Plan text in ROSPlan's format (``0.000: (name a b)  [1.000]``; LPG/POPF output is also read) is
    parsed (only the first block of plan lines, as ROSPlan), checked against the domain's operators,
    and published as an EsterelPlan (``~plan_type`` esterel: the causal/interference graph of
    ``planning.esterel``) or a CompletePlan (simple). ActionDispatch parameters are KeyValues whose keys
    are the operator's parameter labels; every parsed plan gets the next ``plan_id`` (1, 2, ...).
    The domain is ``~domain_path``, or (if empty) the KB's operators (domain/operators,
    operator_details). Pending timed literals of the KB (state/timed_knowledge) add TIL edges.

    ROS Parameters:
        * **~knowledge_base** (str, "rosplan_knowledge_base")
        * **~domain_path** (str, ""): PDDL domain; "" = read the operators from the KB.
        * **~planner_topic** (str, "/rosplan_planner_interface/planner_output")
        * **~plan_topic** (str, "complete_plan")
        * **~plan_type** (str, "esterel"): "esterel" (EsterelPlan) or "simple" (CompletePlan).
        * **~epsilon_time** (float, 0.01): separation before a threatening timed literal (s).
        * **~wait_for_plan_s** (float, 2): ``parse_plan`` waits this long for a planner output newer
          than the last one parsed (the planner's topic may lag behind its service answer).
        * **~use_timed_knowledge** (bool, true)
        * **~max_graph_edges** (int, 200000): an esterel plan whose graph would be larger is refused
          (n actions that all touch one atom make ~n^2 edges; 3000 would take minutes).

    ROS Subscribers:
        * **<planner_topic>** (std_msgs/String): plan texts (the latest is kept).

    ROS Publishers:
        * **~complete_plan** (rosplan_dispatch_msgs/EsterelPlan or rosplan_dispatch_msgs/CompletePlan, latched)

    ROS Services:
        * **~parse_plan** (std_srvs/Empty): parse the latest planner output (a failure is logged).
        * **~parse_plan_from_file** (rosplan_dispatch_msgs/ParsingService): parse ``plan_path``; ``plan_parsed`` is
          false for a missing, unreadable, binary or unparsable file, text without any plan line (an
          empty or comment-only text is the empty plan) or a plan that does not fit the domain.
    """

    def __init__(self, config: ParsingInterfaceConfig) -> None:
        self._config = config
        self._kb = KbClient(config.knowledge_base)
        self._domain: Optional[Domain] = None
        self._condition = threading.Condition()
        self._latest_text: Optional[str] = None
        self._received = 0
        self._parsed_upto = 0
        self._plan_id = 0
        self._parse_lock = threading.Lock()
        plan_class = EsterelPlan if config.plan_type == "esterel" else CompletePlan
        self._plan_pub = rospy.Publisher("~" + config.plan_topic, plan_class, queue_size=1, latch=True)
        self._planner_sub = rospy.Subscriber(config.planner_topic, String, self._on_planner_output, queue_size=5)
        self._services = [
            rospy.Service("~parse_plan", Empty, self._parse_latest),
            rospy.Service("~parse_plan_from_file", ParsingService, self._parse_file),
        ]

    @property
    def config(self) -> ParsingInterfaceConfig:
        return self._config

    def setup(self, timeout_s: float) -> bool:
        """Load the domain (file, or from the KB once its services are up); False if impossible."""
        try:
            if self._config.domain_path:
                self._domain = load_domain(self._config.domain_path)
                return True
            ok, missing = self._kb.wait(timeout_s, ["domain/operators", "domain/operator_details"])
            if not ok:
                rospy.logerr("%s: no ~domain_path and the KB service %s is not available", rospy.get_name(), missing)
                return False
            self._domain = self._domain_from_kb()
            return True
        except (PlanningError, OSError) as error:
            rospy.logerr("%s: cannot load the domain: %s", rospy.get_name(), error)
            return False

    def _domain_from_kb(self) -> Domain:
        actions = []
        for name in self._kb.operator_names():
            op = self._kb.operator(name)
            if op is not None:
                actions.append(convert.operator_from_msg(op))
        return Domain(name="from_knowledge_base", actions=actions)

    # ---- callbacks -----------------------------------------------------------------------

    def _on_planner_output(self, msg: String) -> None:
        with self._condition:
            self._latest_text = msg.data
            self._received += 1
            self._condition.notify_all()

    def _parse_latest(self, _req: Any) -> EmptyResponse:
        with self._condition:
            if self._received <= self._parsed_upto:
                self._condition.wait_for(lambda: self._received > self._parsed_upto, self._config.wait_for_plan_s)
            text, number, fresh = self._latest_text, self._received, self._received > self._parsed_upto
            self._parsed_upto = number
        if text is None:
            rospy.logerr("%s: parse_plan: no planner output received on %s yet", rospy.get_name(),
                         self._config.planner_topic)
            return EmptyResponse()
        if not fresh:
            rospy.logwarn("%s: parse_plan: no new planner output; parsing the last one again", rospy.get_name())
        ok, message = self.parse_and_publish(text, "planner output")
        if not ok:
            rospy.logerr("%s: parse_plan: %s", rospy.get_name(), message)
        return EmptyResponse()

    def _parse_file(self, req: Any) -> ParsingServiceResponse:
        path = req.plan_path.strip()
        try:
            text = Path(path).read_bytes().decode("utf-8")
        except OSError as error:
            rospy.logerr("%s: parse_plan_from_file: cannot read '%s': %s", rospy.get_name(), path, error)
            return ParsingServiceResponse(plan_parsed=False)
        except UnicodeDecodeError:
            rospy.logerr("%s: parse_plan_from_file: '%s' is not a text file (not UTF-8)", rospy.get_name(), path)
            return ParsingServiceResponse(plan_parsed=False)
        ok, message = self.parse_and_publish(text, path)
        if not ok:
            rospy.logerr("%s: parse_plan_from_file: %s", rospy.get_name(), message)
        return ParsingServiceResponse(plan_parsed=ok)

    # ---- parsing -------------------------------------------------------------------------

    def parse_and_publish(self, text: str, source: str) -> Tuple[bool, str]:
        """Parse ``text``, publish the plan message; ``(ok, message)``."""
        with self._parse_lock:
            if self._domain is None:
                return False, "no domain loaded"
            try:
                plan = parse_plan_text_strict(text, source=source)
                check_plan_fits(plan, self._domain)
                self._plan_id += 1
                msg = self._to_msg(plan, self._plan_id)
            except PlanningError as error:
                return False, f"{source}: {error}"
            self._plan_pub.publish(msg)
            rospy.loginfo("%s: plan %d: %d actions, makespan %.3f (%s)", rospy.get_name(), self._plan_id,
                          len(plan.actions), plan.makespan, self._config.plan_type)
            return True, ""

    def _labels(self, name: str) -> List[str]:
        schema = self._domain.action(name)
        return [convert.label(p) for p, _ in schema.params]

    def _to_msg(self, plan: Plan, plan_id: int):
        if self._config.plan_type == "simple":
            return complete_plan_msg(plan, self._labels, plan_id)
        graph = build_esterel_graph(plan, self._domain, self._timed_literals(), self._config.epsilon_time_s,
                                    max_edges=self._config.max_graph_edges)
        return esterel_plan_msg(graph, self._labels, plan_id)

    def _timed_literals(self) -> List[TimedLiteral]:
        if not self._config.use_timed_knowledge:
            return []
        try:
            return timed_literals_from_items(self._kb.timed_knowledge(), rospy.get_time())
        except KnowledgeBaseCallError as error:
            rospy.logwarn_throttle(30.0, "%s: timed literals not read: %s", rospy.get_name(), error)
            return []


def main() -> None:
    """Entry point (scripts/parsing_interface)."""
    init_rospy("rosplan_parsing_interface")
    try:
        node = ParsingInterfaceNode(ParsingInterfaceConfig.from_params(rospy.get_param))
    except (ParamError, PlanningError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not node.setup(30.0):
        sys.exit(1)
    rospy.loginfo("%s: ready (%s plans)", rospy.get_name(), node.config.plan_type)
    rospy.spin()
