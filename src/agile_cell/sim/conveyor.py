"""The conveyor belt: ARIAC's power rule, a two-way belt speed and how loads ride it.

Power is a percentage in [-100, 100]; as in ARIAC a power is either 0 or has a magnitude in
[50, 100], anything else is refused. Speed along world y is
``-BELT_SPEED_MPS_AT_FULL_POWER * power / 100``: a positive power moves loads toward -y
(ARIAC's direction, toward ``left_nomansland``), a NEGATIVE power toward +y, i.e. toward
``right_nomansland`` where our drone collects (the seed paper's two-way belt).

The belt is disabled until the competition starts (ARIAC 2018: then enabled with power 0).

How loads ride: the belt slab is frictionless and drives its loads kinematically. Before each
physics step every loose body whose bottom touches the belt top gets its velocity set to the
belt's: y the belt speed, z left to physics, x and the angular velocity zero. Guided loads
(the shipping boxes) are also steered back onto the belt centre line and to yaw 0 (mod pi) at
``GUIDE_GAIN_PER_S``, like side guides on a real belt, so a box bumped by the arm keeps its
lane and orientation (the break beams rely on aligned boxes). Loads may sleep (``World``): the
drive wakes the ones it moves (the belt running, or a guide correction over 0.1 mm / 1 mrad), so
a box at rest on a stopped belt sleeps with its contents. Products inside a box sit on
the box base (friction 1.0) and ride with it. The belt speed follows the commanded speed with a bounded acceleration
(``acceleration_mps2``, default 2 m/s^2, well below what the base friction holds), so
contents do not slide and a stop from full speed takes 0.1 s and 1 cm. A load whose leading
edge reaches a belt end, or the trailing edge of a load already held there, is stopped:
nothing ever falls off the belt.
"""
from __future__ import annotations

import math
from typing import Callable, Dict, List, Set, Tuple

import pybullet as p

from agile_cell.cell import layout

MIN_NONZERO_POWER = 50.0
MAX_POWER = 100.0
DEFAULT_ACCELERATION_MPS2 = 2.0
QUEUE_GAP_M = 0.003                 # loads closer than this to a held load are held too
BOTTOM_CONTACT_TOLERANCE_M = 0.005
GUIDE_GAIN_PER_S = 10.0            # lane / yaw correction rate of guided loads
GUIDE_MAX_SPEED_MPS = 0.2
GUIDE_MAX_RATE_RADPS = 1.0
QUEUE_OVERLAP_M = 0.05              # a load this far into a held one still counts as behind it
WAKE_BELOW_MPS = 1e-3               # guide corrections under these (0.1 mm, 1 mrad off) leave
WAKE_BELOW_RADPS = 1e-2             # a sleeping load asleep

Aabb = Tuple[Tuple[float, float, float], Tuple[float, float, float]]


def validate_power(power: float) -> Tuple[bool, str]:
    """ARIAC's rule: 0, or a magnitude in [50, 100]."""
    magnitude = abs(power)
    if power != power:  # NaN
        return False, "power must be a number"
    if magnitude == 0.0 or MIN_NONZERO_POWER <= magnitude <= MAX_POWER:
        return True, ""
    return False, (f"power {power:g} refused: must be 0 or have a magnitude in "
                   f"[{MIN_NONZERO_POWER:g}, {MAX_POWER:g}]")


def speed_for_power(power: float) -> float:
    """Belt velocity along world y (m/s) for a power; negative power moves loads toward +y."""
    return -layout.BELT_SPEED_MPS_AT_FULL_POWER * power / 100.0


