"""The cell node's inputs: ARIAC's services and the arm command subscriber.

Threading: every handler runs in a rospy thread and never touches the cell (PyBullet) itself.
It queues a job on the :class:`~agile_cell.gear.sim_queue.SimCommandQueue`; the simulation loop
runs it between two physics steps and the service waits for the answer (at most
``service_timeout_s`` wall seconds, then it answers failure). Arm commands are queued without
waiting (topics cannot answer); a refused command is logged with its reason (rospy.logwarn).
ARIAC's response types have no ``message`` field, so every refusal is logged the same way.
"""
from __future__ import annotations

from typing import Callable, List, Tuple, TypeVar

import rospy
from std_srvs.srv import Trigger, TriggerResponse
from trajectory_msgs.msg import JointTrajectory

from agile_cell.gear import conversions
from agile_cell.gear.config import CellNodeConfig
from agile_cell.gear.errors import SimLoopUnavailable
from agile_cell.gear.sim_queue import SimCommandQueue
from agile_cell.sim.cell import Cell
from agile_cell.sim.errors import SimError
from agile_cell.sim.scorer import SubmitStatus
from osrf_gear.srv import (
    ConveyorBeltControl, ConveyorBeltControlResponse, DroneControl, DroneControlResponse, GetMaterialLocations,
    GetMaterialLocationsResponse, PopulationControl, PopulationControlResponse, SubmitShipment,
    SubmitShipmentResponse, VacuumGripperControl, VacuumGripperControlResponse)

T = TypeVar("T")


