"""What the action handlers decide when the sensors are silent (ARIAC's sensor blackout) (pure).

During ARIAC's ``sensor_blackout`` every logical camera, quality-control sensor and break beam
stops publishing for a while (a belt move then stops on the boxes' TF frames instead of the break
beams: :func:`positions_reached`) (GEAR's samples: 50 s once N products are in boxes); the competitor
is not told, nor for how long. A silent camera is not evidence that a part is gone: parts in a bin
do not move on their own and a stray in a box moves only with the box. So a pick or take-out
whose camera reports nothing aims at the pose the population last sensed (its CellModel) and
says so; a camera that does report and shows no such part still fails the action.

The cameras publish at 10 Hz; when no sensor at all has delivered an image for
:data:`SILENT_AFTER_S`, the sensors are taken to be in a blackout (one camera alone being late
is not one), and a handler then does not wait for an image that will not come.

A quality-control check cannot be done from memory (it is what finds faulty products) and a box
never ships unchecked. What an ARIAC competitor does is wait for the sensors to come back while
the rest of the cell keeps working, rather than fail at once and replan the same check again and
again: ``qc_check`` waits, during a blackout, until the sensors speak again, at most
``max_blackout_s`` after they went silent and never past its own deadline (the dispatcher's
timeout for it, less a guard, so that it fails with its own message and not as a timeout).
Outside a blackout it waits the usual ``image_timeout_s``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Iterable, List, Mapping, Optional, Tuple

from agile_cell.cell.poses import Pose

SILENT_AFTER_S = 0.5               # 5 camera periods without an image from any sensor: a blackout
DEADLINE_GUARD_S = 1.0             # fail this long before the dispatcher would time the action out


class PoseSource(Enum):
    """Where a handler's target pose came from."""

    SENSED = "sensed"              # the camera's detection now
    REGISTERED = "registered"      # the population's last sensed pose (the camera was silent)


@dataclass(frozen=True)
class Located:
    """A target pose and where it came from."""

    pose: Pose
    source: PoseSource


def silent_since_s(last_images_s: Iterable[Optional[float]], now_s: float,
                   silent_after_s: float = SILENT_AFTER_S) -> Optional[float]:
    """When the sensors went silent (the latest image from any of them), or None when one spoke
    within ``silent_after_s`` or none ever did (nothing to compare with: not a blackout)."""
    received = [t for t in last_images_s if t is not None]
    if not received:
        return None
    latest = max(received)
    return latest if now_s - latest > silent_after_s else None


def locate(camera_reported: bool, sighting: Optional[Pose], registered: Pose) -> Optional[Located]:
    """The target: the sighting when the camera reported one; the registered pose when the camera
    was silent; None when the camera reported and the part is not there (it is gone)."""
    if not camera_reported:
        return Located(registered, PoseSource.REGISTERED)
    return Located(sighting, PoseSource.SENSED) if sighting is not None else None


@dataclass(frozen=True)
class DispatchTimeouts:
    """The plan dispatcher's per-action timeout: ``planned x factor + margin`` (off: no deadline)."""

    factor: float = 2.0
    margin_s: float = 5.0
    enabled: bool = True
    extra_s: Tuple[Tuple[str, float], ...] = ()     # (operator, extra margin s): ~action_timeout_extra_s

    def timeout_s(self, planned_s: float, operator: str = "") -> float:
        """How long the dispatcher lets an action of ``operator`` planned ``planned_s`` run (inf when off)."""
        if not self.enabled:
            return math.inf
        return planned_s * self.factor + self.margin_s + dict(self.extra_s).get(operator, 0.0)


def qc_wait_until_s(started_s: float, planned_s: float, timeouts: DispatchTimeouts,
                    silent_since: Optional[float], max_blackout_s: float, image_timeout_s: float,
                    guard_s: float = DEADLINE_GUARD_S, operator: str = "qc_check") -> float:
    """Until when (sim s) a quality-control check started at ``started_s`` waits for an image.

    Outside a blackout: ``image_timeout_s`` after the start. During one: until ``max_blackout_s``
    after the sensors went silent. Never past the action's own deadline (the dispatcher's timeout
    less ``guard_s``), and at least until the usual timeout when that deadline allows it.
    """
    deadline = started_s + timeouts.timeout_s(planned_s, operator) - guard_s
    usual = started_s + image_timeout_s
    end = usual if silent_since is None else max(usual, silent_since + max_blackout_s)
    return max(started_s, min(deadline, end))


#: a box whose centre is this close short of a position has reached it (the break beams' window)
TF_STOP_SHORT_M = 0.02


def positions_reached(lead_y_m: float, direction: int, ahead: Iterable[str],
                      position_y_m: Mapping[str, float], short_m: float = TF_STOP_SHORT_M) -> List[str]:
    """The belt positions in ``ahead`` the leading box (world ``y``, moving ``direction`` +1 toward +y
    or -1) has reached: within ``short_m`` short of them or past them. A belt move stops on these
    when the break beams are silent (the boxes' TF frames still come)."""
    return [p for p in ahead if direction * (position_y_m[p] - lead_y_m) <= short_m]
