"""What the repair actions read off the sensors about a box (actions.box_checks), and which
operators the action interfaces serve: pure, no ROS master."""
from pathlib import Path

import pytest

from agile_cell.actions import box_checks
from agile_cell.actions.sensing import CameraView
from agile_cell.cell import layout
from agile_cell.cell.poses import IDENTITY_QUAT, compose, relative, rpy_to_quat
from agile_cell.planning.pddl.parser import load_domain

ROOT = Path(__file__).resolve().parents[2]
BELT_TOP_Z = layout.BELT_TOP_Z_M + layout.SHIPPING_BOX_BASE_THICKNESS_M


def box_at(position: str, shift_y_m: float = 0.0):
    return (layout.BELT_X_M, layout.BELT_POSITION_Y_M[position] + shift_y_m, BELT_TOP_Z), IDENTITY_QUAT


def qc_view_over(position: str, models_in_world):
    """A quality-control image from a sensor looking straight down over ``position``."""
    camera = ((layout.BELT_X_M, layout.BELT_POSITION_Y_M[position], BELT_TOP_Z + 0.755), rpy_to_quat(0.0, 1.5708, 0.0))
    return CameraView(camera, tuple((kind, relative(camera, world)) for kind, world in models_in_world))


def test_the_sensors_are_named_in_the_order_of_their_positions():
    assert box_checks.quality_control_sensors() == ("quality_control_sensor_1", "quality_control_sensor_2")
    first, second = layout.QUALITY_CONTROL_POSITIONS
    assert box_checks.sensor_over(layout.BELT_POSITION_Y_M[first]) == "quality_control_sensor_1"
    assert box_checks.sensor_over(layout.BELT_POSITION_Y_M[second] + 0.03) == "quality_control_sensor_2"
    assert box_checks.sensor_over(layout.BELT_POSITION_Y_M["bin1"]) is None
    assert box_checks.sensor_over(layout.BELT_POSITION_Y_M[first] + 0.2) is None      # still moving past it


def test_faulty_products_are_reported_in_the_frame_of_the_box_under_the_sensor():
    position = layout.QUALITY_CONTROL_POSITIONS[0]
    box = box_at(position, shift_y_m=0.01)
    in_box = ((0.09, -0.2, 0.0), rpy_to_quat(0.0, 0.0, 0.5))
    beside = ((0.0, 0.6, 0.0), IDENTITY_QUAT)                            # on the belt, beyond the box's end
    view = qc_view_over(position, [("model", compose(box, in_box)), ("model", compose(box, beside)),
                                   (layout.SHIPPING_BOX_TYPE, box)])
    faulty = box_checks.faulty_poses_in_box(view, box)
    assert len(faulty) == 1
    assert faulty[0][0] == pytest.approx(in_box[0], abs=1e-6)
    assert box_checks.describe_poses(faulty) == "(9.0, -20.0) cm"


def test_a_faulty_product_at_a_slot_is_found_only_within_tolerance():
    faulty = [((0.09, -0.2, 0.0), IDENTITY_QUAT), ((-0.09, 0.2, 0.0), IDENTITY_QUAT)]
    assert box_checks.faulty_near(faulty, (0.1, -0.21, 0.0), 0.03) == faulty[0]
    assert box_checks.faulty_near(faulty, (0.0, 0.0, 0.0), 0.03) is None
    assert box_checks.faulty_near([], (0.0, 0.0, 0.0), 0.03) is None


def test_a_stray_is_the_detection_of_its_type_nearest_its_recorded_pose():
    box = box_at("bin3")
    recorded = ((0.05, 0.1, 0.0), IDENTITY_QUAT)
    expected = box_checks.stray_world_pose(box, recorded)
    assert expected[0] == pytest.approx((layout.BELT_X_M + 0.05, layout.BELT_POSITION_Y_M["bin3"] + 0.1, BELT_TOP_Z))
    near = ((expected[0][0] + 0.02, expected[0][1], expected[0][2]), IDENTITY_QUAT)
    nearer_other_type = ((expected[0][0] + 0.005, expected[0][1], expected[0][2]), IDENTITY_QUAT)
    far = ((expected[0][0] + 0.3, expected[0][1], expected[0][2]), IDENTITY_QUAT)
    products = [("gear_part", far), ("disk_part", nearer_other_type), ("gear_part", near)]
    assert box_checks.nearest_product(products, "gear_part", expected, 0.1) == near
    assert box_checks.nearest_product(products, "gear_part", expected, 0.01) is None


def test_the_action_interfaces_serve_every_operator_of_the_domain():
    from agile_cell.actions.interfaces import cell_actions_node
    domain = load_domain(ROOT / "pddl" / "domain.pddl")
    assert set(cell_actions_node.OPERATORS) == {action.name for action in domain.actions}
    take_out = next(h for h in cell_actions_node.HANDLERS if h.OPERATOR == "ur_take_out")
    assert take_out.operators() == ("ur_take_out", "ur_clear_slot")
