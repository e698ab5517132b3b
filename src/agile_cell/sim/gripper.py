"""ARIAC's vacuum gripper rule on the UR10's suction cup, in PyBullet.

The gripper attaches a body only when suction is enabled, the suction cup touches it,
``is_grippable(body_id)`` holds and the contact normal lies within
``max_normal_angle_deg`` of the suction axis (ARIAC: dot > 0.95, about 18 deg). The
attachment is a fixed constraint at the current relative pose (no snapping). Disabling
suction removes the constraint at once and the part falls under physics.

While a part is held, its collisions with the cup are off (the constraint alone holds it,
so contact forces and the constraint do not fight); after a release they come back as
soon as the part no longer overlaps the cup.
"""
from __future__ import annotations

import math
from typing import Callable, Optional, Tuple

import numpy as np
import pybullet as p

from agile_cell.sim.arm import Ur10OnRail
from agile_cell.sim.errors import SimError

CONTACT_DISTANCE_M = 1e-4        # a reported contact closer than this counts as touching
# Strength of the fixed constraint holding the part: ample for a part under the arm's
# accelerations, small enough that an arm still pressing down after the attach squeezes
# the part into its support with at most this force.
ATTACH_MAX_FORCE_N = 150.0


class VacuumGripper:
    """Suction at ``arm``'s ``vacuum_gripper_link``; call :meth:`update` after every physics step."""

    def __init__(self, client: int, arm: Ur10OnRail, is_grippable: Callable[[int], bool],
                 max_normal_angle_deg: float = 18.0, check_period_s: float = 0.004) -> None:
        if not 0.0 < max_normal_angle_deg < 90.0:
            raise SimError(f"max_normal_angle_deg must be in (0, 90), got {max_normal_angle_deg}")
        if check_period_s < 0.0:
            raise SimError(f"check_period_s must not be negative, got {check_period_s}")
        self.client = client
        self.arm = arm
        self.is_grippable = is_grippable
        self.min_normal_cosine = math.cos(math.radians(max_normal_angle_deg))
        self.check_period_s = check_period_s
        self._enabled = False
        self._attached_body: Optional[int] = None
        self._attached_link = -1
        self._constraint_id: Optional[int] = None
        self._ignored_body: Optional[int] = None   # force-detached, until it leaves the cup
        self._uncollided: Optional[Tuple[int, int]] = None  # (body, link) whose cup collisions are off
        self._last_update_s: Optional[float] = None
        self._last_check_s: Optional[float] = None
        self._attached_time_s = 0.0

    # --- state ----------------------------------------------------------------------------

    @property
    def enabled(self) -> bool:
        """Suction on."""
        return self._enabled

    @property
    def attached(self) -> bool:
        """A body is held."""
        return self._attached_body is not None

    @property
    def attached_body(self) -> Optional[int]:
        """PyBullet id of the held body, or None."""
        return self._attached_body

    @property
    def attached_time_s(self) -> float:
        """Accumulated sim time spent enabled and attached (ARIAC's product travel time)."""
        return self._attached_time_s

    # --- commands ---------------------------------------------------------------------------

    def set_enabled(self, enable: bool) -> None:
        """Switch suction; switching it off releases a held part immediately."""
        self._enabled = bool(enable)
        if not self._enabled:
            self._release()
            self._ignored_body = None

    def force_detach(self) -> None:
        """Drop the held part although suction stays on (ARIAC's faulty-gripper drops).

        The dropped body is not picked up again until it has left the suction cup.
        """
        if self._attached_body is not None:
            self._ignored_body = self._attached_body
        self._release()

    def update(self, now_s: float) -> None:
        """Account attached time and, at most every ``check_period_s``, try to attach."""
        if self._last_update_s is not None and self._enabled and self.attached:
            self._attached_time_s += max(now_s - self._last_update_s, 0.0)
        self._last_update_s = now_s
        if self._uncollided is not None and not self.attached:
            self._restore_collisions_when_clear()
        if not self._enabled or self.attached:
            return
        if self._last_check_s is not None and now_s - self._last_check_s < self.check_period_s - 1e-9:
            return
        self._last_check_s = now_s
        candidate = self._aligned_contact()
        if candidate is not None:
            self._attach(*candidate)

    # --- internals --------------------------------------------------------------------------

    def _aligned_contact(self) -> Optional[Tuple[int, int]]:
        """(body, link) of a grippable body touching the cup along the suction axis, if any."""
        _, orientation = self.arm.suction_pose_world()
        suction_axis = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)[:, 2]
        contacts = p.getContactPoints(bodyA=self.arm.body_id, linkIndexA=self.arm.suction_link_index,
                                      physicsClientId=self.client)
        ignored_still_touching = False
        for contact in contacts:
            body, link, distance_m = contact[2], contact[4], contact[8]
            if body == self.arm.body_id or distance_m > CONTACT_DISTANCE_M:
                continue
            if body == self._ignored_body:
                ignored_still_touching = True
                continue
            if not self.is_grippable(body):
                continue
            # contact[7] is the normal on the part pointing at the cup; the suction axis points into the part.
            if -float(np.dot(contact[7], suction_axis)) >= self.min_normal_cosine:
                return body, link
        if not ignored_still_touching:
            self._ignored_body = None
        return None

    def _attach(self, body: int, link: int) -> None:
        cup_state = p.getLinkState(self.arm.body_id, self.arm.suction_link_index, computeForwardKinematics=True,
                                   physicsClientId=self.client)
        cup_com_xyz, cup_com_quat = cup_state[0], cup_state[1]
        if link == -1:
            part_xyz, part_quat = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        else:
            part_state = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=self.client)
            part_xyz, part_quat = part_state[0], part_state[1]
        inverse_xyz, inverse_quat = p.invertTransform(cup_com_xyz, cup_com_quat)
        relative_xyz, relative_quat = p.multiplyTransforms(inverse_xyz, inverse_quat, part_xyz, part_quat)
        self._constraint_id = p.createConstraint(
            self.arm.body_id, self.arm.suction_link_index, body, link, p.JOINT_FIXED, (0.0, 0.0, 0.0),
            relative_xyz, (0.0, 0.0, 0.0), relative_quat, (0.0, 0.0, 0.0, 1.0), physicsClientId=self.client)
        p.changeConstraint(self._constraint_id, maxForce=ATTACH_MAX_FORCE_N, physicsClientId=self.client)
        self._attached_body, self._attached_link = body, link
        if self._uncollided is not None and self._uncollided != (body, link):
            self._set_cup_collision(*self._uncollided, enable=True)
        self._set_cup_collision(body, link, enable=False)
        self._uncollided = (body, link)

    def _set_cup_collision(self, body: int, link: int, enable: bool) -> None:
        p.setCollisionFilterPair(self.arm.body_id, body, self.arm.suction_link_index, link, int(enable),
                                 physicsClientId=self.client)

    def _restore_collisions_when_clear(self) -> None:
        body, link = self._uncollided  # type: ignore[misc]
        overlaps = p.getClosestPoints(self.arm.body_id, body, 0.0, self.arm.suction_link_index, link,
                                      physicsClientId=self.client)
        if not overlaps:
            self._set_cup_collision(body, link, enable=True)
            self._uncollided = None

    def _release(self) -> None:
        if self._constraint_id is not None:
            p.removeConstraint(self._constraint_id, physicsClientId=self.client)
        self._constraint_id = None
        self._attached_body, self._attached_link = None, -1
