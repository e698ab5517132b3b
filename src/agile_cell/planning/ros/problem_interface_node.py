"""The ``/rosplan_problem_interface`` node: builds the PDDL problem from the knowledge base."""
from __future__ import annotations

import sys
import threading
from pathlib import Path
from typing import Any, List, Optional, Set

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from agile_cell.params import ParamError
from agile_cell.planning.errors import KnowledgeError
from agile_cell.planning.knowledge import Instance, ProblemSnapshot, write_problem_text
from agile_cell.planning.ros import convert
from agile_cell.planning.ros.problem_interface_config import ProblemInterfaceConfig
from agile_cell.node_init import init_rospy
from rosplan_dispatch_msgs.srv import ProblemService, ProblemServiceResponse
from rosplan_knowledge_msgs.srv import (
    GetAttributeService, GetDomainNameService, GetDomainTypeService, GetInstanceService, GetMetricService)

SETUP_TIMEOUT_S = 30.0


class KnowledgeBaseClient:
    """Reads a knowledge base's state through its services (no shared memory)."""

    SERVICES = [("domain/name", GetDomainNameService), ("domain/types", GetDomainTypeService),
                ("state/instances", GetInstanceService),
                ("state/propositions", GetAttributeService),
                ("state/functions", GetAttributeService),
                ("state/timed_knowledge", GetAttributeService),
                ("state/goals", GetAttributeService), ("state/metric", GetMetricService)]

    def __init__(self, knowledge_base: str) -> None:
        self._prefix = "/" + knowledge_base.strip("/") + "/"
        self._proxies = {name: rospy.ServiceProxy(self._prefix + name, srv_type)
                         for name, srv_type in self.SERVICES}

    def wait(self, timeout_s: float) -> bool:
        """True once every service is available, False after ``timeout_s``."""
        deadline = rospy.get_time() + timeout_s
        for name, _ in self.SERVICES:
            try:
                rospy.wait_for_service(self._prefix + name, max(deadline - rospy.get_time(), 0.1))
            except rospy.ROSException:
                rospy.logerr("%s: knowledge-base service %s%s not available after %.0f s",
                             rospy.get_name(), self._prefix, name, timeout_s)
                return False
        return True

    def snapshot(self) -> ProblemSnapshot:
        """The knowledge base's current state.

        Raises:
            rospy.ServiceException: a service call failed.
            KnowledgeError: a message could not be converted.
        """
        call = self._proxies
        types: List[str] = list(call["domain/types"]().types)
        objects: List[Instance] = []
        seen: Set[str] = set()
        for type_name in (types + ["object"]) if types else [""]:
            for name in call["state/instances"](type_name=type_name, include_constants=False,
                                                include_subtypes=False).instances:
                if name not in seen:
                    seen.add(name)
                    objects.append(Instance(type_name or "object", name))
        return ProblemSnapshot(
            domain_name=call["domain/name"]().domain_name,
            types=types,
            objects=objects,
            facts=[convert.knowledge_from_msg(k) for k in call["state/propositions"]("").attributes],
            functions=[convert.knowledge_from_msg(k) for k in call["state/functions"]("").attributes],
            timed=[convert.timed_from_msg(k) for k in call["state/timed_knowledge"]("").attributes],
            goals=[convert.knowledge_from_msg(k, as_goal=True)
                   for k in call["state/goals"]("").attributes],
            metric=convert.metric_from_msg(call["state/metric"]().metric),
            now_s=rospy.get_time(),
        )


class ProblemInterfaceNode:
    """ROSPlan's problem interface (PDDL): knowledge-base state -> problem file and topic.

    The problem is built from the KB's services (domain/name, domain/types, state/instances,
    state/propositions, state/functions, state/timed_knowledge, state/goals, state/metric) and
    written by ``knowledge.problem_writer`` in ROSPlan's format.

    ROS Parameters:
        * **~knowledge_base** (str, "rosplan_knowledge_base"): name of the KB node.
        * **~domain_path** (str, ""): accepted for ROSPlan compatibility; the domain comes from the KB.
        * **~problem_path** (str, ""): file written by ~problem_generation_server ("" = none).
        * **~problem_topic** (str, "problem_instance"): name of the problem topic.
        * **~include_timed_fluents** (bool, false): write pending timed fluents (LPG rejects them).
        * **~include_negative_facts** (bool, true): write explicitly-false facts as (not ...).

    ROS Publishers:
        * **~<problem_topic>** (std_msgs/String, latched): the problem text of every generation.

    ROS Services:
        * **~problem_generation_server** (std_srvs/Empty): write ~problem_path and publish.
        * **~problem_generation_server_params** (ProblemService): write ``problem_path`` (or
          ~problem_path if empty), publish, and return the text if ``problem_string_response``;
          ``problem_generated=false`` (and a logged reason) if the KB could not be read or the
          file not written.
    """

    def __init__(self, config: ProblemInterfaceConfig) -> None:
        self._config = config
        self._lock = threading.Lock()
        self._kb = KnowledgeBaseClient(config.knowledge_base)
        self._problem_pub = rospy.Publisher("~" + config.problem_topic, String, queue_size=1,
                                            latch=True)
        self._services = [
            rospy.Service("~problem_generation_server", Empty, self._generate_default),
            rospy.Service("~problem_generation_server_params", ProblemService,
                          self._generate_with_params),
        ]

    @property
    def config(self) -> ProblemInterfaceConfig:
        return self._config

    def setup(self, timeout_s: float) -> bool:
        """Wait for the knowledge base; False if it is not there within ``timeout_s``."""
        return self._kb.wait(timeout_s)

    def generate(self, problem_path: str) -> str:
        """Build the problem text, write it to ``problem_path`` (if any) and publish it.

        Raises:
            rospy.ServiceException, KnowledgeError, OSError: see the callers.
        """
        with self._lock:
            text = write_problem_text(self._kb.snapshot(), self._config.include_timed_fluents,
                                      self._config.include_negative_facts)
            if problem_path:
                path = Path(problem_path)
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(text)
            self._problem_pub.publish(String(data=text))
        return text

    def _try_generate(self, problem_path: str) -> Optional[str]:
        """The problem text, or None (logged) if the KB could not be read or the file written."""
        try:
            return self.generate(problem_path)
        except (rospy.ServiceException, KnowledgeError, OSError) as error:
            rospy.logerr("%s: problem generation failed: %s", rospy.get_name(), error)
            return None

    def _generate_default(self, _req: Any) -> EmptyResponse:
        self._try_generate(self._config.problem_path)  # Empty cannot answer failure: logged only
        return EmptyResponse()

    def _generate_with_params(self, req: Any) -> ProblemServiceResponse:
        text = self._try_generate(req.problem_path.strip() or self._config.problem_path)
        if text is None:
            return ProblemServiceResponse(problem_generated=False, problem_string="")
        return ProblemServiceResponse(problem_generated=True,
                                      problem_string=text if req.problem_string_response else "")


def main() -> None:
    """Entry point (scripts/problem_interface)."""
    init_rospy("rosplan_problem_interface")
    try:
        node = ProblemInterfaceNode(ProblemInterfaceConfig.from_params(rospy.get_param))
    except (ParamError, KnowledgeError) as error:
        rospy.logfatal("%s: cannot start: %s", rospy.get_name(), error)
        sys.exit(1)
    if not node.setup(SETUP_TIMEOUT_S):
        rospy.logfatal("%s: knowledge base /%s not found", rospy.get_name(),
                       node.config.knowledge_base)
        sys.exit(1)
    rospy.loginfo("%s: ready", rospy.get_name())
    rospy.spin()