class CellServices:
    """Advertises the services and the arm command subscriber (see CellNode's docstring)."""

    def __init__(self, cell: Cell, queue: SimCommandQueue, config: CellNodeConfig) -> None:
        self.cell = cell
        self.queue = queue
        self.config = config
        self.services: List[rospy.Service] = [
            rospy.Service("/ariac/start_competition", Trigger, self._start_competition),
            rospy.Service("/ariac/end_competition", Trigger, self._end_competition),
            rospy.Service("/ariac/gripper/control", VacuumGripperControl, self._gripper_control),
            rospy.Service("/ariac/conveyor/control", ConveyorBeltControl, self._conveyor_control),
            rospy.Service("/ariac/drone", DroneControl, self._drone),
            # ARIAC advertises it in both modes; in competition mode it refuses every team call.
            rospy.Service("/ariac/submit_shipment", SubmitShipment, self._submit_shipment),
        ]
        if config.development_mode:
            # GEAR offers these only without ARIAC_COMPETITION (its --development-mode)
            self.services.append(rospy.Service("/ariac/material_locations", GetMaterialLocations,
                                               self._material_locations))
            self.services.append(rospy.Service("/ariac/population/control", PopulationControl,
                                               self._population_control))
            self.services += [rospy.Service(f"/ariac/{box}/clear_shipping_box", Trigger, self._clear_box(box))
                              for box in sorted(cell.box_poses())]
        self.arm_command = rospy.Subscriber("/ariac/arm/command", JointTrajectory,
                                            self._on_arm_command, queue_size=10)

    def shutdown(self) -> None:
        """Stop serving."""
        self.arm_command.unregister()
        for service in self.services:
            service.shutdown("cell node stopping")

    # ---- helpers ---------------------------------------------------------------------------------
    def _in_sim(self, function: Callable[[], T], what: str, refused: T) -> T:
        """Run ``function`` in the simulation thread; ``refused`` (logged) if it does not answer."""
        try:
            return self.queue.call(function, self.config.service_timeout_s)
        except SimLoopUnavailable as error:
            rospy.logerr("%s: %s", what, error)
        except SimError as error:
            rospy.logwarn("%s: refused: %s", what, error)
        return refused

    # ---- competition ---------------------------------------------------------------------------
    def _start_competition(self, _request) -> TriggerResponse:
        ok, message = self._in_sim(self.cell.start_competition, "/ariac/start_competition",
                                   (False, "simulation loop not answering"))
        if ok:
            rospy.loginfo("/ariac/start_competition: %s", message)
        return TriggerResponse(success=ok, message=message)

    def _end_competition(self, _request) -> TriggerResponse:
        ok, message = self._in_sim(self.cell.end_competition, "/ariac/end_competition",
                                   (False, "simulation loop not answering"))
        rospy.loginfo("/ariac/end_competition: %s", message)
        return TriggerResponse(success=ok, message=message)

    # ---- gripper, belt, drone --------------------------------------------------------------------
    def _gripper_control(self, request) -> VacuumGripperControlResponse:
        enable = bool(request.enable)
        ok = self._in_sim(lambda: self.cell.set_gripper(enable), "/ariac/gripper/control", False)
        return VacuumGripperControlResponse(success=ok)

    def _conveyor_control(self, request) -> ConveyorBeltControlResponse:
        power = float(request.power)
        ok, message = self._in_sim(lambda: self.cell.set_conveyor_power(power),
                                   "/ariac/conveyor/control", (False, "simulation loop not answering"))
        if not ok:
            rospy.logwarn("/ariac/conveyor/control: power %g refused: %s", power, message)
        return ConveyorBeltControlResponse(success=ok)

    def _drone(self, request) -> DroneControlResponse:
        shipment_type = request.shipment_type.strip()
        ok, message = self._in_sim(lambda: self.cell.drone_ship(shipment_type), "/ariac/drone",
                                   (False, "simulation loop not answering"))
        (rospy.loginfo if ok else rospy.logwarn)("/ariac/drone '%s': %s", shipment_type, message)
        return DroneControlResponse(success=ok)

    # ---- development-mode extras -----------------------------------------------------------------
    def _submit_shipment(self, request) -> SubmitShipmentResponse:
        if not self.config.development_mode:
            rospy.logerr("/ariac/submit_shipment: competition mode is enabled so this service is not enabled")
            return SubmitShipmentResponse(success=False, inspection_result=0.0)
        box_name = conversions.box_name_from_id(request.shipping_box_id)
        shipment_type = request.shipment_type.strip()
        status, score = self._in_sim(lambda: self.cell.submit_shipment(box_name, shipment_type),
                                     "/ariac/submit_shipment", (None, 0.0))
        if status is None:
            raise rospy.ServiceException("simulation loop not answering")
        if status is SubmitStatus.NOT_RUNNING:
            # GEAR's handler returns false here, so the caller's call fails (not success=False)
            rospy.logerr("/ariac/submit_shipment: competition is not running so shipping boxes "
                         "cannot be submitted")
            raise rospy.ServiceException("competition is not running")
        log = rospy.loginfo if status is SubmitStatus.SCORED else rospy.logwarn
        log("/ariac/submit_shipment: '%s' as '%s': %s, inspection result %g", request.shipping_box_id,
            shipment_type, status.value, score)
        return SubmitShipmentResponse(success=status.box_taken, inspection_result=score)

    def _clear_box(self, box_name: str) -> Callable[[object], TriggerResponse]:
        def clear(_request) -> TriggerResponse:
            ok = self._in_sim(lambda: self.cell.clear_box(box_name), f"/ariac/{box_name}/clear_shipping_box",
                              False)
            return TriggerResponse(success=ok, message="" if ok else f"{box_name} is not in the cell")
        return clear

    def _population_control(self, request) -> PopulationControlResponse:
        action = request.action.strip()
        ok = self._in_sim(lambda: self.cell.population_control(action), "/ariac/population/control", False)
        if not ok:
            rospy.logerr("/ariac/population/control: illegal action '%s' (pause, resume, restart)", action)
        return PopulationControlResponse(success=ok)

    def _material_locations(self, request) -> GetMaterialLocationsResponse:
        material = request.material_type.strip()
        units = self._in_sim(lambda: self.cell.material_locations(material),
                             "/ariac/material_locations", [])
        return GetMaterialLocationsResponse(storage_units=conversions.storage_units(units))

    # ---- arm -------------------------------------------------------------------------------------
    def _on_arm_command(self, trajectory: JointTrajectory) -> None:
        try:
            self.queue.post(lambda: self._command_arm(trajectory))
        except SimLoopUnavailable as error:
            rospy.logwarn("/ariac/arm/command dropped: %s", error)

    def _command_arm(self, trajectory: JointTrajectory) -> Tuple[bool, str]:
        """Runs in the simulation thread."""
        delay_s = conversions.trajectory_delay_s(trajectory.header.stamp.to_sec(),
                                                 self.cell.sim_time_s)
        ok, reason = self.cell.command_arm(list(trajectory.joint_names),
                                           conversions.trajectory_points(trajectory, delay_s))
        if not ok:
            rospy.logwarn("/ariac/arm/command refused: %s", reason)
        return ok, reason
