#!/usr/bin/env python3
"""Regenerates the joint waypoints of test/rostest/test_ariac_client.py (run from the repository root,
after `source setup.bash`): the motions an ARIAC team would have taught its arm for trial
test/data/gear/one_disk.yaml, computed here once with agile_cell's planners on the simulated cell
(no ROS). The client test itself imports nothing of agile_cell; it replays these.

    python test/data/gear/make_ariac_client_motions.py > /tmp/motions.txt
"""
import numpy as np

from agile_cell.kinematics import motion, ur10
from agile_cell.kinematics.grasp import as_matrix
from agile_cell.sim.cell import Cell
from agile_cell.sim.trial import load_trial

TRIAL = "test/data/gear/one_disk.yaml"


def run(cell, path):
    assert cell.command_arm(ur10.JOINT_NAMES, path.points)[0]
    goal = np.array(path.points[-1].positions)
    cell.step_until(lambda: float(np.max(np.abs(np.array(cell.joint_state()[1]) - goal))) < 0.003, 30.0)
    return [(round(p.time_from_start_s, 4), [round(v, 5) for v in p.positions]) for p in path.points]


def main() -> None:
    cell = Cell(load_trial(TRIAL))
    cell.start_competition()
    cell.step(10)
    box = as_matrix(cell.box_poses()["shipping_box_0"])
    part = as_matrix(next(iter(cell.part_poses().values())))
    q = lambda: np.array(cell.joint_state()[1])  # noqa: E731
    motions = {}
    motions["to_bin4"] = run(cell, motion.plan_move_rail(q(), motion.station_rail_position("bin4"),
                                                         facing=motion.FACING_BINS, box_poses_world=[box]))
    pick = motion.plan_pick(q(), part, "disk_part", box_poses_world=[box])
    motions["pick_approach"] = run(cell, pick.approach)
    cell.set_gripper(True)
    assert cell.command_arm(ur10.JOINT_NAMES, pick.descend.points)[0]
    assert cell.step_until(lambda: cell.gripper_state()[1], 20.0), "no attach"
    motions["pick_descend"] = [(round(p.time_from_start_s, 4), [round(v, 5) for v in p.positions])
                               for p in pick.descend.points]
    grasp = motion.grasp_from_poses(ur10.suction_face_pose_world(q()),
                                    as_matrix(next(iter(cell.part_poses().values()))), "disk_part")
    motions["pick_lift"] = run(cell, pick.lift)
    place = motion.plan_place(q(), box @ as_matrix(((0, 0, 0), (0, 0, 0, 1))), grasp, box_poses_world=[box])
    motions["place_approach"] = run(cell, place.approach)
    motions["place_descend"] = run(cell, place.descend)
    cell.set_gripper(False)
    cell.step(300)
    motions["place_retreat"] = run(cell, place.retreat)
    print("MOTIONS = {")
    for name, points in motions.items():
        print(f"    {name!r}: [")
        for t, positions in points:
            print(f"        ({t}, {positions}),")
        print("    ],")
    print("}")


if __name__ == "__main__":
    main()
