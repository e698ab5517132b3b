"""``ur_move ?a ?from ?to``: drive the rail to the station ``?to`` (the arm folds meanwhile)."""
from __future__ import annotations

from agile_cell.actions.interfaces.action_base import ActionHandler, StopFn
from agile_cell.actions.errors import ActionFailure
from agile_cell.kinematics.grasp import MotionError
from agile_cell.kinematics.motion import plan_move_rail
from agile_cell.planning.ros.action_interface import DispatchedAction

RAIL_TOLERANCE_M = 0.01


class UrMove(ActionHandler):
    """Plans a rail move from the measured joints, runs it, and checks the rail is at the station."""

    OPERATOR = "ur_move"

    def run(self, action: DispatchedAction, should_stop: StopFn) -> str:
        _, _, target = action.args
        self.check_stop(should_stop, "before moving")
        if target not in self.cell.layout.stations:
            raise ActionFailure(f"unknown station '{target}'")
        rail_m = self.cell.layout.stations[target]
        q_now = self.cell.arm.current_q()
        held = self.cell.held
        try:
            path = plan_move_rail(q_now, rail_m, grasp=held.grasp if held else None,
                                  box_poses_world=list(self.cell.box_poses().values()))
        except MotionError as error:
            raise ActionFailure(f"no rail move to {target}: {error}") from None
        self.say(action, f"rail {q_now[0]:+.3f} -> {rail_m:+.3f} m ({target}), {path.duration_s:.2f} s")
        self.cell.prefetch_next(action, path.end, held.grasp if held else None)
        self.cell.arm.run(path, f"move to {target}")
        rail_now = self.cell.arm.current_q()[0]
        if abs(rail_now - rail_m) > RAIL_TOLERANCE_M:
            raise ActionFailure(f"the rail stopped at {rail_now:+.3f} m, not at {target} ({rail_m:+.3f} m)")
        return f"at {target}"