class Conveyor:
    """Belt state and the per-step load drive; call :meth:`apply` BEFORE every physics step."""

    def __init__(self, client: int, belt_id: int, is_driven: Callable[[int], bool],
                 physics_dt_s: float, acceleration_mps2: float = DEFAULT_ACCELERATION_MPS2,
                 is_guided: Callable[[int], bool] = lambda body_id: False) -> None:
        self.client = client
        self.belt_id = belt_id
        self.is_driven = is_driven
        self.is_guided = is_guided
        self.physics_dt_s = physics_dt_s
        self.acceleration_mps2 = acceleration_mps2
        self.power = 0.0
        self.enabled = False
        self.speed_mps = 0.0        # actual belt velocity along +y, after the ramp

    @property
    def target_speed_mps(self) -> float:
        """The commanded belt velocity along +y."""
        return speed_for_power(self.power) if self.enabled else 0.0

    @property
    def is_stopped(self) -> bool:
        """True when the belt surface is at rest."""
        return self.speed_mps == 0.0

    def set_enabled(self, enabled: bool) -> None:
        """Enable or disable control; disabling also sets the power to 0."""
        self.enabled = enabled
        if not enabled:
            self.power = 0.0

    def set_power(self, power: float) -> Tuple[bool, str]:
        """Command a power; returns (success, message)."""
        if not self.enabled:
            return False, "conveyor belt is disabled (the competition is not running)"
        ok, message = validate_power(float(power))
        if ok:
            self.power = float(power)
        return ok, message

    def apply(self) -> None:
        """Ramp the belt speed and set the velocity of every load on the belt."""
        max_change = self.acceleration_mps2 * self.physics_dt_s
        change = max(-max_change, min(max_change, self.target_speed_mps - self.speed_mps))
        self.speed_mps += change
        if abs(self.speed_mps) < 1e-9:
            self.speed_mps = 0.0
        loads = self._loads_on_belt()
        held = self._held_loads(loads)
        for body in loads:
            linear, _ = p.getBaseVelocity(body, physicsClientId=self.client)
            vy = 0.0 if body in held else self.speed_mps
            vx, yaw_rate = self._guide(body) if self.is_guided(body) else (0.0, 0.0)
            if vy != 0.0 or abs(vx) > WAKE_BELOW_MPS or abs(yaw_rate) > WAKE_BELOW_RADPS:
                # loads may sleep (World) and a sleeping body ignores a new velocity: wake the
                # ones this step moves; one at rest on its lane sleeps, with what it holds
                p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_WAKE_UP,
                                 physicsClientId=self.client)
            p.resetBaseVelocity(body, (vx, vy, linear[2]), (0.0, 0.0, yaw_rate),
                                physicsClientId=self.client)

    def _guide(self, body: int) -> Tuple[float, float]:
        """(vx, yaw rate) steering a load back to the centre line and to yaw 0 (mod pi)."""
        xyz, quat = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        x, y, z, w = quat
        yaw = math.atan2(2.0 * (x * y + w * z), w * w + x * x - y * y - z * z)
        yaw_error = (yaw + math.pi / 2.0) % math.pi - math.pi / 2.0
        vx = -GUIDE_GAIN_PER_S * (xyz[0] - layout.BELT_X_M)
        rate = -GUIDE_GAIN_PER_S * yaw_error
        return (max(-GUIDE_MAX_SPEED_MPS, min(GUIDE_MAX_SPEED_MPS, vx)),
                max(-GUIDE_MAX_RATE_RADPS, min(GUIDE_MAX_RATE_RADPS, rate)))

    def _loads_on_belt(self) -> List[int]:
        """Bodies whose bottom touches the belt top, in contact order."""
        loads: List[int] = []
        top = layout.BELT_TOP_Z_M
        for contact in p.getContactPoints(bodyA=self.belt_id, physicsClientId=self.client):
            body = contact[2]
            if body in loads or not self.is_driven(body):
                continue
            if abs(contact[6][2] - top) > BOTTOM_CONTACT_TOLERANCE_M:
                continue
            loads.append(body)
        return loads

    def _held_loads(self, bodies: List[int]) -> Set[int]:
        """Loads that may not move along the belt direction: at an end, or queued behind one
        (their AABBs are read only while the belt moves)."""
        if self.speed_mps == 0.0:
            return set(bodies)
        loads: Dict[int, Aabb] = {body: p.getAABB(body, physicsClientId=self.client) for body in bodies}
        forward = 1.0 if self.speed_mps > 0.0 else -1.0
        end = layout.BELT_Y_MAX_M if forward > 0 else layout.BELT_Y_MIN_M

        def leading(aabb: Aabb) -> float:
            return aabb[1][1] if forward > 0 else aabb[0][1]

        def trailing(aabb: Aabb) -> float:
            return aabb[0][1] if forward > 0 else aabb[1][1]

        order: List[int] = sorted(loads, key=lambda body: -forward * leading(loads[body]))
        held: Set[int] = set()
        for body in order:
            aabb = loads[body]
            if forward * (leading(aabb) - end) >= 0.0:
                held.add(body)
                continue
            for other in held:
                other_aabb = loads[other]
                overlap_x = aabb[0][0] < other_aabb[1][0] and other_aabb[0][0] < aabb[1][0]
                gap = forward * (trailing(other_aabb) - leading(aabb))
                if overlap_x and -QUEUE_OVERLAP_M <= gap <= QUEUE_GAP_M:
                    held.add(body)
                    break
        return held
